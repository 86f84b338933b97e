//! `diff A B`: what changed between two result folders or two MCAP logs (see
//! `harness::judge::diff`). Exit 0 when nothing differs, 1 when something does.
use crate::ExitCode;
use std::path::{Path, PathBuf};

use harness::judge::baseline::{self, Results, Status};
use harness::judge::diff;
use harness::render::output::prepare_out_dir;
use harness::run::mcaplog::read_log;

use crate::cli::DiffArgs;

fn is_log(p: &Path) -> bool {
    p.is_file() && p.extension().is_some_and(|e| e == "mcap")
}

pub(crate) fn run(args: DiffArgs) -> anyhow::Result<ExitCode> {
    let DiffArgs {
        ref a,
        ref b,
        threshold: threshold_um,
        out,
    } = args;
    if !(threshold_um.is_finite() && threshold_um >= 0.0) {
        anyhow::bail!("--threshold = {threshold_um}: must be a number of µm >= 0");
    }
    let (changes, base, traces_differ) = match (is_log(a), is_log(b)) {
        (true, true) => {
            let (la, lb) = (read_log(a)?, read_log(b)?);
            let base = Results {
                path: a.to_path_buf(),
                runs: vec![diff::recorded(&la)],
            };
            let mut now = diff::recorded(&lb);
            // Two logs are one run before and after, whatever their names say.
            now.experiment.clone_from(&base.runs[0].experiment);
            now.controller.clone_from(&base.runs[0].controller);
            now.substeps = base.runs[0].substeps;
            let changes = baseline::compare(&base, &[now], &diff::exact());
            let t = diff::traces(&la, &lb, threshold_um * 1e-6);
            say!(
                "{} ticks compared: largest |Δe| = {:.6} µm (RMS {:.6} µm)",
                t.compared,
                t.largest.max * 1e6,
                t.largest.rms * 1e6
            );
            match t.first {
                Some((k, time, d)) => say!(
                    "the error traces part at tick {k}, t = {time:.4} s: Δe = {:+.6} µm (threshold {threshold_um} µm)",
                    d * 1e6
                ),
                None => say!("the error traces never differ by more than {threshold_um} µm"),
            }
            let dir = out.unwrap_or_else(|| PathBuf::from("out/diff"));
            prepare_out_dir(&dir)?;
            let (na, nb) = (
                format!("A: {}", la.header.controller),
                format!("B: {}", lb.header.controller),
            );
            let names = diff::figure(&dir, &la, &lb, [na.as_str(), nb.as_str()])?;
            say!(
                "figure: {}",
                names
                    .iter()
                    .map(|n| dir.join(n).display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            (changes, base, t.largest.max > 0.0)
        }
        (false, false) => {
            let (ra, rb) = (Results::load(a)?, Results::load(b)?);
            let changes = baseline::compare(&ra, &rb.runs, &diff::exact());
            for r in &ra.runs {
                if rb.find(&r.experiment, &r.controller, r.substeps.unwrap_or(0)).is_none() {
                    say!("only in A: {} {}", r.experiment, r.controller);
                }
            }
            (changes, ra, false)
        }
        _ => anyhow::bail!("diff compares two result folders or two .mcap logs, not one of each"),
    };
    let title = format!("{} (B) against {} (A):", b.display(), base.path.display());
    say_raw!("{}", baseline::table(&title, &changes, false));
    let differs = traces_differ || changes.iter().any(|c| c.status != Status::Same);
    Ok(if differs { ExitCode::from(1) } else { ExitCode::SUCCESS })
}
