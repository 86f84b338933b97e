//! The extension module's rpath to the MuJoCo runtime the harness links (fetched by
//! harness/build.rs, passed on as `DEP_MUJOCO_RUNTIME_LIBDIR`). Where that folder is gone,
//! `gantry_ctrl` imports the official `mujoco` package first, whose wheel ships the very same
//! library (the same SONAME), so the loader finds it loaded already.
fn main() {
    println!("cargo::rerun-if-env-changed=DEP_MUJOCO_RUNTIME_LIBDIR");
    if let Ok(dir) = std::env::var("DEP_MUJOCO_RUNTIME_LIBDIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
    }
}
