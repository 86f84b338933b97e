//! MCAP logs of closed-loop runs, for Foxglove, the official readers, and `review`.
//!
//! One file per run. Channels (protobuf, schemas in `proto`), one message per
//! logged tick each, `log_time` = `t₀ + k·Ts` in ns with `t₀` the run's start
//! ([`LogExtras::origin_ns`], [`time_origin_ns`]), `sequence` = tick `k`:
//!
//! The topics and their fields are tabled once, in the book's guide to logs
//! (`docs/src/guides/logs.md`); [`all_topics`] lists them, and `tests/it/docs.rs` checks
//! that the table has a row for each. `/tf` is at [`TF_HZ`].
//!
//! Attachments: the model file and the scenario ([`LogExtras::attachments`]).
//!
//! Metadata `gantry-suite/run` records the scenario file as run, the model's path and
//! SHA-256, the versions of the suite, mujoco-rs and MuJoCo, the git commit when known, and
//! the run's settings; `gantry-suite/run_end` records how the run ended (`complete`,
//! `interrupted`, `error` with the message). The writer closes a chunk every
//! `flush_every` ticks (0.5 s of simulated time by default) and flushes it to disk, so a
//! crashed run leaves readable data up to the last chunk; [`McapSink::finish`] is always
//! called explicitly and its errors surface (the mcap crate's `Drop` would ignore them).
//!
//! | module     | what it holds |
//! |------------|---------------|
//! | this one   | the run's metadata ([`LogHeader`]), the options, the channels' schemas |
//! | [`sink`]   | [`McapSink`]: a run's ticks into a file, as they happen |
//! | `writer`   | the minimal MCAP writer behind it (compression on a background thread) |
//! | `proto`    | protobuf schemas and encoders of the messages |
//! | [`read`]   | [`read_log`]: a log back into ticks, for `review` |
//! | [`signals`] | any logged field by `TOPIC.FIELD`, for `review --plot` / `--csv` |
use std::collections::BTreeMap;

use crate::error::SettingError;
use proto::MsgDef;

pub(crate) mod proto;
pub mod read;
pub(crate) mod records;
pub mod signals;
pub mod sink;
pub(crate) mod writer;

pub use read::{LogContents, read_log};
pub use sink::McapSink;

/// What the log's metadata says about a run.
#[derive(Clone, Debug, PartialEq)]
pub struct LogHeader {
    /// The scenario's `name`.
    pub scenario_name: String,
    /// The scenario file.
    pub scenario_path: String,
    /// Its text as run.
    pub scenario_text: String,
    /// The model file.
    pub model_path: String,
    /// The model file's SHA-256.
    pub model_sha256: String,
    /// The controller's display name.
    pub controller: String,
    /// Its registry kind.
    pub kind: String,
    /// Its estimates' names.
    pub theta_names: Vec<String>,
    /// The model's truth of each estimate (`None`: no truth).
    pub true_theta: Vec<Option<f64>>,
    /// The control period Ts (s).
    pub ts: f64,
    /// The run's simulated time (s).
    pub duration: f64,
    /// The metric window (s).
    pub metric_period: f64,
    /// Physics steps per control period.
    pub substeps: usize,
    /// The physics timestep (s).
    pub timestep: f64,
    /// The run's ticks.
    pub steps: usize,
    /// Every this many ticks logged (1: all).
    pub decimate: usize,
    /// A two-axis run: the log has the `/x_axis` channel.
    pub two_axis: bool,
    /// The command line's `--params` that set defaults of this scenario's controllers (the
    /// scenario's text does not have them); the key is written only when there are some.
    pub command_params: Vec<String>,
}

/// The git commit the suite was built from (captured at build time by harness/build.rs;
/// "unknown" outside a git checkout).
pub const GIT_COMMIT: &str = env!("GANTRY_GIT_COMMIT");

impl LogHeader {
    pub(crate) fn to_map(&self) -> BTreeMap<String, String> {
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
        if !self.command_params.is_empty() {
            m.insert("command_params".into(), j(&self.command_params));
        }
        m.insert("suite_version".into(), crate::SUITE_VERSION.into());
        m.insert("mujoco_rs_version".into(), crate::MUJOCO_RS_VERSION.into());
        m.insert("mujoco_version".into(), crate::MUJOCO_VERSION.into());
        m.insert("git_commit".into(), GIT_COMMIT.into());
        m
    }

    pub(crate) fn from_map(m: &BTreeMap<String, String>) -> Result<Self, crate::error::MetadataError> {
        fn get<T: serde::de::DeserializeOwned>(
            m: &BTreeMap<String, String>,
            k: &str,
        ) -> Result<T, crate::error::MetadataError> {
            let s = m
                .get(k)
                .ok_or_else(|| crate::error::MetadataError::Lacks { key: k.into() })?;
            serde_json::from_str(s).map_err(|e| crate::error::MetadataError::Json {
                key: k.into(),
                message: e.to_string(),
            })
        }
        let s = |k: &str| {
            m.get(k)
                .cloned()
                .ok_or_else(|| crate::error::MetadataError::Lacks { key: k.into() })
        };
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
            command_params: if m.contains_key("command_params") {
                get(m, "command_params")?
            } else {
                vec![]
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

pub(crate) const REF: usize = 0;
pub(crate) const MEAS: usize = 1;
pub(crate) const TRUE: usize = 2;
pub(crate) const CTRL: usize = 3;
pub(crate) const EST: usize = 4;
pub(crate) const TOPICS: [&str; 5] = ["/reference", "/measurement", "/true_state", "/control", "/estimates"];

pub(crate) fn defs(theta_names: &[String]) -> [MsgDef; 5] {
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

pub(crate) const X_TOPIC: &str = "/x_axis";
pub(crate) const ERROR_TOPIC: &str = "/tracking_error";
pub(crate) const TRUTH_TOPIC: &str = "/truth";
pub(crate) const TF_TOPIC: &str = "/tf";

/// Every topic a log may have (a one-axis run lacks `/x_axis`, a model without bodies to
/// show `/tf`), in the order of the book's table.
pub fn all_topics() -> Vec<&'static str> {
    let mut t = TOPICS.to_vec();
    t.extend([X_TOPIC, ERROR_TOPIC, TRUTH_TOPIC, TF_TOPIC]);
    t
}
/// The frame every `/tf` transform is relative to.
pub const WORLD_FRAME: &str = "world";
/// `/tf`'s name for the model's world body, where the base (its geoms, the guides) is fixed:
/// an identity transform, so that the 3D panel shows the base beside the moving frames.
pub const BASE_FRAME: &str = "base";
/// `/tf`'s rate (Hz): enough for the 3D panel, a fraction of the ticks' cost.
pub const TF_HZ: f64 = 100.0;

pub(crate) fn error_def() -> MsgDef {
    MsgDef::new("gantry.v1.TrackingError", &["true_um", "measured_um"], None)
}

pub(crate) fn truth_def(theta_names: &[String]) -> MsgDef {
    let names: Vec<&str> = theta_names.iter().map(String::as_str).collect();
    MsgDef::new("gantry.v1.Truth", &names, None)
}

/// What a log carries beyond its ticks and metadata, for Foxglove: the time origin, the
/// frames of `/tf`, and attached files.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LogExtras {
    /// Unix time (ns) of tick 0: log times are `origin_ns + k·Ts`, so Foxglove's timeline
    /// shows when the run was made. 0: simulation time from 1970.
    pub origin_ns: u64,
    /// The model's bodies by id (0, the world, is not a frame of its own) and the tool site's
    /// name: `/tf` gives each one's pose in [`WORLD_FRAME`]. Empty: no `/tf`.
    pub bodies: Vec<String>,
    /// The tool site's name, if the model has one.
    pub tool: Option<String>,
    /// Files the log carries: (name, media type, bytes).
    pub attachments: Vec<(String, String, Vec<u8>)>,
}

/// The time origin of a log made now: `SOURCE_DATE_EPOCH` (seconds; the reproducible-builds
/// convention, for logs that must repeat byte for byte) or the current time, in whole seconds.
pub fn time_origin_ns() -> u64 {
    let secs = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse::<u64>().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs())
        });
    secs.saturating_mul(1_000_000_000)
}

pub(crate) fn x_def() -> MsgDef {
    MsgDef::new(
        "gantry.v1.XAxis",
        &["x_d", "v_d", "position", "measured", "v", "tool_x", "tool_y", "tool_z"],
        None,
    )
}

/// Chunk compression of the log.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogCompression {
    /// Chunks stored as they are.
    None,
    /// Chunks compressed with zstd (level -5, one of its fast levels: the log is written while
    /// the run goes on).
    Zstd,
}

/// Bytes per logged tick of a zstd log, one-axis and two-axis runs, rounded up from what the
/// repository's runs take with every channel (the Foxglove ones included): 276-306 B
/// (`compare`'s six logs), 345-383 B (`run scenarios/cross_circle.toml`), 276 B (`cargo bench
/// -p harness --bench logging`, which gives 518 B uncompressed). What a run's logs need is
/// checked against the free space before it starts ([`crate::run::runner::check_log_space`]).
pub const LOG_BYTES_PER_TICK: [f64; 2] = [350.0, 450.0];

/// Logging options, checked when made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogOptions {
    compression: LogCompression,
    decimate: usize,
    flush_every: usize,
}

impl Default for LogOptions {
    /// Zstd chunks, every tick logged, a chunk closed and flushed every 2500 ticks (0.5 s).
    fn default() -> Self {
        Self {
            compression: LogCompression::Zstd,
            decimate: 1,
            flush_every: 2500,
        }
    }
}

impl LogOptions {
    /// Every `decimate`-th tick logged (1 = all, 5 kHz).
    pub fn new(decimate: usize) -> Result<Self, SettingError> {
        if decimate == 0 {
            return Err(SettingError::new("--mcap-decimate", 0usize, "must be at least 1"));
        }
        Ok(Self {
            decimate,
            ..Self::default()
        })
    }

    /// The same options with chunk compression `compression`.
    pub fn with_compression(self, compression: LogCompression) -> Self {
        Self { compression, ..self }
    }

    /// A chunk closed and flushed every `ticks` logged ticks.
    pub fn with_flush_every(self, ticks: usize) -> Result<Self, SettingError> {
        if ticks == 0 {
            return Err(SettingError::new("flush_every", 0usize, "must be at least 1"));
        }
        Ok(Self {
            flush_every: ticks,
            ..self
        })
    }

    /// About how many bytes the log of a run of `steps` ticks takes: every `decimate`-th tick
    /// at [`LOG_BYTES_PER_TICK`], doubled without compression.
    pub fn estimated_bytes(&self, steps: usize, two_axis: bool) -> f64 {
        let per = LOG_BYTES_PER_TICK[usize::from(two_axis)];
        let per = match self.compression {
            LogCompression::Zstd => per,
            LogCompression::None => 2.0 * per,
        };
        steps.div_ceil(self.decimate) as f64 * per
    }

    /// The chunks' compression.
    pub fn compression(&self) -> LogCompression {
        self.compression
    }

    /// Every this many ticks logged.
    pub fn decimate(&self) -> usize {
        self.decimate
    }

    /// Ticks per chunk.
    pub fn flush_every(&self) -> usize {
        self.flush_every
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_log_size_estimate_follows_ticks_decimation_axes_and_compression() {
        let every = LogOptions::default();
        assert_eq!(every.estimated_bytes(100_000, false), 100_000.0 * LOG_BYTES_PER_TICK[0]);
        assert_eq!(every.estimated_bytes(100_000, true), 100_000.0 * LOG_BYTES_PER_TICK[1]);
        // Every 5th of 100 001 ticks: 20 001 logged.
        let fifth = LogOptions::new(5).unwrap();
        assert_eq!(fifth.estimated_bytes(100_001, false), 20_001.0 * LOG_BYTES_PER_TICK[0]);
        let raw = every.with_compression(LogCompression::None);
        assert_eq!(raw.estimated_bytes(10, false), 2.0 * every.estimated_bytes(10, false));
    }
}
