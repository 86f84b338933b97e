//! End to end: the paper's comparative experiments I and II in MuJoCo reproduce its
//! conclusions (the ideal profile: no f_u beyond MuJoCo's own friction), with 1 and with 4
//! physics substeps per control period. The bars are the default spec's (`specs/paper.toml`,
//! their one statement); this test runs the spec and requires every bar to pass.
use harness::judge::check::{self, Spec};
use harness::run::runner::RunOptions;

use crate::support;

#[test]
fn every_bar_of_the_papers_findings_passes_with_one_and_four_substeps() {
    let spec = Spec::load(&support::defaults().spec, &support::context()).unwrap();
    let substeps: Vec<Option<usize>> = spec.runs.iter().map(|r| r.substeps).collect();
    assert!(
        substeps.contains(&Some(1)) && substeps.contains(&Some(4)),
        "{substeps:?}"
    );
    let results = check::evaluate(&spec, &RunOptions::default()).unwrap().bars;
    let text = check::summary_text(&spec, &results);
    println!("{text}");
    assert!(results.len() >= 20, "{text}");
    assert!(results.iter().all(|r| r.pass), "{text}");
}

/// The ground truth the estimates are checked against is the compiled model's, not typed in.
#[test]
fn truth_of_exp2_is_eq_39() {
    let e = support::scenario("exp2");
    let th = e.gantry.truth_y.theta(&e.file.dead_zone);
    let want = [0.8, 0.23, 1.395, 1.674, 1.395, -1.395];
    for i in 0..6 {
        approx::assert_relative_eq!(th[i], want[i], max_relative = 1e-12);
    }
    let c3 = e.controller("C3").unwrap();
    for (t, w) in c3.truth.iter().zip(want) {
        approx::assert_relative_eq!(t.unwrap(), w, max_relative = 1e-12);
    }
}
