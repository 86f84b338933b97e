//! # Foreign controllers in a worker process
//!
//! A controller the suite did not write (an FMU's native code) may crash, hang or take the
//! machine's memory. Its run goes to a worker: the suite's own program, started again as
//! `PROGRAM __worker` ([`WORKER_ARG`]), which rebuilds the experiment from the scenario as
//! loaded, runs the whole closed loop (so a tick costs what it costs in process), and
//! replies with the run's result. The parent watches it:
//! - a worker that dies by a signal is a `crashed` run (the signal and the last lines it
//!   wrote on stderr), and the other runs go on;
//! - one past its wall time (`--run-timeout`, the scenario's `run_timeout`) is killed:
//!   `timed_out`;
//! - one that ends (or crashes) with its peak address space at its limit (`--run-memory`,
//!   4 GiB by default) ran `out_of_memory`;
//! - on a signal to the suite (the stop flag), the worker is sent SIGTERM and stops at its
//!   next tick, finishing its log (`stopped`); one that has not ended after the grace period
//!   (`--grace`) is killed.
//!
//! The worker limits itself before it loads the controller ([`sandbox`]): least privilege
//! (address space; writes only to the run's log folder and its own temporary folder, reads
//! only of the system's libraries and the files the scenario names, Landlock; no socket of
//! any family, no `ptrace`, signals kept to itself, seccomp and Landlock's scopes; no
//! capability), killed with its parent. Each run's record says which limits held
//! ([`Sandbox`]); `--require-sandbox` refuses a run whose limits cannot all hold
//! ([`check_required`]).
//!
//! The job goes to the worker's stdin and the reply comes from its stdout (the worker's fd 1
//! itself goes to its stderr, so that what the controller prints cannot mix with it), both in
//! postcard, the ticks as their bytes, streamed while the run makes them ([`wire`]): the parent
//! gets the worker's ticks bit for bit. The worker's side is [`worker`]. The worker
//! rebuilds the experiment from the scenario file's settings as loaded (`Experiment::file`,
//! through TOML, which round-trips every f64), the command line's `--params`, the model and
//! the substeps, with only the controller to run, and checks it got the same controller and
//! model.
pub mod sandbox;
pub mod wire;
pub mod worker;

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use crate::error::{Failure, HarnessError, RunStatus};
use crate::run::single::{Ran, RunOptions, log_path};
use crate::setup::experiment::Experiment;

use sandbox::{Sandbox, vm_peak};
use wire::{Job, PROTOCOL, Reply, read_reply};
pub use worker::{WORKER_ARG, serve};

pub use crate::run::single::{DEFAULT_GRACE, DEFAULT_MEMORY, Isolation};

/// A failure with no step.
fn failed(status: RunStatus, message: String) -> HarnessError {
    HarnessError::RunFailed(Failure {
        status,
        message,
        step: None,
        t: None,
        signal: None,
    })
}

/// A private temporary folder for one worker (an FMU is unpacked there).
fn temp_dir() -> Result<PathBuf, HarnessError> {
    static N: AtomicU64 = AtomicU64::new(0);
    let d = std::env::temp_dir().join(format!(
        "gantry-worker-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::create_dir_all(&d).map_err(|err| HarnessError::Write { path: d.clone(), err })?;
    Ok(d)
}

/// Runs controller `index` of `e` in a worker (see the module comment): the run, and the
/// record of the limits its worker held (none where the worker never replied).
pub fn run_in_worker(
    iso: &Isolation,
    e: &Arc<Experiment>,
    index: usize,
    opts: &RunOptions,
) -> (Result<Ran, HarnessError>, Option<Sandbox>) {
    let file = match toml::to_string(&e.file) {
        Ok(f) => f,
        Err(err) => {
            let msg = format!("the scenario cannot be passed to a worker: {err}");
            return (Err(failed(RunStatus::Error, msg)), None);
        }
    };
    let tmp = match temp_dir() {
        Ok(t) => t,
        Err(err) => return (Err(err), None),
    };
    let mut write_dirs = vec![tmp.clone()];
    write_dirs.extend(opts.logging.map(|l| l.dir.clone()));
    let widened = widened_reads(iso, e);
    let mut read_paths = named_reads(e, index);
    read_paths.extend(widened.iter().cloned());
    let job = Job {
        protocol: PROTOCOL.into(),
        scenario: e.path.clone(),
        text: e.text.clone(),
        file,
        params: e.command_params.clone(),
        model: e.model_path.clone(),
        model_sha256: e.model_sha256.clone(),
        substeps: e.gantry.substeps,
        index,
        controller: e.controllers[index].name.clone(),
        log_stem: e.log_stem.clone(),
        log: opts.logging.map(|l| (l.dir.clone(), l.options.decimate())),
        memory: iso.memory,
        sandbox: iso.sandbox,
        write_dirs,
        read_paths,
        require: iso.require,
    };
    let timeout = iso.timeout.or(e.file.run_timeout);
    let program = iso.worker_of(&e.controllers[index].kind);
    let (r, unfinished, enforced) = watch(iso, &program, &job, &tmp, timeout, opts.stop);
    let _ = std::fs::remove_dir_all(&tmp);
    let sandbox = enforced.map(|on| Sandbox::isolated(&on, iso.memory, &widened));
    let r = match (r, opts.logging) {
        (Err(HarnessError::RunFailed(mut f)), Some(l)) if unfinished => {
            // The worker did not finish its log: it is set apart under another name, so that
            // no file that looks complete is cut short.
            let log = log_path(l, e, index);
            let partial = partial_log(&log);
            if std::fs::rename(&log, &partial).is_ok() {
                f.message.push_str(&format!(
                    "; its log, cut short, is {} (`mcap recover` reads it)",
                    partial.display()
                ));
            }
            Err(HarnessError::RunFailed(f))
        }
        (r, _) => r,
    };
    (r, sandbox)
}

/// `--require-sandbox`: refuses, before a foreign controller's run starts, a kernel that
/// lacks what its limits need, naming what it lacks (a set-up error: exit 2).
pub fn check_required(iso: &Isolation, e: &Experiment, index: usize) -> Result<(), HarnessError> {
    let c = &e.controllers[index];
    if !iso.require || !iso.foreign(&c.kind) {
        return Ok(());
    }
    let lacks = if iso.in_process {
        vec!["a worker process (--in-process runs foreign code unlimited)".to_string()]
    } else {
        sandbox::Kernel::probe().lacks()
    };
    if lacks.is_empty() {
        return Ok(());
    }
    Err(HarnessError::Sandbox {
        scenario: e.path.clone(),
        controller: c.name.clone(),
        lacks: lacks.join("; "),
    })
}

/// The files the scenario names for controller `index`, which its worker reads after its
/// limits are set: the scenario, the model and its folder (MJCF includes and meshes resolve
/// from it, unless [`sandbox::too_wide`]), a recorded reference's CSV, and the controller's
/// own files ([`sandbox::controller_reads`]).
fn named_reads(e: &Experiment, index: usize) -> Vec<PathBuf> {
    let dir = e.path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let folder_of = |p: &Path| p.parent().map(Path::to_path_buf).filter(|d| !sandbox::too_wide(d));
    let mut out = vec![e.path.clone(), e.model_path.clone()];
    out.extend(folder_of(&e.model_path));
    for traj in std::iter::once(&e.file.trajectory).chain(e.file.x_axis.as_ref().map(|x| &x.trajectory)) {
        if let rust_ctrl::reference::Trajectory::Table(t) = traj {
            out.push(dir.join(&*t.file));
        }
    }
    out.extend(sandbox::controller_reads(&dir, &e.controllers[index].entry.settings));
    out.into_iter()
        .map(|p| std::fs::canonicalize(&p).unwrap_or(p))
        .collect()
}

/// What `--allow-read` and the scenario's `[sandbox] allow_read` (relative to the scenario
/// file) add to the reads.
fn widened_reads(iso: &Isolation, e: &Experiment) -> Vec<PathBuf> {
    let mut out = iso.allow_read.clone();
    out.extend(e.file.sandbox.allow_read_paths(&e.path).map(|(_, p)| p));
    out.into_iter()
        .map(|p| std::fs::canonicalize(&p).unwrap_or(p))
        .collect()
}

/// Where the log a worker could not finish is set apart: `NAME.mcap.partial`.
pub fn partial_log(log: &std::path::Path) -> PathBuf {
    let mut s = log.as_os_str().to_owned();
    s.push(".partial");
    PathBuf::from(s)
}

/// The worker's end as the parent saw it.
struct Ended {
    status: std::process::ExitStatus,
    reply: Option<Reply>,
    stderr: String,
    peak: Option<u64>,
    killed: Option<RunStatus>,
}

/// Starts the worker of `job`, watches it to its end, and reads its reply; whether the
/// worker ended without finishing (killed, crashed: its log is cut short), and the limits it
/// reported.
fn watch(
    iso: &Isolation,
    program: &(PathBuf, Vec<String>),
    job: &Job,
    tmp: &Path,
    timeout: Option<f64>,
    stop: &AtomicBool,
) -> (Result<Ran, HarnessError>, bool, Option<sandbox::Enforced>) {
    let bytes = match postcard::to_allocvec(job) {
        Ok(b) => b,
        Err(err) => return (Err(failed(RunStatus::Error, format!("worker job: {err}"))), false, None),
    };
    let spawned = Command::new(&program.0)
        .args(&program.1)
        .arg(WORKER_ARG)
        .env("TMPDIR", tmp)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn();
    let mut child = match spawned {
        Ok(c) => c,
        Err(err) => {
            let e = HarnessError::Read {
                path: program.0.clone(),
                err,
            };
            return (Err(e), false, None);
        }
    };
    if let Some(mut stdin) = child.stdin.take() {
        // A worker that died at once shows in its status, not here.
        let _ = stdin.write_all(&bytes);
    }
    let (tx, rx) = mpsc::channel();
    let mut stdout = child.stdout.take();
    if let Some(s) = &stdout {
        use std::os::fd::AsRawFd as _;
        // A 1 MB pipe (Linux's default limit) in place of 64 kB: the reply's 19 MB pass in
        // fewer rounds. Where it is refused, the pipe stays as it was.
        // SAFETY: fcntl on a descriptor this process owns, with an integer argument.
        #[allow(unsafe_code)]
        unsafe {
            libc::fcntl(s.as_raw_fd(), libc::F_SETPIPE_SZ, 1 << 20)
        };
    }
    std::thread::spawn(move || {
        let reply = stdout.as_mut().and_then(read_reply);
        let _ = tx.send(reply);
    });
    let mut stderr = child.stderr.take();
    let err_reader = std::thread::spawn(move || {
        let mut buf = vec![];
        if let Some(s) = stderr.as_mut() {
            let _ = s.read_to_end(&mut buf);
        }
        String::from_utf8_lossy(&buf[buf.len().saturating_sub(4000)..]).into_owned()
    });
    let ended = supervise(&mut child, &rx, iso, timeout, stop);
    let (status, reply, peak, killed) = ended;
    let stderr = err_reader.join().unwrap_or_default();
    use std::os::unix::process::ExitStatusExt as _;
    let unfinished = killed.is_some() || status.signal().is_some() || status.code() != Some(0);
    let enforced = match &reply {
        Some(Reply::Done { enforced, .. } | Reply::Failed { enforced, .. }) => Some(*enforced),
        _ => None,
    };
    let r = verdict(
        Ended {
            status,
            reply,
            stderr,
            peak,
            killed,
        },
        iso,
        timeout,
    );
    (r, unfinished, enforced)
}

/// Waits for the worker's end, killing it at its time limit or after the grace period of a
/// signal. Its peak address space is read before it is reaped.
fn supervise(
    child: &mut std::process::Child,
    rx: &mpsc::Receiver<Option<Reply>>,
    iso: &Isolation,
    timeout: Option<f64>,
    stop: &AtomicBool,
) -> (std::process::ExitStatus, Option<Reply>, Option<u64>, Option<RunStatus>) {
    let start = Instant::now();
    let pid = child.id() as i32;
    let mut asked: Option<Instant> = None;
    let mut killed = None;
    let mut reply = None;
    let mut peak = None;
    loop {
        if reply.is_none() {
            match rx.recv_timeout(Duration::from_millis(20)) {
                Ok(buf) => reply = Some(buf),
                Err(mpsc::RecvTimeoutError::Disconnected) => reply = Some(None),
                Err(mpsc::RecvTimeoutError::Timeout) => {}
            }
        } else {
            std::thread::sleep(Duration::from_micros(200));
        }
        if exited(pid) {
            break;
        }
        // A zombie has no memory left to show: the peak is read while the worker runs.
        if let Some(p) = std::fs::read_to_string(format!("/proc/{pid}/status"))
            .ok()
            .and_then(|s| vm_peak(&s))
        {
            peak = Some(p);
        }
        if killed.is_some() {
            continue;
        }
        if timeout.is_some_and(|t| start.elapsed().as_secs_f64() > t) {
            let _ = child.kill();
            killed = Some(RunStatus::TimedOut);
        } else if stop.load(Ordering::Relaxed) {
            match asked {
                None => {
                    // SAFETY: kill sends a signal to our own child, whose pid is not yet reaped.
                    #[allow(unsafe_code)]
                    unsafe {
                        libc::kill(pid, libc::SIGTERM)
                    };
                    asked = Some(Instant::now());
                }
                Some(a) if a.elapsed() > iso.grace => {
                    let _ = child.kill();
                    killed = Some(RunStatus::Stopped);
                }
                Some(_) => {}
            }
        }
    }
    let status = child
        .wait()
        .unwrap_or_else(|_| std::os::unix::process::ExitStatusExt::from_raw(0));
    let reply = reply.unwrap_or_else(|| rx.recv().ok().flatten());
    (status, reply, peak, killed)
}

/// Whether the worker `pid` has exited (it is left to be reaped by `Child::wait`).
fn exited(pid: i32) -> bool {
    // SAFETY: waitid writes into the zeroed siginfo it is given; WNOWAIT leaves the child to
    // be reaped by `Child::wait`.
    #[allow(unsafe_code)]
    unsafe {
        let mut info: libc::siginfo_t = std::mem::zeroed();
        let r = libc::waitid(
            libc::P_PID,
            pid as libc::id_t,
            &mut info,
            libc::WEXITED | libc::WNOHANG | libc::WNOWAIT,
        );
        r == 0 && info.si_pid() != 0
    }
}

/// The signal's name.
fn signal_name(sig: i32) -> String {
    let name = match sig {
        libc::SIGSEGV => "SIGSEGV",
        libc::SIGABRT => "SIGABRT",
        libc::SIGBUS => "SIGBUS",
        libc::SIGFPE => "SIGFPE",
        libc::SIGILL => "SIGILL",
        libc::SIGKILL => "SIGKILL",
        libc::SIGTERM => "SIGTERM",
        _ => return format!("signal {sig}"),
    };
    format!("signal {sig} ({name})")
}

/// The run's result, or its failure, from how the worker ended.
fn verdict(end: Ended, iso: &Isolation, timeout: Option<f64>) -> Result<Ran, HarnessError> {
    use std::os::unix::process::ExitStatusExt;
    let last_words = || {
        let lines: Vec<&str> = end.stderr.lines().filter(|l| !l.trim().is_empty()).collect();
        match lines.last() {
            Some(l) => format!("; its last words: {}", l.trim()),
            None => String::new(),
        }
    };
    let reply = end.reply.ok_or(());
    let peak = match &reply {
        Ok(Reply::Failed { peak: Some(p), .. }) => Some(end.peak.unwrap_or(0).max(*p)),
        _ => end.peak,
    };
    // Rust's allocator says so when it aborts; a C library's malloc returns NULL, and the
    // worker's peak address space shows the limit was reached.
    let near_limit = end.stderr.contains("memory allocation of")
        || matches!((iso.memory, peak), (Some(limit), Some(p)) if p as f64 >= 0.9 * limit as f64);
    let oom = |how: &str| {
        failed(
            RunStatus::OutOfMemory,
            format!(
                "the controller used more memory than the worker's limit of {} MB (peak address space {} MB) and {how}; raise the limit with --run-memory MB",
                iso.memory.unwrap_or(0) >> 20,
                peak.unwrap_or(0) >> 20
            ),
        )
    };
    match end.killed {
        Some(RunStatus::TimedOut) => {
            return Err(failed(
                RunStatus::TimedOut,
                format!(
                    "the run took longer than its wall-time limit of {} s (--run-timeout, the scenario's run_timeout): the worker was killed",
                    crate::error::sig(timeout.unwrap_or(0.0))
                ),
            ));
        }
        Some(_) => {
            return Err(failed(
                RunStatus::Stopped,
                format!(
                    "the run did not stop within the grace period of {} s after the signal (stuck in the controller's code?): the worker was killed",
                    iso.grace.as_secs_f64()
                ),
            ));
        }
        None => {}
    }
    if let Some(sig) = end.status.signal() {
        if near_limit {
            return Err(oom(&format!("its worker died by {}", signal_name(sig))));
        }
        return Err(HarnessError::RunFailed(Failure {
            status: RunStatus::Crashed,
            message: format!(
                "the worker running the controller died by {}{}",
                signal_name(sig),
                last_words()
            ),
            step: None,
            t: None,
            signal: Some(sig),
        }));
    }
    match reply {
        Ok(Reply::Done { result, cross, log, .. }) => Ok((*result, cross, log)),
        Ok(Reply::Failed { failure, .. }) if near_limit => Err(oom(&format!("failed: {}", failure.message))),
        Ok(Reply::Failed { mut failure, .. }) => {
            failure.message.push_str(&last_words());
            Err(HarnessError::RunFailed(failure))
        }
        Ok(Reply::SetUp(msg)) => Err(failed(RunStatus::Error, msg)),
        Err(_) if near_limit => Err(oom("its worker ended without a reply")),
        Err(_) => Err(failed(
            RunStatus::Crashed,
            format!(
                "the worker running the controller ended ({}) without a reply{}",
                end.status,
                last_words()
            ),
        )),
    }
}
