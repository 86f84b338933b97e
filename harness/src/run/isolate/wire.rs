//! The worker's reply on the wire: a run's ticks as their bytes, field by field, and the rest
//! of the reply in postcard. A 20 s run at Ts = 0.2 ms has 100 000 ticks (19 MB as f64s):
//! through serde they cost about 20 ms each way; here each tick's zero fields are left out
//! (a mask says which), and the ticks go in chunks through one buffer. f64s go as their 8
//! bytes (little-endian): the parent's ticks are the worker's, bit for bit.
use std::io::{Read, Write};
use std::path::PathBuf;

use crate::error::Failure;
use crate::measure::crossaxis::CrossAxis;
use crate::plant::{RunResult, Tick};
use rust_ctrl::interface::{Breakdown, MAX_THETA, Reference, Update};

/// The f64s of a tick, in their order on the wire.
const FIELDS: usize = 18 + MAX_THETA;

/// The most bytes one tick takes: a mask of its non-zero fields (u32), each such field's 8
/// bytes, n_theta and update. A field whose bits are all zero (+0.0) is left out: most of an
/// FMU's breakdown is, which halves its ticks on the wire.
pub const TICK_BYTES: usize = 4 + 8 * FIELDS + 2;

fn fields(k: &Tick) -> [f64; FIELDS] {
    let b = &k.breakdown;
    let mut f = [0.0; FIELDS];
    let head = [
        k.t,
        k.reference.x,
        k.reference.v,
        k.reference.a,
        k.x,
        k.xdot,
        k.q,
        k.qv,
        k.v,
        k.w,
        k.f_u,
        b.w_da1,
        b.w_da2,
        b.w_ds,
        b.w_d,
        b.s,
        b.d_c,
        b.cov_bound,
    ];
    f[..18].copy_from_slice(&head);
    f[18..].copy_from_slice(&b.theta);
    f
}

/// Ticks per chunk on the wire: written and read through one buffer of this many ticks, so
/// that neither side holds the run's ticks twice.
pub const CHUNK: usize = 4096;

/// Appends `ticks` to `out`.
pub fn put_ticks(out: &mut Vec<u8>, ticks: &[Tick]) {
    for k in ticks {
        let f = fields(k);
        let mask = f
            .iter()
            .enumerate()
            .fold(0u32, |m, (i, x)| if x.to_bits() != 0 { m | 1 << i } else { m });
        out.extend_from_slice(&mask.to_le_bytes());
        for x in f.iter().filter(|x| x.to_bits() != 0) {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out.push(k.breakdown.n_theta);
        out.push(k.breakdown.update as u8);
    }
}

/// Reads one tick from the front of `bytes`: the tick and the bytes it took.
fn take_tick(bytes: &[u8]) -> Option<(Tick, usize)> {
    let mask = u32::from_le_bytes(bytes.get(..4)?.try_into().ok()?);
    let mut f = [0.0; FIELDS];
    let mut at = 4;
    for (i, x) in f.iter_mut().enumerate() {
        if mask & (1 << i) != 0 {
            *x = f64::from_le_bytes(bytes.get(at..at + 8)?.try_into().ok()?);
            at += 8;
        }
    }
    let (n_theta, update) = (*bytes.get(at)?, *bytes.get(at + 1)?);
    let mut theta = [0.0; MAX_THETA];
    theta.copy_from_slice(&f[18..]);
    let tick = Tick {
        t: f[0],
        reference: Reference {
            x: f[1],
            v: f[2],
            a: f[3],
        },
        x: f[4],
        xdot: f[5],
        q: f[6],
        qv: f[7],
        v: f[8],
        w: f[9],
        f_u: f[10],
        breakdown: Breakdown {
            w_da1: f[11],
            w_da2: f[12],
            w_ds: f[13],
            w_d: f[14],
            s: f[15],
            d_c: f[16],
            cov_bound: f[17],
            theta,
            n_theta,
            update: *Update::ALL.get(update as usize)?,
        },
    };
    Some((tick, at + 2))
}

/// The ticks [`put_ticks`] wrote into `bytes` (a whole number of them), appended to `ticks`;
/// `None` for bytes that are not such a record.
pub fn take_ticks(mut bytes: &[u8], ticks: &mut Vec<Tick>) -> Option<()> {
    while !bytes.is_empty() {
        let (t, used) = take_tick(bytes)?;
        ticks.push(t);
        bytes = &bytes[used..];
    }
    Some(())
}

/// Writes `ticks` to `w`: their count (u64), then the ticks, [`CHUNK`] at a time.
pub fn write_ticks(w: &mut impl std::io::Write, ticks: &[Tick]) -> std::io::Result<()> {
    w.write_all(&(ticks.len() as u64).to_le_bytes())?;
    let mut buf = Vec::with_capacity(8 + CHUNK * TICK_BYTES);
    for chunk in ticks.chunks(CHUNK) {
        buf.clear();
        buf.extend_from_slice(&[0; 8]);
        put_ticks(&mut buf, chunk);
        let len = (buf.len() - 8) as u64;
        buf[..8].copy_from_slice(&len.to_le_bytes());
        w.write_all(&buf)?;
    }
    Ok(())
}

/// A run's ticks to the suite as they happen (the worker's extra sink,
/// [`crate::run::single::run_here_with`]): chunks of [`CHUNK`] ticks, each its length (u64)
/// and [`put_ticks`]'s bytes, ended by a zero length ([`StreamSink::end`]). The suite reads
/// and decodes them while the run goes on, so passing them back costs the run little beyond
/// their encoding. A write that fails (the suite gone) is dropped: the worker ends with it.
pub struct StreamSink<W: std::io::Write> {
    w: W,
    buf: Vec<u8>,
    in_buf: usize,
    sent: usize,
    on: bool,
}

impl<W: std::io::Write> std::fmt::Debug for StreamSink<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StreamSink")
            .field("sent", &self.sent)
            .field("on", &self.on)
            .finish_non_exhaustive()
    }
}

impl<W: std::io::Write> StreamSink<W> {
    /// Streams to `w` if `on`; otherwise only [`StreamSink::end`]'s zero length is written.
    pub fn new(w: W, on: bool) -> Self {
        let mut buf = Vec::with_capacity(if on { 8 + CHUNK * TICK_BYTES } else { 8 });
        buf.extend_from_slice(&[0; 8]);
        Self {
            w,
            buf,
            in_buf: 0,
            sent: 0,
            on,
        }
    }

    fn flush_chunk(&mut self) {
        let len = (self.buf.len() - 8) as u64;
        self.buf[..8].copy_from_slice(&len.to_le_bytes());
        let _ = self.w.write_all(&self.buf);
        self.sent += self.in_buf;
        self.in_buf = 0;
        self.buf.truncate(8);
    }

    /// Sends what is left and the end mark; the ticks streamed, and the writer back.
    pub fn end(mut self) -> (usize, W) {
        if self.in_buf > 0 {
            self.flush_chunk();
        }
        let _ = self.w.write_all(&0u64.to_le_bytes());
        let _ = self.w.flush();
        (self.sent, self.w)
    }
}

impl<W: std::io::Write> crate::plant::TickSink for StreamSink<W> {
    #[inline]
    fn tick(&mut self, _k: usize, tick: &Tick) -> Result<(), crate::error::HarnessError> {
        if self.on {
            put_ticks(&mut self.buf, std::slice::from_ref(tick));
            self.in_buf += 1;
            if self.in_buf == CHUNK {
                self.flush_chunk();
            }
        }
        Ok(())
    }
}

/// Reads what a [`StreamSink`] wrote, to its end mark; `None` where `r` ends early or holds
/// something else.
pub fn read_stream(r: &mut impl std::io::Read) -> Option<Vec<Tick>> {
    let mut ticks = vec![];
    let mut buf = vec![0u8; CHUNK * TICK_BYTES];
    loop {
        let mut len = [0u8; 8];
        r.read_exact(&mut len).ok()?;
        let len = u64::from_le_bytes(len) as usize;
        if len == 0 {
            return Some(ticks);
        }
        let chunk = buf.get_mut(..len)?;
        r.read_exact(chunk).ok()?;
        take_ticks(chunk, &mut ticks)?;
    }
}

/// Reads what [`write_ticks`] wrote; `None` where `r` ends early or holds something else.
pub fn read_ticks(r: &mut impl std::io::Read) -> Option<Vec<Tick>> {
    let mut n = [0u8; 8];
    r.read_exact(&mut n).ok()?;
    let n = u64::from_le_bytes(n) as usize;
    let mut ticks = Vec::with_capacity(n.min(1 << 26));
    let mut buf = vec![0u8; CHUNK * TICK_BYTES];
    while ticks.len() < n {
        let mut len = [0u8; 8];
        r.read_exact(&mut len).ok()?;
        let len = u64::from_le_bytes(len) as usize;
        let chunk = buf.get_mut(..len)?;
        r.read_exact(chunk).ok()?;
        take_ticks(chunk, &mut ticks)?;
    }
    (ticks.len() == n).then_some(ticks)
}

/// The job's and the reply's format: the harness's version and the format's own number. A
/// worker is another program where the controller is Python's (the wheel's command line),
/// which may come from another build than the suite that starts it.
pub const PROTOCOL: &str = concat!(env!("CARGO_PKG_VERSION"), "/3");

/// What the parent sends: everything the worker needs to rebuild the experiment and run one
/// of its controllers.
#[derive(serde::Serialize, serde::Deserialize)]
pub(crate) struct Job {
    /// [`PROTOCOL`], first, so that a worker of another build says so rather than misreads.
    pub(crate) protocol: String,
    pub(crate) scenario: PathBuf,
    pub(crate) text: String,
    pub(crate) file: String,
    pub(crate) params: Vec<String>,
    pub(crate) model: PathBuf,
    pub(crate) model_sha256: String,
    pub(crate) substeps: usize,
    pub(crate) index: usize,
    pub(crate) controller: String,
    pub(crate) log_stem: String,
    pub(crate) log: Option<(PathBuf, usize)>,
    pub(crate) memory: Option<u64>,
    pub(crate) sandbox: bool,
    pub(crate) write_dirs: Vec<PathBuf>,
    /// What the worker may read besides the system's files (the files the scenario names,
    /// the widened reads).
    pub(crate) read_paths: Vec<PathBuf>,
    /// The worker refuses to load the controller unless every limit holds
    /// (`--require-sandbox`).
    pub(crate) require: bool,
}

/// What the worker sends back.
// One reply per run, moved once: its variants' sizes do not matter.
#[allow(clippy::large_enum_variant)]
#[derive(serde::Serialize, serde::Deserialize)]
pub(crate) enum Reply {
    Done {
        result: Box<RunResult>,
        cross: Option<CrossAxis>,
        log: Option<PathBuf>,
        enforced: super::sandbox::Enforced,
        /// The trace went ahead of the reply, tick by tick as the run made them
        /// ([`wire::StreamSink`]); otherwise (a decimated trace) it follows the message.
        streamed: bool,
    },
    Failed {
        failure: Failure,
        peak: Option<u64>,
        enforced: super::sandbox::Enforced,
    },
    /// The worker could not set up the run. (Its place and shape stay as they are, so that
    /// a worker of another build can still say so.)
    SetUp(String),
}

/// Writes the reply, after the stream of ticks has ended: the postcard message's length
/// (u64) and the message, then, for a finished run whose ticks were not streamed, its ticks
/// ([`write_ticks`]).
pub(crate) fn write_reply(w: &mut impl Write, mut reply: Reply) -> std::io::Result<()> {
    let ticks = match &mut reply {
        Reply::Done { result, .. } => std::mem::take(&mut result.trace),
        _ => vec![],
    };
    let msg = postcard::to_allocvec(&reply).map_err(std::io::Error::other)?;
    w.write_all(&(msg.len() as u64).to_le_bytes())?;
    w.write_all(&msg)?;
    write_ticks(w, &ticks)?;
    w.flush()
}

/// The reply [`write_reply`] wrote, after the ticks the worker streamed during its run;
/// `None` for a worker that ended without one.
pub(crate) fn read_reply(r: &mut impl Read) -> Option<Reply> {
    let streamed = read_stream(r)?;
    let mut n = [0u8; 8];
    r.read_exact(&mut n).ok()?;
    let mut msg = vec![0u8; u64::from_le_bytes(n).min(1 << 30) as usize];
    r.read_exact(&mut msg).ok()?;
    let mut reply: Reply = postcard::from_bytes(&msg).ok()?;
    let ticks = read_ticks(r)?;
    if let Reply::Done {
        result, streamed: s, ..
    } = &mut reply
    {
        if *s {
            // Every tick of the run, as the trace of an undecimated run holds them.
            if streamed.len() != result.steps {
                return None;
            }
            result.trace = streamed;
        } else {
            result.trace = ticks;
        }
    }
    Some(reply)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_come_back_bit_for_bit() {
        let ticks: Vec<Tick> = (0..5)
            .map(|i| {
                let x = i as f64 * 0.1 + 1e-17;
                let mut b = Breakdown {
                    w_d: -x,
                    s: f64::NAN,
                    n_theta: 6,
                    update: Update::ALL[i % 5],
                    cov_bound: f64::INFINITY,
                    ..Breakdown::default()
                };
                b.theta[5] = x * 3.0;
                Tick {
                    t: x,
                    reference: Reference { x, v: -x, a: 2.0 * x },
                    x: x + 1.0,
                    v: -0.0,
                    breakdown: b,
                    ..Tick::default()
                }
            })
            .collect();
        let mut out = vec![];
        write_ticks(&mut out, &ticks).unwrap();
        out.extend_from_slice(b"rest");
        let mut r = &out[..];
        let back = read_ticks(&mut r).unwrap();
        assert_eq!(r, b"rest");
        for (a, b) in ticks.iter().zip(&back) {
            assert_eq!(format!("{a:?}"), format!("{b:?}"));
            assert_eq!(a.v.to_bits(), b.v.to_bits());
            assert_eq!(a.breakdown.s.to_bits(), b.breakdown.s.to_bits());
        }
        assert!(read_ticks(&mut &out[..20]).is_none());
    }
}
