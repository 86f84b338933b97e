//! `diff A B`: what changed between two result folders or two MCAP logs (see
//! `harness::judge::diff`). Exit 0 when nothing differs, 1 when a compared figure does, 3
//! when none does but some runs are in one folder only.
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
    let mut only_in_a = 0;
    let (changes, base, traces_differ) = match (is_log(a), is_log(b)) {
        (true, true) => {
            let (la, lb) = (read_log(a)?, read_log(b)?);
            let base = Results {
                path: a.to_path_buf(),
                runs: vec![diff::recorded(&la)],
            };
            let mut base = base;
            let mut now = diff::recorded(&lb);
            // Two logs are one run before and after, whatever their names say; under two
            // substep counts each keeps its own, said here, and the rows carry neither.
            now.experiment.clone_from(&base.runs[0].experiment);
            now.controller.clone_from(&base.runs[0].controller);
            if now.substeps != base.runs[0].substeps {
                say!(
                    "A ran with {} physics substep(s) per period, B with {}",
                    base.runs[0].substeps.unwrap_or(0),
                    now.substeps.unwrap_or(0)
                );
                base.runs[0].substeps = None;
                now.substeps = None;
            }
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
            let (mut ra, mut rb) = (Results::load(a)?, Results::load(b)?);
            for (exp, ctrl, sa, sb) in diff::pair_by_name(&mut ra, &mut rb) {
                say!("{exp} {ctrl}: {sa} physics substep(s) per period in A, {sb} in B: compared as one run");
            }
            let changes = baseline::compare(&ra, &rb.runs, &diff::exact());
            for r in &ra.runs {
                if rb.find(&r.experiment, &r.controller, r.substeps.unwrap_or(0)).is_none() {
                    say!("only in A: {} {}", r.experiment, r.controller);
                    only_in_a += 1;
                }
            }
            (changes, ra, false)
        }
        _ => anyhow::bail!("diff compares two result folders or two .mcap logs, not one of each"),
    };
    let title = format!("{} (B) against {} (A):", b.display(), base.path.display());
    say_raw!("{}", baseline::table(&title, &changes, false));
    // A row without a metric is a run B has and A lacks: nothing of it was compared.
    let only_in_b = changes.iter().filter(|c| c.metric.is_empty()).count();
    let differs = traces_differ || changes.iter().any(|c| !c.metric.is_empty() && c.status != Status::Same);
    Ok(if differs {
        ExitCode::from(1)
    } else if only_in_a + only_in_b > 0 {
        say!(
            "nothing compared differs, but {only_in_a} run(s) are only in A and {only_in_b} only in B: \
             not compared (exit 3)"
        );
        ExitCode::from(3)
    } else {
        ExitCode::SUCCESS
    })
}
