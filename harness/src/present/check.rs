//! A check, end to end, for every front end (the command line's `check`, Python's
//! `gantry_ctrl.check`): the spec's runs, its bars measured, the comparison with a baseline,
//! and the result folder (the figures and check.html, `baseline.txt`, the JUnit report and
//! summary.json last, so that a folder with a summary is complete). Loading the spec and
//! printing are the front end's: each says things its own way, the job is the same.
//!
//! It lives here, above `judge` (the verdict) and beside `report` and `summary` (the files),
//! because it uses them all.
use std::path::{Path, PathBuf};

use crate::error::HarnessError;
use crate::judge::baseline::{self, Change, Percent, Recorded, Results};
use crate::judge::check::{self, Checked, Spec};
use crate::render::output::write_atomic;
use crate::run::runner::RunOptions;

/// Where a check's files go.
#[derive(Clone, Debug)]
pub struct Outputs {
    /// The result folder (prepared by the caller: its stale summary already gone).
    pub dir: PathBuf,
    /// The JUnit report (`dir/junit.xml` by default).
    pub junit: PathBuf,
    /// Also this check's figures as a baseline file, to commit (`--save-baseline`).
    pub save_baseline: Option<PathBuf>,
}

impl Outputs {
    /// Into `dir`, the JUnit report there too, no baseline file.
    pub fn into_dir(dir: &Path) -> Self {
        Self {
            dir: dir.to_path_buf(),
            junit: dir.join("junit.xml"),
            save_baseline: None,
        }
    }
}

/// A check that ran: the verdict, its text and the comparison with the baseline.
#[derive(Debug)]
pub struct CheckRun {
    /// The runs and the bars measured on them.
    pub checked: Checked,
    /// The bars as text, then the runs that did not run to their end.
    pub text: String,
    /// Every metric against the baseline (empty without one).
    pub changes: Vec<Change>,
    /// The figure files written (the PNG and SVG of each, and check.html).
    pub files: Vec<PathBuf>,
}

impl CheckRun {
    /// Every bar passes and nothing got worse than the baseline allows.
    pub fn pass(&self) -> bool {
        self.checked.pass() && self.changes.iter().all(Change::pass)
    }

    /// A run was stopped by a signal (or the front end's stop flag).
    pub fn stopped(&self) -> bool {
        self.checked.failed.iter().any(|f| f.failure.status.by_signal())
    }
}

/// The title of the comparison with `base`.
pub fn baseline_title(base: &Results) -> String {
    format!("against the baseline {}:", base.path.display())
}

/// Runs `spec` with `opts`, measures its bars, compares with `base` (metrics may get worse
/// by `tolerance`, or the spec's own per-metric tolerances) and writes `out`'s files.
pub fn run(
    spec: &Spec,
    opts: &RunOptions,
    base: Option<&Results>,
    tolerance: Percent,
    out: Option<&Outputs>,
) -> Result<CheckRun, HarnessError> {
    let checked = check::evaluate(spec, opts)?;
    let mut text = check::summary_text(spec, &checked.bars);
    if !checked.failed.is_empty() {
        text.push_str(&format!("{} run(s) did not run to their end:\n", checked.failed.len()));
        for f in &checked.failed {
            text.push_str(&format!("  {}\n", f.line()));
        }
    }
    let changes = base.map_or_else(Vec::new, |b| spec.against_baseline(b, &checked.runs, tolerance));
    let mut files = vec![];
    if let Some(out) = out {
        let compared = base.map(|b| (b.path.as_path(), changes.as_slice()));
        if let Some(b) = base {
            let table = baseline::table(&baseline_title(b), &changes, true);
            write_atomic(&out.dir.join("baseline.txt"), table.as_bytes())?;
        }
        // The figures and check.html first, summary.json last.
        files = crate::present::report::write_check_outputs(&out.dir, spec, &checked, compared, &text)?;
        crate::present::summary::write_check(spec, &checked, compared, &out.junit, &out.dir.join("summary.json"))?;
        if let Some(file) = &out.save_baseline {
            let now: Vec<Recorded> = checked.runs.iter().map(Recorded::of).collect();
            write_atomic(file, baseline::baseline_json(file, &spec.file.name, &now)?.as_bytes())?;
        }
    }
    Ok(CheckRun {
        checked,
        text,
        changes,
        files,
    })
}
