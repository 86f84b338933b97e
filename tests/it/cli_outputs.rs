//! The command line's outputs: `compare` writes summary.json (every run, with its settings),
//! the paper's figures as PNG and SVG and report.html; `run` runs any scenario; bad
//! scenarios are errors with exit code 2 that name the key, and leave no summary behind.
use std::path::Path;

use crate::support;

#[test]
fn compare_writes_summary_figures_and_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = support::command()
        .args(["compare", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("Table I") && stdout.contains("23.41") && stdout.contains("wall time"),
        "{stdout}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let runs = summary["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 6);
    // README's table of these figures (and the book's introduction, which includes it).
    crate::docs_figures::readme_agrees_with_compare(&summary);
    for r in runs {
        for key in [
            "experiment",
            "controller",
            "rms_um",
            "max_um",
            "final_estimates",
            "true_theta",
            "settings",
        ] {
            assert!(!r[key].is_null(), "run lacks {key}: {r}");
        }
        assert!(r["settings"]["model_sha256"].as_str().unwrap().len() == 64);
    }
    for stem in [
        "fig4_errors",
        "fig5_c3_estimates",
        "fig6_c4_estimates",
        "fig7_inputs",
        "fig8_exp2_errors",
        "fig9_exp2_inputs",
    ] {
        let png = std::fs::read(out.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png");
        let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains("<svg"), "{stem}.svg");
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("fig5_c3_estimates.svg") && html.contains("Table I"));
    // One self-contained page: the figures embedded, real tables, PASS/FAIL, the versions.
    assert_eq!(html.matches("src=\"data:image/png;base64,").count(), 6);
    assert!(!html.contains("src=\"http"), "a network fetch");
    for id in ["findings", "tracking", "estimates-exp1-C3", "estimates-exp2-C5"] {
        assert!(html.contains(&format!("<table id=\"{id}\"")), "no table {id}");
    }
    assert!(html.contains("class=\"pass\">PASS") && html.contains("commit <code>"));
    // A header row per table (8), the 12 findings, 6 runs, and each run's estimates.
    assert_eq!(html.matches("<tr>").count(), 8 + 12 + 6 + (4 + 4 + 6 + 4) + (4 + 6));
    // No temporary file is left behind.
    assert!(
        std::fs::read_dir(&out)
            .unwrap()
            .all(|e| !e.unwrap().file_name().to_string_lossy().starts_with(".partial"))
    );
}

fn scenario(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn run_executes_a_scenario_file_with_a_point_to_point_profile() {
    let dir = tempfile::tempdir().unwrap();
    let f = scenario(
        dir.path(),
        "p2p.toml",
        "name = \"p2p\"\nduration = 3.0\nmetric_period = 1.0\n[trajectory]\nkind = \"point_to_point\"\nstart = 0.0\npoints = [0.1, 0.02]\nmove_time = 0.8\ndwell = 0.5\n[[controllers]]\nkind = \"c3\"\n[[controllers]]\nkind = \"pd\"\n",
    );
    let out = dir.path().join("o");
    let o = support::command()
        .arg("run")
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["runs"].as_array().unwrap().len(), 2);
    assert!(out.join("p2p_errors.png").is_file() && out.join("p2p_C3_estimates.svg").is_file());
}

#[test]
fn bad_scenarios_exit_2_naming_the_key_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "unknown.toml",
            "name = \"u\"\nspeed = 3\n[[controllers]]\nkind = \"c3\"\n",
            "speed",
        ),
        (
            "type.toml",
            "name = \"t\"\nduration = \"long\"\n[[controllers]]\nkind = \"c3\"\n",
            "duration",
        ),
        (
            "range.toml",
            "name = \"r\"\nduration = -1.0\n[[controllers]]\nkind = \"c3\"\n",
            "duration",
        ),
        (
            "kind.toml",
            "name = \"k\"\n[[controllers]]\nkind = \"c9\"\n",
            "controllers",
        ),
        (
            "gain.toml",
            "name = \"g\"\n[[controllers]]\nkind = \"c3\"\nparams = { k_s = nan }\n",
            "k_s",
        ),
        (
            "travel.toml",
            "name = \"tr\"\n[trajectory]\nkind = \"sinusoids\"\noffset = 0.4\nterms = [{ amplitude = 0.2, omega = 1.0, phase = 0.0 }]\n[[controllers]]\nkind = \"c3\"\n",
            "trajectory",
        ),
    ];
    for (name, text, key) in cases {
        let f = scenario(dir.path(), name, text);
        let out = dir.path().join(format!("out-{name}"));
        let o = support::Suite::new()
            .arg("run")
            .arg(&f)
            .arg("--out")
            .arg(&out)
            .run()
            .exits(2);
        let err = o.stderr_text();
        assert!(err.contains(key) && err.contains(name), "{name}: {err}");
        assert!(!out.join("summary.json").exists(), "{name} left a summary");
    }
    let o = support::command()
        .args(["run"])
        .arg(dir.path().join("missing.toml"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing.toml"));
}

#[test]
fn a_reader_that_stops_early_does_not_stop_the_command() {
    // `gantry-suite run … | head -1`: the reader takes one line and closes the pipe. The run
    // carries on, writes its files and exits 0, with no panic.
    use std::io::{BufRead, BufReader};
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/exp1.toml");
    let mut child = support::Suite::new()
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .spawn();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    // The reader is dropped here: every later write to stdout meets a closed pipe.
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(first.starts_with("run "), "{first}");
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(out.join("summary.json").is_file() && out.join("report.html").is_file());
}

/// SIGTERM (what `scancel`, a time limit or a preemption sends) stops a run like Ctrl-C: the
/// runs stop at their next tick, their logs are finished ("interrupted"), the exit code is
/// 128 + 15, and the folder's summary.json is this command's (the previous one's was gone
/// before the run logged), with the stopped run's status.
#[test]
fn sigterm_stops_the_runs_finishes_their_logs_and_exits_143() {
    let tmp = tempfile::tempdir().unwrap();
    let r = support::signal_a_long_run(tmp.path(), "TERM", true, false);
    let err = String::from_utf8_lossy(&r.output.stderr);
    assert_eq!(r.output.status.code(), Some(143), "{err}");
    assert!(err.contains("SIGTERM") && !err.contains("panicked"), "{err}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(r.out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["runs"][0]["status"], "stopped", "{s}");
    let l = harness::run::mcaplog::read_log(&r.log).unwrap();
    assert_eq!(l.status(), Some("interrupted"));
}

/// Off a terminal (here: stderr is a pipe) a long command prints a progress line per finished
/// run or row and a line every `GANTRY_SUITE_PROGRESS_EVERY` seconds while nothing finishes.
#[test]
fn off_a_terminal_long_commands_print_progress_lines() {
    let tmp = tempfile::tempdir().unwrap();
    let f = scenario(
        tmp.path(),
        "l",
        "name = \"l\"\nduration = 60.0\n[[controllers]]\nkind = \"c3\"\n",
    );
    let spec = tmp.path().join("spec.toml");
    std::fs::write(
        &spec,
        format!("name = \"s\"\n[[scenarios]]\nfile = {:?}\n[[bars]]\nname = \"b\"\nscenario = \"l\"\ncontroller = \"C3\"\nmetric = \"rms_um\"\nmax = 5.0\n", f.display().to_string()),
    )
    .unwrap();
    let o = support::command()
        .args(["check", spec.to_str().unwrap(), "--no-mcap", "--out"])
        .arg(tmp.path().join("out"))
        .env("GANTRY_SUITE_PROGRESS_EVERY", "0.05")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains("[check] 0/1 runs, "),
        "no periodic line while the run ran:\n{err}"
    );
    assert!(err.contains("[check] 1/1 runs: l C3 done, "), "{err}");

    std::fs::write(
        tmp.path().join("sw.toml"),
        "name = \"sw\"\nbase = \"l.toml\"\nmetric = \"rms_um\"\n[grid]\n\"dead_zone.m_r\" = [0.9, 0.95]\n",
    )
    .unwrap();
    std::fs::write(
        tmp.path().join("l.toml"),
        "name = \"l\"\nduration = 1.0\nmetric_period = 0.5\n[[controllers]]\nkind = \"c3\"\n",
    )
    .unwrap();
    let o = support::command()
        .args(["sweep", "sw.toml", "--out", "swo"])
        .current_dir(tmp.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    for i in 1..=2 {
        assert!(err.contains(&format!("[sweep] {i}/2 rows: row ")), "{err}");
    }
}

/// A two-axis run plots its X axis (error and command), and where Y holds still its
/// estimate errors are not printed as if they were findings.
#[test]
fn a_two_axis_run_plots_x_and_says_when_y_held_still() {
    let tmp = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let o = support::command()
        .args(["run"])
        .arg(root.join("scenarios/cross_ideal_reverse.toml"))
        .arg("--out")
        .arg(tmp.path())
        .arg("--no-mcap")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(text.contains("Y holds still here"), "{text}");
    assert!(
        !text.contains("14.70%"),
        "an unexcited estimate's error is printed:\n{text}"
    );
    for ext in ["png", "svg"] {
        assert!(tmp.path().join(format!("cross_ideal_reverse_C3_x_axis.{ext}")).exists());
    }
    let svg = std::fs::read_to_string(tmp.path().join("cross_ideal_reverse_C3_x_axis.svg")).unwrap();
    assert!(svg.contains("X tracking error") && svg.contains("X control input"));
    let html = std::fs::read_to_string(tmp.path().join("report.html")).unwrap();
    assert!(html.contains("cross_ideal_reverse_C3_x_axis.svg") && html.contains("Y holds still in this scenario"));
}

/// The suite's own scenarios, specs and models go by name from any folder (`exp1`,
/// `stage_1axis`), and `init` says the whole next command.
#[test]
fn the_suites_own_files_go_by_name_from_any_folder() {
    let dir = tempfile::tempdir().unwrap();
    let o = support::suite(&["init", "stage_1axis", "--out", "s"], dir.path()).ok();
    assert!(
        o.stdout_text()
            .contains("next: gantry-suite check s/spec.toml --out s/res"),
        "{o}"
    );
    assert!(dir.path().join("s/stage_1axis.toml").is_file());
    let o = support::suite(
        &["soak", "--scenario", "exp1", "--duration", "10", "--every", "10"],
        dir.path(),
    )
    .ok();
    assert!(o.text().contains("exp1"), "{o}");
    // A name that is none of them is the missing file it is.
    let o = support::suite(&["run", "no_such_scenario"], dir.path()).exits(2);
    assert!(o.stderr_text().contains("no_such_scenario"), "{o}");
}
