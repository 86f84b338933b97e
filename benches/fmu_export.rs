//! Cost per tick of the gantry exported as an FMU (`export-fmu scenarios/exp1.toml`),
//! against the native tick, in one run: `cargo bench --bench fmu_export`.
//!
//! Experiment I's C3 (100 000 ticks), four ways, medians of 7 rounds:
//! - **native**: the suite's closed loop (`AxisLoop::run`);
//! - **stepped plant**: `harness::plant::SteppedPlant` with C3 outside it, no FFI (the FMU's core);
//! - **FMU closed loop**: C3 through the FMU as a host drives it (the `fmi` crate's import):
//!   fmi2GetReal of y.q, y.qv, y.x, fmi2SetReal of y.v, fmi2DoStep, per tick;
//! - **doStep alone**: the same FMU replaying the recorded commands: fmi2SetReal + fmi2DoStep.
use std::time::Instant;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _};
use fmi::traits::{FmiImport as _, FmiInstance};
use harness::plant::AxisLoop;
use harness::plant::SteppedPlant;
use harness::rust_ctrl::Registry;
use harness::rust_ctrl::interface::{Input, Measurement};
use harness::setup::experiment::{Context, Experiment, Overrides};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let ctx = Context::new(Registry::builtin(), root.join("models/gantry.xml"));
    let scenario = root.join("scenarios/exp1.toml");
    let e = Experiment::load(&scenario, &ctx, &Overrides::default()).unwrap();
    let dir = std::env::temp_dir().join(format!("gantry-fmu-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fmu_path = dir.join("exp1.fmu");
    let lib = gantry_fmu::export::find_library(&std::env::current_exe().unwrap()).unwrap();
    gantry_fmu::export(&scenario, &ctx, &fmu_path, &lib).unwrap();
    let import: Fmi2Import = fmi::import::from_path(&fmu_path).unwrap();
    let vr = |name: &str| {
        import
            .model_description()
            .get_model_variables()
            .find(|v| v.name == name)
            .unwrap()
            .value_reference
    };
    let (read, write) = ([vr("y.q"), vr("y.qv"), vr("y.x")], [vr("y.v")]);
    let plan = e.controller("C3").unwrap();
    let spec = &e.loop_spec;
    let (n, ts) = (spec.steps(), spec.ts);
    let mut rounds = [vec![], vec![], vec![], vec![]];
    let mut commands = Vec::with_capacity(n);
    for _ in 0..7 {
        // Native.
        let mut c = plan.build();
        let mut lp = AxisLoop::new(&e.gantry);
        let t0 = Instant::now();
        let r = lp.run(spec, c.as_mut()).unwrap();
        rounds[0].push(t0.elapsed().as_secs_f64() / n as f64);
        std::hint::black_box(r.truth);

        // The stepped plant.
        let mut c = plan.build();
        c.reset();
        let t0 = Instant::now();
        let mut plant = SteppedPlant::new(e.gantry.clone(), spec.clone()).unwrap();
        for k in 0..n {
            let t = k as f64 * ts;
            let o = plant.outputs().y;
            let v = c.step(&Input {
                t,
                reference: spec.trajectory.at(t),
                measured: Measurement { x: o.q, v: o.qv },
            });
            plant.step(v.v, 0.0).unwrap();
        }
        rounds[1].push(t0.elapsed().as_secs_f64() / n as f64);

        // The FMU in a closed loop.
        let mut c = plan.build();
        c.reset();
        let mut i = import.instantiate_cs("bench", false, false).unwrap();
        FmiInstance::enter_initialization_mode(&mut i, None, 0.0, None).unwrap();
        FmiInstance::exit_initialization_mode(&mut i).unwrap();
        commands.clear();
        let mut y = [0.0; 3];
        let t0 = Instant::now();
        for k in 0..n {
            let t = k as f64 * ts;
            i.get_real(&read, &mut y).unwrap();
            let v = c
                .step(&Input {
                    t,
                    reference: spec.trajectory.at(t),
                    measured: Measurement { x: y[0], v: y[1] },
                })
                .v;
            i.set_real(&write, &[v]).unwrap();
            i.do_step(t, ts, true).unwrap();
            commands.push(v);
        }
        rounds[2].push(t0.elapsed().as_secs_f64() / n as f64);
        drop(i);

        // doStep alone, replaying the commands.
        let mut i = import.instantiate_cs("bench-replay", false, false).unwrap();
        FmiInstance::enter_initialization_mode(&mut i, None, 0.0, None).unwrap();
        FmiInstance::exit_initialization_mode(&mut i).unwrap();
        let t0 = Instant::now();
        for (k, v) in commands.iter().enumerate() {
            i.set_real(&write, &[*v]).unwrap();
            i.do_step(k as f64 * ts, ts, true).unwrap();
        }
        rounds[3].push(t0.elapsed().as_secs_f64() / n as f64);
    }
    let us: Vec<f64> = rounds.into_iter().map(|r| median(r) * 1e6).collect();
    println!("The gantry as an FMU against the native tick: Experiment I, C3, {n} ticks, medians of 7 rounds");
    for (label, v) in [
        ("native closed loop (AxisLoop)        ", us[0]),
        ("stepped plant, C3 outside (no FFI)   ", us[1]),
        ("FMU closed loop: get 3, set 1, doStep", us[2]),
        ("FMU doStep alone (set v, doStep)     ", us[3]),
    ] {
        println!("  {label} {v:.3} µs/tick  ({:.2}× native)", v / us[0]);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
