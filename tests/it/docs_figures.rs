//! Figures from commands, not from memory: what the docs quote of the cheap commands is
//! re-made from their outputs and must agree with the pages. The tests that run those
//! commands anyway call in here (`compare` in `cli_outputs`, `init` then `check` on
//! `models/stage_1axis.xml` in `own_stage`), so nothing runs twice:
//! - README.md's table between `<!-- ANCHOR: compare -->` and `<!-- ANCHOR_END: compare -->`
//!   (the book's introduction includes it) is `compare`'s summary.json, every cell;
//!   `GANTRY_BLESS=1` rewrites it;
//! - the own-stage guide's line on `models/stage_1axis.xml` quotes `check`'s figures.
//!
//! A figure edited by hand fails; [`a_figure_edited_by_hand_is_found`] shows the check can.
//! Figures that depend on the machine (wall times, ratios of them) are not quoted in the
//! guides but in the design notes, with their machine and date.
use serde_json::Value;

use crate::docs::{disagreement, generated_part_is};
use crate::support;

/// The README block of `compare`'s figures.
const BEGIN: &str = "<!-- ANCHOR: compare -->";
const END: &str = "<!-- ANCHOR_END: compare -->";

/// The run of `experiment`'s `controller` in a summary.json.
fn run<'a>(summary: &'a Value, experiment: &str, controller: &str) -> &'a Value {
    summary["runs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["experiment"] == experiment && r["controller"] == controller)
        .unwrap_or_else(|| panic!("no run {experiment} {controller}"))
}

/// README's table of Table I, from `compare`'s summary.json: each cell ours (the paper's).
pub(crate) fn compare_table(summary: &Value) -> String {
    let cols = [
        ("exp1", "C1"),
        ("exp1", "C2"),
        ("exp1", "C3"),
        ("exp1", "C4"),
        ("exp2", "C5"),
        ("exp2", "C3"),
    ];
    let mut out =
        String::from("| | C1 | C2 | C3 | C4 | C5 (Exp. II) | C3 (Exp. II) |\n|---|---|---|---|---|---|---|\n");
    for (label, ours, paper) in [("‖e‖₂", "rms_um", "rms_um"), ("‖e‖∞", "max_um", "max_um")] {
        out.push_str(&format!("| {label} |"));
        for (e, c) in cols {
            let r = run(summary, e, c);
            let v = r[ours].as_f64().unwrap();
            let p = r["paper"][paper].as_f64().unwrap();
            out.push_str(&format!(" {v:.2} ({p:.2}) |"));
        }
        out.push('\n');
    }
    out
}

/// `compare`'s summary.json against README's table.
pub(crate) fn readme_agrees_with_compare(summary: &Value) {
    generated_part_is(&support::repo("README.md"), BEGIN, END, &compare_table(summary));
}

/// The own-stage guide's line on `models/stage_1axis.xml`, from its `check`'s summary.json.
pub(crate) fn own_stage_line(summary: &Value) -> String {
    let runs = summary["runs"].as_array().unwrap();
    let rms = |c: &str| support::record(runs, c)["rms_um"].as_f64().unwrap();
    let worst = support::record(runs, "C3")["metrics"]["estimate_error_max_pct"]
        .as_f64()
        .unwrap();
    format!(
        "C3 {:.3} µm, C2 {:.3} µm, C1 {:.1} µm, C3's worst estimate {worst:.2} % off",
        rms("C3"),
        rms("C2"),
        rms("C1")
    )
}

/// The guide quotes [`own_stage_line`].
pub(crate) fn own_stage_guide_agrees(summary: &Value) {
    let page = support::repo("docs/src/guides/own-stage.md");
    let text = std::fs::read_to_string(&page).unwrap();
    let line = own_stage_line(summary);
    let flat = text.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        flat.contains(&line),
        "{} does not quote what `init models/stage_1axis.xml` then `check` give: {line}",
        page.display()
    );
}

/// The check itself: README's own table, one figure changed, is found and named.
#[test]
fn a_figure_edited_by_hand_is_found() {
    let readme = std::fs::read_to_string(support::repo("README.md")).unwrap();
    let a = readme.find(BEGIN).unwrap() + BEGIN.len();
    let b = readme.find(END).unwrap();
    let table = readme[a..b].trim().to_string();
    assert_eq!(disagreement(&readme, BEGIN, END, &table), None);
    // The first figure of the ‖e‖₂ row, one hundredth off.
    let row = table.lines().nth(2).unwrap();
    let first: f64 = row
        .split('|')
        .nth(2)
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let edited = readme.replacen(&format!("| {first:.2} ("), &format!("| {:.2} (", first + 0.01), 1);
    let found = disagreement(&edited, BEGIN, END, &table).expect("the edit is found");
    assert!(found.contains(&format!("{:.2}", first + 0.01)), "{found}");
}
