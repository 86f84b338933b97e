//! A stage of one's own: `init` on a model, then its scenario and spec run as
//! they are. On the single-axis `models/stage_1axis.xml` (names and masses of its own) C3's
//! estimates end within 3 % of the truth read from that model and C3 < C2 < C1; on the
//! vertical `models/stage_vertical.xml` gravity is in the truth and C3 converges to it; on
//! `models/gantry.xml`, `init` reproduces eq. (37) and its scenario passes its own spec.
//! Lemma 2 and actuator saturation are reported where they apply.
use std::path::Path;

use crate::support::{self, suite, text};

/// `init MODEL --out DIR`, then `check DIR/spec.toml --out DIR/res`: the check's exit code and
/// its summary.json.
fn init_and_check(model: &str, dir: &Path) -> (Option<i32>, serde_json::Value) {
    let m = support::repo(model);
    let o = suite(&["init", m.to_str().unwrap(), "--out", "scaffold"], dir);
    assert!(o.status.success(), "init: {}", text(&o));
    let o = suite(&["check", "scaffold/spec.toml", "--no-mcap", "--out", "res"], dir);
    let summary = std::fs::read_to_string(dir.join("res/summary.json")).unwrap_or_else(|_| panic!("{}", text(&o)));
    (o.status.code(), serde_json::from_str(&summary).unwrap())
}

fn run<'a>(s: &'a serde_json::Value, controller: &str) -> &'a serde_json::Value {
    s["runs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["controller"] == controller)
        .unwrap()
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn a_single_axis_stage_of_ones_own_passes_the_papers_findings() {
    let tmp = tempfile::tempdir().unwrap();
    let (code, s) = init_and_check("models/stage_1axis.xml", tmp.path());
    assert_eq!(code, Some(0), "{s:#}");
    let c3 = run(&s, "C3");
    // The truth the suite read from stage_1axis.xml: M = 10 kg, B = 12/10, A = 3.5/10,
    // E = 20/10, with dead-zone (36) folded in.
    let want = [1.2, 0.35, 1.8, 2.16, 2.0, -2.0];
    let truth = floats(&c3["true_theta"]);
    for (t, w) in truth.iter().zip(want) {
        assert!((t - w).abs() < 1e-12, "{truth:?}");
    }
    assert_eq!(c3["plant"]["y"]["joint"], "carriage_slide");
    assert_eq!(c3["plant"]["x"], serde_json::Value::Null);
    let est = floats(&c3["final_estimates"]);
    for (e, t) in est.iter().zip(&truth) {
        assert!(((e - t) / t).abs() < 0.03, "C3 estimates {est:?} against {truth:?}");
    }
    let rms = |c: &str| run(&s, c)["rms_um"].as_f64().unwrap();
    assert!(rms("C3") < rms("C2") && rms("C2") < rms("C1"));
    // The own-stage guide quotes these figures.
    crate::docs_figures::own_stage_guide_agrees(&s);
}

#[test]
fn init_on_the_default_gantry_reproduces_eq_37_and_passes_its_own_spec() {
    let tmp = tempfile::tempdir().unwrap();
    let (code, s) = init_and_check("models/gantry.xml", tmp.path());
    assert_eq!(code, Some(0), "{s:#}");
    let c3 = run(&s, "C3");
    let truth = floats(&c3["true_theta"]);
    for (t, w) in truth.iter().zip([0.8, 0.23, 1.395, 1.674, 1.55, -1.55]) {
        assert!((t - w).abs() < 1e-12, "{truth:?}");
    }
    // θ(0) is the paper's θ_N: init's nominal ratios are (37) against θ_N.
    let text = std::fs::read_to_string(tmp.path().join("scaffold/gantry.toml")).unwrap();
    assert!(text.contains("theta0 = [0.8, 0.23, 1.6, 1.8, 1.8, -1.4]"), "{text}");
    assert_eq!(c3["lemma2"]["holds"], true);
}

#[test]
fn on_a_vertical_axis_gravity_is_in_the_truth_and_c3_converges_to_it() {
    let tmp = tempfile::tempdir().unwrap();
    let (_, s) = init_and_check("models/stage_vertical.xml", tmp.path());
    let c3 = run(&s, "C3");
    // 3 % of 5 kg's weight is left by the counterbalance: g_a = −0.03·9.81 m/s².
    let g = c3["plant"]["y"]["gravity"].as_f64().unwrap();
    assert!((g + 0.03 * 9.81).abs() < 1e-9, "gravity {g}");
    let truth = floats(&c3["true_theta"]);
    let (e, mr, br, ml, bl) = (1.6, 0.9, 1.2, 1.0, -1.0);
    let want = [e * mr, e * mr * br - g, e * ml, e * ml * bl - g];
    for (t, w) in truth[2..].iter().zip(want) {
        assert!((t - w).abs() < 1e-9, "{truth:?}");
    }
    // The dead-zone estimates converge to the truth with gravity, not to the one without.
    let est = floats(&c3["final_estimates"]);
    for i in 2..6 {
        assert!(
            ((est[i] - truth[i]) / truth[i]).abs() < 0.03,
            "C3 {est:?} against {truth:?}"
        );
    }
    let without = [e * mr * br, e * ml * bl];
    assert!(((est[3] - without[0]) / without[0]).abs() > 0.1 && ((est[5] - without[1]) / without[1]).abs() > 0.1);
    // C1's f_N is the nominal f_u: gravity.
    let c1 = run(&s, "C1");
    assert!((floats(&c1["true_theta"])[3] - g).abs() < 1e-12);
}

#[test]
fn an_h_below_lemma_2_is_warned_recorded_and_a_spec_can_require_it() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let model = support::repo("models/gantry.xml");
    // +3 kg with Ω widened for it, H left at the paper's 0.7.
    let scenario = format!(
        r#"name = "plus3"
model = "{}"
duration = 2.0
metric_period = 1.0
[[payloads]]
carriage = "y"
mass = 3
[[controllers]]
kind = "c3"
params = {{ theta_min = [0.55, 0.1, 1.0, 1.2, 1.1, -1.9], theta_max = [1.0, 0.4, 1.8, 2.0, 1.9, -1.1] }}
"#,
        model.display()
    );
    std::fs::write(dir.join("plus3.toml"), scenario).unwrap();
    let spec = "name = \"lemma\"\n[[scenarios]]\nfile = \"plus3.toml\"\n[[bars]]\nname = \"Lemma 2\"\nscenario = \"plus3\"\ncontroller = \"C3\"\nmetric = \"lemma2_margin\"\nmin = 0.0\n";
    std::fs::write(dir.join("spec.toml"), spec).unwrap();
    let o = suite(&["check", "spec.toml", "--no-mcap", "--out", "res"], dir);
    let out = text(&o);
    assert_eq!(o.status.code(), Some(1), "{out}");
    assert!(out.contains("H = 0.7 is below Lemma 2's bound 0.9600"), "{out}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("res/summary.json")).unwrap()).unwrap();
    let l = &run(&s, "C3")["lemma2"];
    assert_eq!(l["holds"], false);
    // max(1.8·1.2 − 1.2, −1.1 + 1.9·1) = 0.96 (break points), widths max(0.8, 0.8) = 0.8.
    assert!((l["bound"].as_f64().unwrap() - 0.96).abs() < 1e-9, "{l}");
}

#[test]
fn an_actuator_that_clips_is_warned_and_its_saturation_counted() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let xml = std::fs::read_to_string(support::repo("models/gantry.xml"))
        .unwrap()
        .replace(
            r#"<motor name="y_motor" joint="y" gear="31" ctrllimited="false"/>"#,
            r#"<motor name="y_motor" joint="y" gear="31" ctrllimited="true" ctrlrange="-1.5 1.5"/>"#,
        );
    assert!(xml.contains("ctrlrange"));
    std::fs::write(dir.join("clipped.xml"), xml).unwrap();
    std::fs::write(
        dir.join("clipped.toml"),
        "name = \"clipped\"\nmodel = \"clipped.xml\"\nduration = 4.0\nmetric_period = 1.0\n[[controllers]]\nkind = \"c3\"\n",
    )
    .unwrap();
    let o = suite(&["run", "clipped.toml", "--out", "res", "--no-mcap"], dir);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    assert!(out.contains("actuator 'y_motor' ctrlrange = [-1.5, 1.5]"), "{out}");
    assert!(out.contains("actuator 'y_motor' saturated"), "{out}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("res/summary.json")).unwrap()).unwrap();
    let sat = &run(&s, "C3")["saturation"];
    assert!(
        sat["ticks"].as_u64().unwrap() > 0 && sat["first_t"].as_f64().unwrap() >= 0.0,
        "{sat}"
    );
}

#[test]
fn the_built_in_default_files_unpack_into_a_folder_that_runs_like_the_checkout() {
    let tmp = tempfile::tempdir().unwrap();
    let d = gantry_suite::Defaults::unpack_into(tmp.path());
    let files: Vec<&str> = gantry_suite::Defaults::built_in_files().collect();
    for f in [
        "models/gantry.xml",
        "models/stage_1axis.xml",
        "scenarios/exp1.toml",
        "scenarios/exp2.toml",
        "specs/paper.toml",
        "scenarios/hardware_like.toml",
    ] {
        assert!(files.contains(&f), "{f} is not built in: {files:?}");
    }
    for f in &files {
        assert_eq!(
            std::fs::read(tmp.path().join(f)).unwrap(),
            std::fs::read(support::repo(f)).unwrap(),
            "{f}"
        );
    }
    // A scenario of the unpacked folder loads with its relative model path, and the spec too.
    let ctx = harness::setup::experiment::Context::new(harness::rust_ctrl::Registry::builtin(), d.model.clone());
    let e = harness::setup::experiment::Experiment::load(&d.scenarios.join("exp1.toml"), &ctx, &Default::default())
        .unwrap();
    assert!(e.model_path.starts_with(tmp.path()));
    harness::judge::check::Spec::load(&d.spec, &ctx).unwrap();
    // Unpacking again leaves identical files alone.
    gantry_suite::Defaults::unpack_into(tmp.path());
}
