//! C3 against the paper, line by line: the fast `Diarc` and the literal second
//! implementation (`tests/literal/`) are fed the same inputs, and every tick's command v, six
//! estimates, d̂_c and the monitor's decision must agree.
//!
//! **Tolerance.** The two compute the same arithmetic in different orders (the fast one folds
//! 1/Ts into a product, the forgetting factor into the rank-one update, and the Gershgorin
//! bound into the same loop), so single operations differ by a few ulps. Fed the same
//! inputs, neither feeds back into the other, and the LS step contracts, so the differences
//! stay small: 3e-14 relative over a 20 s run here, 2.7e-10 at most over the recorded runs
//! (the 183 s held-load run of the mechanisms spec, whose Γ sits at its limit for minutes;
//! `tests/it/differential_logs.rs` at the workspace's root). A quantity agrees when `|a − b| ≤ 1e-9·max(|a|, |b|) + 1e-12` (the
//! absolute floor for values that pass through zero: d̂_c, v near the dead-band; 1e-12 V and
//! 1e-12 in θ̂ are eight orders below what any figure of the suite resolves). The largest
//! deviation over the inputs is printed. The monitor's decision must be the same.
//!
//! Inputs: the closed loop of C3 on the plain plant of (1) (`rust_ctrl::ode`, the paper's
//! trajectory and encoder), recorded tick by tick; and 10 000 randomised sequences
//! (proptest): parameters inside their validated ranges, a sinusoidal reference with a
//! random error around it, quantised at the encoder's resolution.
mod literal;

use literal::LiteralC3;
use proptest::prelude::*;
use rust_ctrl::interface::{Controller, Input, Measurement, Output, Reference};
use rust_ctrl::ode::{PlantParams, run_closed_loop};
use rust_ctrl::reference::Sinusoids;
use rust_ctrl::{Diarc, DiarcParams};

/// Where the two parted: the tick, the quantity and the two values.
#[derive(Debug)]
struct Parted {
    tick: usize,
    what: String,
    fast: f64,
    literal: f64,
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) + 1e-12
}

/// The largest relative deviation seen, for the printout.
fn deviation(a: f64, b: f64) -> f64 {
    (a - b).abs() / (a.abs().max(b.abs()).max(1e-3))
}

/// Runs both over `inputs`; the first tick and quantity that part, or the largest deviation.
fn differ(p: &DiarcParams, fast: &mut dyn Controller, inputs: &[Input]) -> Result<f64, Parted> {
    let mut lit = LiteralC3::new(p.clone());
    fast.reset();
    let mut worst = 0.0f64;
    for (k, input) in inputs.iter().enumerate() {
        let f: Output = fast.step(input);
        let l = lit.step(input);
        let b = &f.breakdown;
        // The estimates first: a defect in the estimation parts them, and the command after.
        let mut pairs = vec![];
        for (i, name) in rust_ctrl::diarc::THETA_NAMES.iter().enumerate() {
            pairs.push((format!("θ̂[{name}]"), b.theta[i], l.theta[i]));
        }
        pairs.push(("d̂_c".into(), b.d_c, l.d_c));
        pairs.push(("v".into(), f.v, l.v));
        for (what, a, c) in pairs {
            if !close(a, c) {
                return Err(Parted {
                    tick: k,
                    what,
                    fast: a,
                    literal: c,
                });
            }
            worst = worst.max(deviation(a, c));
        }
        if b.update != l.update {
            return Err(Parted {
                tick: k,
                what: format!("the monitor's decision ({:?} against {:?})", b.update, l.update),
                fast: f64::NAN,
                literal: f64::NAN,
            });
        }
    }
    Ok(worst)
}

/// A controller that records the inputs it is given, around C3.
struct Recorder {
    inner: Diarc,
    inputs: Vec<Input>,
}

impl Controller for Recorder {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn theta_names(&self) -> &'static [&'static str] {
        self.inner.theta_names()
    }
    fn step(&mut self, input: &Input) -> Output {
        self.inputs.push(*input);
        self.inner.step(input)
    }
    fn reset(&mut self) {
        self.inner.reset();
    }
}

/// The inputs of C3's closed loop on the plain plant of (1), `duration` s of the paper's
/// trajectory.
fn closed_loop_inputs(p: &DiarcParams, plant: PlantParams, duration: f64) -> Vec<Input> {
    let mut rec = Recorder {
        inner: Diarc::new("C3", p.clone()).unwrap(),
        inputs: vec![],
    };
    run_closed_loop(&mut rec, plant, &Sinusoids::paper(), p.ts, duration, 10.0);
    rec.inputs
}

#[test]
fn the_fast_c3_is_the_literal_one_over_a_closed_loop_run() {
    let p = DiarcParams::default();
    for (label, plant) in [
        ("the paper's plant", PlantParams::default()),
        (
            "a heavier, stickier plant with a load",
            PlantParams {
                e: 1.3,
                b: 0.95,
                a: 0.35,
                f_u: 0.2,
                ..PlantParams::default()
            },
        ),
    ] {
        let inputs = closed_loop_inputs(&p, plant, 20.0);
        let mut fast = Diarc::new("C3", p.clone()).unwrap();
        match differ(&p, &mut fast, &inputs) {
            Ok(worst) => println!(
                "{label}: {} ticks agree, largest relative deviation {worst:.2e}",
                inputs.len()
            ),
            Err(d) => panic!(
                "{label}: parted at tick {}: {} (fast {}, literal {})",
                d.tick, d.what, d.fast, d.literal
            ),
        }
        // The run exercises what is compared: the monitor updates on both sides, and holds.
        let mut lit = LiteralC3::new(p.clone());
        let mut seen = std::collections::BTreeMap::new();
        for input in &inputs {
            *seen.entry(format!("{:?}", lit.step(input).update)).or_insert(0usize) += 1;
        }
        println!("{label}: monitor decisions {seen:?}");
        for side in ["Right", "Left", "None"] {
            assert!(seen.get(side).is_some_and(|n| *n > 1000), "{label}: {seen:?}");
        }
    }
}

/// C3's parameters inside their validated ranges.
fn params() -> impl Strategy<Value = DiarcParams> {
    (
        (50.0..400.0f64, 20.0..400.0f64, 0.0..5000.0f64, 0.5..3.0f64, 0.4..1.2f64),
        (2e-3..5e-2f64, 0.01..1.0f64, 0.0..1.0f64, 2e3..1e6f64, 0.0..0.02f64),
        (prop::array::uniform6(0.0..1.0f64), prop::array::uniform6(10.0..1e4f64)),
    )
        .prop_map(
            |((lambda, k_s, gamma, d_cm, h), (tau_f, unsure_tol, alpha, rho_m, v_min), (at, g0))| {
                let base = DiarcParams::default();
                let mut theta0 = [0.0; 6];
                for i in 0..6 {
                    theta0[i] = base.theta_min[i] + at[i] * (base.theta_max[i] - base.theta_min[i]);
                }
                DiarcParams {
                    lambda,
                    k_s,
                    gamma,
                    d_cm,
                    h,
                    theta0,
                    gamma0: g0,
                    ls: rust_ctrl::estimator::LsParams {
                        tau_f,
                        unsure_tol,
                        alpha,
                        rho_m,
                        v_min,
                        ..base.ls
                    },
                    ..base
                }
            },
        )
}

/// A reference x_d = A sin(ωt + φ) and a position around it (a random walk of the error),
/// quantised at 0.5 µm, the velocity its backward difference: `n` ticks at Ts.
fn inputs(n: usize) -> impl Strategy<Value = Vec<Input>> {
    (
        0.005..0.2f64,
        0.5..20.0f64,
        0.0..6.3f64,
        prop::collection::vec(-2e-6..2e-6f64, n),
    )
        .prop_map(move |(amp, omega, phase, steps)| {
            let ts = 2e-4;
            let res = 0.5e-6;
            let mut e = 0.0;
            let mut q_prev: Option<f64> = None;
            steps
                .iter()
                .enumerate()
                .map(|(k, de)| {
                    let t = k as f64 * ts;
                    let arg = omega * t + phase;
                    let r = Reference {
                        x: amp * arg.sin(),
                        v: amp * omega * arg.cos(),
                        a: -amp * omega * omega * arg.sin(),
                    };
                    e = (e + de).clamp(-2e-4, 2e-4);
                    let q = ((r.x + e) / res).round() * res;
                    let v = q_prev.map_or(0.0, |p| (q - p) / ts);
                    q_prev = Some(q);
                    Input {
                        t,
                        reference: r,
                        measured: Measurement { x: q, v },
                    }
                })
                .collect()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(10_000))]

    #[test]
    fn the_fast_c3_is_the_literal_one_on_random_inputs(p in params(), input in inputs(400)) {
        let mut fast = Diarc::new("C3", p.clone()).unwrap();
        if let Err(d) = differ(&p, &mut fast, &input) {
            prop_assert!(false, "parted at tick {}: {} (fast {}, literal {})", d.tick, d.what, d.fast, d.literal);
        }
    }
}

/// Defects of the kind a single-token mutant is not (rust-ctrl's `faults` feature), each
/// injected into the fast C3: fed the clean closed loop's inputs, each parts from the literal
/// one, and the test names the first tick and the quantity. (What each does to the specs'
/// figures: `tests/it/subtle_defects.rs` at the workspace's root.)
#[cfg(feature = "faults")]
#[test]
fn each_subtle_defect_of_the_fast_c3_parts_it_from_the_literal_one() {
    use rust_ctrl::Faults;
    let p = DiarcParams::default();
    let inputs = closed_loop_inputs(&p, PlantParams::default(), 20.0);
    let defects: [(&str, Faults); 5] = [
        (
            "the regression's velocity at t_k",
            Faults {
                velocity_at_t_k: true,
                ..Faults::default()
            },
        ),
        (
            "the friction column at t_k",
            Faults {
                friction_column_at_t_k: true,
                ..Faults::default()
            },
        ),
        (
            "the filter advanced twice",
            Faults {
                filter_twice: true,
                ..Faults::default()
            },
        ),
        (
            "the newer input twice",
            Faults {
                newer_input_twice: true,
                ..Faults::default()
            },
        ),
        (
            "(18) integrated before the law",
            Faults {
                adapt_before_law: true,
                ..Faults::default()
            },
        ),
    ];
    for (label, faults) in defects {
        let mut fast = Diarc::new("C3", p.clone()).unwrap().with_faults(faults);
        match differ(&p, &mut fast, &inputs) {
            Ok(worst) => panic!("{label}: the fast C3 with it still agrees (largest deviation {worst:.2e})"),
            Err(d) => println!(
                "{label}: parted at tick {}: {} (fast {}, literal {})",
                d.tick, d.what, d.fast, d.literal
            ),
        }
    }
}
