//! The FMU's binary finds the MuJoCo runtime beside itself (`binaries/linux64/` of the FMU):
//! an `$ORIGIN` rpath and nothing else, so an exported FMU never reaches for this
//! checkout's `.mujoco/lib`.
//!
//! It is also linked `-z nodelete`: a host's `dlclose` leaves it mapped, so a host that
//! loads and unloads the library with every instance (the `fmi` crate, fmpy's FMU2Slave)
//! does not pay the loader's per-load memory each time (about 500 B per dlopen/dlclose
//! cycle of glibc's, measured in tests/it/fmu_export_cycles.rs's development), and nothing a
//! host keeps (a callback, a thread-local destructor) can point into unmapped code.
fn main() {
    println!("cargo::rustc-cdylib-link-arg=-Wl,-rpath,$ORIGIN");
    println!("cargo::rustc-cdylib-link-arg=-Wl,-z,nodelete");
}
