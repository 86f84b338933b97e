//! What the specs alone cannot see: four defects of C3 of the kind a single-token
//! mutant is not (rust-ctrl's `faults` feature: the regression's velocity at t_k, the
//! friction column at t_k, the newer input counted twice, (18) integrated before the law
//! uses d̂_c) each pass every bar of the default spec (specs/paper.toml) and of the mechanisms spec, as
//! shipped: each moves C3's figures by less than every bar's margin. The differential test
//! (`rust-ctrl/tests/differential.rs`, with `--features faults`) parts each from the literal
//! C3 at its first tick. The figures are printed beside the clean C3's. (A fifth, the filter
//! advanced twice per sample, is caught by the specs: Exp. II's estimate bar, 3.22 % against
//! 3 %; the differential test parts it too.)
use harness::judge::check::{self, BarResult, Spec};
use harness::run::runner::RunOptions;
use rust_ctrl::Faults;

use crate::support;

/// Every bar of `spec` with C3 carrying `faults`.
fn bars(spec: &std::path::Path, faults: Faults) -> Vec<BarResult> {
    let ctx = support::context_with_faulty_c3(faults);
    let spec = Spec::load(spec, &ctx).unwrap();
    check::evaluate(&spec, &RunOptions::default())
        .expect("the spec runs")
        .bars
}

/// The distance of `b`'s figure to its nearer bound.
fn margin(b: &BarResult) -> f64 {
    let lo = b.min.map_or(f64::INFINITY, |m| b.measured - m);
    let hi = b.max.map_or(f64::INFINITY, |m| m - b.measured);
    lo.min(hi)
}

#[test]
fn four_subtle_defects_pass_every_spec_bar() {
    let specs = [
        support::defaults().spec,
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/mechanisms.toml"),
    ];
    let defects: [(&str, Faults); 4] = [
        (
            "velocity at t_k",
            Faults {
                velocity_at_t_k: true,
                ..Faults::default()
            },
        ),
        (
            "friction column at t_k",
            Faults {
                friction_column_at_t_k: true,
                ..Faults::default()
            },
        ),
        (
            "newer input twice",
            Faults {
                newer_input_twice: true,
                ..Faults::default()
            },
        ),
        (
            "(18) before the law",
            Faults {
                adapt_before_law: true,
                ..Faults::default()
            },
        ),
    ];
    for spec in &specs {
        let clean = bars(spec, Faults::default());
        for (label, faults) in defects {
            let broken = bars(spec, faults);
            let mut worst: Option<(f64, String)> = None;
            for (c, b) in clean.iter().zip(&broken) {
                assert_eq!(c.name, b.name);
                assert!(
                    b.pass,
                    "{label}: the bar '{}' of {} fails (measured {}, clean {}): the specs catch this defect",
                    b.name,
                    spec.display(),
                    b.measured,
                    c.measured
                );
                if b.controller == "C3" && c.measured.is_finite() && b.measured.is_finite() {
                    let change = (b.measured - c.measured).abs();
                    // How much of the bar's margin (for the clean C3) the defect uses up.
                    let used = change / margin(c).max(f64::MIN_POSITIVE);
                    if worst.as_ref().is_none_or(|(u, _)| used > *u) {
                        worst = Some((
                            used,
                            format!(
                                "'{}': {:.4} -> {:.4} (margin {:.4})",
                                b.label(),
                                c.measured,
                                b.measured,
                                margin(c)
                            ),
                        ));
                    }
                }
            }
            let (used, what) = worst.unwrap_or((0.0, "no C3 bar".into()));
            println!(
                "{}: {label}: every bar passes; the C3 bar it moves most, by {:.0} % of its margin: {what}",
                spec.file_name().unwrap().to_string_lossy(),
                100.0 * used
            );
        }
    }
}
