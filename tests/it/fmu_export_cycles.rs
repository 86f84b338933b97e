//! The gantry FMU leaks nothing over batches of 100 instantiate / set a parameter /
//! initialise / step / terminate / reset / initialise / step / free cycles, counted by
//! glibc's heap in use (`mallinfo2`: every Rust and MuJoCo allocation of the process,
//! mmapped blocks included). Its own test binary, so no other test allocates meanwhile.
//! The `fmi` crate loads and unloads the FMU's library with each instance; the library is
//! linked `-z nodelete` (fmu-export/build.rs), without which each load cost about 500 B.
use std::path::PathBuf;
use std::process::Command;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _};
use fmi::traits::{FmiImport as _, FmiInstance};

/// Bytes of heap in use (small blocks and mmapped ones).
fn heap() -> usize {
    // SAFETY: mallinfo2 only reads the allocator's counters.
    #[allow(unsafe_code)]
    let m = unsafe { libc::mallinfo2() };
    m.uordblks + m.hblkhd
}

#[test]
fn a_hundred_instantiate_free_cycles_leak_nothing() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fmu_export_cycles");
    std::fs::create_dir_all(&dir).unwrap();
    let fmu: PathBuf = dir.join("exp1.fmu");
    let o = Command::new(env!("CARGO_BIN_EXE_gantry-suite"))
        .args(["export-fmu", "scenarios/exp1.toml", "--out"])
        .arg(&fmu)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let import: Fmi2Import = fmi::import::from_path(&fmu).unwrap();
    let vr = |name: &str| {
        import
            .model_description()
            .get_model_variables()
            .find(|v| v.name == name)
            .unwrap()
            .value_reference
    };
    let (v, m_r) = (vr("y.v"), vr("dead_zone.m_r"));
    let cycle = || {
        let mut i = import.instantiate_cs("cycle", false, false).unwrap();
        FmiInstance::enter_initialization_mode(&mut i, None, 0.0, None).unwrap();
        i.set_real(&[m_r], &[0.95]).unwrap();
        FmiInstance::exit_initialization_mode(&mut i).unwrap();
        for k in 0..200 {
            i.set_real(&[v], &[2.0]).unwrap();
            i.do_step(k as f64 * 2e-4, 2e-4, true).unwrap();
        }
        FmiInstance::terminate(&mut i).unwrap();
        FmiInstance::reset(&mut i).unwrap();
        FmiInstance::enter_initialization_mode(&mut i, None, 0.0, None).unwrap();
        FmiInstance::exit_initialization_mode(&mut i).unwrap();
        i.do_step(0.0, 2e-4, true).unwrap();
        // fmi2FreeInstance when `i` drops.
    };
    // Warm-up: the allocator's caches, the loader's and the import's first allocations.
    for _ in 0..20 {
        cycle();
    }
    let before = heap();
    // What one live, initialised instance holds (its model, MuJoCo data, the scenario).
    let mut live = import.instantiate_cs("live", false, false).unwrap();
    FmiInstance::enter_initialization_mode(&mut live, None, 0.0, None).unwrap();
    FmiInstance::exit_initialization_mode(&mut live).unwrap();
    let one = heap().saturating_sub(before);
    drop(live);
    // Batches of 100: a leak of L bytes per cycle grows every batch by 100·L; the
    // allocator's warming (its arenas and caches, glibc's tcache counts as in use) fades.
    let mut growth = [0i64; 6];
    for g in &mut growth {
        let start = heap();
        for _ in 0..100 {
            cycle();
        }
        *g = heap() as i64 - start as i64;
    }
    println!("heap growth per 100 cycles: {growth:?} B; one live instance holds {one} B");
    assert!(one > 100_000, "one instance should hold its model and data ({one} B)");
    // Some batch grows by less than 200 B per cycle: no leak of that size or more (one
    // instance's model and data are 13.8 MB; a leaked scenario text alone is 1 kB).
    let least = *growth.iter().min().unwrap();
    assert!(
        least < 20_000,
        "every batch of 100 cycles left 20 kB or more behind: {growth:?} B"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
