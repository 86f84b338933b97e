//! [`McapSink`]: writes one run's ticks into an MCAP file as they happen, one message per
//! channel and logged tick, `log_time` = `k·Ts` in ns, `sequence` = `k` (see the module
//! comment of [`crate::run::mcaplog`]). Channels are declared once and written by index; a
//! message is laid out on the stack (`writer`), so a tick costs a few copies.
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::proto::{MsgDef, encode_frame_transforms, frame_transforms_descriptor_set};
use super::writer::{ChannelSpec, Mcap};
use super::{
    BASE_FRAME, CTRL, ERROR_TOPIC, EST, LogCompression, LogExtras, LogHeader, LogOptions, MEAS, REF, TF_HZ, TF_TOPIC,
    TOPICS, TRUE, TRUTH_TOPIC, WORLD_FRAME, X_TOPIC, defs, error_def, truth_def, x_def,
};
use crate::error::HarnessError;
use crate::plant::{Pose, Tick, TickSink, XTick};

/// Writes one run's ticks into an MCAP file as they happen.
pub struct McapSink {
    path: PathBuf,
    mcap: Mcap,
    has_estimates: bool,
    /// Index of the `/x_axis` channel (two-axis runs).
    x_channel: Option<usize>,
    error_channel: usize,
    /// `/truth` (runs with estimates) and its values (NaN where the truth is not known).
    truth_channel: Option<usize>,
    truth: Vec<f64>,
    /// `/tf`: its channel, every how many ticks, the frames' names (body id order, then the
    /// tool), and the message buffer (kept between messages: no allocation per message).
    tf_channel: Option<usize>,
    tf_every: usize,
    frames: Vec<String>,
    tf_buf: Vec<u8>,
    origin_ns: u64,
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
    /// A log without time origin, frames or attachments (see [`McapSink::create_with`]).
    pub fn create(path: &Path, header: &LogHeader, opts: LogOptions) -> Result<Self, HarnessError> {
        Self::create_with(path, header, opts, &LogExtras::default())
    }

    /// A log of `header`'s run with `extras`: its times from `extras.origin_ns`, `/tf` of
    /// `extras.bodies` and the tool, and the attachments, written first.
    pub fn create_with(
        path: &Path,
        header: &LogHeader,
        opts: LogOptions,
        extras: &LogExtras,
    ) -> Result<Self, HarnessError> {
        let has_estimates = !header.theta_names.is_empty();
        let spec = |topic: &str, name: &str, data: Vec<u8>| ChannelSpec {
            topic: topic.into(),
            schema_name: name.into(),
            schema_encoding: "protobuf".into(),
            schema_data: data,
            message_encoding: "protobuf".into(),
        };
        let channel = |topic: &str, def: &MsgDef| spec(topic, &def.full_name, def.descriptor_set());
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
        channels.push(channel(ERROR_TOPIC, &error_def()));
        let error_channel = channels.len() - 1;
        let truth_channel = has_estimates.then(|| {
            channels.push(channel(TRUTH_TOPIC, &truth_def(&header.theta_names)));
            channels.len() - 1
        });
        // Body 0, the world body, is the base; the others by their names.
        let mut frames: Vec<String> = extras
            .bodies
            .iter()
            .enumerate()
            .map(|(i, b)| if i == 0 { BASE_FRAME.to_string() } else { b.clone() })
            .collect();
        frames.extend(extras.tool.clone());
        let tf_channel = (!frames.is_empty()).then(|| {
            channels.push(spec(
                TF_TOPIC,
                "foxglove.FrameTransforms",
                frame_transforms_descriptor_set(),
            ));
            channels.len() - 1
        });
        let ticks = ((1.0 / (TF_HZ * header.ts)).round() as usize).max(1);
        let tf_every = ticks.next_multiple_of(opts.decimate());
        let mut mcap = Mcap::create(path, &channels, opts.compression() == LogCompression::Zstd)?;
        let mut meta = header.to_map();
        meta.insert("log_time_origin_ns".into(), extras.origin_ns.to_string());
        mcap.metadata("gantry-suite/run", &meta)?;
        for (name, media, data) in &extras.attachments {
            mcap.attachment(name, media, extras.origin_ns, data)?;
        }
        Ok(Self {
            path: path.to_path_buf(),
            mcap,
            has_estimates,
            x_channel,
            error_channel,
            truth_channel,
            truth: (0..header.theta_names.len())
                .map(|i| header.true_theta.get(i).copied().flatten().unwrap_or(f64::NAN))
                .collect(),
            tf_channel,
            tf_every,
            tf_buf: Vec::with_capacity(frames.len() * 128),
            frames,
            origin_ns: extras.origin_ns,
            n_theta: header.theta_names.len(),
            ts_ns: (header.ts * 1e9).round() as u64,
            opts,
            vals: [0.0; 16],
            logged: 0,
            last_k: None,
        })
    }

    /// The log's file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    #[inline]
    fn put(&mut self, ch: usize, k: usize, n: usize, uint: Option<u32>) {
        let t = self.origin_ns + k as u64 * self.ts_ns;
        self.mcap
            .message_doubles(ch as u16 + 1, k as u32, t, &self.vals[..n], uint);
    }

    /// Ends the file: a `run_end` metadata record with `status` and `message`, then the
    /// summary section. Returns the number of ticks logged.
    pub fn finish(mut self, status: RunEnd, message: &str) -> Result<usize, HarnessError> {
        let mut m = BTreeMap::new();
        m.insert("status".into(), status.as_str().into());
        m.insert("message".into(), message.into());
        m.insert("ticks_logged".into(), self.logged.to_string());
        m.insert("last_tick".into(), self.last_k.map_or("none".into(), |k| k.to_string()));
        self.mcap.metadata("gantry-suite/run_end", &m)?;
        self.mcap.finish()?;
        Ok(self.logged)
    }
}

/// How a run ended, as its log's `run_end` metadata records it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunEnd {
    /// It ran to its end.
    Complete,
    /// It was asked to stop (a signal) and stopped at a tick.
    Interrupted,
    /// It stopped on an error (a divergence, a controller's failure).
    Error,
    /// An axis reached the end of its travel.
    EndOfTravel,
}

impl RunEnd {
    /// The status as the log writes it.
    pub fn as_str(self) -> &'static str {
        match self {
            RunEnd::Complete => "complete",
            RunEnd::Interrupted => "interrupted",
            RunEnd::Error => "error",
            RunEnd::EndOfTravel => "end_of_travel",
        }
    }

    /// How the run that returned `r` ended.
    pub fn of<T>(r: &Result<T, HarnessError>) -> Self {
        match r {
            Ok(_) => RunEnd::Complete,
            Err(HarnessError::Interrupted { .. }) => RunEnd::Interrupted,
            Err(HarnessError::EndOfTravel { .. }) => RunEnd::EndOfTravel,
            Err(_) => RunEnd::Error,
        }
    }
}

impl TickSink for McapSink {
    fn pose_every(&self) -> usize {
        if self.tf_channel.is_some() { self.tf_every } else { 0 }
    }

    fn poses(&mut self, k: usize, bodies: &[Pose], tool: Option<Pose>) -> Result<(), HarnessError> {
        let Some(ch) = self.tf_channel else { return Ok(()) };
        let t = self.origin_ns + k as u64 * self.ts_ns;
        let poses = bodies.iter().copied().chain(tool);
        let frames = self.frames.iter().map(String::as_str).zip(poses);
        encode_frame_transforms(&mut self.tf_buf, t, WORLD_FRAME, frames);
        self.mcap.message_raw(ch as u16 + 1, k as u32, t, &self.tf_buf);
        Ok(())
    }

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
        self.vals[..2].copy_from_slice(&[(t.x - r.x) * 1e6, (t.q - r.x) * 1e6]);
        self.put(self.error_channel, k, 2, None);
        let b = &t.breakdown;
        self.vals[..7].copy_from_slice(&[t.v, t.w, b.w_d, b.w_da1, b.w_da2, b.w_ds, b.s]);
        self.put(CTRL, k, 7, None);
        if self.has_estimates {
            let n = self.n_theta;
            self.vals[..n].copy_from_slice(&b.theta[..n]);
            self.vals[n] = b.d_c;
            self.vals[n + 1] = b.cov_bound;
            self.put(EST, k, n + 2, Some(b.update as u32));
            // The truth beside the estimates, once per chunk: a flat line in a plot.
            if let Some(ch) = self.truth_channel
                && self.logged.is_multiple_of(self.opts.flush_every())
            {
                self.vals[..n].copy_from_slice(&self.truth[..n]);
                self.put(ch, k, n, None);
            }
        }
        self.logged += 1;
        self.last_k = Some(k);
        if self.logged.is_multiple_of(self.opts.flush_every()) {
            self.mcap.flush_chunk()?;
        }
        Ok(())
    }
}
