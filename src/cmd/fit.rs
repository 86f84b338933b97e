//! `fit FIT.toml [--out DIR] [--jobs N]`: the plant of a base scenario identified from recorded
//! runs (harness::studies::fit), with a line per iteration on stderr, and what it found: each
//! parameter with its interval, each recording's replay RMS before and after, the warnings.
use crate::ExitCode;
use std::path::PathBuf;

use harness::render::output::prepare_out_dir;
use harness::studies::fit::{Fit, FitOptions, page, write};

use super::{Env, pool, threads};
use crate::cli::FitArgs;

pub(crate) fn run(args: FitArgs, env: &Env) -> anyhow::Result<ExitCode> {
    let FitArgs { ref file, out, jobs } = args;
    let out = out.unwrap_or_else(|| PathBuf::from("out/fit"));
    let pool = pool(jobs)?;
    prepare_out_dir(&out)?;
    let fit = Fit::load(file, &env.ctx)?;
    let rows: usize = fit.train.iter().map(|p| p.rec.commands.len()).sum();
    let segments: usize = fit.train.iter().map(|p| p.segments.len()).sum();
    say!(
        "fit {}: {} parameter(s), {} recording(s) fitted ({rows} rows, {segments} segments), {} held out, {} threads",
        file.display(),
        fit.params.len(),
        fit.train.len(),
        fit.held_out.len(),
        threads(&pool)
    );
    let on_line = |l: &str| say_err!("{l}");
    let _running = super::Running::start();
    let o = match fit.run(&FitOptions {
        pool: pool.as_ref(),
        stop: env.stop,
        on_line: &on_line,
    }) {
        Err(e @ harness::HarnessError::Stopped { .. }) => {
            // A fit writes its files at the end only: an interrupted one has written none.
            say_err!("interrupted: {e}; nothing was written to {}", out.display());
            return Ok(crate::stopped_code());
        }
        o => o?,
    };
    say!(
        "{} iterations, {} replays, {:.1} s; stop: {}",
        o.iterations,
        o.rollouts,
        o.wall_s,
        o.stop.describe()
    );
    say!(
        "{:<36} {:>12} {:>14} {:>11} {:>11} {:>11}  95 % interval",
        "parameter",
        "start",
        "fitted",
        "std. error",
        "statistical",
        "remaining"
    );
    for (i, p) in o.params.iter().enumerate() {
        if p.integer {
            say!(
                "{:<36} {:>12.0} {:>14.0} {:>11} {:>11} {:>11}  {}",
                p.key,
                p.start,
                p.value,
                "-",
                "-",
                "-",
                page::integer_choice(&o, i)
            );
            continue;
        }
        let interval = format!("[{:.6}, {:.6}]", p.interval_95[0], p.interval_95[1]);
        say!(
            "{:<36} {:>12.6} {:>14.6} {:>11.3e} {:>11.3e} {:>+11.3e}  {interval}{}",
            p.key,
            p.start,
            p.value,
            p.std_error,
            p.std_error_statistical,
            p.remaining,
            if p.on_bound { "  (on a bound)" } else { "" }
        );
    }
    say!(
        "{:<24} {:>9} {:>9} {:>14} {:>13} {:>21} {:>16}",
        "recording",
        "role",
        "segments",
        "RMS before µm",
        "RMS after µm",
        "after, starts fitted",
        "after, observed"
    );
    for s in &o.scores {
        say!(
            "{:<24} {:>9} {:>9} {:>14.3} {:>13.3} {:>21.3} {:>16.3}",
            s.name,
            s.role,
            s.segments,
            s.rms_before_um,
            s.rms_after_um,
            s.rms_after_starts_fitted_um,
            s.rms_after_observed_um
        );
    }
    for w in &o.warnings {
        say_err!("warning: {w}");
    }
    // fit.json last (write_all's last file): its presence says the folder is complete.
    let mut files = page::write_page(&fit, &o, &out)?;
    files.extend(write::write_all(&fit, &o, &out, threads(&pool))?);
    say!("wrote {} files: {}", files.len(), out.join("fit.html").display());
    env.wall_time();
    Ok(ExitCode::SUCCESS)
}
