//! Emits the rpath to the MuJoCo runtime for the suite's binary and its end-to-end tests.
//! The folder comes from harness/build.rs (which fetches the runtime) through the `links`
//! metadata `DEP_MUJOCO_RUNTIME_LIBDIR`.
fn main() {
    println!("cargo::rerun-if-env-changed=DEP_MUJOCO_RUNTIME_LIBDIR");
    if let Ok(dir) = std::env::var("DEP_MUJOCO_RUNTIME_LIBDIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
    }
}
