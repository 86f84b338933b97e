//! How long `init` takes on each model the README's table lists, as a user runs it (the
//! process, from start to its `next:` line, the scenario and spec loaded back as `check` will
//! load them), in one run: `cargo bench --bench init`. Medians of 7 rounds per model.
use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// (model, joints to lock)
const MODELS: [(&str, &[&str]); 9] = [
    ("models/gantry.xml", &[]),
    ("models/stage_1axis.xml", &[]),
    ("models/stage_lab.xml", &[]),
    ("tests/fixtures/models/gymnasium/inverted_pendulum.xml", &["hinge"]),
    (
        "tests/fixtures/models/gymnasium/inverted_double_pendulum.xml",
        &["hinge", "hinge2"],
    ),
    ("tests/fixtures/models/dm_control/cartpole.xml", &["hinge_1"]),
    ("tests/fixtures/models/dm_control/ball_in_cup.xml", &[]),
    ("tests/fixtures/models/dm_control/point_mass.xml", &[]),
    ("tests/fixtures/models/mujoco/press.xml", &[]),
];

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    println!("{:<62} {:>10} {:>8}", "init on", "median", "exit");
    let mut worst: f64 = 0.0;
    for (model, locks) in MODELS {
        let mut times = vec![];
        let mut code = None;
        for round in 0..7 {
            let out = dir.path().join(format!("r{round}"));
            let _ = std::fs::remove_dir_all(&out);
            let mut c = Command::new(env!("CARGO_BIN_EXE_gantry-suite"));
            c.arg("init").arg(root.join(model)).arg("--out").arg(&out);
            for l in locks {
                c.args(["--lock", l]);
            }
            let t = Instant::now();
            let o = c.output().unwrap();
            times.push(t.elapsed().as_secs_f64());
            code = o.status.code();
        }
        times.sort_by(f64::total_cmp);
        let median = times[times.len() / 2];
        worst = worst.max(median);
        let name = if locks.is_empty() {
            model.to_string()
        } else {
            format!("{model} --lock {}", locks.join(" --lock "))
        };
        println!(
            "{name:<62} {:>8.3} s {:>8}",
            median,
            code.map_or("-".into(), |c| c.to_string())
        );
    }
    println!("slowest median: {worst:.3} s (the target: under 1 s)");
}
