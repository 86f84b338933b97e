// The rpath to the MuJoCo runtime (see the root build.rs).
fn main() {
    if let Ok(dir) = std::env::var("DEP_MUJOCO_RUNTIME_LIBDIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
    }
}
