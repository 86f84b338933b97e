//! The worker's side ([`serve`]): the job read from stdin, the limits set ([`super::sandbox`]),
//! the experiment rebuilt with only the controller to run, the run made with its ticks
//! streamed to the suite as they come, the reply written ([`super::wire`]).
use std::io::{Read, Write};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use super::sandbox::{self, vm_peak};
use super::wire::{self, Job, PROTOCOL, Reply, write_reply};
use crate::error::{Failure, HarnessError};
use crate::plant::model::Substeps;
use crate::run::mcaplog::LogOptions;
use crate::run::single::{Logging, RunOptions, run_here_with};
use crate::setup::experiment::{Context, Experiment, Overrides, ParamOverlay};
use crate::setup::scenario::{self, ScenarioFile};

/// The hidden first argument that makes the suite's program a worker.
pub const WORKER_ARG: &str = "__worker";

/// The worker: reads a job on stdin, runs it, writes the reply on stdout; the exit code
/// (0, or 2 for a job it cannot read). `ctx` is the program's context (its registry);
/// `stop` is set by a signal.
pub fn serve(ctx: &Context, stop: &AtomicBool) -> u8 {
    let mut bytes = vec![];
    let read = std::io::stdin().read_to_end(&mut bytes).map_err(|e| e.to_string());
    if read.is_ok()
        && let Ok((theirs, _)) = postcard::take_from_bytes::<String>(&bytes)
        && theirs != PROTOCOL
    {
        let reply = Reply::SetUp(format!(
            "the worker ({}) is of another build than the suite that started it (its job format {theirs}, the worker's {PROTOCOL}): install the wheel built from the same checkout",
            std::env::current_exe()
                .map(|p| p.display().to_string())
                .unwrap_or_default()
        ));
        let mut out = std::io::stdout().lock();
        let ok = out.write_all(&0u64.to_le_bytes()).is_ok() && write_reply(&mut out, reply).is_ok();
        return if ok { 0 } else { 2 };
    }
    let job: Job = match read.and_then(|_| postcard::from_bytes(&bytes).map_err(|e| e.to_string())) {
        Ok(j) => j,
        Err(e) => {
            eprintln!(
                "error: {WORKER_ARG}: cannot read the job on stdin ({e}); this is the suite's worker, not a command"
            );
            return 2;
        }
    };
    let mut out = reply_channel();
    let mut streamed = false;
    let reply = work(ctx, stop, job, &mut out, &mut streamed);
    // A worker that did not get to its run still ends the (empty) stream of ticks.
    if !streamed && out.write_all(&0u64.to_le_bytes()).is_err() {
        return 2;
    }
    if write_reply(&mut out, reply).is_err() {
        return 2;
    }
    0
}

/// Where the reply goes: the worker's stdout as it was started, while fd 1 itself now goes to
/// stderr, so that what the controller prints (a Python class's `print`, an FMU's `printf`)
/// cannot mix with the reply.
fn reply_channel() -> std::fs::File {
    use std::os::fd::FromRawFd as _;
    let _ = std::io::stdout().lock().flush();
    // SAFETY: dup and dup2 on this process's own standard descriptors; the duplicate is
    // owned by the File from here on.
    #[allow(unsafe_code)]
    unsafe {
        let fd = libc::dup(1);
        if fd >= 0 && libc::dup2(2, 1) >= 0 {
            return std::fs::File::from_raw_fd(fd);
        }
        std::fs::File::from_raw_fd(if fd >= 0 { fd } else { libc::dup(1) })
    }
}

/// One job's run, in this (the worker's) process, its ticks streamed to `out` as they come
/// (`ended`: the stream was ended).
fn work(ctx: &Context, stop: &AtomicBool, job: Job, out: &mut std::fs::File, ended: &mut bool) -> Reply {
    let limits = sandbox::Limits {
        memory: job.memory,
        sandbox: job.sandbox,
        write: job.write_dirs.clone(),
        read: job.read_paths.clone(),
    };
    let enforced = sandbox::apply(&limits);
    let missing = enforced.missing(job.memory.is_some());
    if job.require && !missing.is_empty() {
        // The suite checked the kernel before the run; this is the last line, before any
        // foreign code is loaded.
        return Reply::SetUp(format!(
            "--require-sandbox: the worker's limits did not all hold (no {}), so the controller was not loaded",
            missing.join("; no ")
        ));
    }
    let built = (|| -> Result<Arc<Experiment>, HarnessError> {
        let mut file: ScenarioFile = scenario::from_toml(&job.file, &job.scenario)?;
        // Only the controller to run is built (another FMU of the file is not loaded), under
        // the name the suite gave it.
        if let Some(mut entry) = file.controllers.get(job.index).cloned() {
            entry.name = Some(job.controller.clone());
            file.controllers = vec![entry];
        }
        let mut ctx = ctx.clone();
        ctx.params = job.params.iter().filter_map(|p| ParamOverlay::parse(p).ok()).collect();
        let over = Overrides {
            model: Some(job.model.clone()),
            substeps: Some(Substeps::Count(job.substeps)),
            edits: vec![],
        };
        let mut e = Experiment::from_file(file, job.text.clone(), &job.scenario, &ctx, &over)?;
        e.log_stem = job.log_stem.clone();
        Ok(Arc::new(e))
    })();
    let e = match built {
        Ok(e) => e,
        Err(err) => return Reply::SetUp(format!("the worker cannot rebuild the experiment: {err}")),
    };
    let same = e.controllers.first().is_some_and(|c| c.name == job.controller) && e.model_sha256 == job.model_sha256;
    if !same {
        return Reply::SetUp(format!(
            "the worker rebuilt another experiment than the suite's (controller {} of '{}')",
            job.index, job.controller
        ));
    }
    let logging = match job.log {
        Some((dir, decimate)) => match LogOptions::new(decimate) {
            Ok(options) => Some(Logging { dir, options }),
            Err(err) => return Reply::SetUp(err.to_string()),
        },
        None => None,
    };
    let opts = RunOptions {
        logging: logging.as_ref(),
        in_place: true,
        stop,
        ..RunOptions::default()
    };
    // An undecimated trace goes out tick by tick; a decimated one after the run.
    let stream = e.loop_spec.steps() <= crate::plant::trace::TRACE_CAP;
    let mut sink = wire::StreamSink::new(std::io::BufWriter::with_capacity(1 << 16, &mut *out), stream);
    let ran = run_here_with(&e, 0, &opts, &mut sink);
    let (sent, _) = sink.end();
    *ended = true;
    match ran {
        Ok((mut result, cross, log)) => {
            let streamed = stream && sent == result.trace.len();
            if streamed {
                result.trace = vec![];
            }
            Reply::Done {
                result: Box::new(result),
                cross,
                log,
                enforced,
                streamed,
            }
        }
        Err(err) => match Failure::of(&err) {
            Some(failure) => Reply::Failed {
                failure,
                enforced,
                peak: std::fs::read_to_string("/proc/self/status")
                    .ok()
                    .and_then(|s| vm_peak(&s)),
            },
            None => Reply::SetUp(err.to_string()),
        },
    }
}
