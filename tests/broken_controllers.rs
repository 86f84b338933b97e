//! The suite catches broken controllers: C3 with one deliberate defect each (rust-ctrl's
//! `faults` feature) fails the default spec (specs/paper.toml) or the mechanisms spec
//! (specs/mechanisms.toml), and the failure names the bar. The specs are used as shipped;
//! nothing here loosens or edits them.
use harness::check::{self, BarResult, Spec};
use harness::experiment::Context;
use harness::runner::RunOptions;
use rust_ctrl::{Diarc, DiarcParams, Faults, Registry};

mod support;

/// The bars C3 with `faults` fails in the spec at `spec` (the default one, or
/// specs/mechanisms.toml), each checked to be named in the summary.
fn failed_bars_in(spec: &std::path::Path, faults: Faults) -> Vec<BarResult> {
    // The registry's C3 swapped for a broken copy: the spec and its scenarios as shipped.
    let mut registry = Registry::builtin();
    registry.replace("c3", "C3", move |a| {
        let p = a.overlay(DiarcParams {
            ts: a.ts,
            ..DiarcParams::default()
        })?;
        Ok(Diarc::new(a.name, p)?.with_faults(faults))
    });
    let ctx = Context::new(registry, support::defaults().model);
    let spec = Spec::load(spec, &ctx).unwrap();
    // A broken controller may also make the run diverge: that is a failure too, and the
    // error must say so; here every fault below still runs to the end.
    let results = check::evaluate(&spec, &RunOptions::default())
        .expect("the spec runs")
        .bars;
    let text = check::summary_text(&spec, &results);
    let failed: Vec<BarResult> = results.into_iter().filter(|r| !r.pass).collect();
    assert!(!failed.is_empty(), "{faults:?} passed the spec:\n{text}");
    for f in &failed {
        assert!(
            text.contains(&format!("{}: measured", f.label())),
            "the summary names each failed bar:\n{text}"
        );
    }
    failed
}

fn names(f: &[BarResult]) -> Vec<String> {
    f.iter().map(|r| r.name.clone()).collect()
}

fn assert_fails(faults: Faults, bar_fragment: &str) {
    assert_fails_in(&support::defaults().spec, faults, bar_fragment);
}

fn assert_fails_in(spec: &std::path::Path, faults: Faults, bar_fragment: &str) {
    let f = failed_bars_in(spec, faults);
    for r in &f {
        eprintln!(
            "{faults:?}: FAIL {}: measured {:.4}, bar {}",
            r.label(),
            r.measured,
            r.bar_text()
        );
    }
    assert!(
        names(&f).iter().any(|n| n.contains(bar_fragment)),
        "{faults:?}: expected a failing bar containing '{bar_fragment}', failed: {:?}",
        names(&f)
    );
}

#[test]
fn sign_error_in_the_dead_zone_inverse_fails_tracking() {
    assert_fails(
        Faults {
            inverse_sign: true,
            ..Default::default()
        },
        "C3 ‖e‖₂ ≤ 1 µm",
    );
}

#[test]
fn disabled_projection_lets_estimates_leave_omega() {
    assert_fails(
        Faults {
            no_projection: true,
            ..Default::default()
        },
        "stay inside Ω",
    );
}

#[test]
fn swapped_kappas_fail_tracking() {
    assert_fails(
        Faults {
            kappa_swapped: true,
            ..Default::default()
        },
        "C3 ‖e‖₂ ≤ 1 µm",
    );
}

#[test]
fn frozen_adaptation_fails_convergence() {
    assert_fails(
        Faults {
            frozen: true,
            ..Default::default()
        },
        "estimate within 3 %",
    );
}

#[test]
fn ignored_condition_monitor_fails_convergence() {
    assert_fails(
        Faults {
            monitor_ignored: true,
            ..Default::default()
        },
        "estimate within 3 %",
    );
}

#[test]
fn wrong_regressor_sign_fails_convergence() {
    assert_fails(
        Faults {
            regressor_sign: true,
            ..Default::default()
        },
        "estimate within 3 %",
    );
}

/// The worst gap issue 18 found: a controller with its projection off that reports no Ω
/// passed, because the bar took Ω from the controller. Ω now comes from the scenario.
#[test]
fn a_controller_hiding_its_bounds_is_held_to_the_scenarios_omega() {
    assert_fails(
        Faults {
            no_projection: true,
            reports_no_bounds: true,
            ..Default::default()
        },
        "stay inside Ω",
    );
}

/// k_s halved passed all 26 bars of the old spec (‖e‖∞ 2.39 µm against a bar of 3): C3 is
/// now also compared with C4 in ‖e‖∞, where it goes from 1.00 to 1.34.
#[test]
fn a_weaker_robust_feedback_fails_the_max_norm_ratio() {
    assert_fails(
        Faults {
            weak_feedback: true,
            ..Default::default()
        },
        "within 20 % of each other in ‖e‖∞",
    );
}

/// S_f = sign(ẋ) in place of (2/π)·atan(900·ẋ) passed the default spec, MuJoCo's friction
/// being sign-like. On a plant whose friction has the assumed shape
/// (scenarios/mech_friction_atan.toml) C3's A ends 1.37 % off instead of 0.10 %.
#[test]
fn a_sign_shaped_friction_model_fails_on_a_plant_with_the_assumed_shape() {
    let spec = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/mechanisms.toml");
    assert_fails_in(
        &spec,
        Faults {
            sign_friction: true,
            ..Default::default()
        },
        "C3's A within 0.5 %",
    );
}
