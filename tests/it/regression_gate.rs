//! Regression gates: `check --baseline DIR` passes against its own previous result folder,
//! and fails, naming the run and the metric, against a baseline in which Experiment I's C3
//! tracked 20 % better; a run the baseline lacks is new, not a failure.
use std::path::Path;

use crate::support;

/// `gantry-suite check specs/paper.toml ARGS` in `dir`.
fn check(args: &[&str], dir: &Path) -> (Option<i32>, String) {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/paper.toml");
    let mut all = vec!["check", spec.to_str().unwrap(), "--no-mcap"];
    all.extend(args);
    suite(&all, dir)
}

/// `gantry-suite ARGS` in `dir`: the exit code and stdout followed by stderr (never a panic).
fn suite(args: &[&str], dir: &Path) -> (Option<i32>, String) {
    let r = support::suite(args, dir);
    (r.code(), r.text())
}

#[test]
fn a_baseline_gates_what_got_worse() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let (code, text) = check(&["--out", "first"], d);
    assert_eq!(code, Some(0), "{text}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("first/summary.json")).unwrap()).unwrap();
    let runs = summary["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 15, "every run of the spec, under each substep count");
    assert!(
        runs.iter()
            .all(|r| r["metrics"]["rms_um"].is_f64() && r["substeps"].is_u64())
    );
    assert_eq!(summary["bars"].as_array().unwrap().len(), 28);

    // Against itself: nothing is worse.
    let (code, text) = check(&["--out", "second", "--baseline", "first"], d);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("no metric worse than before"), "{text}");

    // A baseline where Exp. I's C3 tracked 20 % better (‖e‖₂), with one substep.
    let mut better = summary.clone();
    for r in better["runs"].as_array_mut().unwrap() {
        if r["experiment"] == "exp1" && r["controller"] == "C3" && r["substeps"] == 1 {
            let lower = r["rms_um"].as_f64().unwrap() * 0.8;
            r["rms_um"] = lower.into();
            r["metrics"]["rms_um"] = lower.into();
        }
    }
    std::fs::create_dir_all(d.join("better")).unwrap();
    std::fs::write(d.join("better/summary.json"), serde_json::to_string(&better).unwrap()).unwrap();
    let (code, text) = check(&["--out", "third", "--baseline", "better"], d);
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("1 of") && text.contains("exp1 C3 rms_um [substeps=1]"),
        "{text}"
    );
    // check.html: a real page with the bars, the comparison (the worse figure in red), the
    // headroom chart and each scenario's figures, embedded.
    let html = std::fs::read_to_string(d.join("third/check.html")).unwrap();
    for id in [
        "bars",
        "baseline",
        "tracking",
        "estimates-exp1-C3-s1",
        "estimates-exp1-C3-s4",
    ] {
        assert!(html.contains(&format!("<table id=\"{id}\"")), "no table {id}");
    }
    assert!(html.contains("Bars: 28 of 28 pass") && html.contains("class=\"fail\">FAIL"));
    assert!(html.contains("check_headroom.svg") && html.contains("exp1_C3_estimates.svg"));
    let pngs = html.matches("src=\"data:image/png;base64,").count();
    let on_disk = std::fs::read_dir(d.join("third"))
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "png"))
        .count();
    assert!(pngs == on_disk && pngs > 10, "{pngs} figures embedded, {on_disk} drawn");
    let junit = std::fs::read_to_string(d.join("third/junit.xml")).unwrap();
    assert!(
        junit.contains("baseline.exp1.C3") && junit.contains("<failure message=\"rms_um: before"),
        "{junit}"
    );
    // Within the spec's own tolerance for rms_um (8 %, argued in specs/paper.toml's
    // [baseline], which overrides --tolerance for the metrics it names): 5 % better passes.
    let mut slightly = summary.clone();
    for r in slightly["runs"].as_array_mut().unwrap() {
        if r["experiment"] == "exp1" && r["controller"] == "C3" && r["substeps"] == 1 {
            let lower = r["metrics"]["rms_um"].as_f64().unwrap() * 0.95;
            r["metrics"]["rms_um"] = lower.into();
        }
    }
    std::fs::create_dir_all(d.join("slightly")).unwrap();
    std::fs::write(
        d.join("slightly/summary.json"),
        serde_json::to_string(&slightly).unwrap(),
    )
    .unwrap();
    let (code, text) = check(&["--out", "fourth", "--baseline", "slightly"], d);
    assert_eq!(code, Some(0), "{text}");

    // A baseline without the outside-Ω scenario: its run is new, not a failure.
    let mut fewer = summary.clone();
    fewer["runs"]
        .as_array_mut()
        .unwrap()
        .retain(|r| r["experiment"] != "outside_omega");
    std::fs::create_dir_all(d.join("fewer")).unwrap();
    std::fs::write(d.join("fewer/summary.json"), serde_json::to_string(&fewer).unwrap()).unwrap();
    let (code, text) = check(&["--out", "fifth", "--baseline", "fewer"], d);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("outside_omega C3") && text.contains("new run"), "{text}");

    // Not a result folder: exit 2, naming it.
    let (code, text) = check(&["--out", "sixth", "--baseline", "nowhere"], d);
    assert_eq!(code, Some(2), "{text}");
    assert!(text.contains("nowhere"), "{text}");
}

/// `diff`: two runs of one scenario are the same (exit 0); two controllers' logs differ,
/// with the tick where their error traces part and a figure (exit 1).
#[test]
fn diff_shows_what_changed_and_where_the_traces_part() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(
        d.join("short.toml"),
        "name = \"short\"\nduration = 1.0\nmetric_period = 0.5\n[[controllers]]\nkind = \"c3\"\n[[controllers]]\nkind = \"c4\"\n",
    )
    .unwrap();
    for out in ["a", "b"] {
        assert_eq!(suite(&["run", "short.toml", "--out", out], d).0, Some(0));
    }
    let (code, text) = suite(&["diff", "a", "b"], d);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("no metric worse than before (17 compared"), "{text}");
    let (code, text) = suite(&["diff", "a/short_C3.mcap", "b/short_C3.mcap", "--out", "same"], d);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("never differ by more than 0.01 µm"), "{text}");
    let (code, text) = suite(&["diff", "a/short_C3.mcap", "a/short_C4.mcap", "--out", "other"], d);
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("the error traces part at tick") && text.contains("rms_um"),
        "{text}"
    );
    assert!(d.join("other/diff_errors.png").is_file() && d.join("other/diff_errors.svg").is_file());
    let (code, text) = suite(&["diff", "a", "a/short_C3.mcap"], d);
    assert_eq!(code, Some(2), "{text}");
    // Under another physics step every run is still one run: compared, the two counts said.
    assert_eq!(
        suite(&["run", "short.toml", "--out", "two", "--substeps", "2"], d).0,
        Some(0)
    );
    let (code, text) = suite(&["diff", "a", "two"], d);
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("short C3: 1 physics substep(s) per period in A, 2 in B: compared as one run")
            && !text.contains("only in A")
            && !text.contains("[substeps="),
        "{text}"
    );
    let (code, text) = suite(&["diff", "a/short_C3.mcap", "two/short_C3.mcap", "--out", "steps"], d);
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("A ran with 1 physics substep(s) per period, B with 2") && !text.contains("[substeps=1]"),
        "{text}"
    );
    // A run in one folder only: nothing of it compared, said, and exit 3.
    std::fs::write(
        d.join("c3.toml"),
        "name = \"short\"\nduration = 1.0\nmetric_period = 0.5\n[[controllers]]\nkind = \"c3\"\n",
    )
    .unwrap();
    assert_eq!(suite(&["run", "c3.toml", "--out", "c3", "--no-mcap"], d).0, Some(0));
    let (code, text) = suite(&["diff", "a", "c3"], d);
    assert_eq!(code, Some(3), "{text}");
    assert!(
        text.contains("only in A: short C4") && text.contains("1 run(s) are only in A and 0 only in B"),
        "{text}"
    );
}

/// The figures committed in specs/baselines/ hold: every run of both specs is within the
/// spec's argued tolerances of its baseline (`.ci/run` checks the same), and a baseline
/// written now has the same runs and metric names as the committed one.
#[test]
fn the_committed_baselines_hold() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().unwrap();
    for spec in ["paper", "mechanisms"] {
        let committed = root.join(format!("specs/baselines/{spec}.json"));
        let fresh = tmp.path().join(format!("{spec}.json"));
        let (code, text) = suite(
            &[
                "check",
                root.join(format!("specs/{spec}.toml")).to_str().unwrap(),
                "--no-mcap",
                "--out",
                spec,
                "--baseline",
                committed.to_str().unwrap(),
                "--save-baseline",
                fresh.to_str().unwrap(),
            ],
            tmp.path(),
        );
        assert_eq!(code, Some(0), "{text}");
        assert!(text.contains("no metric worse than before"), "{text}");
        let keys = |p: &Path| -> Vec<(String, String, u64, Vec<String>)> {
            let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
            v["runs"]
                .as_array()
                .unwrap()
                .iter()
                .map(|r| {
                    (
                        r["experiment"].as_str().unwrap().to_string(),
                        r["controller"].as_str().unwrap().to_string(),
                        r["substeps"].as_u64().unwrap(),
                        r["metrics"].as_object().unwrap().keys().cloned().collect(),
                    )
                })
                .collect()
        };
        assert_eq!(
            keys(&committed),
            keys(&fresh),
            "{spec}: regenerate with --save-baseline"
        );
    }
}
