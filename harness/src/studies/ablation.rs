//! The ablation: Table I (Exp. I: C1-C4, Exp. II: C5, C3) on the ideal plant, with each
//! hardware effect of a profile alone, with any extra effects the profile lists (stress
//! cases outside the profile), and with the whole profile at once. One set of plant
//! settings for every controller: nothing is tuned per controller.
//!
//! A profile file (`scenarios/hardware_like.toml`) holds `[effects]` (the profile) and
//! optional `[[extra]]` rows `{ name, effects }`. Every row runs `scenarios/exp1.toml` and
//! `scenarios/exp2.toml` with its effects; the table gives ‖e‖₂/‖e‖∞ per controller, whether
//! the paper's ordering holds (the `[[ordering]]` bars of the default spec: C3 ≈ C4 within
//! 20 %, C3 < C2 < C1, C3 < C5), C3's worst estimate error against the ground truth, and for
//! the profile the ratio of each entry to the paper's hardware figure.
use crate::error::{Warning, WarningKind};
use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::error::{HarnessError, SettingError};
use crate::judge::check::Bar;
use crate::judge::paper::{PaperFigures, TABLE_ONE, table_one as paper_table};
use crate::measure::metrics::{estimate_errors, worst_estimate_error};
use crate::plant::effects::Effects;
use crate::present::report::{RunFigures, TraceView};
use crate::render::output::{read_text, to_json, write_atomic};
use crate::run::runner::{self, RunOptions, RunOutcome, find};
use crate::setup::experiment::{Context, Experiment, Overrides};
use crate::setup::scenario::from_toml;

/// A stress row of a profile, outside the profile itself.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Extra {
    /// The row's name.
    pub name: String,
    /// Its effects.
    pub effects: Effects,
}

/// A profile file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// The profile's name (the last row's).
    #[serde(default)]
    pub title: String,
    /// The profile: every effect the hardware has.
    pub effects: Effects,
    /// Stress rows outside it.
    #[serde(default)]
    pub extra: Vec<Extra>,
    /// The file's text, as read (ablation.html shows it).
    #[serde(skip)]
    pub text: String,
}

impl Profile {
    /// Reads the profile at `path` and checks every effect, naming the file and key.
    pub fn load(path: &Path) -> Result<Self, HarnessError> {
        let text = read_text(path)?;
        let mut p: Profile = from_toml(&text, path)?;
        p.text = text;
        p.effects.validate().map_err(|e| e.in_file(path))?;
        for (i, x) in p.extra.iter().enumerate() {
            x.effects.validate().map_err(|e| {
                SettingError {
                    key: format!("extra[{i}].{}", e.key),
                    ..e
                }
                .in_file(path)
            })?;
        }
        Ok(p)
    }

    /// The rows: ideal, each effect of the profile alone ([`Effects::each_alone`]), the
    /// extras, the whole profile.
    pub fn rows(&self) -> Vec<(String, Effects)> {
        let mut rows = vec![("ideal".to_string(), Effects::default())];
        rows.extend(self.effects.each_alone());
        for x in &self.extra {
            rows.push((format!("{} (extra)", x.name), x.effects.clone()));
        }
        rows.push((
            if self.title.is_empty() {
                "profile (all)".into()
            } else {
                format!("{} (all)", self.title)
            },
            self.effects.clone(),
        ));
        rows
    }
}

/// Table I's columns: (experiment, controller).
pub const COLUMNS: [(&str, &str); 6] = TABLE_ONE;

/// One row of the ablation.
#[derive(Debug, Serialize)]
pub struct Row {
    /// The row's name.
    pub name: String,
    /// Its effects.
    pub effects: Effects,
    /// ‖e‖₂ (µm) per column of [`COLUMNS`] (`None`: the run diverged or is missing).
    pub rms_um: Vec<Option<f64>>,
    /// ‖e‖∞ (µm) per column.
    pub max_um: Vec<Option<f64>>,
    /// C3's final estimates in Exp. I.
    pub c3_estimates: Vec<f64>,
    /// Their errors against the truth (%).
    pub c3_errors_pct: Vec<Option<f64>>,
    /// C3's worst estimate error (%), Exp. I and Exp. II.
    pub c3_worst_error_pct: [Option<f64>; 2],
    /// The paper's ordering: C3 ≈ C4 (within 20 %), C3 < C2 < C1 (Exp. I), C3 < C5 (Exp. II).
    pub ordering: Vec<(String, bool)>,
    /// Exp. I's figures of a row whose ordering breaks (see [`RunFigures`]).
    #[serde(skip)]
    pub broken_figures: Option<RunFigures>,
}

impl Row {
    fn of(name: String, effects: Effects, ordering: &[Bar], outs: &[RunOutcome]) -> Self {
        let cells: Vec<Option<&RunOutcome>> = COLUMNS.iter().map(|(e, c)| find(outs, e, c)).collect();
        let rms: Vec<Option<f64>> = cells.iter().map(|o| o.map(|o| o.result.truth.rms * 1e6)).collect();
        let max = cells.iter().map(|o| o.map(|o| o.result.truth.max * 1e6)).collect();
        let c3 = cells[2];
        let errors = |o: &RunOutcome| estimate_errors(&o.final_estimates(), &o.plan().truth);
        let worst = |o: &RunOutcome| worst_estimate_error(&o.final_estimates(), &o.plan().truth);
        Self {
            name,
            effects,
            rms_um: rms,
            max_um: max,
            c3_estimates: c3.map(|o| o.final_estimates()).unwrap_or_default(),
            c3_errors_pct: c3.map(errors).unwrap_or_default(),
            c3_worst_error_pct: [c3.and_then(worst), cells[5].and_then(worst)],
            ordering: ordering
                .iter()
                .map(|b| (b.name.clone(), b.passes(b.measure(outs))))
                .collect(),
            broken_figures: None,
        }
    }

    /// Whether every bar of the paper's ordering holds on the row.
    pub fn ordering_holds(&self) -> bool {
        self.ordering.iter().all(|(_, ok)| *ok)
    }
}

/// The ablation's table and what did not stop it.
#[derive(Debug)]
pub struct Ablation {
    /// The rows, in order: ideal, each effect alone, the extras, the whole profile.
    pub rows: Vec<Row>,
    /// Rows whose runs diverged (their cells are empty).
    pub warnings: Vec<Warning>,
}

/// Runs every row (all runs in parallel on the pool of `opts`); `exp1`, `exp2` are the
/// paper's two experiments, `ordering` the bars of the paper's ordering (the default spec's
/// `[[ordering]]`). A row whose run diverges leaves its cells empty, with a warning; other
/// errors stop. `opts.on_done` is called for every finished run (a command's progress).
pub fn run(
    ctx: &Context,
    exp1: &Experiment,
    exp2: &Experiment,
    profile: &Profile,
    ordering: &[Bar],
    opts: &RunOptions,
) -> Result<Ablation, HarnessError> {
    let rows = profile.rows();
    // Every row's two experiments are built (and checked) before any run starts.
    let mut pairs = vec![];
    for (_, effects) in &rows {
        let mut pair = vec![];
        for base in [exp1, exp2] {
            let mut file = base.file.clone();
            file.effects = effects.clone();
            let e = Experiment::from_file(file, base.text.clone(), &base.path, ctx, &Overrides::default())?;
            pair.push(Arc::new(e));
        }
        pairs.push(pair);
    }
    // A row's runs one after another on the thread that took the row, the rows in parallel.
    // Each run gives its Exp. I figures' panels (decimated series, a few kB) as it ends and
    // then lets its ticks go (`shed_ticks`): a row holds one run's trace at a time, and keeps
    // the panels only if its ordering breaks. Memory grows with the number of threads, not
    // of rows or runs; the figures drawn are the same as from the whole runs.
    let inner = RunOptions {
        in_place: true,
        ..opts.nested()
    };
    let idx: Vec<usize> = (0..pairs.len()).collect();
    let results = runner::map(opts, &idx, |&i| {
        let (name, e) = &rows[i];
        let mut figures = RunFigures::new(&format!("Exp. I under '{name}'"));
        let mut outs = vec![];
        let mut warning = None;
        'runs: for exp in &pairs[i] {
            for c in 0..exp.controllers.len() {
                match runner::run_one(exp, c, &inner) {
                    Ok(mut o) => {
                        (opts.on_done)(&o);
                        if o.scenario() == "exp1" {
                            figures.add(&TraceView::of(&o));
                        }
                        o.result.shed_ticks();
                        outs.push(o);
                    }
                    Err(
                        err @ (HarnessError::Diverged { .. }
                        | HarnessError::EndOfTravel { .. }
                        | HarnessError::RunFailed(crate::error::Failure {
                            status:
                                crate::error::RunStatus::Error
                                | crate::error::RunStatus::Crashed
                                | crate::error::RunStatus::TimedOut
                                | crate::error::RunStatus::OutOfMemory
                                | crate::error::RunStatus::EndOfTravel,
                            ..
                        })),
                    ) => {
                        warning = Some(Warning::new(WarningKind::Run, format!("ablation row '{name}': {err}")));
                        outs.clear();
                        break 'runs;
                    }
                    Err(err) => return Err(err),
                }
            }
        }
        let mut row = Row::of(name.clone(), e.clone(), ordering, &outs);
        if !row.ordering_holds() && !outs.is_empty() {
            row.broken_figures = Some(figures);
        }
        Ok((row, warning))
    });
    let mut out = vec![];
    let mut warnings = vec![];
    for r in results {
        let (row, warning) = r?;
        out.push(row);
        warnings.extend(warning);
    }
    Ok(Ablation { rows: out, warnings })
}

fn cell(v: Option<f64>) -> String {
    v.map(|v| format!("{v:>8.2}")).unwrap_or(format!("{:>8}", "-"))
}

/// The ablation table, the profile's ratios to the paper, and C3's estimates per row.
pub fn text(rows: &[Row]) -> String {
    let mut s = String::new();
    let head = COLUMNS
        .iter()
        .map(|(e, c)| format!("{:>8}", if *e == "exp2" { format!("{c}/II") } else { c.to_string() }))
        .collect::<String>();
    let _ = writeln!(
        s,
        "Ablation: Table I over the last period (µm), ‖e‖₂ then ‖e‖∞; Exp. I: C1-C4, Exp. II: C5, C3"
    );
    let _ = writeln!(s, "{:<34}{head}   order  C3 est. err. I/II", "");
    let paper = |f: &dyn Fn(PaperFigures) -> f64| {
        COLUMNS
            .iter()
            .map(|(e, c)| cell(paper_table(e, c).map(f)))
            .collect::<String>()
    };
    let _ = writeln!(s, "{:<34}{}", "paper (hardware) ‖e‖₂", paper(&|p| p.rms_um));
    let _ = writeln!(s, "{:<34}{}", "paper (hardware) ‖e‖∞", paper(&|p| p.max_um));
    let pct = |v: Option<f64>| v.map(|v| format!("{v:.1}%")).unwrap_or("-".into());
    for r in rows {
        let _ = writeln!(
            s,
            "{:<34}{}   {:<5}  {} / {}",
            format!("{} ‖e‖₂", r.name),
            r.rms_um.iter().map(|v| cell(*v)).collect::<String>(),
            if r.ordering_holds() { "ok" } else { "BROKEN" },
            pct(r.c3_worst_error_pct[0]),
            pct(r.c3_worst_error_pct[1])
        );
        let _ = writeln!(
            s,
            "{:<34}{}",
            format!("{} ‖e‖∞", r.name),
            r.max_um.iter().map(|v| cell(*v)).collect::<String>()
        );
    }
    for r in rows.iter().filter(|r| !r.ordering_holds()) {
        let broken: Vec<&str> = r
            .ordering
            .iter()
            .filter(|(_, ok)| !ok)
            .map(|(n, _)| n.as_str())
            .collect();
        let _ = writeln!(
            s,
            "  finding: under '{}' the paper's ordering breaks: {} does not hold",
            r.name,
            broken.join(", ")
        );
    }
    if let Some(all) = rows.last() {
        let _ = writeln!(s, "\n'{}' against the paper's hardware (suite / paper):", all.name);
        let mut within = 0;
        let mut n = 0;
        for (label, ours, f) in [
            ("‖e‖₂", &all.rms_um, (|p: PaperFigures| p.rms_um) as fn(_) -> f64),
            ("‖e‖∞", &all.max_um, |p| p.max_um),
        ] {
            let mut line = format!("{label:<34}");
            for ((e, c), v) in COLUMNS.iter().zip(ours) {
                let r = v.zip(paper_table(e, c).map(f)).map(|(a, b)| a / b);
                if let Some(r) = r {
                    n += 1;
                    if (0.5..=2.0).contains(&r) {
                        within += 1;
                    }
                }
                line.push_str(&r.map(|r| format!("{r:>8.2}")).unwrap_or(format!("{:>8}", "-")));
            }
            let _ = writeln!(s, "{line}");
        }
        let _ = writeln!(
            s,
            "{within} of {n} entries within a factor of 2 of the paper's; ordering {}",
            if all.ordering_holds() { "intact" } else { "broken" }
        );
    }
    let _ = writeln!(
        s,
        "\nC3's final estimates in Exp. I under each row (error against the model's truth):"
    );
    for r in rows {
        let est: String = r
            .c3_estimates
            .iter()
            .zip(&r.c3_errors_pct)
            .map(|(v, e)| format!("{v:>8.4} ({})", e.map(|e| format!("{e:+.1}%")).unwrap_or("-".into())))
            .collect::<Vec<_>>()
            .join(" ");
        let _ = writeln!(s, "  {:<32}{est}", r.name);
    }
    s
}

/// ablation.html: the table (each row's ‖e‖₂ and ‖e‖∞ per column, the ordering as
/// PASS/FAIL, C3's worst estimate error) beside the paper's hardware figures, a chart of ‖e‖₂
/// per controller and row, C3's estimates per row, the figures of every row whose ordering
/// breaks, the profile and scenario files (`sources`: path, text), and the console text;
/// self-contained ([`crate::render::html`]). The figures it draws go into `written`.
fn page(
    dir: &Path,
    rows: &[Row],
    text: &str,
    profile_path: &Path,
    sources: &[(&Path, &str)],
    written: &mut Vec<std::path::PathBuf>,
) -> Result<String, HarnessError> {
    use crate::render::html::{Cell, Page};
    use crate::render::plots::{self, PALETTE, Panel, Series};
    let mut page = Page::new();
    page.p(&format!("Profile: {}", profile_path.display()));
    let col_name = |(e, c): &(&str, &str)| if *e == "exp2" { format!("{c}/II") } else { c.to_string() };
    let mut header: Vec<String> = vec!["#".into(), "row".into()];
    for col in COLUMNS.iter() {
        header.push(format!("{} ‖e‖₂", col_name(col)));
    }
    for col in COLUMNS.iter() {
        header.push(format!("{} ‖e‖∞", col_name(col)));
    }
    header.extend([
        "paper's ordering".into(),
        "C3 worst est. err. I (%)".into(),
        "II (%)".into(),
    ]);
    let mut body: Vec<Vec<Cell>> = vec![];
    let paper_row =
        |f: fn(PaperFigures) -> f64| COLUMNS.iter().map(move |(e, c)| Cell::opt(paper_table(e, c).map(f), 2));
    let mut paper: Vec<Cell> = vec![Cell::Text("–".into()), Cell::Text("paper (hardware)".into())];
    paper.extend(paper_row(|p| p.rms_um));
    paper.extend(paper_row(|p| p.max_um));
    paper.extend([Cell::Text("–".into()), Cell::Text("–".into()), Cell::Text("–".into())]);
    body.push(paper);
    for (i, r) in rows.iter().enumerate() {
        let mut cells = vec![Cell::Num(i.to_string()), Cell::Text(r.name.clone())];
        cells.extend(r.rms_um.iter().map(|v| Cell::opt(*v, 2)));
        cells.extend(r.max_um.iter().map(|v| Cell::opt(*v, 2)));
        cells.push(Cell::Pass(r.ordering_holds()));
        cells.extend(r.c3_worst_error_pct.iter().map(|v| Cell::opt(*v, 1)));
        body.push(cells);
    }
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    page.h2("Table I under each hardware effect (µm, the last period)");
    page.table(
        "ablation",
        "Exp. I: C1-C4, Exp. II: C5, C3; the first row is the paper's hardware",
        &header,
        &body,
    );
    // The chart: ‖e‖₂ per controller (a line each) against the row number, log scale.
    let series = COLUMNS
        .iter()
        .enumerate()
        .map(|(j, col)| {
            let pts = rows
                .iter()
                .enumerate()
                .filter_map(|(i, r)| r.rms_um[j].map(|v| (i as f64, v)))
                .collect();
            Series::line_markers(col_name(col), pts, PALETTE[j % 6])
        })
        .collect();
    let chart = Panel {
        title: "‖e‖₂ per controller and row (rows numbered as in the table)".into(),
        y_label: "‖e‖₂ (µm)".into(),
        series,
        x_label: Some("row #".into()),
        log_y: true,
    };
    let names = plots::figure(dir, "ablation_chart", "Ablation: ‖e‖₂ per controller and row", &[chart])?;
    written.extend(names.iter().map(|n| dir.join(n)));
    page.figure(
        &dir.join(&names[0]),
        "the ablation chart",
        "‖e‖₂ of each controller under each row (log scale)",
        &names[1],
    )?;
    let n_theta = rows.iter().map(|r| r.c3_estimates.len()).max().unwrap_or(0);
    if n_theta > 0 {
        let mut head = vec!["row".to_string()];
        head.extend((0..n_theta).map(|i| format!("θ̂{} (error %)", i + 1)));
        let head: Vec<&str> = head.iter().map(String::as_str).collect();
        let est_rows: Vec<Vec<Cell>> =
            rows.iter()
                .map(|r| {
                    let mut c = vec![Cell::Text(r.name.clone())];
                    c.extend(r.c3_estimates.iter().zip(&r.c3_errors_pct).map(|(v, e)| {
                        Cell::Num(format!("{v:.4} ({})", e.map_or("–".into(), |e| format!("{e:+.1}%"))))
                    }));
                    c
                })
                .collect();
        page.h2("C3's final estimates in Exp. I under each row");
        page.table(
            "c3-estimates",
            "Against the model's truth (order of C3's θ: B, A, m_r, m_r·b_r, m_l, m_l·b_l)",
            &head,
            &est_rows,
        );
    }
    for (i, r) in rows.iter().enumerate() {
        let Some(figures) = &r.broken_figures else { continue };
        page.h2(&format!("Exp. I under '{}': the ordering breaks", r.name));
        let names = figures.draw(dir, &format!("ablation_row{i}"))?;
        for n in names {
            let svg = n.replace(".png", ".svg");
            page.figure(&dir.join(&n), &n, &format!("Exp. I under '{}'", r.name), &svg)?;
            written.push(dir.join(n));
        }
    }
    page.h2("The profile and the scenarios");
    for (path, body) in sources {
        page.details_pre(&path.display().to_string(), body);
    }
    page.details_pre("The console's table", text);
    Ok(page.finish(
        "Ablation: the hardware effects, alone and together",
        &crate::render::html::meta_line(crate::run::mcaplog::GIT_COMMIT),
    ))
}

/// Writes ablation.txt, ablation.csv, ablation.html and (last) ablation.json into `dir`;
/// `sources` (path, text) are the files the page shows: the profile and the scenarios.
pub fn write(
    dir: &Path,
    rows: &[Row],
    text: &str,
    profile_path: &Path,
    sources: &[(&Path, &str)],
) -> Result<Vec<std::path::PathBuf>, HarnessError> {
    let mut csv = String::from("row");
    for (e, c) in COLUMNS {
        let _ = write!(csv, ",{e}_{c}_rms_um,{e}_{c}_max_um");
    }
    csv.push_str(",ordering_holds,c3_worst_error_exp1_pct,c3_worst_error_exp2_pct\n");
    for r in rows {
        let _ = write!(csv, "\"{}\"", r.name.replace('"', "\"\""));
        for i in 0..COLUMNS.len() {
            let f = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
            let _ = write!(csv, ",{},{}", f(r.rms_um[i]), f(r.max_um[i]));
        }
        let f = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
        let _ = writeln!(
            csv,
            ",{},{},{}",
            r.ordering_holds(),
            f(r.c3_worst_error_pct[0]),
            f(r.c3_worst_error_pct[1])
        );
    }
    let mut written = vec![];
    let html = page(dir, rows, text, profile_path, sources, &mut written)?;
    let files = [
        ("ablation.txt", text.to_string()),
        ("ablation.csv", csv),
        ("ablation.html", html),
    ];
    for (f, body) in files {
        write_atomic(&dir.join(f), body.as_bytes())?;
        written.push(dir.join(f));
    }
    let json = serde_json::json!({ "schema": "gantry-suite/ablation/1", "profile": profile_path.display().to_string(), "columns": COLUMNS, "rows": rows });
    let path = dir.join("ablation.json");
    write_atomic(&path, to_json(&path, &json)?.as_bytes())?;
    written.push(dir.join("ablation.json"));
    Ok(written)
}
