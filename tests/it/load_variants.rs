//! Load variants are built from models/gantry.xml by MuJoCo's model editing (MjSpec), never
//! by a copied file, and their ground truth comes from the compiled variant; a run whose
//! truth lies outside its Ω warns and records it.
use harness::plant::model::{Gantry, Substeps};
use harness::plant::variant::{PayloadSpec, Variant};
use harness::run::runner::{self, RunOptions};

use crate::support;

fn with_payload(body: &str, mass: f64, offset: [f64; 3]) -> Variant {
    Variant {
        payloads: vec![PayloadSpec {
            body: body.into(),
            mass,
            offset,
        }],
        ..Variant::default()
    }
}

#[test]
fn a_payload_changes_the_compiled_mass_and_so_the_truth() {
    let path = support::defaults().model;
    let before = std::fs::read(&path).unwrap();
    let g = Gantry::load_variant(
        &path,
        &with_payload("y_carriage", 5.0, [0.0, 0.0, 0.08]),
        2e-4,
        Substeps::FromModel,
    )
    .unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), before, "the model file must not change");
    approx::assert_relative_eq!(g.truth_y.mass, 25.0, max_relative = 1e-12);
    approx::assert_relative_eq!(g.truth_x.unwrap().mass, 50.0, max_relative = 1e-12);
    let th = g.truth_y.theta(&rust_ctrl::DeadZone::EXP1);
    let want = [
        16.0 / 25.0,
        4.6 / 25.0,
        0.9 * 31.0 / 25.0,
        0.9 * 1.2 * 31.0 / 25.0,
        31.0 / 25.0,
        -31.0 / 25.0,
    ];
    for i in 0..6 {
        approx::assert_relative_eq!(th[i], want[i], max_relative = 1e-12);
    }
    let e = Gantry::load_variant(
        &path,
        &with_payload("z_carriage", 1.0, [0.0; 3]),
        2e-4,
        Substeps::FromModel,
    )
    .unwrap_err();
    assert!(e.to_string().contains("z_carriage"), "{e}");
}

#[test]
fn truth_outside_omega_is_warned_and_recorded() {
    // +5 kg with the paper's Ω (38): B = 0.64 < 0.7, m_r = 1.116 < 1.2, m_r·b_r = 1.339 < 1.4.
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("heavy.toml");
    let model = support::defaults().model;
    std::fs::write(
        &f,
        format!("name = \"heavy\"\nmodel = {:?}\nduration = 1.0\nmetric_period = 0.5\n[[payloads]]\ncarriage = \"y\"\nmass = 5.0\n[[controllers]]\nkind = \"c3\"\n", model.display().to_string()),
    )
    .unwrap();
    let s = support::load(&f);
    assert_eq!(s.warnings().len(), 1, "{:?}", s.warnings());
    let outs = runner::run(&[s], &RunOptions::default()).unwrap();
    let bad = &outs[0].plan().truth_outside_omega;
    assert_eq!(bad.len(), 3, "{bad:?}");
    assert!(bad[0].starts_with("B = 0.6400"), "{bad:?}");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_gantry-suite"))
        .arg("run")
        .arg(&f)
        .arg("--no-mcap")
        .arg("--out")
        .arg(dir.path().join("o"))
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("outside the Ω it runs with"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("o/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["runs"][0]["truth_outside_omega"].as_array().unwrap().len(), 3);
}

/// +0, +2.5 and +5 kg on the Y carriage (scenarios/load_y_*kg.toml, one Ω for the whole
/// range): C3's final estimates within 5 % of each variant's own truth, and C3 ahead of C2.
#[test]
fn c3_learns_each_load_variant_and_stays_ahead_of_c2() {
    let list: Vec<_> = ["load_y_0kg", "load_y_2p5kg", "load_y_5kg"]
        .iter()
        .map(|n| support::scenario(n))
        .collect();
    let outs = runner::run(&list, &RunOptions::default()).unwrap();
    for s in &list {
        let get = |c: &str| runner::find(&outs, &s.name, c).unwrap();
        let (c2, c3) = (get("C2"), get("C3"));
        let p = c3.plan();
        assert!(
            p.truth_outside_omega.is_empty(),
            "{}: {:?}",
            s.name,
            p.truth_outside_omega
        );
        for (i, (e, t)) in c3.final_estimates().iter().zip(&p.truth).enumerate() {
            let t = t.unwrap();
            assert!(
                ((e - t) / t).abs() <= 0.05,
                "{}: C3 {} = {e}, variant truth {t}",
                s.name,
                p.theta_names[i]
            );
        }
        assert!(
            c3.result.truth.rms < c2.result.truth.rms,
            "{}: C3 {} ≥ C2 {} m",
            s.name,
            c3.result.truth.rms,
            c2.result.truth.rms
        );
    }
}

/// A payload picked up mid-run (`payloads[].from`): the run is the unloaded one, bit for
/// bit, up to the tick of the change and departs from it after; the estimates are checked
/// against the loaded plant's truth, that of a run with the payload throughout; summary.json
/// lists the change.
#[test]
fn a_payload_picked_up_mid_run_changes_the_plant_from_then_on() {
    let dir = tempfile::tempdir().unwrap();
    let model = support::defaults().model;
    let write = |name: &str, payload: &str| {
        let f = dir.path().join(format!("{name}.toml"));
        std::fs::write(
            &f,
            format!(
                "name = \"{name}\"\nmodel = {:?}\nduration = 2.0\nmetric_period = 1.0\n{payload}[[controllers]]\nkind = \"c3\"\n",
                model.display().to_string()
            ),
        )
        .unwrap();
        f
    };
    let none = support::load(&write("none", ""));
    let timed = support::load(&write(
        "timed",
        "[[payloads]]\ncarriage = \"y\"\nmass = 2.0\nfrom = 1.0\n",
    ));
    let always = support::load(&write("always", "[[payloads]]\ncarriage = \"y\"\nmass = 2.0\n"));
    let outs = runner::run(&[none, timed, always], &RunOptions::default()).unwrap();
    let get = |n: &str| runner::find(&outs, n, "C3").unwrap();
    let (a, b, c) = (get("none"), get("timed"), get("always"));
    let (ta, tb) = (&a.result.trace, &b.result.trace);
    assert_eq!(ta.len(), tb.len());
    // The tick at t = 1.0 s reads the state before the change acts.
    let k_change = ta.iter().position(|t| t.t >= 1.0).unwrap();
    for k in 0..=k_change {
        assert_eq!(
            ta[k].x.to_bits(),
            tb[k].x.to_bits(),
            "tick {k}: the same plant until 1 s"
        );
    }
    let departs = (k_change + 1..ta.len()).find(|&k| ta[k].x != tb[k].x);
    assert_eq!(
        departs,
        Some(k_change + 1),
        "the heavier carriage moves differently at once"
    );
    // The truth checked is the loaded plant's: M = 22 kg, as in the run that carries it throughout.
    assert_eq!(b.plan().truth, c.plan().truth);
    assert_ne!(b.plan().truth, a.plan().truth);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_gantry-suite"))
        .arg("run")
        .arg(dir.path().join("timed.toml"))
        .arg("--no-mcap")
        .arg("--out")
        .arg(dir.path().join("o"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("o/summary.json")).unwrap()).unwrap();
    let changes = &summary["runs"][0]["plant"]["changes"];
    assert_eq!(changes[0]["at"], 1.0);
    approx::assert_relative_eq!(changes[0]["y"]["mass"].as_f64().unwrap(), 22.0, max_relative = 1e-12);
    approx::assert_relative_eq!(
        summary["runs"][0]["plant"]["y"]["mass"].as_f64().unwrap(),
        20.0,
        max_relative = 1e-12
    );
}
