//! Each controller closes the loop on the plain plant of (1) (no MuJoCo) and tracks
//! trajectory (35) with bounded error; C3 and C4 learn what they should.
use rust_ctrl::ode::{PlantParams, run_closed_loop};
use rust_ctrl::reference::Sinusoids;
use rust_ctrl::*;

const TS: f64 = 2e-4;

fn run(ctrl: &mut dyn Controller, plant: PlantParams, duration: f64) -> ode::LoopResult {
    run_closed_loop(ctrl, plant, &Sinusoids::paper(), TS, duration, 10.0)
}

#[test]
fn c3_tracks_to_a_micrometre_and_learns_theta() {
    let plant = PlantParams::default();
    let mut c3 = Diarc::new("C3", DiarcParams::default()).unwrap();
    let r = run(&mut c3, plant, 20.0);
    assert!(r.rms < 1.0e-6, "C3 rms {} m", r.rms);
    assert!(r.max < 3.0e-6, "C3 max {} m", r.max);
    for (i, (est, truth)) in r.last.breakdown.theta().iter().zip(plant.theta()).enumerate() {
        assert!(((est - truth) / truth).abs() < 0.03, "θ[{i}] = {est}, truth {truth}");
    }
}

#[test]
fn c4_with_true_inverse_tracks_and_learns_e() {
    let plant = PlantParams::default();
    let mut c4 = LumpedDiarc::new("C4", LumpedParams::c4(DeadZone::EXP1)).unwrap();
    let r = run(&mut c4, plant, 20.0);
    assert!(r.rms < 1.0e-6, "C4 rms {} m", r.rms);
    let th = r.last.breakdown.theta;
    assert!((th[2] - 1.55).abs() / 1.55 < 0.03, "Ê = {}", th[2]);
}

#[test]
fn c1_c2_c5_track_with_bounded_error() {
    let plant = PlantParams::default();
    let mut c1 = LumpedDiarc::new("C1", LumpedParams::c1()).unwrap();
    let mut c2 = LumpedDiarc::new("C2", LumpedParams::c2([1.6, 1.8, 1.8, -1.4])).unwrap();
    let mut c5 = RobustAdaptive::new("C5", RobustParams::default()).unwrap();
    for (c, bound) in [
        (&mut c1 as &mut dyn Controller, 200e-6),
        (&mut c2, 100e-6),
        (&mut c5, 300e-6),
    ] {
        let r = run(c, plant, 20.0);
        assert!(r.rms.is_finite() && r.max < bound, "{} max {} m", c.name(), r.max);
    }
}

#[test]
fn reset_restores_the_initial_state() {
    let plant = PlantParams::default();
    let mut c3 = Diarc::new("C3", DiarcParams::default()).unwrap();
    let a = run(&mut c3, plant, 2.0);
    c3.reset();
    let b = run(&mut c3, plant, 2.0);
    assert_eq!(a, b);
}

/// The fast adaptation (18) on a plant with a constant disturbance (a plant without one
/// cannot show a d̂_c defect). With f_u = 1 m/s², θ̂ runs into
/// Ω's bounds (m_r·b_r at its minimum 1.4) and cannot absorb it; d̂_c takes it up (0.93) and
/// keeps ‖e‖₂ at 3.3 µm, where C3 without fast adaptation (γ = 0) reaches 18.9 µm. Beyond
/// d_cM (f_u = 3 > 2), d̂_c stays on its bound.
#[test]
fn fast_adaptation_takes_up_a_constant_disturbance_within_its_bound() {
    let run_with = |f_u: f64, gamma: f64| {
        let plant = PlantParams {
            f_u,
            ..PlantParams::default()
        };
        let mut c3 = Diarc::new(
            "C3",
            DiarcParams {
                gamma,
                ..DiarcParams::default()
            },
        )
        .unwrap();
        run(&mut c3, plant, 20.0)
    };
    let adapted = run_with(1.0, 1000.0);
    let d_c = adapted.last.breakdown.d_c;
    assert!(d_c > 0.85 && d_c < 1.0, "d̂_c = {d_c} for f_u = 1");
    assert!(adapted.rms < 4e-6, "rms {} m", adapted.rms);
    let without = run_with(1.0, 0.0);
    assert!(without.last.breakdown.d_c == 0.0);
    assert!(without.rms > 3.0 * adapted.rms, "γ = 0: rms {} m", without.rms);
    let beyond = run_with(3.0, 1000.0);
    assert_eq!(beyond.last.breakdown.d_c, 2.0, "d̂_c leaves |d̂_c| <= d_cM");
}

/// S_f is the paper's (2/π)·atan(900·ẋ), which the regression and the compensation use.
#[test]
fn s_f_is_the_papers_smooth_sign() {
    for v in [-0.01, -1e-3, 0.0, 1e-4, 5e-3, 0.2] {
        let want = std::f64::consts::FRAC_2_PI * (900.0f64 * v).atan();
        assert_eq!(s_f(v), want);
    }
    // Below about 5 mm/s it differs from sign(ẋ) by more than 10 %.
    assert!(s_f(5e-3) < 0.87 && s_f(1.1e-3) < 0.51 && s_f(-0.2) < -0.99);
}
