//! [`McapSink`]: writes one run's ticks into an MCAP file as they happen, one message per
//! channel and logged tick, `log_time` = `k·Ts` in ns, `sequence` = `k` (see the module
//! comment of [`crate::mcaplog`]). Channels are declared once and written by index; a
//! message is laid out on the stack (`writer`), so a tick costs a few copies.
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::proto::MsgDef;
use super::writer::{ChannelSpec, Mcap};
use super::{CTRL, EST, LogCompression, LogHeader, LogOptions, MEAS, REF, TOPICS, TRUE, X_TOPIC, defs, x_def};
use crate::error::HarnessError;
use crate::sim::{Tick, TickSink, XTick};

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
        let mut mcap = Mcap::create(path, &channels, opts.compression() == LogCompression::Zstd)?;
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
        if !k.is_multiple_of(self.opts.decimate()) {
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
        if !k.is_multiple_of(self.opts.decimate()) {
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
        if self.logged.is_multiple_of(self.opts.flush_every()) {
            self.mcap.flush_chunk()?;
        }
        Ok(())
    }
}
