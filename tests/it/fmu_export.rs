//! The gantry exported as an FMU (`export-fmu`, the `gantry-fmu` crate), imported back
//! through the `fmi` crate as any FMI 2.0 host would: C3 closing the loop through it gives
//! Experiment I's native figures exactly; two instances with different dead-zones, stepped
//! alternately, give each its own native run; bad settings and calls are refused with
//! fmi2Error, a divergence with its time, and the instance is still there to reset.
//! (fmpy's closed loop, its validation and its log messages: python/fmu_gantry.py;
//! the memory over 100 instantiate/free cycles: tests/it/fmu_export_cycles.rs.)
use crate::support;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _, InstanceCS};
use fmi::traits::{FmiImport as _, FmiInstance};
use harness::plant::AxisLoop;
use harness::rust_ctrl::interface::{Controller, Input, Measurement};
use support::{parse, repo, scenario};

/// exp1's FMU, exported once per test binary by the command line.
fn exp1_fmu() -> &'static Path {
    static FMU: OnceLock<PathBuf> = OnceLock::new();
    FMU.get_or_init(|| {
        // In cargo's scratch folder for tests (target/tmp/), replaced by the next run.
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fmu_export");
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("exp1.fmu");
        let o = Command::new(env!("CARGO_BIN_EXE_gantry-suite"))
            .args(["export-fmu", "scenarios/exp1.toml", "--out"])
            .arg(&out)
            .current_dir(repo(""))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(
            text.contains("inputs:     y.v") && text.contains("y.q, y.qv, y.x, y.xdot, y.w"),
            "{text}"
        );
        out
    })
}

struct Fmu {
    import: Fmi2Import,
}

impl Fmu {
    fn open(path: &Path) -> Self {
        Self {
            import: fmi::import::from_path(path).unwrap(),
        }
    }

    fn vr(&self, name: &str) -> u32 {
        self.import
            .model_description()
            .get_model_variables()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .value_reference
    }

    fn instance(&self, name: &str) -> InstanceCS {
        self.import.instantiate_cs(name, false, false).unwrap()
    }
}

/// Sets `params` (name, value) in initialisation mode and initialises.
fn init(fmu: &Fmu, i: &mut InstanceCS, params: &[(&str, f64)]) -> Result<(), String> {
    FmiInstance::enter_initialization_mode(i, None, 0.0, None).map_err(|e| format!("{e:?}"))?;
    for (n, v) in params {
        i.set_real(&[fmu.vr(n)], &[*v]).map_err(|e| format!("set {n}: {e:?}"))?;
    }
    FmiInstance::exit_initialization_mode(i)
        .map(drop)
        .map_err(|e| format!("{e:?}"))
}

/// A C3 loop through one instance, one tick: read q, q̇ and x, step the controller, set v,
/// doStep. Returns the true position at the tick.
struct Driver {
    c: Box<dyn Controller>,
    vr: [u32; 4],
    k: usize,
    e: Vec<f64>,
}

impl Driver {
    fn new(fmu: &Fmu, c: Box<dyn Controller>) -> Self {
        let mut c = c;
        c.reset();
        Self {
            c,
            vr: [fmu.vr("y.q"), fmu.vr("y.qv"), fmu.vr("y.x"), fmu.vr("y.v")],
            k: 0,
            e: vec![],
        }
    }

    fn tick(&mut self, i: &mut InstanceCS, traj: &harness::rust_ctrl::reference::Trajectory, ts: f64) {
        let mut y = [0.0; 3];
        i.get_real(&self.vr[..3], &mut y).unwrap();
        let t = self.k as f64 * ts;
        let r = traj.at(t);
        self.e.push(y[2] - r.x);
        let v = self.c.step(&Input {
            t,
            reference: r,
            measured: Measurement { x: y[0], v: y[1] },
        });
        i.set_real(&[self.vr[3]], &[v.v]).unwrap();
        i.do_step(t, ts, true).unwrap();
        self.k += 1;
    }

    /// ‖e‖₂, ‖e‖∞ over the last `n` ticks (µm), as the harness computes them.
    fn figures(&self, n: usize) -> (f64, f64) {
        let m = harness::rust_ctrl::norms::Norms::of(self.e[self.e.len() - n..].iter().copied()).scaled(1e6);
        (m.rms, m.max)
    }
}

/// The native run of `exp`'s C3: ‖e‖₂, ‖e‖∞ (µm).
fn native(exp: &harness::Experiment) -> (f64, f64) {
    let mut c = exp.controller("C3").unwrap().build();
    let r = AxisLoop::new(&exp.gantry).run(&exp.loop_spec, c.as_mut()).unwrap();
    let t = r.truth.scaled(1e6);
    (t.rms, t.max)
}

/// exp1 with another dead-zone, as its own scenario file would be.
fn exp1_with_dead_zone(m_r: f64, b_r: f64, m_l: f64, b_l: f64) -> std::sync::Arc<harness::Experiment> {
    let text = std::fs::read_to_string(repo("scenarios/exp1.toml"))
        .unwrap()
        .replace("m_r = 0.9", &format!("m_r = {m_r:?}"))
        .replace("b_r = 1.2", &format!("b_r = {b_r:?}"))
        .replace("m_l = 1.0", &format!("m_l = {m_l:?}"))
        .replace("b_l = -1.0", &format!("b_l = {b_l:?}"));
    let exp = parse(&text, &repo("scenarios/exp1_other_dz.toml")).unwrap();
    assert_eq!(exp.loop_spec.dead_zone.m_r, m_r);
    exp
}

#[test]
fn c3_through_the_fmu_gives_experiment_ones_native_figures_exactly() {
    let exp = scenario("exp1");
    let fmu = Fmu::open(exp1_fmu());
    let mut i = fmu.instance("c3");
    init(&fmu, &mut i, &[]).unwrap();
    let mut d = Driver::new(&fmu, exp.controller("C3").unwrap().build());
    let (ts, n) = (exp.loop_spec.ts, exp.loop_spec.steps());
    for _ in 0..n {
        d.tick(&mut i, &exp.loop_spec.trajectory, ts);
    }
    let got = d.figures(exp.loop_spec.metric_steps());
    let want = native(&exp);
    println!(
        "exp1 C3 through the FMU: {:.9} / {:.9} µm; native {:.9} / {:.9} µm",
        got.0, got.1, want.0, want.1
    );
    assert_eq!(got, want);
    FmiInstance::terminate(&mut i).unwrap();
}

#[test]
fn two_instances_with_different_dead_zones_stepped_alternately_give_each_its_native_run() {
    let fmu = Fmu::open(exp1_fmu());
    let a_exp = scenario("exp1");
    let dz_b = (1.1, 0.8, 0.9, -1.3);
    let b_exp = exp1_with_dead_zone(dz_b.0, dz_b.1, dz_b.2, dz_b.3);
    let mut a = fmu.instance("a");
    let mut b = fmu.instance("b");
    init(&fmu, &mut a, &[]).unwrap();
    init(
        &fmu,
        &mut b,
        &[
            ("dead_zone.m_r", dz_b.0),
            ("dead_zone.b_r", dz_b.1),
            ("dead_zone.m_l", dz_b.2),
            ("dead_zone.b_l", dz_b.3),
        ],
    )
    .unwrap();
    let mut da = Driver::new(&fmu, a_exp.controller("C3").unwrap().build());
    let mut db = Driver::new(&fmu, b_exp.controller("C3").unwrap().build());
    let spec = &a_exp.loop_spec;
    for _ in 0..spec.steps() {
        da.tick(&mut a, &spec.trajectory, spec.ts);
        db.tick(&mut b, &spec.trajectory, spec.ts);
    }
    let n = spec.metric_steps();
    let (ga, gb) = (da.figures(n), db.figures(n));
    let (wa, wb) = (native(&a_exp), native(&b_exp));
    println!("instance a (36): {ga:?} native {wa:?}; instance b {dz_b:?}: {gb:?} native {wb:?}");
    assert_eq!(ga, wa);
    assert_eq!(gb, wb);
    assert_ne!(ga, gb, "the two dead-zones must give different runs");
}

#[test]
fn bad_settings_and_calls_are_refused_and_the_instance_survives() {
    let fmu = Fmu::open(exp1_fmu());
    // A communication step that is not a whole number of physics steps (h = Ts = 0.2 ms).
    let mut i = fmu.instance("bad-step");
    assert!(init(&fmu, &mut i, &[("communication_step", 3e-4)]).is_err());
    // The host may correct it and initialise again.
    i.set_real(&[fmu.vr("communication_step")], &[4e-4]).unwrap();
    FmiInstance::exit_initialization_mode(&mut i).unwrap();
    // A doStep of another size, or from another time, is refused; the right one goes.
    assert!(i.do_step(0.0, 2e-4, true).is_err());
    assert!(i.do_step(1e-3, 4e-4, true).is_err());
    i.do_step(0.0, 8e-4, true).unwrap();
    let mut x = [0.0];
    // Parameters are fixed after initialisation; outputs cannot be set; unknown references.
    assert!(i.set_real(&[fmu.vr("dead_zone.m_r")], &[1.0]).is_err());
    assert!(i.set_real(&[fmu.vr("y.x")], &[1.0]).is_err());
    assert!(i.get_real(&[9999], &mut x).is_err());
    i.get_real(&[fmu.vr("y.x")], &mut x).unwrap();

    // A dead-zone the scenario loader refuses (a negative slope), named at initialisation.
    let mut j = fmu.instance("bad-dz");
    assert!(init(&fmu, &mut j, &[("dead_zone.m_r", -1.0)]).is_err());
    FmiInstance::reset(&mut j).unwrap();
    init(&fmu, &mut j, &[]).unwrap();

    // A divergence: a command far beyond the motor's drives the carriage to the end of its
    // travel; doStep returns an error, later steps are refused, reset brings it back.
    let v = fmu.vr("y.v");
    j.set_real(&[v], &[1e4]).unwrap();
    let mut failed = None;
    for k in 0..50_000 {
        if j.do_step(k as f64 * 2e-4, 2e-4, true).is_err() {
            failed = Some(k);
            break;
        }
    }
    let k = failed.expect("a 10 kV command must reach the end of travel");
    assert!(j.do_step((k + 1) as f64 * 2e-4, 2e-4, true).is_err());
    FmiInstance::reset(&mut j).unwrap();
    init(&fmu, &mut j, &[]).unwrap();
    j.get_real(&[fmu.vr("y.x")], &mut x).unwrap();
    assert_eq!(x[0], 0.0);
}

#[test]
fn the_fmu_carries_its_model_and_mujoco_and_links_them_by_origin() {
    let dir = std::env::temp_dir().join(format!("gantry-fmu-unzip-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let f = std::fs::File::open(exp1_fmu()).unwrap();
    zip::ZipArchive::new(f).unwrap().extract(&dir).unwrap();
    for p in [
        "modelDescription.xml",
        "resources/scenario.toml",
        "resources/model/gantry.xml",
        "binaries/linux64/gantry.so",
        "binaries/linux64/libmujoco.so.3.17.0",
    ] {
        assert!(dir.join(p).is_file(), "{p} missing");
    }
    let so = std::fs::read(dir.join("binaries/linux64/gantry.so")).unwrap();
    let has = |s: &[u8]| so.windows(s.len()).any(|w| w == s);
    assert!(has(b"$ORIGIN\0"), "no $ORIGIN rpath");
    assert!(
        !has(b".mujoco/lib"),
        "the FMU's binary points into the build's checkout"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_scenario_the_fmu_cannot_carry_is_refused_naming_its_key() {
    let dir = std::env::temp_dir().join(format!("gantry-fmu-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    let text = std::fs::read_to_string(repo("scenarios/exp1.toml"))
        .unwrap()
        .replace(
            "model = \"../models/gantry.xml\"",
            &format!("model = {:?}", repo("models/gantry.xml").display().to_string()),
        )
        .replace("m_r = 0.9", "m_r = -0.9");
    std::fs::write(&bad, text).unwrap();
    let out = dir.join("bad.fmu");
    let o = Command::new(env!("CARGO_BIN_EXE_gantry-suite"))
        .args(["export-fmu"])
        .arg(&bad)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("dead_zone") && err.contains("bad.toml"), "{err}");
    assert!(!out.exists() && !dir.join("bad.fmu.partial").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
