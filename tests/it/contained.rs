//! Foreign controllers contained (`harness::run::isolate`): the misbehaving test FMU
//! (examples/fmu/misbehave/misbehave.c, built by build.rs) fails, crashes, hangs, allocates
//! without bound, opens a socket and writes outside its folders, each beside C3 and PD. Every
//! command exits 1 (never by a signal), summary.json holds C3's and PD's figures and each
//! failed run's status and message; a hung run ends at `--run-timeout`, and a SIGTERM ends
//! the command with 143 within the grace period and 2 s, with every finished run written.
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::support;

/// A scenario of C3, PD and one misbehaving FMU per `(name, parameter)`, 2 s long.
fn scenario(dir: &Path, fmus: &[(&str, &str)]) -> PathBuf {
    let fmu = support::repo("examples/fmu/misbehave.fmu");
    let mut text = format!(
        "name = \"contained\"\nmodel = {:?}\nduration = 2.0\nmetric_period = 1.0\n\
         [[controllers]]\nkind = \"c3\"\nname = \"C3\"\n[[controllers]]\nkind = \"pd\"\nname = \"PD\"\n",
        support::defaults().model.display().to_string()
    );
    for (name, param) in fmus {
        text.push_str(&format!(
            "[[controllers]]\nkind = \"fmu\"\nname = \"{name}\"\npath = {:?}\nparameters = {{ {param} = 0.5 }}\n",
            fmu.display().to_string()
        ));
    }
    let path = dir.join(format!(
        "{}.toml",
        fmus.iter().map(|f| f.0).collect::<Vec<_>>().join("_")
    ));
    std::fs::write(&path, text).unwrap();
    path
}

/// C3's and PD's figures are there, as in a run without the FMUs.
fn healthy_runs_kept(runs: &[Value]) {
    for c in ["C3", "PD"] {
        let r = support::record(runs, c);
        assert_eq!(r["status"], "ok", "{r}");
        assert!(r["rms_um"].as_f64().is_some_and(|v| v > 0.0 && v < 500.0), "{r}");
    }
}

fn run(args: &[&str]) -> Output {
    Command::new(support::BIN).args(args).output().unwrap()
}

#[test]
fn a_failing_crashing_and_hanging_fmu_fail_their_runs_and_the_others_finish() {
    let dir = tempfile::tempdir().unwrap();
    let s = scenario(
        dir.path(),
        &[("FAIL", "fail_at"), ("CRASH", "crash_at"), ("HANG", "hang_at")],
    );
    let out = dir.path().join("run");
    let start = Instant::now();
    let o = run(&[
        "run",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--run-timeout",
        "4",
    ]);
    let wall = start.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let runs = support::runs(&out);
    healthy_runs_kept(&runs);
    let fail = support::record(&runs, "FAIL");
    assert_eq!(fail["status"], "error");
    assert_eq!(fail["step"], 2500);
    let msg = fail["message"].as_str().unwrap();
    assert!(
        msg.contains("controller FAIL failed at step 2500")
            && msg.contains("fmi2DoStep at t = 0.500000 s returned Error"),
        "{msg}"
    );
    assert!(!msg.contains("diverged"), "{msg}");
    let crash = support::record(&runs, "CRASH");
    assert_eq!(crash["status"], "crashed");
    assert_eq!(crash["signal"], 11);
    assert!(crash["message"].as_str().unwrap().contains("SIGSEGV"), "{crash}");
    let hang = support::record(&runs, "HANG");
    assert_eq!(hang["status"], "timed_out");
    assert!(wall < 4.0 + 10.0, "the hung run ends at its limit: {wall} s");
    // The failed run's log is finished; the crashed and killed ones are set apart.
    let log = harness::run::mcaplog::read_log(&out.join("contained_FAIL.mcap")).unwrap();
    assert!(log.has_summary && log.read_error.is_none());
    assert_eq!(log.ticks.len(), 2500);
    for name in ["CRASH", "HANG"] {
        assert!(!out.join(format!("contained_{name}.mcap")).exists());
        assert!(out.join(format!("contained_{name}.mcap.partial")).exists());
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("Failed runs: 3") && html.contains("class=\"fail\">crashed"));
    println!("run: exit 1 after {wall:.2} s; {}", msg);
}

#[test]
fn check_fails_the_bars_of_a_crashed_controller_and_passes_the_others() {
    let dir = tempfile::tempdir().unwrap();
    let s = scenario(dir.path(), &[("CRASH", "crash_at")]);
    let spec = dir.path().join("spec.toml");
    std::fs::write(
        &spec,
        format!(
            "name = \"contained\"\n[[scenarios]]\nfile = {:?}\n\
             [[bars]]\nname = \"C3 tracks\"\nscenario = \"contained\"\ncontroller = \"C3\"\nmetric = \"rms_um\"\nmax = 10.0\n\
             [[bars]]\nname = \"the FMU tracks\"\nscenario = \"contained\"\ncontroller = \"CRASH\"\nmetric = \"rms_um\"\nmax = 1000.0\n",
            s.display().to_string()
        ),
    )
    .unwrap();
    let out = dir.path().join("check");
    let o = run(&[
        "check",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-mcap",
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{text}{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        text.contains("PASS C3 tracks") && text.contains("FAIL the FMU tracks"),
        "{text}"
    );
    assert!(text.contains("[contained] CRASH CRASHED"), "{text}");
    let runs = support::runs(&out);
    healthy_runs_kept(&runs);
    assert_eq!(support::record(&runs, "CRASH")["status"], "crashed");
    assert!(
        std::fs::read_to_string(out.join("check.html"))
            .unwrap()
            .contains("Failed runs: 1")
    );
}

#[test]
fn sigterm_ends_a_command_with_a_hung_run_in_the_grace_period() {
    let dir = tempfile::tempdir().unwrap();
    let s = scenario(dir.path(), &[("HANG", "hang_at")]);
    let out = dir.path().join("run");
    let mut child = Command::new(support::BIN)
        .args([
            "run",
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--grace",
            "2",
            "--no-mcap",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // C3 and PD finish in well under a second; the FMU hangs from t = 0.5 s.
    std::thread::sleep(Duration::from_secs(3));
    let sent = Instant::now();
    support::signal(&child, libc::SIGTERM);
    let status = child.wait().unwrap();
    let took = sent.elapsed().as_secs_f64();
    assert_eq!(status.code(), Some(143), "{status:?}");
    assert!(took < 2.0 + 2.0, "exit {took:.2} s after SIGTERM, grace 2 s");
    let runs = support::runs(&out);
    healthy_runs_kept(&runs);
    assert_eq!(support::record(&runs, "HANG")["status"], "stopped");
    println!("SIGTERM: exit 143 {took:.2} s after the signal (grace 2 s)");
}

#[test]
fn a_runaway_allocation_is_out_of_memory_and_the_sandbox_refuses_network_and_writes() {
    let escape = Path::new("/tmp/gantry-fmu-escape.txt");
    let _ = std::fs::remove_file(escape);
    let dir = tempfile::tempdir().unwrap();
    let s = scenario(
        dir.path(),
        &[("ALLOC", "alloc_at"), ("NET", "net_at"), ("WRITE", "write_at")],
    );
    let out = dir.path().join("run");
    let o = run(&[
        "run",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--run-memory",
        "512",
        "--no-mcap",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let runs = support::runs(&out);
    healthy_runs_kept(&runs);
    let alloc = support::record(&runs, "ALLOC");
    assert_eq!(alloc["status"], "out_of_memory", "{alloc}");
    // This machine's kernel (Landlock ABI >= 1, seccomp) refuses both; one without them
    // would let the FMU run on (see harness::run::isolate::sandbox).
    let net = support::record(&runs, "NET");
    let write = support::record(&runs, "WRITE");
    println!(
        "ALLOC: {}\nNET: {}\nWRITE: {}",
        alloc["message"], net["message"], write["message"]
    );
    if std::env::var_os("GANTRY_NO_SANDBOX_CHECK").is_none() {
        assert_eq!(net["status"], "error");
        assert!(
            net["message"]
                .as_str()
                .unwrap()
                .contains("socket(AF_INET) refused: Permission denied"),
            "{net}"
        );
        assert_eq!(write["status"], "error");
        assert!(
            write["message"]
                .as_str()
                .unwrap()
                .contains("refused: Permission denied"),
            "{write}"
        );
        assert!(!escape.exists(), "the FMU wrote outside its folders");
    }
    // In process, nothing limits it: the same FMUs write and connect.
    let out2 = dir.path().join("in-process");
    let s2 = scenario(dir.path(), &[("NET", "net_at"), ("WRITE", "write_at")]);
    let o = run(&[
        "run",
        s2.to_str().unwrap(),
        "--out",
        out2.to_str().unwrap(),
        "--in-process",
        "--no-mcap",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(escape.exists());
    let _ = std::fs::remove_file(escape);
}

#[test]
fn an_isolated_fmu_run_gives_the_in_process_figures_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let pd = support::repo("examples/fmu/pd.toml");
    let mut figures = vec![];
    for flag in [None, Some("--in-process")] {
        let out = dir.path().join(flag.unwrap_or("worker"));
        let mut args = vec!["run", pd.to_str().unwrap(), "--out", out.to_str().unwrap(), "--no-mcap"];
        args.extend(flag);
        let o = run(&args);
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        let runs = support::runs(&out);
        let keep: Vec<(Value, Value, Value, Value)> = runs
            .iter()
            .map(|r| {
                (
                    r["controller"].clone(),
                    r["rms_um"].clone(),
                    r["metrics"].clone(),
                    r["final_estimates"].clone(),
                )
            })
            .collect();
        figures.push(keep);
    }
    assert_eq!(figures[0], figures[1]);
}
