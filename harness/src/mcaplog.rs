//! MCAP logs of closed-loop runs, for Foxglove, the official readers, and `review`.
//!
//! One file per run. Channels (protobuf, schemas in [`crate::proto`]), one message per
//! logged tick each, `log_time` = simulation time in ns (`k·Ts`), `sequence` = tick `k`:
//!
//! | topic          | schema                  | fields |
//! |----------------|-------------------------|--------|
//! | `/reference`   | `gantry.v1.Reference`   | x_d, v_d, a_d |
//! | `/measurement` | `gantry.v1.Measurement` | position (quantized), velocity (backward difference) |
//! | `/true_state`  | `gantry.v1.TrueState`   | position, velocity (MuJoCo), f_u |
//! | `/control`     | `gantry.v1.Control`     | v, w, w_d, w_da1, w_da2, w_ds, s |
//! | `/estimates`   | `gantry.v1.Estimates`   | θ̂ by name, d_c, cov_bound, update (0 none, 1 right, 2 left, 3 both, 4 lumped) |
//! | `/x_axis`      | `gantry.v1.XAxis`       | two-axis runs only: x_d, v_d, position (true), measured, v, tool_x, tool_y, tool_z (the tool point in the world) |
//!
//! Metadata `gantry-suite/run` records the scenario file as run, the model's path and
//! SHA-256, the versions of the suite, mujoco-rs and MuJoCo, the git commit when known, and
//! the run's settings; `gantry-suite/run_end` records how the run ended (`complete`,
//! `interrupted`, `error` with the message). The writer closes a chunk every
//! `flush_every` ticks (0.5 s of simulated time by default) and flushes it to disk, so a
//! crashed run leaves readable data up to the last chunk; [`McapSink::finish`] is always
//! called explicitly and its errors surface (the mcap crate's `Drop` would ignore them).
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::mcapw::{ChannelSpec, Mcap};
use rust_ctrl::interface::{Breakdown, Reference, Update};

use crate::HarnessError;
use crate::metrics::Norms;
use crate::proto::{self, MsgDef};
use crate::sim::{Tick, TickSink, XTick};

/// What the log's metadata says about a run.
#[derive(Clone, Debug, PartialEq)]
pub struct LogHeader {
    pub scenario_name: String,
    pub scenario_path: String,
    pub scenario_text: String,
    pub model_path: String,
    pub model_sha256: String,
    pub controller: String,
    pub kind: String,
    pub theta_names: Vec<String>,
    pub true_theta: Vec<Option<f64>>,
    pub ts: f64,
    pub duration: f64,
    pub metric_period: f64,
    pub substeps: usize,
    pub timestep: f64,
    pub steps: usize,
    pub decimate: usize,
    /// A two-axis run: the log has the `/x_axis` channel.
    pub two_axis: bool,
}

/// The git commit of the source tree, when git and a checkout are there.
pub fn git_commit() -> &'static str {
    static C: OnceLock<String> = OnceLock::new();
    C.get_or_init(|| {
        std::process::Command::new("git")
            .args(["-C", env!("CARGO_MANIFEST_DIR"), "rev-parse", "HEAD"])
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
            .unwrap_or_else(|| "unknown".into())
    })
}

impl LogHeader {
    fn to_map(&self) -> BTreeMap<String, String> {
        let j = |v: &dyn erased::Json| v.json();
        let mut m = BTreeMap::new();
        m.insert("scenario_name".into(), self.scenario_name.clone());
        m.insert("scenario_path".into(), self.scenario_path.clone());
        m.insert("scenario_toml".into(), self.scenario_text.clone());
        m.insert("model_path".into(), self.model_path.clone());
        m.insert("model_sha256".into(), self.model_sha256.clone());
        m.insert("controller".into(), self.controller.clone());
        m.insert("kind".into(), self.kind.clone());
        m.insert("theta_names".into(), j(&self.theta_names));
        m.insert("true_theta".into(), j(&self.true_theta));
        m.insert("ts".into(), j(&self.ts));
        m.insert("duration".into(), j(&self.duration));
        m.insert("metric_period".into(), j(&self.metric_period));
        m.insert("substeps".into(), j(&self.substeps));
        m.insert("timestep".into(), j(&self.timestep));
        m.insert("steps".into(), j(&self.steps));
        m.insert("decimate".into(), j(&self.decimate));
        m.insert("two_axis".into(), j(&self.two_axis));
        m.insert("suite_version".into(), env!("CARGO_PKG_VERSION").into());
        m.insert("mujoco_rs_version".into(), "7.0.0".into());
        m.insert("mujoco_version".into(), "3.17.0".into());
        m.insert("git_commit".into(), git_commit().into());
        m
    }

    fn from_map(m: &BTreeMap<String, String>) -> Result<Self, String> {
        fn get<T: serde::de::DeserializeOwned>(m: &BTreeMap<String, String>, k: &str) -> Result<T, String> {
            let s = m.get(k).ok_or_else(|| format!("metadata lacks '{k}'"))?;
            serde_json::from_str(s).map_err(|e| format!("metadata '{k}': {e}"))
        }
        let s = |k: &str| m.get(k).cloned().ok_or_else(|| format!("metadata lacks '{k}'"));
        Ok(Self {
            scenario_name: s("scenario_name")?,
            scenario_path: s("scenario_path")?,
            scenario_text: s("scenario_toml")?,
            model_path: s("model_path")?,
            model_sha256: s("model_sha256")?,
            controller: s("controller")?,
            kind: s("kind")?,
            theta_names: get(m, "theta_names")?,
            true_theta: get(m, "true_theta")?,
            ts: get(m, "ts")?,
            duration: get(m, "duration")?,
            metric_period: get(m, "metric_period")?,
            substeps: get(m, "substeps")?,
            timestep: get(m, "timestep")?,
            steps: get(m, "steps")?,
            decimate: get(m, "decimate")?,
            // Logs written before two-axis runs existed lack the key.
            two_axis: if m.contains_key("two_axis") {
                get(m, "two_axis")?
            } else {
                false
            },
        })
    }
}

mod erased {
    pub trait Json {
        fn json(&self) -> String;
    }
    impl<T: serde::Serialize> Json for T {
        fn json(&self) -> String {
            serde_json::to_string(self).unwrap_or_default()
        }
    }
}

const REF: usize = 0;
const MEAS: usize = 1;
const TRUE: usize = 2;
const CTRL: usize = 3;
const EST: usize = 4;
const TOPICS: [&str; 5] = ["/reference", "/measurement", "/true_state", "/control", "/estimates"];

fn defs(theta_names: &[String]) -> [MsgDef; 5] {
    let mut est: Vec<&str> = theta_names.iter().map(String::as_str).collect();
    est.extend(["d_c", "cov_bound"]);
    [
        MsgDef::new("gantry.v1.Reference", &["x_d", "v_d", "a_d"], None),
        MsgDef::new("gantry.v1.Measurement", &["position", "velocity"], None),
        MsgDef::new("gantry.v1.TrueState", &["position", "velocity", "f_u"], None),
        MsgDef::new(
            "gantry.v1.Control",
            &["v", "w", "w_d", "w_da1", "w_da2", "w_ds", "s"],
            None,
        ),
        MsgDef::new("gantry.v1.Estimates", &est, Some("update")),
    ]
}

const X_TOPIC: &str = "/x_axis";

fn x_def() -> MsgDef {
    MsgDef::new(
        "gantry.v1.XAxis",
        &["x_d", "v_d", "position", "measured", "v", "tool_x", "tool_y", "tool_z"],
        None,
    )
}

/// Chunk compression of the log.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogCompression {
    None,
    Zstd,
}

/// Logging options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogOptions {
    pub compression: LogCompression,
    /// Log every `decimate`-th tick (1 = all, 5 kHz).
    pub decimate: usize,
    /// Close and flush a chunk every this many logged ticks.
    pub flush_every: usize,
}

impl Default for LogOptions {
    fn default() -> Self {
        Self {
            compression: LogCompression::Zstd,
            decimate: 1,
            flush_every: 2500,
        }
    }
}

/// Writes one run's ticks into an MCAP file as they happen.
pub struct McapSink {
    path: PathBuf,
    mcap: Mcap,
    has_estimates: bool,
    /// Index of the `/x_axis` channel (two-axis runs).
    x_channel: Option<usize>,
    n_theta: usize,
    ts_ns: u64,
    opts: LogOptions,
    vals: [f64; 16],
    logged: usize,
    last_k: Option<usize>,
}

impl std::fmt::Debug for McapSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapSink")
            .field("path", &self.path)
            .field("logged", &self.logged)
            .finish()
    }
}

impl McapSink {
    pub fn create(path: &Path, header: &LogHeader, opts: LogOptions) -> Result<Self, HarnessError> {
        if opts.decimate == 0 {
            return Err(HarnessError::setting("--mcap-decimate", 0, "must be at least 1"));
        }
        if opts.flush_every == 0 {
            return Err(HarnessError::setting("flush_every", 0, "must be at least 1"));
        }
        let has_estimates = !header.theta_names.is_empty();
        let channel = |topic: &str, def: &MsgDef| ChannelSpec {
            topic: topic.into(),
            schema_name: def.full_name.clone(),
            schema_encoding: "protobuf".into(),
            schema_data: def.descriptor_set(),
            message_encoding: "protobuf".into(),
        };
        let mut channels: Vec<ChannelSpec> = defs(&header.theta_names)
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != EST || has_estimates)
            .map(|(i, def)| channel(TOPICS[i], def))
            .collect();
        let x_channel = header.two_axis.then(|| {
            channels.push(channel(X_TOPIC, &x_def()));
            channels.len() - 1
        });
        let mut mcap = Mcap::create(path, &channels, opts.compression == LogCompression::Zstd)?;
        mcap.metadata("gantry-suite/run", &header.to_map())?;
        Ok(Self {
            path: path.to_path_buf(),
            mcap,
            has_estimates,
            x_channel,
            n_theta: header.theta_names.len(),
            ts_ns: (header.ts * 1e9).round() as u64,
            opts,
            vals: [0.0; 16],
            logged: 0,
            last_k: None,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    #[inline]
    fn put(&mut self, ch: usize, k: usize, n: usize, uint: Option<u32>) {
        let t = k as u64 * self.ts_ns;
        self.mcap
            .message_doubles(ch as u16 + 1, k as u32, t, &self.vals[..n], uint);
    }

    /// Ends the file: a `run_end` metadata record with `status` and `message`, then the
    /// summary section. Returns the number of ticks logged.
    pub fn finish(mut self, status: &str, message: &str) -> Result<usize, HarnessError> {
        let mut m = BTreeMap::new();
        m.insert("status".into(), status.into());
        m.insert("message".into(), message.into());
        m.insert("ticks_logged".into(), self.logged.to_string());
        m.insert("last_tick".into(), self.last_k.map_or("none".into(), |k| k.to_string()));
        self.mcap.metadata("gantry-suite/run_end", &m)?;
        self.mcap.finish()?;
        Ok(self.logged)
    }
}

impl TickSink for McapSink {
    #[inline]
    fn x_tick(&mut self, k: usize, x: &XTick) -> Result<(), HarnessError> {
        let Some(ch) = self.x_channel else { return Ok(()) };
        if !k.is_multiple_of(self.opts.decimate) {
            return Ok(());
        }
        self.vals[..8].copy_from_slice(&[
            x.reference.x,
            x.reference.v,
            x.x,
            x.q,
            x.v,
            x.tool[0],
            x.tool[1],
            x.tool[2],
        ]);
        self.put(ch, k, 8, None);
        Ok(())
    }

    #[inline]
    fn tick(&mut self, k: usize, t: &Tick) -> Result<(), HarnessError> {
        if !k.is_multiple_of(self.opts.decimate) {
            return Ok(());
        }
        let r = &t.reference;
        self.vals[..3].copy_from_slice(&[r.x, r.v, r.a]);
        self.put(REF, k, 3, None);
        self.vals[..2].copy_from_slice(&[t.q, t.qv]);
        self.put(MEAS, k, 2, None);
        self.vals[..3].copy_from_slice(&[t.x, t.xdot, t.f_u]);
        self.put(TRUE, k, 3, None);
        let b = &t.breakdown;
        self.vals[..7].copy_from_slice(&[t.v, t.w, b.w_d, b.w_da1, b.w_da2, b.w_ds, b.s]);
        self.put(CTRL, k, 7, None);
        if self.has_estimates {
            let n = self.n_theta;
            self.vals[..n].copy_from_slice(&b.theta[..n]);
            self.vals[n] = b.d_c;
            self.vals[n + 1] = b.cov_bound;
            self.put(EST, k, n + 2, Some(b.update as u32));
        }
        self.logged += 1;
        self.last_k = Some(k);
        if self.logged.is_multiple_of(self.opts.flush_every) {
            self.mcap.flush_chunk()?;
        }
        Ok(())
    }
}

/// What `review` reads back from a log.
#[derive(Debug)]
pub struct LogContents {
    pub header: LogHeader,
    /// `run_end` metadata, if the file got that far.
    pub end: Option<BTreeMap<String, String>>,
    /// Whether the file has its summary section (it was finished).
    pub has_summary: bool,
    /// Where reading stopped early, if it did (a file cut short).
    pub read_error: Option<String>,
    /// Messages per topic.
    pub counts: BTreeMap<String, u64>,
    /// The ticks, in order (only fully logged ticks: every channel present).
    pub ticks: Vec<(usize, Tick)>,
    /// A two-axis run's X ticks, one per entry of `ticks` (empty otherwise).
    pub x_ticks: Vec<XTick>,
}

impl LogContents {
    /// A complete run: finished, summary present, ended with status `complete`.
    pub fn is_complete(&self) -> bool {
        self.has_summary
            && self.read_error.is_none()
            && self
                .end
                .as_ref()
                .and_then(|m| m.get("status"))
                .is_some_and(|s| s == "complete")
    }

    /// ‖e‖ over the last metric period, from the true and the measured position, computed
    /// exactly as the run computed them (bit for bit when the log is not decimated).
    /// A two-axis log's tool-point figures over the last period (µm), recomputed from the log.
    pub fn tool_norms(&self) -> Option<crate::crossaxis::ToolNorms> {
        if self.x_ticks.is_empty() {
            return None;
        }
        let ty: Vec<Tick> = self.ticks.iter().map(|(_, t)| *t).collect();
        crate::crossaxis::tool_norms(&ty, &self.x_ticks, self.n_metric())
    }

    /// How many of the logged ticks the last period's metrics cover (fewer in a decimated log).
    pub fn n_metric(&self) -> usize {
        let h = &self.header;
        (((h.metric_period / h.ts).round() as usize) / h.decimate.max(1)).min(self.ticks.len())
    }

    pub fn metrics(&self) -> (Norms, Norms) {
        let n = self.ticks.len();
        let last = &self.ticks[n - self.n_metric()..];
        (
            Norms::of(last.iter().map(|(_, t)| t.x - t.reference.x)),
            Norms::of(last.iter().map(|(_, t)| t.q - t.reference.x)),
        )
    }
}

/// Reads a log written by [`McapSink`]; a file cut short is read up to where it breaks.
pub fn read_log(path: &Path) -> Result<LogContents, HarnessError> {
    let bytes = std::fs::read(path).map_err(|err| HarnessError::Io {
        path: path.to_path_buf(),
        err,
    })?;
    let bad = |msg: String| HarnessError::Output {
        path: path.to_path_buf(),
        msg,
    };
    if bytes.len() < 8 || &bytes[..8] != mcap::MAGIC {
        return Err(bad("not an MCAP file (no magic)".into()));
    }
    let has_summary = matches!(mcap::Summary::read(&bytes), Ok(Some(_)));
    let mut topics: BTreeMap<u16, String> = BTreeMap::new();
    let mut meta: Option<BTreeMap<String, String>> = None;
    let mut end = None;
    let mut counts = BTreeMap::new();
    let mut read_error = None;
    // Partial ticks keyed by k: one slot per channel.
    let mut rows: BTreeMap<usize, ([bool; 5], Tick)> = BTreeMap::new();
    let mut x_rows: BTreeMap<usize, XTick> = BTreeMap::new();
    let mut n_theta = 0usize;
    let reader = mcap::read::ChunkFlattener::new_with_options(&bytes, mcap::read::Options::IgnoreEndMagic.into())
        .map_err(|e| bad(e.to_string()))?;
    let mut vals = [0.0f64; 16];
    for rec in reader {
        let rec = match rec {
            Ok(r) => r,
            Err(e) => {
                read_error = Some(e.to_string());
                break;
            }
        };
        match rec {
            mcap::records::Record::Channel(c) => {
                topics.insert(c.id, c.topic.clone());
            }
            mcap::records::Record::Metadata(m) if m.name == "gantry-suite/run" => {
                if let Ok(names) =
                    serde_json::from_str::<Vec<String>>(m.metadata.get("theta_names").map_or("[]", |s| s.as_str()))
                {
                    n_theta = names.len();
                }
                meta = Some(m.metadata);
            }
            mcap::records::Record::Metadata(m) if m.name == "gantry-suite/run_end" => end = Some(m.metadata),
            mcap::records::Record::Message { header, data } => {
                let Some(topic) = topics.get(&header.channel_id) else {
                    continue;
                };
                *counts.entry(topic.clone()).or_insert(0u64) += 1;
                if topic == X_TOPIC {
                    vals.fill(0.0);
                    proto::decode(&data, &mut vals)
                        .map_err(|e| bad(format!("{topic} message {}: {e}", header.sequence)))?;
                    let v = &vals;
                    x_rows.insert(
                        header.sequence as usize,
                        XTick {
                            reference: Reference {
                                x: v[0],
                                v: v[1],
                                a: 0.0,
                            },
                            x: v[2],
                            q: v[3],
                            v: v[4],
                            tool: [v[5], v[6], v[7]],
                        },
                    );
                    continue;
                }
                let Some(ch) = TOPICS.iter().position(|t| t == topic) else {
                    continue;
                };
                vals.fill(0.0);
                let uint = proto::decode(&data, &mut vals)
                    .map_err(|e| bad(format!("{topic} message {}: {e}", header.sequence)))?;
                let k = header.sequence as usize;
                let entry = rows.entry(k).or_insert_with(|| ([false; 5], Tick::default()));
                entry.0[ch] = true;
                let t = &mut entry.1;
                match ch {
                    REF => {
                        t.reference = Reference {
                            x: vals[0],
                            v: vals[1],
                            a: vals[2],
                        }
                    }
                    MEAS => (t.q, t.qv) = (vals[0], vals[1]),
                    TRUE => (t.x, t.xdot, t.f_u) = (vals[0], vals[1], vals[2]),
                    CTRL => {
                        t.v = vals[0];
                        t.w = vals[1];
                        let b = &mut t.breakdown;
                        (b.w_d, b.w_da1, b.w_da2, b.w_ds, b.s) = (vals[2], vals[3], vals[4], vals[5], vals[6]);
                    }
                    _ => {
                        let b: &mut Breakdown = &mut t.breakdown;
                        b.theta[..n_theta].copy_from_slice(&vals[..n_theta]);
                        b.n_theta = n_theta as u8;
                        b.d_c = vals[n_theta];
                        b.cov_bound = vals[n_theta + 1];
                        b.update = match uint.unwrap_or(0) {
                            1 => Update::Right,
                            2 => Update::Left,
                            3 => Update::Both,
                            4 => Update::Lumped,
                            _ => Update::None,
                        };
                    }
                }
            }
            _ => {}
        }
    }
    let meta = meta.ok_or_else(|| bad("no gantry-suite/run metadata: not a log of this suite".into()))?;
    let header = LogHeader::from_map(&meta).map_err(bad)?;
    let need_est = !header.theta_names.is_empty();
    let mut ticks: Vec<(usize, Tick)> = rows
        .into_iter()
        .filter(|(_, (seen, _))| seen[..4].iter().all(|&s| s) && (!need_est || seen[EST]))
        .map(|(k, (_, mut t))| {
            t.t = k as f64 * header.ts;
            (k, t)
        })
        .collect();
    // A two-axis log keeps the ticks where both axes are present.
    let mut x_ticks = vec![];
    if header.two_axis {
        ticks.retain(|(k, _)| x_rows.contains_key(k));
        x_ticks = ticks.iter().map(|(k, _)| x_rows[k]).collect();
    }
    Ok(LogContents {
        header,
        end,
        has_summary,
        read_error,
        counts,
        ticks,
        x_ticks,
    })
}
