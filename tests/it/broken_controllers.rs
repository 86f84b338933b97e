//! The suite catches broken controllers: C3 with one deliberate defect each (rust-ctrl's
//! `faults` feature) fails the default spec (specs/paper.toml) or the mechanisms spec
//! (specs/mechanisms.toml), and the failure names the bar. The specs are used as shipped;
//! nothing here loosens or edits them.
use harness::judge::check::{self, BarResult, Spec};
use harness::run::runner::RunOptions;
use rust_ctrl::{DiarcParams, Faults};

use crate::support;

/// The bars C3 with `faults` fails in the spec at `spec` (the default one, or
/// specs/mechanisms.toml), each checked to be named in the summary.
fn failed_bars_in(spec: &std::path::Path, faults: Faults) -> Vec<BarResult> {
    // The registry's C3 swapped for a broken copy: the spec and its scenarios as shipped.
    let ctx = support::context_with_faulty_c3(faults);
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

/// specs/mechanisms.toml, as shipped.
fn mechanisms_spec() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/mechanisms.toml")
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

/// A controller with its projection off that reports no Ω would pass a bar that took Ω from
/// the controller; Ω comes from the scenario, so it fails.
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
    assert_fails_in(
        &mechanisms_spec(),
        Faults {
            sign_friction: true,
            ..Default::default()
        },
        "C3's A within 0.5 %",
    );
}

/// Covariance limiting off (ρ_M = ∞) was bit-identical to the unbroken C3 in every 20-24 s
/// scenario: Γ never came near ρ_M. Holding against a constant load for 60 s between moves
/// (scenarios/mech_hold_load.toml) keeps the estimator updating with data that excite one
/// direction, so forgetting winds Γ up; the next move's ‖e‖₂ goes from 0.64 to 5.8 µm.
#[test]
fn covariance_limiting_off_fails_when_a_held_load_winds_the_covariance_up() {
    assert_fails_in(
        &mechanisms_spec(),
        Faults {
            no_covariance_limit: true,
            ..Default::default()
        },
        "Held load: C3 ‖e‖₂",
    );
}

/// The linear error dynamics that (12)-(18) leave after a step Δ in f_u, with the estimates
/// converged and the inverse exact: `ṡ = −k_s·s + Δ − d̂_c`, `d̂_c' = γ·s`, `x̃' = s − λ·x̃`,
/// from rest, over `t_end`. Returns the peak |x̃| and the RMS of x̃ (m).
fn step_response(lambda: f64, k_s: f64, gamma: f64, delta: f64, t_end: f64) -> (f64, f64) {
    // Semi-implicit Euler at 1 µs: 200× below the fastest time constant (1/λ = 5 ms).
    let dt = 1e-6;
    let n = (t_end / dt).round() as usize;
    let (mut s, mut dc, mut e, mut peak, mut sq) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for _ in 0..n {
        s += (-k_s * s + delta - dc) * dt;
        dc += gamma * s * dt;
        e += (s - lambda * e) * dt;
        peak = peak.max(e.abs());
        sq += e * e;
    }
    (peak, (sq / n as f64).sqrt())
}

/// The step-force bars of specs/mechanisms.toml are derived from Section IV's gains, not
/// fitted: each is 1.15× what the linear error dynamics predict (the ‖e‖₂ with Exp. I's own
/// tracking error over those 2 s, 0.284 µm measured without the step, added in quadrature).
/// A weaker feedback (k_s halved) predicts a peak past the bar, and the broken C3 fails it.
#[test]
fn the_disturbance_bars_follow_from_the_gains() {
    let p = DiarcParams::default();
    let (delta, window, own_rms_um) = (0.5, 2.0, 0.284);
    let (peak, rms) = step_response(p.lambda, p.k_s, p.gamma, delta, window);
    let (peak_um, rms_um) = (peak * 1e6, (rms * 1e6).hypot(own_rms_um));
    eprintln!("predicted: peak {peak_um:.3} µm, ‖e‖₂ {rms_um:.3} µm");
    assert!(delta < p.d_cm, "d̂_c can take up the step");
    let spec = harness::judge::check::SpecFile::load(&mechanisms_spec()).unwrap();
    let bar = |metric: &str| {
        spec.bars
            .iter()
            .find(|b| b.scenario == "mech_disturbance_step" && b.metric.as_str() == metric)
            .and_then(|b| b.max)
            .unwrap_or_else(|| panic!("a {metric} bar on mech_disturbance_step"))
    };
    assert!(
        (bar("max_um") - 1.15 * peak_um).abs() < 0.01,
        "{} vs 1.15 × {peak_um}",
        bar("max_um")
    );
    assert!(
        (bar("rms_um") - 1.15 * rms_um).abs() < 0.01,
        "{} vs 1.15 × {rms_um}",
        bar("rms_um")
    );
    let (weak_peak, _) = step_response(p.lambda, p.k_s / 2.0, p.gamma, delta, window);
    assert!(
        weak_peak * 1e6 > bar("max_um") * 1.3,
        "k_s halved predicts {} µm",
        weak_peak * 1e6
    );
    assert_fails_in(
        &mechanisms_spec(),
        Faults {
            weak_feedback: true,
            ..Default::default()
        },
        "Step force: C3 ‖e‖∞",
    );
}

/// A monitor that checks only the newer of the two inputs a sample spans was
/// indistinguishable from C3 wherever the filtered unsure weight (unsure_tol = 0.1) also
/// gates the update: that gate holds back most samples next to an unsure input. With the
/// monitor as the paper writes it (scenarios/mech_monitor_literal.toml, unsure_tol = 1), the
/// samples after each crossing of the band get in: C3's worst estimate error goes from 3.05
/// to 8.50 %.
#[test]
fn a_monitor_checking_only_the_newer_input_fails_when_it_gates_alone() {
    assert_fails_in(
        &mechanisms_spec(),
        Faults {
            monitor_newer_only: true,
            ..Default::default()
        },
        "Literal monitor: every C3 estimate within 5 %",
    );
}
