//! Any logged signal by its path `TOPIC.FIELD` (`/tracking_error.true_um`, `/control.w_d`,
//! `/estimates.m_r`), read back from a log for `review --plot` and `review --csv`.
//!
//! A field is found by name in the schema the log stores (the protobuf FileDescriptorSet),
//! so any flat channel of the suite's (`gantry.v1.*`) is readable, from this version's logs
//! and older ones. Times are simulation times, `(log_time − origin) / 1e9` s with the origin
//! the log's `log_time_origin_ns` (0 in logs older than it). `/tf` is nested, not a signal.
use std::collections::BTreeMap;
use std::path::Path;

use prost::Message as _;
use prost_types::FileDescriptorSet;
use prost_types::field_descriptor_proto::Type;

use super::proto::decode;
use crate::error::{HarnessError, SettingError};

/// One signal: its path and its samples `(t, value)` in log order.
#[derive(Clone, Debug, PartialEq)]
pub struct Signal {
    /// The signal's path, `TOPIC.FIELD`.
    pub path: String,
    /// The message's tick `k` (MCAP `sequence`), `t` (s) and the value.
    pub samples: Vec<(u32, f64, f64)>,
}

/// What a path names: its topic, the field's number and whether it is the varint field.
struct Wanted {
    topic: String,
    number: usize,
    varint: bool,
}

/// Why a log's signals cannot be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SignalRule {
    /// The mcap crate's error reading it.
    #[error("{0}")]
    Mcap(String),
    /// No summary section: the channels are unknown.
    #[error("the log has no summary section (cut short?): its channels are unknown")]
    NoSummary,
    /// A message that does not decode.
    #[error("{topic}: {error}")]
    Decode {
        /// The message's topic.
        topic: String,
        /// Why it does not decode.
        error: crate::error::DecodeError,
    },
}

/// The signals at `paths` between `from` and `to` (s, inclusive; `None`: the whole log) of
/// the log `bytes` read from `path` (see [`super::read::read_bytes`]). A path whose topic or
/// field the log lacks is an error naming it and what the log has.
pub fn read_signals(
    path: &Path,
    bytes: &[u8],
    paths: &[String],
    from: Option<f64>,
    to: Option<f64>,
) -> Result<Vec<Signal>, HarnessError> {
    let bad = |r: SignalRule| HarnessError::rule(path, "(mcap)", r);
    let summary = mcap::Summary::read(bytes)
        .map_err(|e| bad(SignalRule::Mcap(e.to_string())))?
        .ok_or_else(|| bad(SignalRule::NoSummary))?;
    // Every flat channel's fields: topic → (field name → (number, is varint)).
    let mut fields: BTreeMap<String, BTreeMap<String, (usize, bool)>> = BTreeMap::new();
    for ch in summary.channels.values() {
        let Some(schema) = &ch.schema else { continue };
        let Ok(set) = FileDescriptorSet::decode(&schema.data[..]) else {
            continue;
        };
        let short = schema.name.rsplit('.').next().unwrap_or(&schema.name);
        let Some(msg) = set
            .file
            .iter()
            .flat_map(|f| &f.message_type)
            .find(|d| d.name() == short)
        else {
            continue;
        };
        let flat: BTreeMap<String, (usize, bool)> = msg
            .field
            .iter()
            .filter_map(|f| match f.r#type() {
                Type::Double => Some((f.name().to_string(), (f.number() as usize, false))),
                Type::Uint32 => Some((f.name().to_string(), (f.number() as usize, true))),
                _ => None,
            })
            .collect();
        if flat.len() == msg.field.len() {
            fields.insert(ch.topic.clone(), flat);
        }
    }
    let listing = || {
        fields
            .iter()
            .map(|(t, f)| format!("{t}: {}", f.keys().cloned().collect::<Vec<_>>().join(", ")))
            .collect::<Vec<_>>()
            .join("; ")
    };
    let mut wanted = vec![];
    for p in paths {
        let (topic, field) = p.rsplit_once('.').filter(|(t, _)| t.starts_with('/')).ok_or_else(|| {
            HarnessError::from(SettingError::new(
                "--plot",
                p.as_str(),
                "a signal is TOPIC.FIELD, for example /tracking_error.true_um",
            ))
        })?;
        let &(number, varint) = fields.get(topic).and_then(|f| f.get(field)).ok_or_else(|| {
            HarnessError::from(SettingError::new(
                "--plot",
                p.as_str(),
                format!("{} has no such signal; it has {}", path.display(), listing()),
            ))
        })?;
        wanted.push(Wanted {
            topic: topic.to_string(),
            number,
            varint,
        });
    }
    let origin = summary
        .metadata_indexes
        .iter()
        .find(|m| m.name == "gantry-suite/run")
        .and_then(|m| mcap::read::metadata(bytes, m).ok())
        .and_then(|m| m.metadata.get("log_time_origin_ns").and_then(|o| o.parse::<u64>().ok()))
        .unwrap_or(0);
    let mut out: Vec<Signal> = paths
        .iter()
        .map(|p| Signal {
            path: p.clone(),
            samples: vec![],
        })
        .collect();
    let mut doubles = [0.0f64; 32];
    for m in mcap::MessageStream::new(bytes).map_err(|e| bad(SignalRule::Mcap(e.to_string())))? {
        let m = match m {
            Ok(m) => m,
            Err(_) => break,
        };
        let t = m.log_time.saturating_sub(origin) as f64 / 1e9;
        if from.is_some_and(|f| t < f) || to.is_some_and(|e| t > e) {
            continue;
        }
        let mut decoded = false;
        let mut uint = None;
        for (w, s) in wanted.iter().zip(out.iter_mut()) {
            if w.topic != m.channel.topic {
                continue;
            }
            if !decoded {
                doubles.fill(f64::NAN);
                uint = decode(&m.data, &mut doubles).map_err(|e| {
                    bad(SignalRule::Decode {
                        topic: w.topic.clone(),
                        error: e,
                    })
                })?;
                decoded = true;
            }
            let v = if w.varint {
                uint.map_or(f64::NAN, f64::from)
            } else {
                doubles.get(w.number - 1).copied().unwrap_or(f64::NAN)
            };
            s.samples.push((m.sequence, t, v));
        }
    }
    Ok(out)
}

/// The signals as CSV: `k,t,<path>…`, a row per tick any of them has (blank where one has
/// no sample at that tick: signals of different rates).
pub fn signals_csv(signals: &[Signal]) -> String {
    let mut rows: BTreeMap<u32, (f64, Vec<Option<f64>>)> = BTreeMap::new();
    for (i, s) in signals.iter().enumerate() {
        for &(k, t, v) in &s.samples {
            rows.entry(k).or_insert_with(|| (t, vec![None; signals.len()])).1[i] = Some(v);
        }
    }
    let mut csv = String::from("k,t");
    for s in signals {
        csv.push(',');
        csv.push_str(&s.path);
    }
    csv.push('\n');
    for (k, (t, vals)) in rows {
        csv.push_str(&format!("{k},{t}"));
        for v in vals {
            csv.push(',');
            if let Some(v) = v {
                csv.push_str(&v.to_string());
            }
        }
        csv.push('\n');
    }
    csv
}
