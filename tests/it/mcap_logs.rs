//! MCAP logs: `review` recomputes a run's metrics from its log alone, equal to the summary
//! bit for bit; a file cut short is reported incomplete with how far it reaches; the same
//! scenario gives byte-identical logs; Ctrl-C finishes the logs properly; and the official
//! `mcap` Python package reads every message (a reader no one here wrote).
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::support;

const SHORT: &str = "name = \"short\"\nduration = 2.0\nmetric_period = 1.0\n[[controllers]]\nkind = \"c3\"\n[[controllers]]\nkind = \"c4\"\n";

/// Runs [`SHORT`] into `dir/out`, its logs' times from a fixed origin (`SOURCE_DATE_EPOCH`),
/// so that two runs' logs can be compared byte for byte.
fn run_short(dir: &Path, out: &str) -> PathBuf {
    let f = dir.join("short.toml");
    std::fs::write(&f, SHORT).unwrap();
    let out = dir.join(out);
    let o = support::command()
        .arg("run")
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .env("SOURCE_DATE_EPOCH", "1765670400")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

fn review_json(file: &Path) -> (Option<i32>, serde_json::Value) {
    let o = support::command()
        .arg("review")
        .arg(file)
        .arg("--json")
        .output()
        .unwrap();
    let v = serde_json::from_slice(&o.stdout).unwrap_or(serde_json::Value::Null);
    (o.status.code(), v)
}

#[test]
fn review_recomputes_the_summary_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_short(dir.path(), "o");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for run in summary["runs"].as_array().unwrap() {
        let log = out.join(run["mcap"].as_str().unwrap());
        let (code, r) = review_json(&log);
        assert_eq!(code, Some(0), "{r}");
        assert_eq!(r["complete"], true);
        for key in ["rms_um", "max_um", "rms_measured_um", "max_measured_um"] {
            let (a, b) = (run[key].as_f64().unwrap(), r[key].as_f64().unwrap());
            assert_eq!(a.to_bits(), b.to_bits(), "{key}: summary {a} vs review {b}");
        }
        assert_eq!(run["final_estimates"], r["final_estimates"]);
        assert_eq!(r["ticks"], 10_000);
    }
    // And the figures can be regenerated from the log alone.
    let plots = dir.path().join("plots");
    let o = support::command()
        .arg("review")
        .arg(out.join("short_C3.mcap"))
        .arg("--plots")
        .arg(&plots)
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(plots.join("short_errors.png").is_file() && plots.join("short_C3_estimates.svg").is_file());
}

#[test]
fn a_log_cut_short_is_reported_incomplete_with_how_far_it_reaches() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_short(dir.path(), "o");
    let bytes = std::fs::read(out.join("short_C3.mcap")).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 6 / 10]).unwrap();
    let o = support::command().arg("review").arg(&cut).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{text}");
    assert!(
        text.contains("INCOMPLETE") && text.contains("no summary section") && text.contains("reaches t ="),
        "{text}"
    );
    let (_, r) = review_json(&cut);
    assert_eq!(r["complete"], false);
    let reach = r["reaches_t"].as_f64().unwrap();
    assert!(reach > 0.3 && reach < 1.9, "reaches {reach} s of 2 s");
    // Not an MCAP at all: an error (exit 2) naming the file.
    let junk = dir.path().join("junk.mcap");
    std::fs::write(&junk, b"hello").unwrap();
    let o = support::command().arg("review").arg(&junk).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("junk.mcap"));
}

#[test]
fn the_same_scenario_gives_byte_identical_logs_and_summaries() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (run_short(dir.path(), "a"), run_short(dir.path(), "b"));
    for f in ["short_C3.mcap", "short_C4.mcap", "summary.json"] {
        let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap());
        assert!(x == y, "{f} differs between two runs of the same scenario");
    }
}

#[test]
fn ctrl_c_finishes_the_logs_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let r = support::signal_a_long_run(dir.path(), "INT", false, false);
    let err = String::from_utf8_lossy(&r.output.stderr);
    assert_eq!(r.output.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupt"), "{err}");
    let text =
        String::from_utf8_lossy(&support::command().arg("review").arg(&r.log).output().unwrap().stdout).to_string();
    assert!(
        text.contains("run_end status: interrupted") && text.contains("finished"),
        "{text}"
    );
    // The summary says the run was stopped: no figures of it.
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(r.out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["runs"][0]["status"], "stopped", "{s}");
    assert!(s["runs"][0].get("rms_um").is_none(), "{s}");
}

/// Ctrl-C while the first of two runs goes, one at a time: what the command says it wrote is
/// what the folder holds, the second run is `not_started` with no log (not "done", not
/// "stopped at step 0"), and `review` refuses a log without ticks, naming why.
#[test]
fn a_run_that_never_started_is_not_started_and_the_counts_are_the_folders() {
    let dir = tempfile::tempdir().unwrap();
    let r = support::signal_a_long_run(dir.path(), "INT", false, true);
    let (out, err) = (
        String::from_utf8_lossy(&r.output.stdout),
        String::from_utf8_lossy(&r.output.stderr),
    );
    assert_eq!(r.output.status.code(), Some(130), "{err}");
    let logs: Vec<_> = std::fs::read_dir(&r.out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
        .collect();
    assert_eq!(logs, std::slice::from_ref(&r.log), "only C3 logged");
    assert!(out.contains(&format!("and {} MCAP logs", logs.len())), "{out}");
    assert!(err.contains("C4 NOT_STARTED") && !err.contains("C4 done"), "{err}");
    let runs = support::runs(&r.out);
    let c4 = support::record(&runs, "C4");
    assert_eq!(c4["status"], "not_started", "{c4}");
    assert!(c4["mcap"].is_null() && c4["step"].is_null(), "{c4}");
    assert_eq!(support::record(&runs, "C3")["status"], "stopped");
    // A log cut before its first tick: no figures to recompute, said, exit 2.
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &std::fs::read(&r.log).unwrap()[..30_000]).unwrap();
    let o = support::Suite::new().arg("review").arg(&cut).run().exits(2);
    assert!(o.stderr_text().contains("no ticks logged"), "{o}");
}

/// The official reader. `cargo test` skips this (saying so) when Python or the package is
/// missing; under CI (CI=true, where .ci/run installs it into a venv) it never skips.
#[test]
fn official_python_mcap_reads_every_message() {
    let python = std::env::var("GANTRY_PYTHON").unwrap_or_else(|_| "python3".into());
    let has = Command::new(&python)
        .args(["-c", "import mcap.reader"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has {
        assert!(
            std::env::var("CI").is_err(),
            "CI must run the interop test: no `mcap` package for {python} (set GANTRY_PYTHON)"
        );
        eprintln!(
            "SKIPPED official_python_mcap_reads_every_message: `{python}` lacks the `mcap` package (pip install mcap, or set GANTRY_PYTHON)"
        );
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = run_short(dir.path(), "o");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/interop/read_mcap.py");
    // Per tick: the five signal topics and /tracking_error; /truth once per 2500-tick chunk,
    // /tf at 100 Hz (every 50th tick).
    for (file, topics) in [("short_C3.mcap", 6), ("short_C4.mcap", 6)] {
        let o = Command::new(&python).arg(&script).arg(out.join(file)).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let counts = v["counts"].as_object().unwrap();
        assert_eq!(counts.len(), topics + 2, "{v}");
        for (topic, n) in counts {
            let want = match topic.as_str() {
                "/truth" => 4,
                "/tf" => 200,
                _ => 10_000,
            };
            assert_eq!(
                n.as_u64(),
                Some(want),
                "{file} {topic}: {n} messages for 10000 control steps"
            );
        }
        assert_eq!(
            v["statistics_message_count"].as_u64(),
            Some(10_000 * topics as u64 + 204)
        );
        let attached: Vec<&str> = v["attachments"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| a[0].as_str().unwrap())
            .collect();
        assert_eq!(attached, ["gantry.xml", "short.toml"], "{v}");
        assert_eq!(v["attachment_count"].as_u64(), Some(2));
        let in_ci = std::env::var("CI").is_ok();
        match v["foxglove"].as_object() {
            Some(fx) => {
                assert_eq!(fx["count"].as_u64(), Some(200));
                let frames: Vec<&str> = fx["frames"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|f| f[1].as_str().unwrap())
                    .collect();
                assert_eq!(frames, ["base", "x_carriage", "y_carriage", "load", "tool"]);
                // The Y carriage's frame follows the reference (35) from 0 towards 0.42 m.
                let y = fx["y_carriage_y"].as_array().unwrap();
                assert!(y[0].as_f64().unwrap() < 0.001 && y[1].as_f64().unwrap() > 0.1, "{y:?}");
            }
            None => assert!(!in_ci, "CI must decode /tf with foxglove-schemas-protobuf"),
        }
        if let Some(e) = v["tracking_error"].as_object() {
            assert_eq!(e["ticks"].as_u64(), Some(10_000));
            assert!(e["max_abs_diff_um"].as_f64().unwrap() < 1e-6, "{e:?}");
        }
        assert!(
            v["metadata"]
                .as_array()
                .unwrap()
                .iter()
                .any(|m| m == "gantry-suite/run_end")
        );
        if let Some(fields) = v["decoded_fields"].as_object() {
            let est: Vec<&str> = fields["/estimates"]
                .as_array()
                .unwrap()
                .iter()
                .map(|f| f.as_str().unwrap())
                .collect();
            assert!(est.contains(&"B") && est.contains(&"update"), "{est:?}");
        }
    }
}

/// Destabilizing gains: the carriage flies to the end of its travel within a few ticks (the
/// default model's joint range, checked before a NaN could appear); the run stops as a failed
/// run naming step, time and position, and its log is finished up to that point and marked as
/// ended there.
#[test]
fn a_diverging_run_stops_with_a_clear_error_and_a_finished_log() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("unstable.toml");
    std::fs::write(&f, "name = \"unstable\"\nduration = 5.0\nmetric_period = 1.0\n[[controllers]]\nkind = \"c3\"\nparams = { k_s = 100000.0 }\n").unwrap();
    let out = dir.path().join("o");
    let o = support::Suite::new().arg("run").arg(&f).arg("--out").arg(&out).run();
    let err = o.stderr_text();
    // A failed run, not a bad input: exit 1, its status and message in summary.json.
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("end of its travel at step") && err.contains("t = ") && err.contains("position"),
        "{err}"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["runs"][0]["status"], "end_of_travel", "{s}");
    let r = support::command()
        .arg("review")
        .arg(out.join("unstable_C3.mcap"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&r.stdout);
    assert_eq!(r.status.code(), Some(1), "{text}");
    assert!(
        text.contains("run_end status: end_of_travel") && text.contains("end of its travel at step"),
        "{text}"
    );
    assert!(text.contains("INCOMPLETE: finished"), "{text}");
}

/// `foxglove/gantry-layout.json` plots only fields a C3 log has: every `/topic.field` path
/// of its panels is a field of that topic's schema (the FileDescriptorSet in the log), and
/// its 3D panel's frames are `/tf`'s.
#[test]
fn the_foxglove_layout_plots_fields_the_logs_have() {
    use prost::Message as _;
    let dir = tempfile::tempdir().unwrap();
    let out = run_short(dir.path(), "o");
    let bytes = std::fs::read(out.join("short_C3.mcap")).unwrap();
    let mut fields: std::collections::BTreeMap<String, Vec<String>> = Default::default();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let ch = m.unwrap().channel;
        if fields.contains_key(&ch.topic) {
            continue;
        }
        let schema = ch.schema.as_ref().unwrap();
        let set = prost_types::FileDescriptorSet::decode(&schema.data[..]).unwrap();
        let short = schema.name.rsplit('.').next().unwrap();
        let msg = set
            .file
            .iter()
            .flat_map(|f| &f.message_type)
            .find(|d| d.name() == short)
            .unwrap();
        fields.insert(
            ch.topic.clone(),
            msg.field.iter().map(|f| f.name().to_string()).collect(),
        );
    }
    let layout: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("foxglove/gantry-layout.json")).unwrap(),
    )
    .unwrap();
    let mut n = 0;
    for (id, panel) in layout["configById"].as_object().unwrap() {
        for p in panel["paths"].as_array().into_iter().flatten() {
            let path = p["value"].as_str().unwrap();
            let (topic, field) = path.split_once('.').unwrap();
            assert!(
                fields.get(topic).is_some_and(|f| f.iter().any(|x| x == field)),
                "{id}: {path} is not in the log (topics and fields: {fields:?})"
            );
            n += 1;
        }
    }
    assert!(n >= 16, "{n} plotted paths");
    assert!(fields.contains_key("/tf") && layout["configById"]["3D!gantry"]["topics"]["/tf"]["visible"] == true);
}

/// `review --plot` draws any logged field over a window and `--csv` exports it: one row per
/// tick of the window, the error equal to the true state minus the reference of that tick.
#[test]
fn review_plots_and_exports_any_logged_signal() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_short(dir.path(), "o");
    let log = out.join("short_C3.mcap");
    let csv = dir.path().join("sig.csv");
    let figs = dir.path().join("figs");
    let o = support::command()
        .arg("review")
        .arg(&log)
        .args([
            "--plot",
            "/tracking_error.true_um,/true_state.position,/reference.x_d,/estimates.update",
        ])
        .args(["--from", "0.5", "--to", "1.0", "--csv"])
        .arg(&csv)
        .arg("--out")
        .arg(&figs)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(figs.join("short_C3_signals.png").exists() && figs.join("short_C3_signals.svg").exists());
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("k,t,/tracking_error.true_um,/true_state.position,/reference.x_d,/estimates.update")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect();
    // Ticks 2500..=5000 at Ts = 0.2 ms.
    assert_eq!(rows.len(), 2501);
    assert_eq!((rows[0][0], rows[2500][0]), (2500.0, 5000.0));
    for r in &rows {
        assert!((r[2] - (r[3] - r[4]) * 1e6).abs() < 1e-9, "{r:?}");
        assert!((0.0..=4.0).contains(&r[5]));
    }
    // A field the log lacks: exit 2, naming it and what the log has.
    let o = support::command()
        .arg("review")
        .arg(&log)
        .args(["--plot", "/control.nope"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("/control.nope") && err.contains("/tracking_error: measured_um, true_um"),
        "{err}"
    );
    assert!(o.stdout.is_empty(), "nothing printed before the error");
}
