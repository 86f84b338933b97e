//! The foundation: the MJCF implements eq. (1), the ground truth comes from the model, the
//! loop is independent of the substep count, and bad input is a clear error.
use std::path::{Path, PathBuf};

use harness::HarnessError;
use harness::error::Divergence;
use harness::plant::model::{Gantry, Substeps};
use harness::plant::{AxisLoop, LoopSpec};
use nalgebra::{Matrix3, Vector3};
use rust_ctrl::{DeadZone, Diarc, DiarcParams};

const TS: f64 = 2e-4;

use crate::support;

fn default_model() -> PathBuf {
    support::defaults().model
}

/// Isolates the MJCF: open-loop voltage in, simulated motion out, least squares on
/// `(v_{k+1} − v_k)/dt = E·w − B·v_{k+1} − A·sgn(v_{k+1})` over the sliding samples. MuJoCo's
/// Euler integrates damping implicitly, hence `v_{k+1}` in the damping term.
#[test]
fn open_loop_identification_recovers_b_a_e_within_2_percent() {
    let g = Gantry::load(&default_model(), TS, Substeps::Count(1)).unwrap();
    let mut lp = AxisLoop::new(&g);
    let pi2 = 2.0 * std::f64::consts::PI;
    // Two zero-mean voltage profiles (cosines, so that the velocity has no drift and the
    // carriage stays well inside its travel): fast reversals, and a slow swing with a ripple.
    let profiles: [&dyn Fn(f64) -> f64; 2] = [&|t| 2.0 * (pi2 * 2.0 * t).cos() + 0.8 * (pi2 * 5.0 * t).cos(), &|t| {
        1.0 * (pi2 * 0.7 * t).cos() + 2.5 * (pi2 * 3.0 * t).cos()
    }];
    let (mut ata, mut atb) = (Matrix3::<f64>::zeros(), Vector3::<f64>::zeros());
    let mut used = 0;
    for w in profiles {
        let tr = lp.open_loop(TS, 4.0, 0.21, w);
        assert!(
            tr.iter().all(|&(_, x, _)| (0.0..0.42).contains(&x)),
            "the carriage left the middle of its travel"
        );
        for k in 0..tr.len() - 1 {
            let (t, _, v0) = tr[k];
            let v1 = tr[k + 1].2;
            if v1.abs() < 1e-3 || v0.signum() != v1.signum() {
                continue; // sticking, or a reversal inside the step
            }
            let row = Vector3::new(w(t), -v1, -v1.signum());
            let y = (v1 - v0) / TS;
            ata += row * row.transpose();
            atb += row * y;
            used += 1;
        }
    }
    assert!(used > 10_000, "only {used} sliding samples");
    let est = ata.lu().solve(&atb).unwrap();
    let (e, b, a) = (est[0], est[1], est[2]);
    eprintln!("open-loop fit: E = {e:.5} m/s²/V, B = {b:.5} /s, A = {a:.5} m/s² ({used} sliding samples)");
    for (name, got, want) in [("E", e, 1.55), ("B", b, 0.8), ("A", a, 0.23)] {
        assert!(((got - want) / want).abs() < 0.02, "{name} = {got}, paper {want}");
    }
}

#[test]
fn ground_truth_of_default_model_equals_eq_37() {
    let g = Gantry::load(&default_model(), TS, Substeps::FromModel).unwrap();
    let th = g.truth_y.theta(&DeadZone::EXP1);
    let want = [0.8, 0.23, 1.395, 1.674, 1.55, -1.55];
    for i in 0..6 {
        approx::assert_relative_eq!(th[i], want[i], max_relative = 1e-12);
    }
}

/// C3's tracking with 1 and with 4 physics substeps per control period. Tolerance: the
/// figures may differ by 0.15 µm RMS and 0.5 µm peak (the plant differs by the
/// friction constraint's discretization, about 1e-3 of a count per period), and both meet
/// the micrometre bar.
#[test]
fn one_and_four_substeps_give_the_same_tracking() {
    let spec = LoopSpec::paper();
    let mut figs = vec![];
    for n in [1, 4] {
        let g = Gantry::load(&default_model(), TS, Substeps::Count(n)).unwrap();
        let mut c3 = Diarc::new("C3", DiarcParams::default()).unwrap();
        let r = AxisLoop::new(&g).run(&spec, &mut c3).unwrap();
        figs.push(r.truth.scaled(1e6));
    }
    let (a, b) = (figs[0], figs[1]);
    assert!(a.rms < 1.0 && b.rms < 1.0, "{a:?} {b:?}");
    assert!((a.rms - b.rms).abs() < 0.15, "rms {} vs {} µm", a.rms, b.rms);
    assert!((a.max - b.max).abs() < 0.5, "max {} vs {} µm", a.max, b.max);
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn model_text() -> String {
    std::fs::read_to_string(default_model()).unwrap()
}

#[test]
fn bad_models_and_substeps_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.xml");
    let e = Gantry::load(&missing, TS, Substeps::FromModel).unwrap_err();
    assert!(
        matches!(
            &e,
            HarnessError::ModelLoad {
                err: harness::error::LoadError::NoSuchFile,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("nope.xml"));

    let broken = write(dir.path(), "broken.xml", "<mujoco><worldbody><body></mujoco>");
    let e = Gantry::load(&broken, TS, Substeps::FromModel).unwrap_err();
    assert!(matches!(e, HarnessError::ModelLoad { .. }), "{e}");
    assert!(e.to_string().contains("broken.xml"), "{e}");

    let no_y = write(
        dir.path(),
        "no_y.xml",
        &model_text()
            .replace("name=\"y\"", "name=\"why\"")
            .replace("joint=\"y\"", "joint=\"why\""),
    );
    let e = Gantry::load(&no_y, TS, Substeps::FromModel).unwrap_err();
    assert!(
        matches!(&e, HarnessError::MissingJoint { name, .. } if name == "y"),
        "{e}"
    );

    let no_act = write(
        dir.path(),
        "no_act.xml",
        &model_text().replace("name=\"y_motor\"", "name=\"y_drive\""),
    );
    let e = Gantry::load(&no_act, TS, Substeps::FromModel).unwrap_err();
    assert!(
        matches!(&e, HarnessError::MissingActuator { name, .. } if name == "y_motor"),
        "{e}"
    );

    let odd_dt = write(
        dir.path(),
        "odd_dt.xml",
        &model_text().replace("timestep=\"0.0002\"", "timestep=\"0.00015\""),
    );
    let e = Gantry::load(&odd_dt, TS, Substeps::FromModel).unwrap_err();
    assert!(e.to_string().contains("divide"), "{e}");
    let e = Gantry::load(&default_model(), TS, Substeps::Timestep(3e-5)).unwrap_err();
    assert!(e.to_string().contains("physics.timestep"), "{e}");
    let e = Gantry::load(&default_model(), TS, Substeps::Count(0)).unwrap_err();
    assert!(e.to_string().contains("physics.substeps"), "{e}");
}

/// The same through the command line: a message naming the problem and exit code 2.
#[test]
fn cli_reports_bad_input_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let broken = write(dir.path(), "broken.xml", "<mujoco><worldbody>");
    for (args, needle) in [
        (
            vec![
                "compare".to_string(),
                "--model".into(),
                dir.path().join("nope.xml").display().to_string(),
            ],
            "nope.xml",
        ),
        (
            vec!["compare".to_string(), "--model".into(), broken.display().to_string()],
            "broken.xml",
        ),
        (
            vec!["compare".to_string(), "--substeps".into(), "0".into()],
            "physics.substeps",
        ),
        (
            vec!["compare".to_string(), "--timestep".into(), "3e-5".into()],
            "physics.timestep",
        ),
    ] {
        let out = support::command().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

/// C5's law (40) read literally (ê unprojected) drifts until the sampled loop goes unstable
/// about 10 s into Experiment II; the loop stops with an error naming step, time and quantity
/// (here the carriage leaving its travel), instead of running on or resetting silently.
#[test]
fn literal_c5_diverges_and_the_loop_says_where() {
    let path = support::defaults().scenarios.join("exp2.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("kind = \"c5\"", "kind = \"c5\"\nparams = { e_projection = false }");
    let s = support::parse(&text, &path).unwrap();
    let mut c5 = s.controllers[0].build();
    assert_eq!(c5.name(), "C5");
    let e = AxisLoop::new(&s.gantry).run(&s.loop_spec, c5.as_mut()).unwrap_err();
    let (step, t) = match &e {
        HarnessError::Diverged { step, t, what } => {
            assert!(
                matches!(
                    what,
                    Divergence::NotFinite { axis: "y", .. } | Divergence::Mujoco { .. }
                ),
                "{e}"
            );
            (step, t)
        }
        HarnessError::EndOfTravel { step, t, axis, .. } => {
            assert_eq!(*axis, "y", "{e}");
            (step, t)
        }
        _ => panic!("expected a divergence or the end of travel, got {e}"),
    };
    assert!((5.0..20.0).contains(t), "{e}");
    assert_eq!(*step, (t / TS).round() as usize - 1, "{e}");
    // The safeguarded law (the default) runs the same scenario to the end.
    let mut safe = support::load(&path).controllers[0].build();
    assert!(AxisLoop::new(&s.gantry).run(&s.loop_spec, safe.as_mut()).is_ok());
}
