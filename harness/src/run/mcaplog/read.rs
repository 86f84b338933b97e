//! [`read_log`]: a log written by [`super::McapSink`] read back into ticks, with how the
//! run ended, for `review`. A file cut short (a crash) is read up to its last whole chunk.
use std::collections::BTreeMap;
use std::path::Path;

use rust_ctrl::interface::{Breakdown, Reference, Update};

use super::{CTRL, EST, LogHeader, MEAS, REF, TOPICS, TRUE, X_TOPIC, proto};
use crate::error::{HarnessError, LogError};
use crate::measure::metrics::Norms;
use crate::plant::{Tick, XTick};

/// What `review` reads back from a log.
#[derive(Debug)]
pub struct LogContents {
    /// The run's metadata.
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
    /// The `run_end` status: `complete`, `interrupted` or `error` (`None`: the file ends
    /// before it).
    pub fn status(&self) -> Option<&str> {
        self.end.as_ref()?.get("status").map(String::as_str)
    }

    /// A complete run: finished, summary present, ended with status `complete`.
    pub fn is_complete(&self) -> bool {
        self.has_summary && self.read_error.is_none() && self.status() == Some(super::sink::RunEnd::Complete.as_str())
    }

    /// A two-axis log's tool-point figures over the last period (µm), recomputed from the log.
    pub fn tool_norms(&self) -> Option<crate::measure::crossaxis::ToolNorms> {
        if self.x_ticks.is_empty() {
            return None;
        }
        let ty: Vec<Tick> = self.ticks.iter().map(|(_, t)| *t).collect();
        let n = ty.len().min(self.x_ticks.len());
        let w0 = n - self.n_metric().min(n);
        crate::measure::crossaxis::tool_norms((ty.first()?, self.x_ticks.first()?), &ty[w0..n], &self.x_ticks[w0..n])
    }

    /// How many of the logged ticks the last period's metrics cover (fewer in a decimated log).
    pub fn n_metric(&self) -> usize {
        let h = &self.header;
        (((h.metric_period / h.ts).round() as usize) / h.decimate.max(1)).min(self.ticks.len())
    }

    /// ‖e‖ over the last metric period, from the true and the measured position, computed
    /// exactly as the run computed them (bit for bit when the log is not decimated).
    pub fn metrics(&self) -> (Norms, Norms) {
        let n = self.ticks.len();
        let last = &self.ticks[n - self.n_metric()..];
        (
            Norms::of(last.iter().map(|(_, t)| t.x - t.reference.x)),
            Norms::of(last.iter().map(|(_, t)| t.q - t.reference.x)),
        )
    }
}

/// Reads a log written by [`super::McapSink`]; a file cut short is read up to where it breaks.
pub fn read_log(path: &Path) -> Result<LogContents, HarnessError> {
    read_log_bytes(path, &read_bytes(path)?)
}

/// The bytes of the log at `path`, its error naming the file.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>, HarnessError> {
    std::fs::read(path).map_err(|err| HarnessError::Read {
        path: path.to_path_buf(),
        err,
    })
}

/// As [`read_log`], from the log's `bytes` already read (`path` names it in errors).
pub fn read_log_bytes(path: &Path, bytes: &[u8]) -> Result<LogContents, HarnessError> {
    let bad = |err: LogError| HarnessError::ReadLog {
        path: path.to_path_buf(),
        err,
    };
    if bytes.len() < 8 || &bytes[..8] != mcap::MAGIC {
        return Err(bad(LogError::NoMagic));
    }
    let has_summary = matches!(mcap::Summary::read(bytes), Ok(Some(_)));
    let mut topics: BTreeMap<u16, String> = BTreeMap::new();
    let mut meta: Option<BTreeMap<String, String>> = None;
    let mut end = None;
    let mut counts = BTreeMap::new();
    let mut read_error = None;
    // Partial ticks keyed by k: one slot per channel.
    let mut rows: BTreeMap<usize, ([bool; 5], Tick)> = BTreeMap::new();
    let mut x_rows: BTreeMap<usize, XTick> = BTreeMap::new();
    let mut n_theta = 0usize;
    let reader = mcap::read::ChunkFlattener::new_with_options(bytes, mcap::read::Options::IgnoreEndMagic.into())
        .map_err(|e| bad(LogError::Mcap(e)))?;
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
                    proto::decode(&data, &mut vals).map_err(|what| {
                        bad(LogError::Record {
                            topic: topic.clone(),
                            sequence: header.sequence,
                            what,
                        })
                    })?;
                    x_rows.insert(header.sequence as usize, x_tick(&vals));
                    continue;
                }
                let Some(ch) = TOPICS.iter().position(|t| t == topic) else {
                    continue;
                };
                vals.fill(0.0);
                let uint = proto::decode(&data, &mut vals).map_err(|what| {
                    bad(LogError::Record {
                        topic: topic.clone(),
                        sequence: header.sequence,
                        what,
                    })
                })?;
                let k = header.sequence as usize;
                let entry = rows.entry(k).or_insert_with(|| ([false; 5], Tick::default()));
                entry.0[ch] = true;
                fill(&mut entry.1, ch, &vals, uint, n_theta);
            }
            _ => {}
        }
    }
    let meta = meta.ok_or_else(|| bad(LogError::NoRunMetadata))?;
    let header = LogHeader::from_map(&meta).map_err(|e| bad(LogError::Metadata(e)))?;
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

/// X's tick of a two-axis log from its message's doubles.
fn x_tick(v: &[f64; 16]) -> XTick {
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
    }
}

/// The part of tick `t` that channel `ch`'s message carries (its doubles `vals` and varint
/// `uint`), for a controller of `n_theta` estimates.
fn fill(t: &mut Tick, ch: usize, vals: &[f64; 16], uint: Option<u32>, n_theta: usize) {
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
            b.update = u8::try_from(uint.unwrap_or(0))
                .ok()
                .and_then(|c| Update::try_from(c).ok())
                .unwrap_or(Update::None);
        }
    }
}
