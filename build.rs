//! The suite's binary package's build script:
//!
//! 1. the rpath to the MuJoCo runtime for the suite's binary and its end-to-end tests (the
//!    folder comes from harness/build.rs, which fetches the runtime, through the `links`
//!    metadata `DEP_MUJOCO_RUNTIME_LIBDIR`);
//! 2. the test FMU, `examples/fmu/pd.fmu` (git-ignored): `examples/fmu/pd/pd.c` compiled
//!    against the standard FMI 2.0 headers (vendor/fmi-sys/fmi-standard2/headers) into
//!    `binaries/linux64/pd.so`, zipped with its `modelDescription.xml`, written under a
//!    temporary name and renamed into place.
use std::io::Write;
use std::path::{Path, PathBuf};

fn main() {
    println!("cargo::rerun-if-env-changed=DEP_MUJOCO_RUNTIME_LIBDIR");
    if let Ok(dir) = std::env::var("DEP_MUJOCO_RUNTIME_LIBDIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
    }
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    if let Err(e) = test_fmu(&root) {
        println!("cargo::warning=the test FMU examples/fmu/pd.fmu was not built: {e}");
    }
}

fn test_fmu(root: &Path) -> Result<(), String> {
    let src = root.join("examples/fmu/pd");
    let headers = root.join("vendor/fmi-sys/fmi-standard2/headers");
    for f in ["pd.c", "modelDescription.xml"] {
        println!("cargo::rerun-if-changed={}", src.join(f).display());
    }
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap());
    let lib = out.join("pd.so");
    // The C compiler the cc crate would use; a shared library, with the C standard's
    // floating point (no contraction into fused multiply-adds: the FMU must compute what
    // rust-ctrl's PD computes).
    let cc = cc::Build::new().get_compiler();
    let status = cc
        .to_command()
        .args(["-shared", "-fPIC", "-O2", "-ffp-contract=off", "-std=c99"])
        .arg("-I")
        .arg(&headers)
        .arg(src.join("pd.c"))
        .arg("-o")
        .arg(&lib)
        .arg("-lm")
        .status()
        .map_err(|e| format!("cannot run the C compiler: {e}"))?;
    if !status.success() {
        return Err(format!("the C compiler failed ({status})"));
    }
    let fmu = root.join("examples/fmu/pd.fmu");
    let tmp = fmu.with_file_name(format!(".pd.fmu.partial-{}", std::process::id()));
    let read = |p: &Path| std::fs::read(p).map_err(|e| format!("{}: {e}", p.display()));
    let file = std::fs::File::create(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default();
    for (name, bytes) in [
        ("modelDescription.xml", read(&src.join("modelDescription.xml"))?),
        ("binaries/linux64/pd.so", read(&lib)?),
    ] {
        zip.start_file(name, opts).map_err(|e| e.to_string())?;
        zip.write_all(&bytes).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    std::fs::rename(&tmp, &fmu).map_err(|e| format!("{}: {e}", fmu.display()))
}
