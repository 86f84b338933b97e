//! Sweeps: the same rows on one core, two, or split into shards and merged, byte for byte;
//! seeded random samples repeat; a merge with a part missing is an error.
use std::path::Path;
use std::process::Command;

use crate::support::{self, suite};

/// `gantry-suite ARGS` in `dir`, which must exit 0: its stdout.
fn ok(args: &[&str], dir: &Path) -> String {
    suite(args, dir).ok().stdout_text()
}

fn setup(dir: &Path) {
    let model = support::defaults().model.display().to_string();
    std::fs::write(
        dir.join("base.toml"),
        format!("name = \"base\"\nmodel = {model:?}\nduration = 1.0\nmetric_period = 0.5\n[sensor]\nnoise_std = 0.1e-6\n[[controllers]]\nkind = \"c2\"\n[[controllers]]\nkind = \"c3\"\n"),
    )
    .unwrap();
    std::fs::write(
        dir.join("grid.toml"),
        "name = \"g\"\nbase = \"base.toml\"\nmetric = \"rms_um\"\nplot_x = \"dead_zone.m_r\"\n[grid]\n\"sensor.seed\" = [0, 1, 2]\n\"dead_zone.m_r\" = [0.9, 0.95]\n",
    )
    .unwrap();
}

fn read(dir: &Path, f: &str) -> String {
    std::fs::read_to_string(dir.join(f)).unwrap()
}

#[test]
fn rows_do_not_depend_on_threads_or_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    setup(d);
    ok(&["sweep", "grid.toml", "--out", "two", "--jobs", "2"], d);
    ok(&["sweep", "grid.toml", "--out", "one", "--jobs", "1"], d);
    let (csv, json) = (read(&d.join("two"), "sweep.csv"), read(&d.join("two"), "sweep.json"));
    assert_eq!(csv.lines().count(), 1 + 12, "6 variants × 2 controllers:\n{csv}");
    assert!(d.join("two").join("sweep_rms_um.png").exists() && d.join("two").join("sweep_rms_um.svg").exists());
    // sweep.html: the plot embedded and a row per table row, each with its status.
    let html = read(&d.join("two"), "sweep.html");
    assert_eq!(html.matches("src=\"data:image/png;base64,").count(), 1);
    assert!(html.contains("<table id=\"sweep\"") && html.contains("dead_zone.m_r (1)"));
    assert_eq!(html.matches("<tr>").count(), 1 + 12);
    assert_eq!(read(&d.join("one"), "sweep.csv"), csv);
    assert_eq!(read(&d.join("one"), "sweep.json"), json);
    // Rows really differ between seeds (the noise is on), so equality is not vacuous.
    let t: harness::studies::sweep::Table = serde_json::from_str(&json).unwrap();
    let rms: Vec<f64> = t.rows.iter().map(|r| r.metrics["rms_um"].unwrap()).collect();
    assert!(rms.windows(2).any(|w| w[0] != w[1]));
    assert!(t.rows.iter().all(|r| r.status.is_ok()));

    // Shard 3 names the sweep by its absolute path: sweep.json's paths are canonical, so
    // the merge is still byte-identical.
    let absolute = d.join("grid.toml").display().to_string();
    for i in 1..=3 {
        ok(
            &[
                "sweep",
                if i == 3 { &absolute } else { "grid.toml" },
                "--out",
                &format!("part{i}"),
                "--shard",
                &format!("{i}/3"),
            ],
            d,
        );
        let part: harness::studies::sweep::Table =
            serde_json::from_str(&read(&d.join(format!("part{i}")), "sweep.json")).unwrap();
        assert_eq!(part.rows.len(), 4);
        assert_eq!(part.shard.as_deref(), Some(format!("{i}/3").as_str()));
    }
    ok(&["merge", "part3", "part1", "part2/sweep.json", "--out", "merged"], d);
    assert_eq!(
        read(&d.join("merged"), "sweep.csv"),
        csv,
        "merged shards differ from the unsplit sweep"
    );
    assert_eq!(read(&d.join("merged"), "sweep.json"), json);

    // A part missing, or a part given twice: errors that say which rows.
    let o = suite(&["merge", "part1", "part2", "--out", "incomplete"], d);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("4 of 12 rows missing") && err.contains("2, 5, 8, 11") && err.contains("rerun shard 3/3"),
        "{err}"
    );
    assert!(!d.join("incomplete").join("sweep.json").exists());
    let o = suite(&["merge", "part1", "part1", "part2", "part3", "--out", "twice"], d);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("in two parts"));
}

#[test]
fn merge_refuses_a_part_made_with_another_model_file() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    setup(d);
    let model = std::fs::read_to_string(support::defaults().model).unwrap();
    std::fs::write(d.join("model.xml"), &model).unwrap();
    let base = read(d, "base.toml");
    let line = base.lines().find(|l| l.starts_with("model =")).unwrap().to_string();
    std::fs::write(d.join("base.toml"), base.replace(&line, "model = \"model.xml\"")).unwrap();
    ok(&["sweep", "grid.toml", "--out", "p1", "--shard", "1/2"], d);
    ok(&["sweep", "grid.toml", "--out", "p2", "--shard", "2/2"], d);
    ok(&["merge", "p1", "p2", "--out", "same"], d);
    // The same sweep and base scenario, the model edited (a heavier Y carriage) before shard 2 ran
    // again: its rows differ, and merge says why instead of mixing them.
    let heavier = model.replacen("mass=\"15\"", "mass=\"16\"", 1);
    assert_ne!(heavier, model);
    std::fs::write(d.join("model.xml"), heavier).unwrap();
    ok(&["sweep", "grid.toml", "--out", "p2b", "--shard", "2/2"], d);
    assert_ne!(read(&d.join("p2b"), "sweep.csv"), read(&d.join("p2"), "sweep.csv"));
    let o = suite(&["merge", "p1", "p2b", "--out", "mixed"], d);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("p2b") && err.contains("models_sha256") && err.contains("other model files"),
        "{err}"
    );
    assert!(!d.join("mixed").join("sweep.json").exists());
    // A part that says it was made by another suite version.
    let mut other: serde_json::Value = serde_json::from_str(&read(&d.join("p2"), "sweep.json")).unwrap();
    other["suite_version"] = "0.0.9".into();
    std::fs::write(d.join("p2").join("sweep.json"), other.to_string()).unwrap();
    let o = suite(&["merge", "p1", "p2", "--out", "mixed"], d);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("suite_version") && err.contains("0.0.9"), "{err}");
}

#[test]
fn random_samples_repeat_with_their_seed() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    setup(d);
    let sweep = |seed: u64, name: &str| {
        std::fs::write(
            d.join(format!("{name}.toml")),
            format!("name = \"r\"\nbase = \"base.toml\"\ncontrollers = [\"C3\"]\n[random]\nsamples = 3\nseed = {seed}\nparams = {{ \"dead_zone.m_r\" = {{ min = 0.85, max = 0.95 }}, \"sensor.seed\" = {{ integers = [0, 1000] }} }}\n"),
        )
        .unwrap();
        ok(&["sweep", &format!("{name}.toml"), "--out", name], d);
        let t: harness::studies::sweep::Table = serde_json::from_str(&read(&d.join(name), "sweep.json")).unwrap();
        t.rows
            .iter()
            .map(|r| {
                (
                    r.params["dead_zone.m_r"].as_f64().unwrap(),
                    r.params["sensor.seed"].as_i64().unwrap(),
                    r.metrics["rms_um"].unwrap(),
                )
            })
            .collect::<Vec<_>>()
    };
    let a = sweep(3, "a");
    let b = sweep(3, "b");
    let c = sweep(4, "c");
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert!(
        a.iter()
            .all(|(m, s, _)| (0.85..=0.95).contains(m) && (0..=1000).contains(s))
    );
}

#[test]
fn a_sweep_can_vary_a_controllers_parameters() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    setup(d);
    // base.toml's entry 1 is C3: sweep its robust gain.
    std::fs::write(d.join("gain.toml"), "name = \"k\"\nbase = \"base.toml\"\ncontrollers = [\"C3\"]\n[grid]\n\"controllers[1].params.k_s\" = [20.0, 200.0]\n").unwrap();
    ok(&["sweep", "gain.toml", "--out", "k"], d);
    let t: harness::studies::sweep::Table = serde_json::from_str(&read(&d.join("k"), "sweep.json")).unwrap();
    let rms: Vec<f64> = t.rows.iter().map(|r| r.metrics["rms_um"].unwrap()).collect();
    assert_eq!(rms.len(), 2);
    assert!(
        rms[1] < 0.8 * rms[0],
        "a tenfold robust gain must track better: {rms:?}"
    );
}

/// A sweep stopped by SIGTERM (what `scancel` or a preemption sends) keeps the rows it had
/// finished; `--resume` runs only the others, and the result is byte-identical to the
/// uninterrupted sweep. A resume against an edited sweep is refused naming rows/plan.json.
#[test]
fn a_sweep_killed_mid_run_resumes_to_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // scenarios/sweeps/bench.toml's 16 rows of 10 s, on a copy of its base.
    let base = std::fs::read_to_string(support::repo("scenarios/load_y_5kg.toml"))
        .unwrap()
        .replace("../models/gantry.xml", support::defaults().model.to_str().unwrap());
    std::fs::write(d.join("load_y_5kg.toml"), base).unwrap();
    let sweep = std::fs::read_to_string(support::repo("scenarios/sweeps/bench.toml"))
        .unwrap()
        .replace("../load_y_5kg.toml", "load_y_5kg.toml");
    std::fs::write(d.join("bench.toml"), &sweep).unwrap();
    std::fs::write(d.join("edited.toml"), sweep.replace("[0.5, 1.0,", "[0.6, 1.0,")).unwrap();
    ok(&["sweep", "bench.toml", "--out", "whole"], d);
    let child = Command::new(env!("CARGO_BIN_EXE_gantry-suite"))
        .args(["sweep", "bench.toml", "--out", "cut", "--jobs", "1"])
        .current_dir(d)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let rows = |dir: &str| {
        std::fs::read_dir(d.join(dir).join("rows"))
            .map(|r| {
                r.flatten()
                    .filter(|e| e.file_name().to_string_lossy().starts_with("row-"))
                    .count()
            })
            .unwrap_or(0)
    };
    let start = std::time::Instant::now();
    while rows("cut") < 3 && start.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    let status = child.wait_with_output().unwrap().status;
    let kept = rows("cut");
    assert_eq!(
        status.code(),
        Some(143),
        "the sweep was not stopped by SIGTERM ({kept} rows kept)"
    );
    assert!((3..16).contains(&kept), "{kept} rows kept");
    assert!(!d.join("cut/sweep.json").exists());
    let text = ok(&["sweep", "bench.toml", "--out", "cut", "--resume"], d);
    assert!(
        text.contains(&format!("resuming: {kept} of these rows were done")),
        "{text}"
    );
    for f in ["sweep.csv", "sweep.json"] {
        assert_eq!(read(d, &format!("whole/{f}")), read(d, &format!("cut/{f}")), "{f}");
    }
    // The same folder against an edited sweep: refused, nothing mixed.
    let e = suite(&["sweep", "edited.toml", "--out", "cut", "--resume"], d);
    let err = String::from_utf8_lossy(&e.stderr);
    assert_eq!(e.status.code(), Some(2), "{err}");
    assert!(err.contains("plan.json") && err.contains("another plan"), "{err}");
}
