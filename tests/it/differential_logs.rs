//! The literal C3 (`rust-ctrl/tests/literal/`) against the fast one on recorded closed-loop
//! runs: Experiment I, Experiment II and each scenario of the mechanisms spec is
//! run with C3 through MuJoCo, its MCAP log read back, and each logged tick's input (time,
//! reference, encoder position and velocity) fed to a fresh fast C3 and to the literal one.
//! The fast one must give the log's own command and estimates bit for bit (the log is the
//! run), and the literal one must agree with it to the differential test's tolerance (see
//! `rust-ctrl/tests/differential.rs`): every tick's v, six estimates, d̂_c and the monitor's
//! decision.
#[path = "../../rust-ctrl/tests/literal/mod.rs"]
mod literal;
use crate::support;

use harness::run::mcaplog::{LogOptions, read_log};
use harness::run::runner::{self, Logging, RunOptions};
use rust_ctrl::interface::{Controller, Input, Measurement};
use rust_ctrl::registry::BuildArgs;
use rust_ctrl::{Diarc, DiarcParams};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) + 1e-12
}

#[test]
fn the_fast_c3_is_the_literal_one_on_recorded_runs() {
    let dir = tempfile::tempdir().unwrap();
    let files = [
        "scenarios/exp1.toml",
        "scenarios/exp2.toml",
        "scenarios/mech_friction_atan.toml",
        "scenarios/mech_dead_zone_asym.toml",
        "scenarios/mech_payload.toml",
        "scenarios/mech_hold_load.toml",
        "scenarios/mech_disturbance_step.toml",
        "scenarios/mech_creep.toml",
        "scenarios/mech_monitor_literal.toml",
    ];
    let logging = Logging {
        dir: dir.path().to_path_buf(),
        options: LogOptions::new(1).unwrap(),
    };
    let mut checked = 0;
    for file in files {
        let e = support::load(&support::repo(file));
        for (index, plan) in e.controllers.iter().enumerate().filter(|(_, c)| c.kind == "c3") {
            let opts = RunOptions {
                logging: Some(&logging),
                ..RunOptions::default()
            };
            let out = runner::run_one(&e, index, &opts).unwrap();
            let log = read_log(out.log.as_ref().unwrap()).unwrap();
            assert!(log.is_complete(), "{file}");
            // The scenario's C3, as the registry builds it: its `params` over Section IV's.
            let p: DiarcParams = BuildArgs {
                params: plan.entry.params.as_ref(),
                ..BuildArgs::new(&plan.name, e.loop_spec.ts)
            }
            .overlay(DiarcParams {
                ts: e.loop_spec.ts,
                ..DiarcParams::default()
            })
            .unwrap();
            let mut fast = Diarc::new("C3", p.clone()).unwrap();
            fast.reset();
            let mut lit = literal::LiteralC3::new(p);
            let mut worst = 0.0f64;
            for (k, tick) in &log.ticks {
                let input = Input {
                    t: tick.t,
                    reference: tick.reference,
                    measured: Measurement { x: tick.q, v: tick.qv },
                };
                let f = fast.step(&input);
                let l = lit.step(&input);
                let b = &f.breakdown;
                assert_eq!(
                    f.v.to_bits(),
                    tick.v.to_bits(),
                    "{file}: tick {k}: the replay is not the run"
                );
                assert_eq!(b.theta, tick.breakdown.theta, "{file}: tick {k}");
                let mut pairs = vec![("v".to_string(), f.v, l.v), ("d̂_c".into(), b.d_c, l.d_c)];
                for (i, name) in rust_ctrl::diarc::THETA_NAMES.iter().enumerate() {
                    pairs.push((format!("θ̂[{name}]"), b.theta[i], l.theta[i]));
                }
                for (what, a, c) in pairs {
                    assert!(
                        close(a, c),
                        "{file} ({}): parted at tick {k}: {what} (fast {a}, literal {c})",
                        plan.name
                    );
                    worst = worst.max((a - c).abs() / a.abs().max(c.abs()).max(1e-3));
                }
                assert_eq!(b.update, l.update, "{file}: tick {k}: the monitor's decision");
            }
            println!(
                "{file} ({}): {} logged ticks agree, largest relative deviation {worst:.2e}",
                plan.name,
                log.ticks.len()
            );
            checked += 1;
        }
    }
    assert!(checked >= files.len(), "{checked} C3 runs checked");
}
