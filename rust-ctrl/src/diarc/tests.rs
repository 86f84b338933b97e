use super::*;
use crate::deadzone::DeadZone;
use proptest::prelude::*;

#[test]
fn paper_h_satisfies_lemma_2_for_its_bounds() {
    // H = max{1.9 − 1.4, −1.2 − (−1.8)} = 0.6 ≤ 0.7.
    let p = DiarcParams::default();
    assert!((p.lemma2_h() - 0.6).abs() < 1e-12);
    assert!(p.h >= p.lemma2_h());
}

/// What C3 reports about itself (the names, Ω, H, θ̂(0), its parameters) is what it was
/// given. The suite no longer trusts `bounds()` for its bars (Ω comes from the scenario),
/// but it still compares the two and warns, so a wrong report must be caught here.
#[test]
fn what_c3_reports_about_itself_is_what_it_was_given() {
    let mut p = DiarcParams {
        h: 0.9,
        theta0: [0.85, 0.2, 1.5, 1.7, 1.6, -1.5],
        ..DiarcParams::default()
    };
    p.theta_min[0] = 0.6;
    p.theta_max[5] = -1.1;
    let c = Diarc::new("C3", p.clone()).unwrap();
    assert_eq!(c.theta_names(), &["B", "A", "m_r", "m_r*b_r", "m_l", "m_l*b_l"]);
    assert_eq!(c.bounds(), Some((&p.theta_min[..], &p.theta_max[..])));
    assert_eq!(c.lemma2_h(), Some(0.9));
    assert_eq!(c.theta(), p.theta0);
    assert_eq!(c.params(), &p);
}

/// Lemma 2's condition at its edges: `(H + (m_r b_r)_min)/m_r,max ≥ b_r` and
/// `(−H + (m_l b_l)_max)/m_l,max ≤ b_l`, each side failing alone, and the 1e-12 tolerance.
#[test]
fn lemma_2_condition_holds_to_its_edges_and_fails_past_them() {
    let p = DiarcParams::default();
    let right = (p.h + p.theta_min[3]) / p.theta_max[2]; // 2.1/1.7 = 1.2353
    let left = (-p.h + p.theta_max[5]) / p.theta_max[4]; // −1.9/1.9 = −1
    let dz = |b_r: f64, b_l: f64| DeadZone::new(1.0, b_r, 1.0, b_l).unwrap();
    assert!(p.lemma2_holds_for(&dz(1.2, -1.0)));
    assert!(p.lemma2_holds_for(&dz(right + 0.5e-12, left)), "within the tolerance");
    assert!(
        !p.lemma2_holds_for(&dz(right + 1e-3, -1.0)),
        "the right side alone fails"
    );
    assert!(!p.lemma2_holds_for(&dz(1.2, left - 1e-3)), "the left side alone fails");
    assert!(p.lemma2_holds_for(&dz(1.2, left + 0.2)));
}

/// Drives C3 at rest on its reference (x = x_d = 0, so s = 0 and w_d = ẍ_d exactly) with
/// the commands `a[k]` as ẍ_d, and returns which regression each tick updated. Each
/// sample completed at tick k spans the inputs of ticks k−1 and k−2.
fn update_kinds(c: &mut Diarc, a: &[f64]) -> Vec<Update> {
    a.iter()
        .enumerate()
        .map(|(k, &a)| {
            let input = Input {
                t: k as f64 * c.p.ts,
                reference: crate::interface::Reference { x: 0.0, v: 0.0, a },
                measured: Default::default(),
            };
            let out = c.step(&input);
            assert_eq!(out.breakdown.w_d, a, "w_d = ẍ_d at rest on the reference");
            out.breakdown.update
        })
        .collect()
}

/// Which ticks updated the estimates (see [`update_kinds`]).
fn updates_for(c: &mut Diarc, a: &[f64]) -> Vec<bool> {
    update_kinds(c, a).into_iter().map(|u| u != Update::None).collect()
}

/// Lemma 2's monitor: a sample updates only when |w_d| ≥ H at *both* inputs it spans.
/// The filtered unsure weight starts at 1 (no data yet) and falls below `unsure_tol` =
/// 0.1 after ln(10)/(Ts/τ_f) ≈ 115 sure samples; from then on one unsure input
/// (|w_d| = 0.3 < H = 0.7) at tick 200 blocks the sample of tick 201 (its newer input
/// unsure) and of tick 202 (its older input unsure), and no other: one unsure sample
/// adds only 0.02 to the filtered weight. Commands that straddle the break points
/// change side with w_d's sign, and the sample whose inputs lie on both sides updates
/// both regressions.
#[test]
fn the_monitor_needs_both_inputs_of_a_sample_sure() {
    let mut c = Diarc::new("C3", DiarcParams::default()).unwrap();
    let mut a = vec![1.0; 260];
    a[200] = 0.3;
    let up = updates_for(&mut c, &a);
    let first = up.iter().position(|&u| u).unwrap();
    assert!(
        (110..=120).contains(&first),
        "the unsure weight decays from 1: first update at {first}"
    );
    for (k, &u) in up.iter().enumerate().skip(first) {
        assert_eq!(u, k != 201 && k != 202, "tick {k}");
    }
    // Both sides: w_d = +1 until tick 199, then −1 (v from above b̂_r to below b̂_l).
    let mut c = Diarc::new("C3", DiarcParams::default()).unwrap();
    let a: Vec<f64> = (0..210).map(|k| if k < 200 { 1.0 } else { -1.0 }).collect();
    let kinds = update_kinds(&mut c, &a);
    assert_eq!(kinds[200], Update::Right);
    assert_eq!(
        kinds[201],
        Update::Both,
        "the sample spanning inputs 199 and 200 straddles"
    );
    assert_eq!(kinds[202], Update::Left);
    #[cfg(feature = "faults")]
    {
        // The defect that checks only the newer input updates at tick 202 too.
        let mut c = Diarc::new("C3", DiarcParams::default()).unwrap().with_faults(Faults {
            monitor_newer_only: true,
            ..Faults::default()
        });
        let mut a = vec![1.0; 260];
        a[200] = 0.3;
        let up = updates_for(&mut c, &a);
        assert!(!up[201] && up[202]);
    }
}

fn bad(f: impl FnOnce(&mut DiarcParams)) -> ParamError {
    let mut p = DiarcParams::default();
    f(&mut p);
    Diarc::new("C3", p).unwrap_err()
}

#[test]
fn invalid_parameters_are_named() {
    assert!(matches!(bad(|p| p.theta_min[0] = 1.5), ParamError::BoundsOrder { field, .. } if field == "C3.B"));
    assert!(matches!(bad(|p| p.theta0[2] = 1.8), ParamError::OutsideBounds { field, .. } if field == "C3.theta0[m_r]"));
    assert!(
        matches!(bad(|p| { p.theta_min[2] = -0.1; }), ParamError::NotPositive { field, .. } if field == "C3.theta_min[m_r]")
    );
    assert!(
        matches!(bad(|p| { p.theta_min[3] = 0.0; }), ParamError::NotPositive { field, .. } if field == "C3.theta_min[m_r*b_r]")
    );
    assert!(
        matches!(bad(|p| { p.theta_max[5] = 0.1; }), ParamError::NotNegative { field, .. } if field == "C3.theta_max[m_l*b_l]")
    );
    assert!(matches!(
        bad(|p| p.gamma0[3] = 0.0),
        ParamError::NotPositiveDefinite { .. }
    ));
    assert!(matches!(bad(|p| p.ls.alpha = -0.1), ParamError::Negative { field, .. } if field == "C3.ls.alpha"));
    assert!(matches!(bad(|p| p.h = 0.0), ParamError::NotPositive { field, .. } if field == "C3.h"));
    assert!(matches!(bad(|p| p.ts = 0.0), ParamError::NotPositive { field, .. } if field == "C3.ts"));
    assert!(matches!(bad(|p| p.lambda = f64::INFINITY), ParamError::NonFinite { field, .. } if field == "C3.lambda"));
    assert!(matches!(
        bad(|p| p.theta_max[1] = f64::NAN),
        ParamError::NonFinite { .. }
    ));
}

#[test]
fn params_load_from_toml_with_paper_defaults() {
    let p: DiarcParams = toml::from_str("k_s = 150.0\n[ls]\ntau_f = 0.02\n").unwrap();
    assert_eq!(p.k_s, 150.0);
    assert_eq!(p.lambda, 200.0);
    assert_eq!(p.ls.tau_f, 0.02);
    assert!(toml::from_str::<DiarcParams>("k_z = 1.0").is_err());
}

proptest! {
    /// Lemma 2: |w_d| ≥ H puts v outside the true dead band for every θ̂ in Ω, for the
    /// experiments' true dead-zones (37) and (39).
    #[test]
    fn lemma_2_holds_over_omega(
        est in proptest::array::uniform4(0.0f64..=1.0),
        w_mag in 0.7f64..20.0, right in any::<bool>(), exp2 in any::<bool>(),
    ) {
        let p = DiarcParams::default();
        let mut e = [0.0; 4];
        for i in 0..4 {
            e[i] = p.theta_min[i + 2] + est[i] * (p.theta_max[i + 2] - p.theta_min[i + 2]);
        }
        let t = if exp2 { DeadZone::EXP2 } else { DeadZone::EXP1 }.scaled(1.55);
        prop_assert!(p.lemma2_holds_for(&t));
        let w_d = if right { w_mag } else { -w_mag };
        let v = inverse_products(e[0], e[1], e[2], e[3], w_d, 0.0);
        // The left case of (37) is tight: (−0.7 − 1.2)/1.9 = −1 = b_l exactly.
        prop_assert!(v >= t.b_r - 1e-12 || v <= t.b_l + 1e-12, "v = {} inside ({}, {})", v, t.b_l, t.b_r);
    }
}

#[test]
fn lemma_2_needs_the_true_break_points_inside_its_margin() {
    // The proof of Lemma 2 divides by m̂ where b = (m b)/m has the true slope; for a true
    // dead-zone with a slope much smaller than m̂ it fails, and the check says so.
    let p = DiarcParams::default();
    let wide = DeadZone::from_products([1.2, 1.9, 1.2, -1.8]);
    assert!(!p.lemma2_holds_for(&wide));
    let v = inverse_products(1.7, 1.4, 1.9, -1.2, 0.7, 0.0);
    assert!(v < wide.b_r);
}
