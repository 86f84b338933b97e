//! `excite SCENARIO --out ref.csv [--duration S]`: an excitation reference for the stage of a
//! scenario (harness::studies::fit::excite), to run on the hardware and record for `fit`.
use crate::ExitCode;
use std::fmt::Write as _;

use harness::render::output::write_atomic;
use harness::setup::experiment::{Experiment, Overrides};

use super::Env;
use crate::cli::ExciteArgs;

pub(crate) fn run(args: ExciteArgs, env: &Env) -> anyhow::Result<ExitCode> {
    let ExciteArgs {
        ref scenario,
        ref out,
        duration,
    } = args;
    let scenario = &env.defaults.resolve(crate::Shipped::Scenario, scenario);
    if !(duration.is_finite() && (5.0..=3600.0).contains(&duration)) {
        return Err(harness::error::SettingError::new("--duration", duration, "must be 5 to 3600 s").into());
    }
    let e = Experiment::load(scenario, &env.ctx, &Overrides::default())?;
    let (rows, line) = harness::studies::fit::excite::excitation(&e, duration);
    let mut csv = String::with_capacity(rows.len() * 24);
    csv.push_str("t,x_d\n");
    for (t, x) in &rows {
        let _ = writeln!(csv, "{t:.6},{x:.9}");
    }
    write_atomic(out, csv.as_bytes())?;
    say!("excite {}: {line}", scenario.display());
    say!(
        "wrote {} ({} rows): run it with trajectory = {{ kind = \"table\", file = \"{}\" }}",
        out.display(),
        rows.len(),
        out.file_name().map_or("ref.csv".into(), |n| n.to_string_lossy())
    );
    Ok(ExitCode::SUCCESS)
}
