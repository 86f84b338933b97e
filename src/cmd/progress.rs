//! Progress of a long command (`compare`, `check`, `ablation`, `sweep`) on stderr.
//!
//! On a terminal, `ablation` and `sweep` draw a bar with an ETA (`compare` and `check` print a
//! line per finished run on stdout already). Elsewhere (CI, a batch job's log, `2>&1 | cat`)
//! every command prints a plain line per finished run or row, and a line at least every
//! `GANTRY_SUITE_PROGRESS_EVERY` seconds (default 10) while nothing finishes, so that a log
//! shows the command is alive and how far it got. Lines go through `say_err!`: a closed
//! stderr loses them, not the command.
use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// The default seconds between two progress lines when nothing finishes.
pub(crate) const EVERY_S: f64 = 10.0;

struct Shared {
    /// The command's name, as each line starts: `[ablation]`.
    what: String,
    /// What is counted: "runs", "rows".
    unit: &'static str,
    total: usize,
    done: AtomicUsize,
    start: Instant,
    /// When the last line was printed, and whether the command ended.
    state: Mutex<(Instant, bool)>,
    wake: Condvar,
}

impl Shared {
    fn line(&self, done: usize, item: &str, how: &str) {
        let t = self.start.elapsed().as_secs_f64();
        let (what, unit, total) = (&self.what, self.unit, self.total);
        if item.is_empty() {
            say_err!("[{what}] {done}/{total} {unit}, {t:.0} s elapsed");
        } else {
            say_err!("[{what}] {done}/{total} {unit}: {item} {how}, {t:.1} s elapsed");
        }
        if let Ok(mut s) = self.state.lock() {
            s.0 = Instant::now();
        }
    }
}

/// A command's progress (see the module comment).
pub(crate) struct Progress {
    shared: Arc<Shared>,
    bar: Option<ProgressBar>,
    heartbeat: Option<JoinHandle<()>>,
}

impl Progress {
    /// Progress over `total` `unit`s of command `what`; `bar`: draw a bar on a terminal.
    pub(crate) fn new(what: &str, total: usize, unit: &'static str, bar: bool) -> Self {
        Self::with(what, total, unit, bar, std::io::stderr().is_terminal(), every())
    }

    fn with(what: &str, total: usize, unit: &'static str, bar: bool, terminal: bool, every: Duration) -> Self {
        let shared = Arc::new(Shared {
            what: what.to_string(),
            unit,
            total,
            done: AtomicUsize::new(0),
            start: Instant::now(),
            state: Mutex::new((Instant::now(), false)),
            wake: Condvar::new(),
        });
        if terminal {
            let bar = bar.then(|| {
                let b = ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stderr());
                b.set_style(
                    ProgressStyle::with_template(&format!(
                        "{{msg}} [{{bar:36}}] {{pos}}/{{len}} {unit}, {{elapsed}} elapsed, ETA {{eta}}"
                    ))
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> "),
                );
                b.set_message(what.to_string());
                b.enable_steady_tick(Duration::from_millis(500));
                b
            });
            return Self {
                shared,
                bar,
                heartbeat: None,
            };
        }
        let s = shared.clone();
        let heartbeat = std::thread::Builder::new()
            .name("progress".into())
            .spawn(move || {
                let Ok(mut state) = s.state.lock() else { return };
                loop {
                    let (last, ended) = *state;
                    if ended {
                        return;
                    }
                    let due = every.saturating_sub(last.elapsed());
                    if due.is_zero() {
                        drop(state);
                        s.line(s.done.load(Ordering::Relaxed), "", "");
                        state = match s.state.lock() {
                            Ok(g) => g,
                            Err(_) => return,
                        };
                        continue;
                    }
                    state = match s.wake.wait_timeout(state, due) {
                        Ok((g, _)) => g,
                        Err(_) => return,
                    };
                }
            })
            .ok();
        Self {
            shared,
            bar: None,
            heartbeat,
        }
    }

    /// One `unit` finished; `item` names it ("exp1 C3", "row 4").
    pub(crate) fn done(&self, item: &str) {
        self.ended(item, "done");
    }

    /// One more item ended, `how` (`done`, `stopped`, `not started`, ...).
    pub(crate) fn ended(&self, item: &str, how: &str) {
        let n = self.shared.done.fetch_add(1, Ordering::Relaxed) + 1;
        match &self.bar {
            Some(b) => b.inc(1),
            None if self.heartbeat.is_some() => self.shared.line(n, item, how),
            None => {}
        }
    }

    /// Ends the progress: the bar is cleared, the periodic lines stop.
    pub(crate) fn finish(mut self) {
        self.stop();
    }

    fn stop(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
        if let Ok(mut s) = self.shared.state.lock() {
            s.1 = true;
        }
        self.shared.wake.notify_all();
        if let Some(h) = self.heartbeat.take() {
            let _ = h.join();
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.stop();
    }
}

/// `GANTRY_SUITE_PROGRESS_EVERY` (seconds, > 0), else [`EVERY_S`].
fn every() -> Duration {
    let s = std::env::var("GANTRY_SUITE_PROGRESS_EVERY")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|v| v.is_finite() && *v > 0.0)
        .unwrap_or(EVERY_S);
    Duration::from_secs_f64(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn off_a_terminal_it_counts_and_stops_its_heartbeat() {
        let p = Progress::with("t", 3, "runs", true, false, Duration::from_millis(5));
        assert!(p.heartbeat.is_some() && p.bar.is_none());
        p.done("a");
        p.done("b");
        std::thread::sleep(Duration::from_millis(30));
        assert_eq!(p.shared.done.load(Ordering::Relaxed), 2);
        let shared = p.shared.clone();
        p.finish();
        // The heartbeat thread has ended: only this test holds the shared state.
        assert_eq!(Arc::strong_count(&shared), 1);
    }
}
