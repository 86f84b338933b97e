//! `soak`: one long run without logs, its resident memory and throughput printed at
//! intervals: what shows that a run's memory does not grow with its duration (see
//! `harness::plant::RunResult`). The figures are this process's `VmRSS` and `VmHWM` (peak)
//! from `/proc/self/status`.
use crate::ExitCode;
use std::time::Instant;

use anyhow::bail;
use harness::HarnessError;
use harness::plant::{AxisLoop, Tick, TickSink};
use harness::setup::experiment::{Experiment, Overrides};
use harness::setup::scenario::{self, ScenarioFile};

use super::Env;
use crate::cli::SoakArgs;

/// `(VmRSS, VmHWM)` in MB, where /proc has them.
pub(crate) fn resident_mb() -> Option<(f64, f64)> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let kb = |key: &str| -> Option<f64> {
        let line = s.lines().find(|l| l.starts_with(key))?;
        line.split_whitespace().nth(1)?.parse::<f64>().ok()
    };
    Some((kb("VmRSS:")? / 1024.0, kb("VmHWM:")? / 1024.0))
}

/// Prints a line every `every` ticks.
struct Report {
    every: usize,
    ts: f64,
    start: Instant,
    last: (Instant, usize),
}

impl TickSink for Report {
    fn tick(&mut self, k: usize, _tick: &Tick) -> Result<(), HarnessError> {
        if k > 0 && k.is_multiple_of(self.every) {
            self.line(k);
        }
        Ok(())
    }
}

impl Report {
    fn line(&mut self, k: usize) {
        let now = Instant::now();
        let rate = (k - self.last.1) as f64 / now.duration_since(self.last.0).as_secs_f64().max(1e-9);
        self.last = (now, k);
        let (rss, peak) = resident_mb().unwrap_or((f64::NAN, f64::NAN));
        say!(
            "  t = {:8.1} s simulated, {:7.1} s wall: {:6.2} M ticks/s ({:.3} µs/tick), resident {:7.1} MB (peak {:7.1} MB)",
            k as f64 * self.ts,
            now.duration_since(self.start).as_secs_f64(),
            rate / 1e6,
            1e6 / rate,
            rss,
            peak
        );
    }
}

pub(crate) fn run(args: SoakArgs, env: &Env) -> anyhow::Result<ExitCode> {
    let SoakArgs {
        scenario: scenario_path,
        controller,
        duration,
        every,
    } = args;
    let path = scenario_path.map_or_else(
        || env.defaults.scenarios.join("exp1.toml"),
        |p| env.defaults.resolve(crate::Shipped::Scenario, &p),
    );
    if !(every.is_finite() && every > 0.0) {
        bail!("--every {every}: must be a positive number of seconds");
    }
    let text = harness::render::output::read_text(&path)?;
    let mut file: ScenarioFile = scenario::from_toml(&text, &path)?;
    file.duration = duration;
    file.x_axis = None;
    let e = Experiment::from_file(file, text, &path, &env.ctx, &Overrides::default())
        .map_err(|e| anyhow::anyhow!("{e} (with --duration {duration})"))?;
    let plan = match &controller {
        Some(name) => e
            .controller(name)
            .ok_or_else(|| anyhow::anyhow!("--controller {name}: {} has no such controller", path.display()))?,
        None => e.controller("C3").unwrap_or(&e.controllers[0]),
    };
    let spec = &e.loop_spec;
    let every_ticks = ((every / spec.ts).round() as usize).max(1);
    say!(
        "soak: {} {} for {duration} s ({} ticks), no logs; a line every {every} s",
        e.name,
        plan.name,
        spec.steps()
    );
    if let Some((rss, _)) = resident_mb() {
        say!("  before the run: resident {rss:.1} MB");
    }
    let mut ctrl = plan.build();
    let mut lp = AxisLoop::new(&e.gantry);
    let start = Instant::now();
    let mut report = Report {
        every: every_ticks,
        ts: spec.ts,
        start,
        last: (start, 0),
    };
    let r = lp.run_axes(spec, ctrl.as_mut(), None, &mut report, env.stop)?;
    report.line(spec.steps());
    let t = r.truth.scaled(1e6);
    say!(
        "done: ‖e‖₂ = {:.3} µm, ‖e‖∞ = {:.3} µm over the last {} s; {} ticks kept for figures ({}), {} in the metric window",
        t.rms,
        t.max,
        spec.metric_period,
        r.trace.len(),
        if r.is_decimated() { "decimated" } else { "every tick" },
        r.window().len()
    );
    env.wall_time();
    Ok(ExitCode::SUCCESS)
}
