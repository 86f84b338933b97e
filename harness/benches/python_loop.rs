//! Per-step cost of the Python-driven closed loop (official mujoco bindings + gantry_ctrl)
//! against the native harness, in one run: `cargo bench -p harness --bench python_loop`.
//! Needs GANTRY_PYTHON (or python3) with gantry_ctrl and mujoco==3.17.0 installed.
use std::process::Command;
use std::time::Instant;

use harness::plant::AxisLoop;

mod common;

fn main() {
    let path = common::repo("scenarios/exp1.toml");
    let e = common::experiment("scenarios/exp1.toml");
    let c3_plan = e.controller("C3").unwrap();
    let (g, spec) = (&e.gantry, &e.loop_spec);
    let n = spec.steps() as f64;
    let mut times = vec![];
    for _ in 0..5 {
        let mut c3 = c3_plan.build();
        let t0 = Instant::now();
        std::hint::black_box(AxisLoop::new(g).run(spec, c3.as_mut()).unwrap().truth);
        times.push(t0.elapsed().as_secs_f64() / n);
    }
    let native = common::median(times);
    println!(
        "native harness, C3, Exp. I:            {:.3} µs/step (median of 5 × {n} steps)",
        native * 1e6
    );
    let py = std::env::var("GANTRY_PYTHON").unwrap_or_else(|_| "python3".into());
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../python/cross_check.py");
    match Command::new(&py).arg(script).arg(&path).output() {
        Ok(o) if o.status.success() => {
            let runs: Vec<serde_json::Value> = serde_json::from_slice(&o.stdout).unwrap();
            for r in runs {
                let us = r["wall_s"].as_f64().unwrap() / n * 1e6;
                println!(
                    "python + official mujoco ({:<8}):   {us:.3} µs/step   {:.1}× native",
                    r["mode"].as_str().unwrap(),
                    us / (native * 1e6)
                );
            }
        }
        _ => println!("python loop: skipped ({py} lacks gantry_ctrl or mujoco)"),
    }
    // A Python controller in the harness's own loop: the cost of the call itself.
    let script = common::repo("python/bench_step.py");
    match Command::new(&py).arg(script).output() {
        Ok(o) if o.status.success() => {
            let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
            let us = |k: &str| v[k].as_f64().unwrap() * 1e6;
            let (native, python, pure) = (us("native"), us("python"), us("pure_python"));
            println!("per tick of the harness's loop, driven from Python (medians of 5 rounds):");
            println!("  native controller returning a constant (rust-ctrl PD, gains 0): {native:.3} µs");
            println!(
                "  Python `step` returning a constant:                            {python:.3} µs   (+{:.3} µs; target ≤ +1 µs)",
                python - native
            );
            println!(
                "  pure-Python loop, official mujoco, the same work:               {pure:.3} µs   ({:.1}× the harness with the Python step)",
                pure / python
            );
            let (here, worker) = (us("kind_in_process"), us("kind_worker"));
            println!("  the same class as kind = \"python\" in a scenario file:");
            println!("    run by the Python API, in process:                           {here:.3} µs");
            println!(
                "    run by the command line, in its worker process:              {worker:.3} µs   ({:.2}× in process)",
                worker / here
            );
        }
        Ok(o) => println!("python step: failed: {}", String::from_utf8_lossy(&o.stderr)),
        Err(e) => println!("python step: skipped ({py}: {e})"),
    }
}
