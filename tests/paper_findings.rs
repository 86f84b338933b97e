//! End to end: the paper's comparative experiments I and II in MuJoCo reproduce its
//! conclusions (the ideal profile: no f_u beyond MuJoCo's own friction), with 1 and with 4
//! physics substeps per control period. Bars from the comparative-experiments issue; they
//! are never loosened here.
use harness::model::Substeps;
use harness::runner::{self, RunOutcome};
use harness::scenario::Scenario;

fn scenarios() -> Vec<Scenario> {
    let dir = harness::cli::default_scenarios_dir();
    vec![
        Scenario::load(&dir.join("exp1.toml")).unwrap(),
        Scenario::load(&dir.join("exp2.toml")).unwrap(),
    ]
}

fn rms(outs: &[RunOutcome], exp: &str, c: &str) -> f64 {
    outs.iter()
        .find(|o| o.scenario == exp && o.controller == c)
        .unwrap()
        .result
        .truth
        .rms
        * 1e6
}

fn check(substeps: usize) {
    let list = scenarios();
    let outs = runner::run_all(&list, Some(Substeps::Count(substeps)), &|_| {}).unwrap();
    assert_eq!(outs.len(), 6);
    let tag = format!("{substeps} substep(s)");
    let (c1, c2, c3, c4) = (
        rms(&outs, "exp1", "C1"),
        rms(&outs, "exp1", "C2"),
        rms(&outs, "exp1", "C3"),
        rms(&outs, "exp1", "C4"),
    );
    let (c5, c3b) = (rms(&outs, "exp2", "C5"), rms(&outs, "exp2", "C3"));
    assert!(
        (c3 / c4 - 1.0).abs() <= 0.2,
        "{tag}: C3 {c3} vs C4 {c4} µm not within 20 %"
    );
    assert!(c2 >= 1.8 * c3, "{tag}: C2 {c2} < 1.8 × C3 {c3} µm");
    assert!(c1 >= 5.0 * c3, "{tag}: C1 {c1} < 5 × C3 {c3} µm");
    assert!(c5 >= 5.0 * c3b, "{tag}: C5 {c5} < 5 × C3 {c3b} µm (Exp. II)");
    for o in outs.iter().filter(|o| o.controller == "C3") {
        let (r, m) = (o.result.truth.rms * 1e6, o.result.truth.max * 1e6);
        assert!(r <= 1.0, "{tag} {}: C3 ‖e‖₂ = {r} µm > 1.0", o.scenario);
        assert!(m <= 3.0, "{tag} {}: C3 ‖e‖∞ = {m} µm > 3.0", o.scenario);
        let est = o.final_estimates();
        for (i, (e, t)) in est.iter().zip(&o.truth).enumerate() {
            let t = t.unwrap();
            assert!(
                ((e - t) / t).abs() <= 0.03,
                "{tag} {}: C3 {} = {e}, truth {t} (> 3 %)",
                o.scenario,
                o.theta_names[i]
            );
        }
    }
}

#[test]
fn paper_ordering_accuracy_and_convergence_with_one_substep() {
    check(1);
}

#[test]
fn paper_ordering_accuracy_and_convergence_with_four_substeps() {
    check(4);
}

/// The ground truth the estimates are checked against is the compiled model's, not typed in.
#[test]
fn truth_of_exp2_is_eq_39() {
    let list = scenarios();
    let g = list[1].gantry(None).unwrap();
    let th = g.truth_y.theta(&list[1].file.dead_zone);
    let want = [0.8, 0.23, 1.395, 1.674, 1.395, -1.395];
    for i in 0..6 {
        approx::assert_relative_eq!(th[i], want[i], max_relative = 1e-12);
    }
}
