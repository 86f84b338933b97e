//! The FMU's binary finds the MuJoCo runtime beside itself (`binaries/linux64/` of the FMU):
//! an `$ORIGIN` rpath and nothing else, so an exported FMU never reaches for this
//! checkout's `.mujoco/lib`.
fn main() {
    println!("cargo::rustc-cdylib-link-arg=-Wl,-rpath,$ORIGIN");
}
