//! The binary's rpath to the MuJoCo runtime, which harness/build.rs fetched (passed on as
//! the `links` metadata `DEP_MUJOCO_RUNTIME_LIBDIR`), so that it runs with nothing set.
fn main() {
    println!("cargo::rerun-if-env-changed=DEP_MUJOCO_RUNTIME_LIBDIR");
    if let Ok(dir) = std::env::var("DEP_MUJOCO_RUNTIME_LIBDIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
    }
}
