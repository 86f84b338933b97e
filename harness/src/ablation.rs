//! The ablation: Table I (Exp. I: C1-C4, Exp. II: C5, C3) on the ideal plant, with each
//! hardware effect of a profile alone, with any extra effects the profile lists (stress
//! cases outside the profile), and with the whole profile at once. One set of plant
//! settings for every controller: nothing is tuned per controller.
//!
//! A profile file (`scenarios/hardware_like.toml`) holds `[effects]` (the profile) and
//! optional `[[extra]]` rows `{ name, effects }`. Every row runs `scenarios/exp1.toml` and
//! `scenarios/exp2.toml` with its effects; the table gives ‖e‖₂/‖e‖∞ per controller, whether
//! the paper's ordering holds (C3 ≈ C4 within 20 %, C3 < C2 < C1, C3 < C5), C3's worst
//! estimate error against the ground truth, and for the profile the ratio of each entry to
//! the paper's hardware figure.
use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::HarnessError;
use crate::effects::Effects;
use crate::report::{estimate_errors, find, worst_estimate_error, write_atomic};
use crate::runner::{self, RunOutcome, paper_table};
use crate::scenario::{Scenario, from_toml};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Extra {
    pub name: String,
    pub effects: Effects,
}

/// A profile file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    #[serde(default)]
    pub title: String,
    pub effects: Effects,
    #[serde(default)]
    pub extra: Vec<Extra>,
}

impl Profile {
    pub fn load(path: &Path) -> Result<Self, HarnessError> {
        let text = std::fs::read_to_string(path).map_err(|err| HarnessError::Io {
            path: path.to_path_buf(),
            err,
        })?;
        let p: Profile = from_toml(&text, path)?;
        let in_file = |e: HarnessError, prefix: &str| match e {
            HarnessError::BadSetting { key, value, reason } => HarnessError::Scenario {
                path: path.to_path_buf(),
                key: format!("{prefix}{key}"),
                msg: format!("{value}: {reason}"),
            },
            other => other,
        };
        p.effects.validate().map_err(|e| in_file(e, ""))?;
        for (i, x) in p.extra.iter().enumerate() {
            x.effects.validate().map_err(|e| in_file(e, &format!("extra[{i}].")))?;
        }
        Ok(p)
    }

    /// The rows: ideal, each effect of the profile alone, the extras, the whole profile.
    pub fn rows(&self) -> Vec<(String, Effects)> {
        let e = &self.effects;
        let none = Effects::default();
        let mut rows = vec![("ideal".to_string(), none.clone())];
        if e.cogging.is_some() || e.ripple.is_some() {
            rows.push((
                "cogging + ripple".into(),
                Effects {
                    cogging: e.cogging.clone(),
                    ripple: e.ripple,
                    ..none.clone()
                },
            ));
        }
        if e.delay > 0 {
            rows.push((
                format!("delay {} period(s)", e.delay),
                Effects {
                    delay: e.delay,
                    ..none.clone()
                },
            ));
        }
        if e.noise_std > 0.0 {
            rows.push((
                format!("noise {:.2} µm", e.noise_std * 1e6),
                Effects {
                    noise_std: e.noise_std,
                    ..none.clone()
                },
            ));
        }
        if e.velocity_window.is_some() || e.velocity_cutoff_hz.is_some() {
            rows.push((
                "velocity estimate".into(),
                Effects {
                    velocity_window: e.velocity_window,
                    velocity_cutoff_hz: e.velocity_cutoff_hz,
                    ..none.clone()
                },
            ));
        }
        if e.f_u.is_some() {
            rows.push((
                "f_u(t)".into(),
                Effects {
                    f_u: e.f_u,
                    ..none.clone()
                },
            ));
        }
        if e.resonance.is_some() {
            rows.push((
                "resonance".into(),
                Effects {
                    resonance: e.resonance,
                    ..none.clone()
                },
            ));
        }
        for x in &self.extra {
            rows.push((format!("{} (extra)", x.name), x.effects.clone()));
        }
        rows.push((
            if self.title.is_empty() {
                "profile (all)".into()
            } else {
                format!("{} (all)", self.title)
            },
            e.clone(),
        ));
        rows
    }
}

/// Table I's columns: (experiment, controller).
pub const COLUMNS: [(&str, &str); 6] = [
    ("exp1", "C1"),
    ("exp1", "C2"),
    ("exp1", "C3"),
    ("exp1", "C4"),
    ("exp2", "C5"),
    ("exp2", "C3"),
];

/// One row of the ablation.
#[derive(Debug, Serialize)]
pub struct Row {
    pub name: String,
    pub effects: Effects,
    /// ‖e‖₂, ‖e‖∞ (µm) per column of [`COLUMNS`] (`None`: the run diverged or is missing).
    pub rms_um: Vec<Option<f64>>,
    pub max_um: Vec<Option<f64>>,
    /// C3's final estimates in Exp. I and their errors against the truth (%).
    pub c3_estimates: Vec<f64>,
    pub c3_errors_pct: Vec<Option<f64>>,
    /// C3's worst estimate error (%), Exp. I and Exp. II.
    pub c3_worst_error_pct: [Option<f64>; 2],
    /// The paper's ordering: C3 ≈ C4 (within 20 %), C3 < C2 < C1 (Exp. I), C3 < C5 (Exp. II).
    pub ordering: Vec<(String, bool)>,
    /// Exp. I's runs of a row whose ordering breaks, kept for its figures.
    #[serde(skip)]
    pub broken_runs: Vec<RunOutcome>,
}

impl Row {
    fn of(name: String, effects: Effects, outs: &[RunOutcome]) -> Self {
        let cells: Vec<Option<&RunOutcome>> = COLUMNS.iter().map(|(e, c)| find(outs, e, c)).collect();
        let rms: Vec<Option<f64>> = cells.iter().map(|o| o.map(|o| o.result.truth.rms * 1e6)).collect();
        let max = cells.iter().map(|o| o.map(|o| o.result.truth.max * 1e6)).collect();
        let c3 = cells[2];
        let lt = |a: Option<f64>, b: Option<f64>| matches!((a, b), (Some(a), Some(b)) if a < b);
        let ordering = vec![
            (
                "C3 ≈ C4 (±20 %)".to_string(),
                matches!((rms[2], rms[3]), (Some(a), Some(b)) if (a / b - 1.0).abs() <= 0.2),
            ),
            ("C3 < C2".to_string(), lt(rms[2], rms[1])),
            ("C2 < C1".to_string(), lt(rms[1], rms[0])),
            ("C3 < C5 (Exp. II)".to_string(), lt(rms[5], rms[4])),
        ];
        Self {
            name,
            effects,
            rms_um: rms,
            max_um: max,
            c3_estimates: c3.map(|o| o.final_estimates()).unwrap_or_default(),
            c3_errors_pct: c3.map(estimate_errors).unwrap_or_default(),
            c3_worst_error_pct: [
                c3.and_then(worst_estimate_error),
                cells[5].and_then(worst_estimate_error),
            ],
            ordering,
            broken_runs: vec![],
        }
    }

    pub fn ordering_holds(&self) -> bool {
        self.ordering.iter().all(|(_, ok)| *ok)
    }
}

/// Runs every row (all runs in parallel); `exp1`, `exp2` are the paper's two scenarios.
/// A run that diverges leaves its cells empty (and is reported on stderr); other errors stop.
pub fn run(exp1: &Scenario, exp2: &Scenario, profile: &Profile) -> Result<Vec<Row>, HarnessError> {
    let rows = profile.rows();
    let mut list = vec![];
    for (_, e) in &rows {
        for base in [exp1, exp2] {
            let mut s = base.clone();
            s.file.effects = e.clone();
            list.push(s);
        }
    }
    // One scenario pair per row; the runner keeps their order.
    let mut out = vec![];
    let results: Vec<Result<Vec<RunOutcome>, HarnessError>> = {
        use rayon::prelude::*;
        list.par_chunks(2)
            .map(|pair| runner::run_all(pair, None, &|_| {}))
            .collect()
    };
    for ((name, e), r) in rows.into_iter().zip(results) {
        let outs = match r {
            Ok(o) => o,
            Err(err @ HarnessError::Diverged { .. }) => {
                eprintln!("warning: ablation row '{name}': {err}");
                vec![]
            }
            Err(err) => return Err(err),
        };
        let mut row = Row::of(name, e, &outs);
        if !row.ordering_holds() {
            row.broken_runs = outs.into_iter().filter(|o| o.scenario == "exp1").collect();
        }
        out.push(row);
    }
    Ok(out)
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
    let paper = |f: &dyn Fn(crate::runner::PaperFigures) -> f64| {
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
            (
                "‖e‖₂",
                &all.rms_um,
                (|p: crate::runner::PaperFigures| p.rms_um) as fn(_) -> f64,
            ),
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

/// Writes ablation.txt, ablation.csv, ablation.html and (last) ablation.json into `dir`.
pub fn write(
    dir: &Path,
    rows: &[Row],
    text: &str,
    profile_path: &Path,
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
    // Figures of every row whose ordering breaks: the finding, with its evidence.
    let mut written = vec![];
    let mut figs = String::new();
    for (i, r) in rows.iter().enumerate().filter(|(_, r)| !r.broken_runs.is_empty()) {
        let refs: Vec<&RunOutcome> = r.broken_runs.iter().collect();
        let names = crate::report::run_figures(
            dir,
            &format!("ablation_row{i}"),
            &format!("Exp. I under '{}'", r.name),
            &refs,
        )?;
        let _ = write!(
            figs,
            "<h2>Exp. I under '{}': the ordering breaks</h2>",
            r.name.replace('<', "&lt;")
        );
        for n in names {
            let _ = write!(figs, "<p><img src=\"{n}\" style=\"max-width:100%\"></p>");
            written.push(dir.join(n));
        }
    }
    let html = format!(
        "<!doctype html><meta charset=\"utf-8\"><title>gantry-suite ablation</title><h1>Ablation: the hardware effects, alone and together</h1><p>Profile: {}</p><pre>{}</pre>{figs}",
        profile_path.display(),
        text.replace('&', "&amp;").replace('<', "&lt;")
    );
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
    write_atomic(
        &dir.join("ablation.json"),
        serde_json::to_string_pretty(&json).unwrap_or_default().as_bytes(),
    )?;
    written.push(dir.join("ablation.json"));
    Ok(written)
}
