//! The outputs' oracle: every scenario file, spec, sweep, the ablation, `review` and every
//! bad-input case gives what the recorded binary (commit 016a443) gave, bit for bit, so a
//! change of the code's shape is shown to change no output.
//!
//! `tests/golden/outputs.json` holds the figures recorded with the binary of 016a443:
//! - `run` of every file in `scenarios/` (the profile `hardware_like.toml` is the ablation's)
//!   and `compare`: each run's `rms_um`, `max_um`, `rms_measured_um`, `max_measured_um`,
//!   `final_estimates`, `true_theta`, `cross_axis` (every figure as an exact f64), and a
//!   SHA-256 of every MCAP log's messages and metadata, leaving out the fields that name
//!   versions, the commit or paths (a fresh clone lives elsewhere);
//! - `check specs/paper.toml`: its exit code and every bar's line (bars added since are left
//!   out: [`ADDED_BARS`]);
//! - every sweep in `scenarios/sweeps/`: sweep.csv byte for byte, sweep.json without paths
//!   and without the two keys the recorded binary did not write, `merge`'s checks
//!   (`models_sha256`, `suite_version`);
//! - `ablation`: ablation.csv and ablation.txt byte for byte;
//! - `review --json` of a log;
//! - every case of `tests/bad_inputs/cases.toml`: its exit code and stderr. A message that
//!   was changed on purpose is listed, with the reason, in `tests/golden/changed_messages.toml`
//!   (it must still name file, key and value: `tests/it/bad_input.rs` checks that).
//!
//! summary.json's record of a foreign controller's run has a `sandbox` object since 016a443
//! ([`SANDBOX_KEY`]); no case here has one.
//!
//! What the recorded binary did otherwise, each shown here to be the only difference:
//! - its default bound on the E of C1, C2 and C4 was [1.0, 2.0]: every case but the bad
//!   inputs runs under that bound ([`FORMER_E_BOUNDS`], the command line's `--params`);
//! - its hardware-like profile had fewer effects: the ablation's rows are compared one by
//!   one, all but the whole profile's ([`CHANGED_ABLATION_ROWS`]) as they were.
//!
//! Re-recording (only ever from the old binary): `GOLDEN_RECORD=1 GOLDEN_BIN=<binary>
//! cargo test --test it outputs_unchanged::`.
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use crate::support;
use sha2::{Digest, Sha256};

fn bin() -> PathBuf {
    std::env::var_os("GOLDEN_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(support::BIN))
}

struct Ran {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// The default bound on C1's, C2's and C4's E is (38)'s [1.2, 1.9] (see
/// `rust_ctrl::lumped::LumpedParams::theta_min`); the recorded binary's was [1.0, 2.0].
/// Every case but the bad inputs runs under that reading, so that everything else is shown
/// unchanged.
const FORMER_E_BOUNDS: [&str; 4] = [
    "--params",
    "c1,c2,c4.theta_min=[0.7,0.1,1.0,-2.0]",
    "--params",
    "c1,c2,c4.theta_max=[1.0,0.4,2.0,2.0]",
];

/// The metadata key the runs under [`FORMER_E_BOUNDS`] add to their logs (the command line's
/// `--params`): left out of the digest.
const COMMAND_PARAMS_KEY: &str = "command_params";

/// The ablation's rows the recorded binary gave otherwise: the whole profile, which has
/// effects it lacked (every row it had must be as it was).
const CHANGED_ABLATION_ROWS: [&str; 1] = ["\"hardware-like (all)\""];

/// The gantry-suite binary under the former reading of the E bound.
fn suite_former(dir: &Path, args: &[&str]) -> Ran {
    let mut all: Vec<&str> = args.to_vec();
    all.extend(FORMER_E_BOUNDS);
    suite(dir, &all)
}

fn suite(dir: &Path, args: &[&str]) -> Ran {
    let r = support::Suite::new().program(bin()).args(args).dir(dir).run();
    Ran {
        code: r.code(),
        stdout: r.stdout_text(),
        stderr: r.stderr_text(),
    }
}

/// Metadata keys that name versions, the commit or where the files were (allowed to change:
/// a fresh clone lives elsewhere).
const VERSION_KEYS: [&str; 6] = [
    "suite_version",
    "mujoco_rs_version",
    "mujoco_version",
    "git_commit",
    "scenario_path",
    "model_path",
];

/// Channels and a metadata key for Foxglove that 016a443 did not write: the digest leaves
/// them out, and counts times from the log's origin (`log_time_origin_ns`, 0 before), so
/// that every message of 016a443's channels must still be what it was.
const FOXGLOVE_TOPICS: [&str; 3] = ["/tracking_error", "/truth", "/tf"];

/// Bars of specs/paper.toml that 016a443's spec did not have, left out of its comparison
/// (every other bar's line must be as before): C3 against C4 in ‖e‖∞ too.
const ADDED_BARS: [&str; 1] = ["Exp. I: C3 and C4 within 20 % of each other in ‖e‖∞"];
const ORIGIN_KEY: &str = "log_time_origin_ns";

/// The key summary.json's record of a foreign controller's run (`fmu`, `python`) gained
/// after 016a443: `sandbox`, with `isolated`, `contained`, `landlock_abi`, `writes`, `reads`,
/// `sockets`, `scopes`, `ptrace`, `seccomp`, `no_privileges`, `memory_limit_mb`,
/// `widened_reads` and `missing` (`harness::run::isolate::sandbox::Sandbox`). The cases here
/// run built-in kinds only, whose records have none ([`summary_figures`] checks it); a
/// foreign run's figures, isolated against in process, are `tests/it/contained.rs`'s.
const SANDBOX_KEY: &str = "sandbox";

/// SHA-256 over every message (topic, sequence, log and publish time, bytes) and every
/// metadata record (name, entries but the version keys) of an MCAP file, in file order.
fn mcap_digest(path: &Path) -> String {
    let bytes = std::fs::read(path).unwrap();
    let mut h = Sha256::new();
    let mut topics = BTreeMap::new();
    let mut origin = 0u64;
    for rec in mcap::read::ChunkFlattener::new(&bytes).unwrap() {
        match rec.unwrap() {
            mcap::records::Record::Channel(c) => {
                topics.insert(c.id, c.topic.clone());
            }
            mcap::records::Record::Message { header, data } => {
                let topic = &topics[&header.channel_id];
                if FOXGLOVE_TOPICS.contains(&topic.as_str()) {
                    continue;
                }
                h.update(topic.as_bytes());
                h.update(header.sequence.to_le_bytes());
                h.update((header.log_time - origin).to_le_bytes());
                h.update((header.publish_time - origin).to_le_bytes());
                h.update(&data);
            }
            mcap::records::Record::Metadata(m) => {
                if let Some(o) = m.metadata.get(ORIGIN_KEY) {
                    origin = o.parse().unwrap();
                }
                h.update(m.name.as_bytes());
                for (k, v) in m.metadata.iter().filter(|(k, _)| {
                    !VERSION_KEYS.contains(&k.as_str()) && k.as_str() != ORIGIN_KEY && k.as_str() != COMMAND_PARAMS_KEY
                }) {
                    h.update(k.as_bytes());
                    h.update([0]);
                    h.update(v.as_bytes());
                    h.update([0]);
                }
            }
            _ => {}
        }
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// The figures of summary.json that must not change, and the digests of the logs.
fn summary_figures(out: &Path) -> Value {
    let s: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let keys = [
        "experiment",
        "controller",
        "kind",
        "rms_um",
        "max_um",
        "rms_measured_um",
        "max_measured_um",
        "theta_names",
        "final_estimates",
        "true_theta",
        "paper",
        "truth_outside_omega",
        "cross_axis",
        "mcap",
    ];
    let runs: Vec<Value> = s["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            // A foreign controller's run gained `sandbox` (the limits it ran under); these
            // runs are all built-in kinds, whose records must not have one.
            assert!(r.get(SANDBOX_KEY).is_none(), "a built-in run with a sandbox: {r}");
            let mut m = serde_json::Map::new();
            for k in keys {
                m.insert(k.into(), r.get(k).cloned().unwrap_or(Value::Null));
            }
            if let Some(f) = r["mcap"].as_str() {
                m.insert("mcap_digest".into(), Value::String(mcap_digest(&out.join(f))));
            }
            Value::Object(m)
        })
        .collect();
    Value::Array(runs)
}

/// Every case; with `known`, only the sweeps it has (a sweep added since has no "before",
/// and running it here would only cost time).
fn record_all(known: Option<&BTreeMap<String, Value>>) -> BTreeMap<String, Value> {
    let tmp = tempfile::tempdir().unwrap();
    let t = |name: &str| tmp.path().join(name).display().to_string();
    let mut g = BTreeMap::new();
    let r = support::root();

    let out = t("compare");
    let ran = suite_former(&r, &["compare", "--out", &out]);
    g.insert(
        "compare".into(),
        json!({ "exit": ran.code, "runs": summary_figures(Path::new(&out)) }),
    );
    let ran = suite_former(&r, &["review", "--json", &format!("{out}/exp1_C3.mcap")]);
    let mut review: Value = serde_json::from_str(&ran.stdout).unwrap();
    review.as_object_mut().unwrap().remove("file");
    // The message counts of the channels added for Foxglove are not 016a443's.
    if let Some(counts) = review.pointer_mut("/counts").and_then(Value::as_object_mut) {
        for t in FOXGLOVE_TOPICS {
            counts.remove(t);
        }
    }
    g.insert("review/exp1_C3".into(), json!({ "exit": ran.code, "json": review }));

    let mut files: Vec<PathBuf> = std::fs::read_dir(r.join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    for f in files.iter().filter(|f| f.extension().is_some_and(|e| e == "toml")) {
        let stem = f.file_stem().unwrap().to_string_lossy().to_string();
        if stem == "hardware_like" {
            continue;
        }
        let out = t(&format!("run-{stem}"));
        let ran = suite_former(&r, &["run", &format!("scenarios/{stem}.toml"), "--out", &out]);
        assert_eq!(ran.code, Some(0), "run {stem}: {}", ran.stderr);
        g.insert(
            format!("run/{stem}"),
            json!({ "exit": ran.code, "runs": summary_figures(Path::new(&out)) }),
        );
    }

    let out = t("check");
    let ran = suite_former(&r, &["check", "specs/paper.toml", "--no-mcap", "--out", &out]);
    let bars: Vec<&str> = ran
        .stdout
        .lines()
        .filter(|l| l.starts_with("  PASS ") || l.starts_with("  FAIL "))
        .filter(|l| !ADDED_BARS.iter().any(|b| l.contains(b)))
        .collect();
    g.insert("check/paper".into(), json!({ "exit": ran.code, "bars": bars }));

    let mut sweeps: Vec<PathBuf> = std::fs::read_dir(r.join("scenarios/sweeps"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    sweeps.sort();
    for f in &sweeps {
        let stem = f.file_stem().unwrap().to_string_lossy().to_string();
        if known.is_some_and(|k| !k.contains_key(&format!("sweep/{stem}"))) {
            continue;
        }
        let out = t(&format!("sweep-{stem}"));
        let ran = suite_former(&r, &["sweep", &format!("scenarios/sweeps/{stem}.toml"), "--out", &out]);
        assert_eq!(ran.code, Some(0), "sweep {stem}: {}", ran.stderr);
        let csv = std::fs::read_to_string(Path::new(&out).join("sweep.csv")).unwrap();
        let mut table: Value =
            serde_json::from_str(&std::fs::read_to_string(Path::new(&out).join("sweep.json")).unwrap()).unwrap();
        for k in ["sweep_file", "base", "models_sha256", "suite_version"] {
            table.as_object_mut().unwrap().remove(k);
        }
        g.insert(
            format!("sweep/{stem}"),
            json!({ "exit": ran.code, "csv": csv, "json": table }),
        );
    }

    let out = t("ablation");
    let ran = suite_former(&r, &["ablation", "--out", &out]);
    let read = |f: &str| std::fs::read_to_string(Path::new(&out).join(f)).unwrap();
    g.insert(
        "ablation".into(),
        json!({ "exit": ran.code, "csv": read("ablation.csv"), "txt": read("ablation.txt") }),
    );

    let (dir, corpus) = support::bad_inputs();
    for c in &corpus.case {
        let out = t(&format!("bad-{}", c.name));
        let mut args: Vec<&str> = c.args.iter().map(String::as_str).collect();
        if !args.contains(&"--out") && args[0] != "review" {
            args.extend(["--out", &out]);
        }
        let ran = suite(&dir, &args);
        let stderr = ran
            .stderr
            .replace(&out, "<OUT>")
            .replace(&format!("{}/", r.display()), "<ROOT>/");
        g.insert(format!("bad/{}", c.name), json!({ "exit": ran.code, "stderr": stderr }));
    }
    g
}

#[derive(serde::Deserialize)]
struct Changed {
    #[serde(default)]
    message: Vec<ChangedMessage>,
}

#[derive(serde::Deserialize)]
struct ChangedMessage {
    case: String,
    #[allow(dead_code)]
    why: String,
}

#[test]
fn every_output_is_what_it_was_before_the_refit() {
    let golden = support::root().join("tests/golden/outputs.json");
    let recording = std::env::var_os("GOLDEN_RECORD").is_some();
    let before: BTreeMap<String, Value> = if recording {
        BTreeMap::new()
    } else {
        serde_json::from_str(&std::fs::read_to_string(&golden).unwrap()).unwrap()
    };
    let now = record_all((!recording).then_some(&before));
    if recording {
        std::fs::write(&golden, serde_json::to_string_pretty(&now).unwrap() + "\n").unwrap();
        eprintln!("recorded {} cases into {}", now.len(), golden.display());
        return;
    }
    let changed: Changed =
        toml::from_str(&std::fs::read_to_string(support::root().join("tests/golden/changed_messages.toml")).unwrap())
            .unwrap();
    let may_change: Vec<&str> = changed.message.iter().map(|m| m.case.as_str()).collect();
    let mut diffs = vec![];
    for (case, was) in &before {
        let Some(is) = now.get(case) else {
            diffs.push(format!("{case}: no longer recorded"));
            continue;
        };
        if case.starts_with("bad/") && may_change.contains(&case.strip_prefix("bad/").unwrap()) {
            if was["exit"] != is["exit"] {
                diffs.push(format!("{case}: exit {} before, {} now", was["exit"], is["exit"]));
            }
            continue;
        }
        if case == "ablation" {
            // Row by row: each row of before as it was, but those changed on purpose.
            if was["exit"] != is["exit"] {
                diffs.push(format!("ablation: exit {} before, {} now", was["exit"], is["exit"]));
            }
            let rows = |v: &Value| -> BTreeMap<String, String> {
                v["csv"]
                    .as_str()
                    .unwrap_or("")
                    .lines()
                    .map(|l| (l.split(',').next().unwrap_or("").to_string(), l.to_string()))
                    .collect()
            };
            let (rb, rn) = (rows(was), rows(is));
            for (name, line) in &rb {
                if CHANGED_ABLATION_ROWS.contains(&name.as_str()) {
                    continue;
                }
                if rn.get(name) != Some(line) {
                    diffs.push(format!(
                        "ablation row {name}:\n--- before\n{line}\n--- now\n{}",
                        rn.get(name).map_or("(missing)", String::as_str)
                    ));
                }
            }
            continue;
        }
        if was != is {
            let (a, b) = (
                serde_json::to_string_pretty(was).unwrap(),
                serde_json::to_string_pretty(is).unwrap(),
            );
            let first = a.lines().zip(b.lines()).position(|(x, y)| x != y).unwrap_or(0);
            let show = |s: &str| {
                s.lines()
                    .skip(first.saturating_sub(2))
                    .take(6)
                    .collect::<Vec<_>>()
                    .join("\n")
            };
            diffs.push(format!(
                "{case}: differs from line {first}:\n--- before\n{}\n--- now\n{}",
                show(&a),
                show(&b)
            ));
        }
    }
    // Cases added since (new bad inputs) have no "before": they are the other tests' to check.
    let new: Vec<&String> = now.keys().filter(|c| !before.contains_key(*c)).collect();
    assert!(
        diffs.is_empty(),
        "{} case(s) differ from before the refit:\n{}",
        diffs.len(),
        diffs.join("\n\n")
    );
    eprintln!(
        "{} of {} cases identical to before the refit; {} bad-input messages changed on purpose, their exit codes identical; {} case(s) added since: {new:?}",
        before.len() - may_change.len(),
        before.len(),
        may_change.len(),
        new.len()
    );
}
