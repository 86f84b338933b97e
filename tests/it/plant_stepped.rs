//! The stepped plant (`harness::plant`, the gantry FMU's core) against the closed loop: a
//! controller outside it that reads the encoder and steps gives the native run bit for bit,
//! for Y alone, with the hardware effects, and for two axes.
use crate::support;

use harness::plant::AxisLoop;
use harness::plant::SteppedPlant;
use harness::rust_ctrl::interface::{Input, Measurement};
use support::scenario;

/// Runs `name`'s controller `ctrl` natively and through the stepped plant; every tick's
/// true position (and X's) must be equal, and the figures too.
fn same_as_native(name: &str, ctrl: &str) {
    same_as_native_exp(scenario(name), name, ctrl);
}

fn same_as_native_exp(exp: std::sync::Arc<harness::Experiment>, name: &str, ctrl: &str) {
    let plan = exp.controller(ctrl).unwrap();
    let mut native_c = plan.build();
    let mut spec = exp.loop_spec.clone();
    spec.duration = spec.duration.min(4.0);
    spec.metric_period = spec.metric_period.min(spec.duration);
    let mut lp = AxisLoop::new(&exp.gantry);
    let native = match &exp.x_axis {
        Some(xp) => {
            let mut xc = xp.build();
            lp.run_axes(
                &spec,
                native_c.as_mut(),
                Some(xc.as_mut()),
                &mut harness::plant::NoSink,
                &harness::plant::NEVER_STOP,
            )
        }
        None => lp.run(&spec, native_c.as_mut()),
    }
    .unwrap();

    let mut c = plan.build();
    c.reset();
    let mut xc = exp.x_axis.as_ref().map(|p| {
        let mut c = p.build();
        c.reset();
        c
    });
    let mut plant = SteppedPlant::new(exp.gantry.clone(), spec.clone()).unwrap();
    assert_eq!(plant.drives_x(), exp.x_axis.is_some());
    for (k, tick) in native.trace.iter().enumerate() {
        let o = *plant.outputs();
        let t = k as f64 * spec.ts;
        assert_eq!(o.t, t);
        assert_eq!(
            (o.y.x, o.y.xdot, o.y.q, o.y.qv),
            (tick.x, tick.xdot, tick.q, tick.qv),
            "{name} tick {k}"
        );
        let v = c.step(&Input {
            t,
            reference: spec.trajectory.at(t),
            measured: Measurement { x: o.y.q, v: o.y.qv },
        });
        assert_eq!(v.v, tick.v, "{name} tick {k}");
        let vx = match (&mut xc, o.x, &spec.x_axis, &native.x_axis) {
            (Some(xc), Some(xo), Some(xl), Some(nx)) => {
                assert_eq!((xo.x, xo.q), (nx.trace[k].x, nx.trace[k].q), "{name} X tick {k}");
                assert_eq!(o.tool, Some(nx.trace[k].tool), "{name} tool tick {k}");
                xc.step(&Input {
                    t,
                    reference: xl.trajectory.at(t),
                    measured: Measurement { x: xo.q, v: xo.qv },
                })
                .v
            }
            _ => 0.0,
        };
        plant.step(v.v, vx).unwrap();
        assert_eq!(plant.outputs().w, tick.w, "{name} w at tick {k}");
    }
    assert_eq!(plant.steps(), native.steps);
    assert_eq!(plant.saturation(), native.saturation);
}

#[test]
fn experiment_one_stepped_from_outside_is_the_native_run() {
    same_as_native("exp1", "C3");
}

#[test]
fn the_hardware_profile_stepped_from_outside_is_the_native_run() {
    // Experiment I with the profile's [effects]: LuGre friction, DAC, amplifier, force
    // constant, interpolation, delay, noise, cogging, ripple, f_u, resonance.
    let profile: toml::Table =
        toml::from_str(&std::fs::read_to_string(support::repo("scenarios/hardware_like.toml")).unwrap()).unwrap();
    let mut effects = toml::Table::new();
    effects.insert("effects".into(), profile["effects"].clone());
    let text = format!(
        "{}\n{}",
        std::fs::read_to_string(support::repo("scenarios/exp1.toml")).unwrap(),
        toml::to_string(&effects).unwrap()
    );
    let exp = support::parse(&text, &support::repo("scenarios/exp1_hw.toml")).unwrap();
    assert!(exp.loop_spec.effects.friction.is_some() && exp.loop_spec.effects.amplifier.is_some());
    same_as_native_exp(exp, "exp1 + hardware-like", "C3");
}

#[test]
fn a_two_axis_run_stepped_from_outside_is_the_native_run() {
    same_as_native("cross_circle", "C3");
}

#[test]
fn a_payload_change_stepped_from_outside_is_the_native_run() {
    same_as_native("mech_payload", "C3");
}

#[test]
fn a_non_finite_command_is_a_divergence_with_its_time() {
    let exp = scenario("exp1");
    let mut plant = SteppedPlant::new(exp.gantry.clone(), exp.loop_spec.clone()).unwrap();
    plant.step(0.5, 0.0).unwrap();
    let e = plant.step(f64::NAN, 0.0).unwrap_err().to_string();
    assert!(e.contains("y.v = NaN") && e.contains("0.0002"), "{e}");
}
