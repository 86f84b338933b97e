//! Both axes under control in one model and one step, the cross-axis mechanisms (each a
//! scenario setting that edits models/gantry.xml through MjSpec) against their first-order
//! estimates (derived in harness/src/variant.rs), and the contour error of a circle.
use std::path::{Path, PathBuf};

use harness::measure::crossaxis::CrossAxis;
use harness::run::runner::RunOptions;
use harness::run::runner::{self, RunOutcome};

use crate::support;

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")
}

/// Runs scenario text as if it were a file in scenarios/ (so `model = "../models/…"` resolves).
fn run_text(name: &str, text: &str) -> Vec<RunOutcome> {
    let s = support::parse(text, &scenarios_dir().join(format!("{name}.toml"))).unwrap();
    runner::run(&[s], &RunOptions::default()).unwrap()
}

fn run_file(name: &str) -> Vec<RunOutcome> {
    let text = std::fs::read_to_string(scenarios_dir().join(format!("{name}.toml"))).unwrap();
    run_text(name, &text)
}

fn cross(o: &RunOutcome) -> &CrossAxis {
    o.cross.as_ref().expect("a two-axis run has cross-axis figures")
}

fn within(measured: f64, estimate: f64, rel: f64, what: &str) {
    let r = measured / estimate;
    println!("{what}: measured {measured:.4} µm, estimate {estimate:.4} µm, ratio {r:.4}");
    assert!(
        (r - 1.0).abs() <= rel,
        "{what}: measured {measured} µm vs first-order estimate {estimate} µm (ratio {r})"
    );
}

#[test]
fn the_ideal_model_couples_nothing_in_either_direction() {
    // Y moves, X holds.
    let o = &run_file("cross_ideal")[0];
    let c = cross(o);
    println!(
        "Y moves: X axis {:?}, tool X {:?}, induced {:?}/{:?}",
        c.x, c.tool_x, c.induced_x, c.induced_y
    );
    assert!(
        c.x.rms < 0.1 && c.tool_x.rms < 0.1,
        "Y's motion induced {:?} at X, {:?} at the tool",
        c.x,
        c.tool_x
    );
    assert!(c.induced_x.max < 1e-6 && c.induced_y.max < 1e-6);
    // Y itself tracks as in Exp. I (the X loop does not disturb it).
    assert!(c.y.rms > 0.3 && c.y.rms < 1.0, "{:?}", c.y);
    // The reverse: X moves, Y holds.
    let o = &run_file("cross_ideal_reverse")[0];
    let c = cross(o);
    println!("X moves: Y axis {:?}, tool Y {:?}", c.y, c.tool_y);
    assert!(
        c.y.rms < 0.1 && c.tool_y.rms < 0.1,
        "X's motion induced {:?} at Y, {:?} at the tool",
        c.y,
        c.tool_y
    );
    // X tracks under its own DIARC (C1) and learns X's truth [1.0, 0.2, 1.2, 0].
    assert!(c.x.rms > 0.1 && c.x.rms < 2.0, "{:?}", c.x);
    for i in 0..3 {
        let e = (c.x_estimates[i] - c.x_true_theta[i]).abs() / c.x_true_theta[i];
        assert!(
            e < 0.05,
            "X estimate {} = {} vs truth {}",
            c.x_theta_names[i],
            c.x_estimates[i],
            c.x_true_theta[i]
        );
    }
}

#[test]
fn squareness_shows_at_the_tool_point_as_estimated() {
    let o = &run_file("cross_squareness")[0];
    let c = cross(o);
    assert!(c.estimate.induced_x.rms > 5.0, "{:?}", c.estimate);
    within(
        c.induced_x.rms,
        c.estimate.induced_x.rms,
        0.2,
        "squareness, induced X RMS",
    );
    within(
        c.induced_x.max,
        c.estimate.induced_x.max,
        0.2,
        "squareness, induced X max",
    );
    within(c.tool_x.rms, c.estimate.induced_x.rms, 0.2, "squareness, tool X RMS");
    // The off-diagonal mass m_Y·sin α·ÿ is mN against X's 9 N of dry friction: X does not slip.
    assert!(c.x.rms < 0.1, "{:?}", c.x);
    // The ideal model's tool point with the same motion shows nothing.
    let ideal = cross(&run_file("cross_ideal")[0]).tool_x.rms;
    assert!(ideal < 0.1 * c.tool_x.rms);
}

#[test]
fn yaw_compliance_and_the_tool_offset_show_as_estimated() {
    let o = &run_file("cross_yaw")[0];
    let c = cross(o);
    assert!(
        c.estimate.induced_x.rms > 0.3 && c.estimate.induced_y.rms > 0.1,
        "{:?}",
        c.estimate
    );
    within(
        c.induced_x.rms,
        c.estimate.induced_x.rms,
        0.2,
        "yaw, induced X RMS (lever y_t − y_p)",
    );
    within(
        c.induced_y.rms,
        c.estimate.induced_y.rms,
        0.2,
        "yaw + tool offset, induced Y RMS (Abbe arm x_t − x_p)",
    );
    within(c.induced_x.max, c.estimate.induced_x.max, 0.2, "yaw, induced X max");
    // No encoder sees it: Y holds to the nm, and the tool point's Y error is the induced one.
    assert!(c.y.rms < 0.01, "{:?}", c.y);
    within(
        c.tool_y.rms,
        c.estimate.induced_y.rms,
        0.2,
        "yaw + tool offset, tool Y RMS",
    );

    // The same yaw with the tool on the carriage's centre line: the Abbe arm is gone.
    let text = std::fs::read_to_string(scenarios_dir().join("cross_yaw.toml"))
        .unwrap()
        .replace("[0.05, 0.0, 0.08]", "[0.0, 0.0, 0.08]");
    let c0 = cross(&run_text("cross_yaw_centred", &text)[0]).clone();
    println!(
        "tool centred: induced Y {:?}, estimate {:?}",
        c0.induced_y, c0.estimate.induced_y
    );
    assert!(c0.estimate.induced_y.rms < 1e-9);
    assert!(
        c0.induced_y.rms < 0.05 * c.induced_y.rms,
        "{:?} vs {:?}",
        c0.induced_y,
        c.induced_y
    );
    within(
        c0.induced_x.rms,
        c0.estimate.induced_x.rms,
        0.2,
        "yaw, tool centred, induced X RMS",
    );

    // A softer hinge (k/4) quadruples the quasi-static yaw: the estimate follows, still within 20 %.
    let text = std::fs::read_to_string(scenarios_dir().join("cross_yaw.toml"))
        .unwrap()
        .replace("stiffness = 1.0e6", "stiffness = 2.5e5");
    let c4 = cross(&run_text("cross_yaw_soft", &text)[0]).clone();
    within(
        c4.induced_x.rms,
        c4.estimate.induced_x.rms,
        0.2,
        "yaw k = 2.5e5, induced X RMS",
    );
    let r = c4.induced_x.rms / c.induced_x.rms;
    assert!((r - 4.0).abs() < 0.8, "k/4 gave {r} × the induced error");
}

#[test]
fn a_tool_offset_alone_changes_nothing_on_the_rigid_model() {
    let text = std::fs::read_to_string(scenarios_dir().join("cross_ideal_reverse.toml")).unwrap();
    let text = text.replace("[x_axis]", "[mechanisms]\ntool_offset = [0.05, 0.03, 0.12]\n\n[x_axis]");
    let c = cross(&run_text("cross_offset_rigid", &text)[0]).clone();
    println!("tool offset, rigid: induced {:?} / {:?}", c.induced_x, c.induced_y);
    assert!(c.estimate.induced_x.rms == 0.0 && c.estimate.induced_y.rms == 0.0);
    assert!(c.induced_x.rms < 1e-6 && c.induced_y.rms < 1e-6);
    assert!(c.tool_y.rms < 0.1);
}

#[test]
fn the_contour_error_of_a_circle_is_its_radial_error() {
    let outs = run_file("cross_circle");
    for o in &outs {
        let c = cross(o);
        let xr = o.result.x_axis.as_ref().unwrap();
        let (ty, tx) = (&o.result.trace, &xr.trace);
        // Radial distance from the circle's centre, in the tool point's frame.
        let (p0, x0, y0) = (tx[0].tool, tx[0].x, ty[0].x);
        let centre = [p0[0] + (0.21 - x0), p0[1] + (0.21 - y0)];
        let n = ty.len();
        let w0 = n - o.result.n_metric;
        let radial = harness::measure::metrics::Norms::of((w0..n).map(|k| {
            let p = tx[k].tool;
            ((p[0] - centre[0]).hypot(p[1] - centre[1]) - 0.1) * 1e6
        }));
        println!("{}: contour {:?}, radial {:?}", o.controller(), c.contour, radial);
        assert!(
            (c.contour.rms / radial.rms - 1.0).abs() < 0.02,
            "{:?} vs {:?}",
            c.contour,
            radial
        );
        assert!(
            (c.contour.max / radial.max - 1.0).abs() < 0.05,
            "{:?} vs {:?}",
            c.contour,
            radial
        );
        // Both axes really moved: the contour error is not either axis's error alone.
        assert!(c.x.rms > 0.1 && c.y.rms > 0.1);
    }
}

#[test]
fn a_two_axis_log_carries_the_x_axis_and_the_tool_point() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(scenarios_dir().join("cross_yaw.toml"))
        .unwrap()
        .replace("[mechanisms]", "duration = 0.5\nmetric_period = 0.25\n[mechanisms]");
    let s = support::parse(&text, &scenarios_dir().join("cross_yaw.toml")).unwrap();
    let logging = runner::Logging {
        dir: dir.path().to_path_buf(),
        options: Default::default(),
    };
    let opts = RunOptions {
        logging: Some(&logging),
        ..RunOptions::default()
    };
    let outs = runner::run(&[s], &opts).unwrap();
    let log = harness::run::mcaplog::read_log(outs[0].log.as_ref().unwrap()).unwrap();
    assert!(log.header.two_axis);
    assert_eq!(log.counts.get("/x_axis"), Some(&2500), "{:?}", log.counts);
    assert_eq!(log.counts.get("/control"), Some(&2500));
    // The Y-axis ticks read back as before, and the tool point's figures recompute from the
    // log alone, bit for bit.
    assert_eq!(log.ticks.len(), 2500);
    let c = cross(&outs[0]);
    let t = log.tool_norms().expect("a two-axis log");
    assert_eq!(
        (t.tool_x, t.tool_y, t.induced_x, t.induced_y, t.contour),
        (c.tool_x, c.tool_y, c.induced_x, c.induced_y, c.contour)
    );
    assert!(t.induced_x.rms > 0.0);
}

#[test]
fn squareness_couples_the_mass_matrix_as_derived() {
    // variant.rs: the tilted Y rail gives M_xy = −m_Y·sin α (m_Y: all that Y carries, 20 kg).
    let text = std::fs::read_to_string(scenarios_dir().join("cross_squareness.toml")).unwrap();
    let s = support::parse(&text, &scenarios_dir().join("cross_squareness.toml")).unwrap();
    let g = &s.gantry;
    let mut d = harness::mujoco_rs::prelude::MjData::new(g.model.clone());
    d.forward();
    let nv = g.model.ffi().nv as usize;
    let mut m = vec![0.0; nv * nv];
    d.full_m(&mut m).unwrap();
    let (ix, iy) = (g.x.unwrap().dof, g.y.dof);
    let want = -20.0 * 50e-6f64.sin();
    println!("M_xy = {} (derived {want})", m[ix * nv + iy]);
    approx::assert_relative_eq!(m[ix * nv + iy], want, max_relative = 1e-9);
    // The ideal model's is exactly zero: nothing couples its axes.
    let g0 = support::scenario("cross_ideal").gantry.clone();
    let mut d0 = harness::mujoco_rs::prelude::MjData::new(g0.model.clone());
    d0.forward();
    let mut m0 = vec![0.0; 4];
    d0.full_m(&mut m0).unwrap();
    assert_eq!(m0[g0.x.unwrap().dof * 2 + g0.y.dof], 0.0);
}
