//! The bad-input corpus (tests/bad_inputs/cases.toml): every case is a clear error with exit
//! code 2 that names the file, key and value; none panics; none leaves a summary behind.
use std::process::Command;

use crate::support;

#[test]
fn every_bad_input_is_a_clear_error_with_exit_code_2() {
    let (dir, corpus) = support::bad_inputs();
    assert!(corpus.case.len() >= 20, "the corpus has {} cases", corpus.case.len());
    let tmp = tempfile::tempdir().unwrap();
    let mut failures = vec![];
    for c in &corpus.case {
        let out = tmp.path().join(format!("out-{}", c.name));
        let mut args = c.args.clone();
        if !args.iter().any(|a| a == "--out") && args[0] != "review" {
            args.extend(["--out".to_string(), out.display().to_string()]);
        }
        let o = Command::new(env!("CARGO_BIN_EXE_gantry-suite"))
            .args(&args)
            .current_dir(&dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        let mut why = vec![];
        if o.status.code() != Some(2) {
            why.push(format!("exit {:?}", o.status.code()));
        }
        for e in &c.expect {
            if !err.contains(e.as_str()) {
                why.push(format!("stderr lacks {e:?}"));
            }
        }
        if err.contains("panicked") {
            why.push("panicked".into());
        }
        for f in ["summary.json", "sweep.json"] {
            if out.join(f).exists() {
                why.push(format!("left a {f}"));
            }
        }
        if !why.is_empty() {
            failures.push(format!("{}: {} — stderr: {}", c.name, why.join(", "), err.trim()));
        }
    }
    assert!(
        failures.is_empty(),
        "{} case(s) failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
