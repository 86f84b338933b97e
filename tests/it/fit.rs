//! `gantry-suite fit` end to end, as a lab would use it: an excitation written by `excite`,
//! recorded by the suite on a stage with known non-default values (examples/fit/), fitted
//! from the default gantry's values, checked on a held-out run; a payload's mass recovered
//! and the fitted twin passing `check`; bad recordings refused naming row, column and fix;
//! an interrupted fit exiting 130 with nothing written.
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use crate::support::{self, Ran, suite};

/// `gantry-suite ARGS` in `dir`, which must exit 0.
fn ok(dir: &Path, args: &[&str]) -> Ran {
    suite(args, dir).ok()
}

/// examples/fit/ copied into a fresh folder (its model path made absolute), with the
/// excitation written and both recordings made, as the README's steps do.
fn recorded() -> (tempfile::TempDir, PathBuf) {
    recorded_with_seed(11)
}

/// [`recorded`] with the encoder's noise drawn from `seed` (the example's is 11).
fn recorded_with_seed(seed: u64) -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_path_buf();
    for f in [
        "base.toml",
        "fit.toml",
        "stage_truth.toml",
        "stage_truth.xml",
        "stage_heldout.toml",
    ] {
        std::fs::copy(support::repo(&format!("examples/fit/{f}")), dir.join(f)).unwrap();
    }
    let truth = std::fs::read_to_string(dir.join("stage_truth.toml")).unwrap();
    assert!(
        truth.contains("\nseed = 11\n"),
        "examples/fit/stage_truth.toml's [sensor] seed"
    );
    std::fs::write(
        dir.join("stage_truth.toml"),
        truth.replace("\nseed = 11\n", &format!("\nseed = {seed}\n")),
    )
    .unwrap();
    ok(&dir, &["excite", "base.toml", "--out", "excite.csv"]);
    ok(&dir, &["run", "stage_truth.toml", "--out", "r1"]);
    ok(&dir, &["run", "stage_heldout.toml", "--out", "r2"]);
    std::fs::create_dir_all(dir.join("rec")).unwrap();
    std::fs::copy(dir.join("r1/stage_record_PD.mcap"), dir.join("rec/train.mcap")).unwrap();
    std::fs::copy(dir.join("r2/stage_heldout_C3.mcap"), dir.join("rec/heldout.mcap")).unwrap();
    (tmp, dir)
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn param<'a>(fit: &'a serde_json::Value, key: &str) -> &'a serde_json::Value {
    fit["params"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["key"] == key)
        .unwrap()
}

fn rms(fit: &serde_json::Value, role: &str, field: &str) -> f64 {
    fit["recordings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["role"] == role)
        .unwrap()[field]
        .as_f64()
        .unwrap()
}

/// The example stage's values (examples/fit/stage_truth.*) and the relative error each may
/// end with: 1 % for mass, damping and the dead-zone, 5 % for the friction's shape.
const TRUTH: [(&str, f64, f64); 9] = [
    ("model.body.y_carriage.mass", 17.0, 0.01),
    ("model.joint.y.damping", 19.0, 0.01),
    ("dead_zone.b_r", 1.1, 0.01),
    ("dead_zone.m_l", 0.95, 0.01),
    ("dead_zone.b_l", -1.3, 0.01),
    ("model.joint.y.frictionloss", 5.2, 0.05),
    ("effects.friction.static_ratio", 1.5, 0.05),
    ("effects.friction.stribeck_velocity", 0.002, 0.05),
    ("effects.cogging.amplitude", 0.8, 0.05),
];

/// With the encoder's noise of seed 41 the first phase (the parameters alone, from the
/// estimated starts) ends lower at 0 ticks of delay than at the true one, on a plateau; the
/// screening with the starts corrected still chooses one tick. Only the choice is checked,
/// so the fit is cut short after it.
#[test]
fn the_delay_is_chosen_with_the_starts_corrected_where_the_first_phase_alone_would_miss_it() {
    let (_tmp, dir) = recorded_with_seed(41);
    let text = std::fs::read_to_string(dir.join("fit.toml")).unwrap() + "\n[optimizer]\nmax_iterations = 30\n";
    std::fs::write(dir.join("short.toml"), text).unwrap();
    let o = ok(&dir, &["fit", "short.toml", "--out", "short"]);
    let fit = json(&dir.join("short/fit.json"));
    let rows = fit["integer_screening"].as_array().unwrap();
    let cost = |i: usize, k: &str| rows[i][k].as_f64().unwrap();
    assert_eq!(rows.len(), 3, "{rows:?}");
    assert!(
        cost(0, "cost") < cost(1, "cost"),
        "the first phase alone prefers 0 ticks here: {rows:?}"
    );
    assert!(
        cost(1, "shooting_cost") < cost(0, "shooting_cost").min(cost(2, "shooting_cost")),
        "{rows:?}"
    );
    assert_eq!(param(&fit, "effects.delay")["value"].as_f64(), Some(1.0), "the delay");
    assert!(String::from_utf8_lossy(&o.stderr).contains("chose effects.delay = 1"));
}

#[test]
fn a_stage_recorded_by_the_suite_is_recovered_and_its_held_out_run_predicted() {
    let (_tmp, dir) = recorded();
    let o = ok(&dir, &["fit", "fit.toml", "--out", "fit"]);
    let fit = json(&dir.join("fit/fit.json"));
    let (inside, inside_statistical) = intervals_holding_the_truth(&fit);
    assert_eq!(param(&fit, "effects.delay")["value"].as_f64(), Some(1.0), "the delay");
    // Why it stopped, consistent with `converged` (this one on a stalled model, its step
    // left in the intervals).
    let stop = fit["stop"].as_str().unwrap();
    assert!(["converged", "stalled"].contains(&stop), "stop = {stop}");
    assert_eq!(fit["converged"].as_bool(), Some(true));
    println!("the optimiser's stop: {stop}");
    println!(
        "the truth inside the 95 % interval for {inside} of {} parameters ({inside_statistical} inside the statistical one alone)",
        TRUTH.len()
    );
    // On this recording every one (the cogging's at 1.93 of 1.96 standard errors); on
    // other noise seeds not (README, "What it does not do yet").
    assert_eq!(inside, TRUTH.len(), "the truth inside every interval");
    // The true plant, replayed the same way (the base is the stage itself, nothing moved).
    std::fs::write(
        dir.join("truth_fit.toml"),
        std::fs::read_to_string(dir.join("fit.toml"))
            .unwrap()
            .replace("base = \"base.toml\"", "base = \"stage_truth.toml\"")
            + "\n[optimizer]\nmax_iterations = 0\n",
    )
    .unwrap();
    let text = std::fs::read_to_string(dir.join("truth_fit.toml")).unwrap();
    let text = text
        .lines()
        .filter(|l| !l.starts_with('"') || l.starts_with("\"model.joint.y.damping\""))
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.join("truth_fit.toml"), text).unwrap();
    ok(&dir, &["fit", "truth_fit.toml", "--out", "truth"]);
    // That base follows a table reference beside it (excite.csv): its fitted.toml finds it
    // from its own folder, as it finds fitted.xml.
    let fitted = std::fs::read_to_string(dir.join("truth/fitted.toml")).unwrap();
    assert!(fitted.contains("file = \"../excite.csv\""), "{fitted}");
    ok(&dir.join("truth"), &["run", "fitted.toml", "--out", "run"]);
    let truth = json(&dir.join("truth/fit.json"));
    let (fitted, true_plant) = (
        rms(&fit, "validate", "rms_after_um"),
        rms(&truth, "validate", "rms_before_um"),
    );
    println!(
        "held out: the base {:.3} µm, fitted {fitted:.3} µm, the true plant {true_plant:.3} µm ({:.3}x)",
        rms(&fit, "validate", "rms_before_um"),
        fitted / true_plant
    );
    assert!(
        fitted <= 1.2 * true_plant,
        "held out {fitted} µm against the true plant's {true_plant} µm"
    );
    // With each segment's start fitted to it, the plant's own error: the true plant's is the
    // encoder's noise and steps (0.52 µm), and so must the fitted twin's be.
    let (fitted_s, true_s) = (
        rms(&fit, "validate", "rms_after_starts_fitted_um"),
        rms(&truth, "validate", "rms_after_starts_fitted_um"),
    );
    println!("held out, the starts fitted: fitted {fitted_s:.3} µm, the true plant {true_s:.3} µm");
    assert!(
        fitted_s <= 1.2 * true_s && true_s < 0.6 && true_s < fitted / 10.0,
        "held out with the starts fitted {fitted_s} µm against the true plant's {true_s} µm"
    );
    // Predicted from the state observed over the 50 ms before each segment: within 1.2x the
    // true plant's, and the observer takes most of the estimate's error away (14.9 -> 0.57).
    let (fitted_o, true_o) = (
        rms(&fit, "validate", "rms_after_observed_um"),
        rms(&truth, "validate", "rms_after_observed_um"),
    );
    println!("held out, observed: fitted {fitted_o:.3} µm, the true plant {true_o:.3} µm");
    assert!(
        fitted_o <= 1.2 * true_o && true_o < true_plant / 5.0,
        "held out observed {fitted_o} µm against the true plant's {true_o} µm (from the estimates {true_plant})"
    );
    // Start corrections held to a bound far below the estimates' error: the fit says so,
    // naming the key to raise.
    let tight = std::fs::read_to_string(dir.join("truth_fit.toml"))
        .unwrap()
        .replace("\nsegment = ", "\nstart_bound = [1e-9, 1e-7]\nsegment = ");
    std::fs::write(dir.join("tight.toml"), tight).unwrap();
    let tight = ok(&dir, &["fit", "tight.toml", "--out", "tight"]);
    let err = String::from_utf8_lossy(&tight.stderr);
    assert!(
        err.contains("ended on [replay] start_bound = [0.000000001, 0.0000001]"),
        "{err}"
    );
    let quiet = String::from_utf8_lossy(&o.stderr);
    assert!(!quiet.contains("start_bound"), "the example's own fit: {quiet}");
    written_files_hold_the_fit(&dir, &fit);
    ok(&dir, &["run", "fit/fitted.toml", "--out", "refit", "--no-mcap"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("converged"), "{out}");
}

/// Each of [`TRUTH`]'s parameters recovered within its tolerance, printed with its interval:
/// how many intervals hold the truth (the reported one, and the statistical one alone).
fn intervals_holding_the_truth(fit: &serde_json::Value) -> (usize, usize) {
    let (mut inside, mut inside_statistical) = (0, 0);
    for (key, truth, tol) in TRUTH {
        let p = param(fit, key);
        let v = p["value"].as_f64().unwrap();
        let se = p["std_error"].as_f64().unwrap();
        let (stat, remaining) = (
            p["std_error_statistical"].as_f64().unwrap(),
            p["remaining"].as_f64().unwrap(),
        );
        assert_eq!(se, stat.hypot(remaining), "{key}: the standard error counts both");
        let ci = p["interval_95"].as_array().unwrap();
        let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
        let err = (v - truth).abs() / truth.abs();
        let z = (v - truth).abs() / se;
        println!(
            "{key:<36} truth {truth:>9} fitted {v:>12.6} error {:>7.4} % interval [{lo:.6}, {hi:.6}] {z:.1} std. errors off",
            100.0 * err
        );
        assert!(
            err < tol,
            "{key}: {v} against {truth}: {:.3} % > {:.0} %",
            100.0 * err,
            100.0 * tol
        );
        if lo <= truth && truth <= hi {
            inside += 1;
        }
        if (v - truth).abs() <= 1.96 * stat {
            inside_statistical += 1;
        }
    }
    (inside, inside_statistical)
}

/// What a fit writes: its files, the replay's CSV, and fitted.xml to 15 digits.
fn written_files_hold_the_fit(dir: &Path, fit: &serde_json::Value) {
    // What it wrote, and fitted.toml runs as it is.
    for f in [
        "fit.json",
        "fitted.toml",
        "fitted.xml",
        "fit.html",
        "replay/train.csv",
        "replay/heldout.csv",
    ] {
        assert!(dir.join("fit").join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(dir.join("fit/replay/heldout.csv")).unwrap();
    assert!(csv.starts_with("t,x_measured,x_sim,segment\n"));
    // fitted.xml holds the fitted values to 15 digits, not MuJoCo's default six.
    let xml = std::fs::read_to_string(dir.join("fit/fitted.xml")).unwrap();
    let joint = &xml[xml.find("<joint name=\"y\"").expect("joint y")..];
    let written: f64 = joint["<joint name=\"y\" damping=\"".len()..]
        .split('"')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let fitted = param(fit, "model.joint.y.damping")["value"].as_f64().unwrap();
    assert!(
        (written - fitted).abs() <= 1e-13 * fitted,
        "fitted.xml {written}, fit.json {fitted}"
    );
}

#[test]
fn a_payloads_mass_is_recovered_and_the_fitted_twin_passes_check() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let text = std::fs::read_to_string(support::repo("scenarios/load_y_2p5kg.toml")).unwrap();
    let text = text.replace(
        "../models/gantry.xml",
        &support::repo("models/gantry.xml").display().to_string(),
    );
    std::fs::write(dir.join("truth.toml"), &text).unwrap();
    std::fs::write(dir.join("base.toml"), text.replace("mass = 2.5", "mass = 1.0")).unwrap();
    ok(dir, &["run", "truth.toml", "--out", "rec"]);
    let fit_file = "name = \"payload\"\nbase = \"base.toml\"\n\
        [[recordings]]\nfile = \"rec/load_y_2p5kg_C3.mcap\"\ncolumns = { t = \"t\", command = \"v\", position = \"q\" }\n\
        [params]\n\"payloads[0].mass\" = [0.1, 5.0]\n[replay]\nsegment = 0.1\n";
    std::fs::write(dir.join("fit.toml"), fit_file).unwrap();
    ok(dir, &["fit", "fit.toml", "--out", "f1", "--jobs", "1"]);
    ok(dir, &["fit", "fit.toml", "--out", "f2", "--jobs", "2"]);
    let (a, b) = (json(&dir.join("f1/fit.json")), json(&dir.join("f2/fit.json")));
    let m = param(&a, "payloads[0].mass")["value"].as_f64().unwrap();
    println!("payload: fitted {m:.6} kg against 2.5 kg");
    assert!((m - 2.5).abs() < 0.025, "{m}");
    // The same on one thread as on two, bit for bit (all but the wall time and threads).
    for k in ["params", "correlation", "recordings", "trace", "iterations", "replays"] {
        assert_eq!(a[k], b[k], "{k}");
    }
    std::fs::write(
        dir.join("spec.toml"),
        "name = \"fitted\"\ntitle = \"the fitted twin\"\n[[scenarios]]\nfile = \"f1/fitted.toml\"\n\
         [[bars]]\nname = \"C3's estimates within 3 % of the fitted twin's truth\"\nscenario = \"payload_fitted\"\n\
         controller = \"C3\"\nmetric = \"estimate_error_pct\"\nmax = 3.0\n",
    )
    .unwrap();
    let o = ok(dir, &["check", "spec.toml", "--out", "chk", "--no-mcap"]);
    println!("{}", String::from_utf8_lossy(&o.stdout));
    interrupted_fit_writes_nothing(dir);
}

/// Ctrl-C once the fit has begun, into the folder of an earlier fit: exit 130, the reason
/// on stderr, and the earlier fit.json gone (a fit writes at the end only, fit.json last),
/// so no folder looks complete that is not.
fn interrupted_fit_writes_nothing(dir: &Path) {
    let f3 = dir.join("f3");
    std::fs::create_dir(&f3).unwrap();
    std::fs::copy(dir.join("f1/fit.json"), f3.join("fit.json")).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_gantry-suite"))
        .args(["fit", "fit.toml", "--out", "f3", "--jobs", "1"])
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let first = lines.next().expect("a progress line").unwrap();
    assert!(first.contains("the parameters alone"), "{first}");
    support::signal(&child, libc::SIGINT);
    let rest: Vec<String> = lines.map(Result::unwrap).collect();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{status:?}: {rest:?}");
    assert!(rest.iter().any(|l| l.contains("nothing was written")), "{rest:?}");
    let left: Vec<_> = std::fs::read_dir(dir.join("f3")).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
}

/// A good CSV of `n` rows (t, v, x) at Ts inside the travel.
fn csv(n: usize, edit: impl Fn(usize, &mut [String; 3])) -> String {
    let mut s = String::from("t,v,x\n");
    for k in 0..n {
        let mut row = [
            format!("{:.6}", k as f64 * 2e-4),
            format!("{:.6}", 1.5 * (k as f64 * 1e-3).sin()),
            format!("{:.9}", 0.21 + 1e-3 * (k as f64 * 1e-3).sin()),
        ];
        edit(k, &mut row);
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

#[test]
fn bad_recordings_are_refused_naming_the_file_the_row_and_the_fix() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let base = std::fs::read_to_string(support::repo("examples/fit/base.toml"))
        .unwrap()
        .replace(
            "../../models/gantry.xml",
            &support::repo("models/gantry.xml").display().to_string(),
        );
    std::fs::write(dir.join("base.toml"), base).unwrap();
    let cases: Vec<(&str, String, &str, Vec<&str>)> = vec![
        (
            "uneven",
            csv(3000, |k, r| {
                if k >= 1000 {
                    r[0] = format!("{:.6}", k as f64 * 2e-4 + 0.6e-4);
                }
            }),
            "",
            vec!["row 1002", "not one period", "resample"],
        ),
        (
            "gap",
            csv(3000, |k, r| {
                r[0] = format!("{:.6}", (k + 10 * usize::from(k >= 1500)) as f64 * 2e-4)
            }),
            "",
            vec!["gap", "row 1502", "split the recording"],
        ),
        (
            "nan",
            csv(3000, |k, r| {
                if k == 700 {
                    r[1] = "NaN".into()
                }
            }),
            "",
            vec!["row 702", "column 'v'", "not a finite number"],
        ),
        (
            "short",
            csv(300, |_, _| {}),
            "",
            vec!["300 rows", "one segment", "record longer"],
        ),
        (
            "column",
            csv(3000, |_, _| {}),
            "columns = { position = \"pos\" }",
            vec!["no column 'pos'", "t, v, x", "columns.position"],
        ),
        (
            "units",
            csv(3000, |k, r| r[2] = format!("{:.6}", 210.0 + (k as f64 * 1e-3).sin())),
            "",
            vec!["row 2", "outside the travel", "units.position"],
        ),
    ];
    for (name, text, extra, expect) in cases {
        let file = format!("{name}.csv");
        std::fs::write(dir.join(&file), text).unwrap();
        std::fs::write(
            dir.join("fit.toml"),
            format!(
                "name = \"bad\"\nbase = \"base.toml\"\n[[recordings]]\nfile = \"{file}\"\n{extra}\n[params]\n\"model.joint.y.damping\" = [8.0, 30.0]\n[replay]\nsegment = 0.1\n"
            ),
        )
        .unwrap();
        let out = dir.join(format!("out_{name}"));
        let o = suite(&["fit", "fit.toml", "--out", out.to_str().unwrap()], dir);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(&file), "{name}: the file: {err}");
        for e in expect {
            assert!(err.contains(e), "{name}: {e:?} in {err}");
        }
        assert!(!out.join("fit.json").exists(), "{name}: nothing written");
    }
    // A start bound that is not a positive number: the fit file's key, exit 2.
    std::fs::write(dir.join("good.csv"), csv(3000, |_, _| {})).unwrap();
    std::fs::write(
        dir.join("fit.toml"),
        "name = \"bad\"\nbase = \"base.toml\"\n[[recordings]]\nfile = \"good.csv\"\n[params]\n\"model.joint.y.damping\" = [8.0, 30.0]\n[replay]\nsegment = 0.1\nstart_bound = [0.0, 1e-3]\n",
    )
    .unwrap();
    let o = suite(&["fit", "fit.toml", "--out", "out_bound"], dir);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("fit.toml") && err.contains("replay.start_bound[0]") && err.contains("above 0"),
        "{err}"
    );
    assert!(!dir.join("out_bound/fit.json").exists());
}
