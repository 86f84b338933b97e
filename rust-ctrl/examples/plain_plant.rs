//! Runs C1-C5 on the plain plant of eq. (1) (no MuJoCo) along trajectory (35) for 20 s and
//! prints the last period's tracking figures and final estimates:
//! `cargo run --release -p rust-ctrl --example plain_plant`.
use rust_ctrl::ode::{PlantParams, run_closed_loop};
use rust_ctrl::reference::Sinusoids;
use rust_ctrl::*;

fn main() {
    let plant = PlantParams::default();
    let mut cs: Vec<Box<dyn Controller>> = vec![
        Box::new(LumpedDiarc::new("C1", LumpedParams::c1()).unwrap()),
        Box::new(LumpedDiarc::new("C2", LumpedParams::c2([1.6, 1.8, 1.8, -1.4])).unwrap()),
        Box::new(Diarc::new("C3", DiarcParams::default()).unwrap()),
        Box::new(LumpedDiarc::new("C4", LumpedParams::c4(DeadZone::EXP1)).unwrap()),
        Box::new(RobustAdaptive::new("C5", RobustParams::default()).unwrap()),
    ];
    println!("true θ = {:?}", plant.theta());
    for c in cs.iter_mut() {
        let r = run_closed_loop(c.as_mut(), plant, &Sinusoids::paper(), TS_PAPER, 20.0, 10.0);
        let th = &r.last.breakdown.theta[..r.last.breakdown.n_theta as usize];
        println!(
            "{:3} ‖e‖₂ {:8.3} µm  ‖e‖∞ {:8.3} µm  θ̂ {:?} ({:?})",
            c.name(),
            r.rms * 1e6,
            r.max * 1e6,
            th,
            c.theta_names()
        );
    }
}
