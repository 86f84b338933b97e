//! The suite's binary package's build script:
//!
//! 1. the rpath to the MuJoCo runtime for the suite's binary and its end-to-end tests (the
//!    folder comes from harness/build.rs, which fetches the runtime, through the `links`
//!    metadata `DEP_MUJOCO_RUNTIME_LIBDIR`);
//! 2. the test FMUs (git-ignored): `examples/fmu/pd.fmu`, `examples/fmu/pd/pd.c` compiled
//!    against the standard FMI 2.0 headers (vendor/fmi-sys/fmi-standard2/headers) into
//!    `binaries/linux64/pd.so`, and its FMI 3.0 twin `examples/fmu/pd3.fmu` from
//!    `examples/fmu/pd3/pd3.c` (vendor/fmi-sys/fmi-standard3/headers, `binaries/x86_64-linux`
//!    as FMI 3.0 names the platform), both with the law of `examples/fmu/pd/pd_law.h`; each
//!    zipped with its `modelDescription.xml`, written under a temporary name and renamed into
//!    place.
use std::io::Write;
use std::path::{Path, PathBuf};

fn main() {
    println!("cargo::rerun-if-env-changed=DEP_MUJOCO_RUNTIME_LIBDIR");
    if let Ok(dir) = std::env::var("DEP_MUJOCO_RUNTIME_LIBDIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
    }
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    println!("cargo::rerun-if-changed=examples/fmu/pd/pd_law.h");
    for fmu in [
        TestFmu {
            id: "pd",
            standard: "fmi-standard2",
            platform: "linux64",
        },
        TestFmu {
            id: "pd3",
            standard: "fmi-standard3",
            platform: "x86_64-linux",
        },
    ] {
        if let Err(e) = fmu.build(&root) {
            println!(
                "cargo::warning=the test FMU examples/fmu/{}.fmu was not built: {e}",
                fmu.id
            );
        }
    }
}

/// One test FMU: its model identifier (its folder under examples/fmu, its C file, its
/// library), the headers of its FMI version, and the platform folder that version names.
struct TestFmu {
    id: &'static str,
    standard: &'static str,
    platform: &'static str,
}

impl TestFmu {
    fn build(&self, root: &Path) -> Result<(), String> {
        let id = self.id;
        let src = root.join("examples/fmu").join(id);
        let headers = root.join("vendor/fmi-sys").join(self.standard).join("headers");
        let c_file = src.join(format!("{id}.c"));
        for f in [&c_file, &src.join("modelDescription.xml")] {
            println!("cargo::rerun-if-changed={}", f.display());
        }
        let out = PathBuf::from(std::env::var("OUT_DIR").unwrap());
        let lib = out.join(format!("{id}.so"));
        // The C compiler the cc crate would use; a shared library, with the C standard's
        // floating point (no contraction into fused multiply-adds: the FMU must compute what
        // rust-ctrl's PD computes).
        let cc = cc::Build::new().get_compiler();
        let status = cc
            .to_command()
            .args(["-shared", "-fPIC", "-O2", "-ffp-contract=off", "-std=c99"])
            .arg("-I")
            .arg(&headers)
            .arg("-I")
            .arg(root.join("examples/fmu/pd"))
            .arg(&c_file)
            .arg("-o")
            .arg(&lib)
            .arg("-lm")
            .status()
            .map_err(|e| format!("cannot run the C compiler: {e}"))?;
        if !status.success() {
            return Err(format!("the C compiler failed ({status})"));
        }
        let fmu = root.join(format!("examples/fmu/{id}.fmu"));
        let tmp = fmu.with_file_name(format!(".{id}.fmu.partial-{}", std::process::id()));
        let read = |p: &Path| std::fs::read(p).map_err(|e| format!("{}: {e}", p.display()));
        let file = std::fs::File::create(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
        let mut zip = zip::ZipWriter::new(file);
        let lib_name = format!("binaries/{}/{id}.so", self.platform);
        let opts = zip::write::SimpleFileOptions::default();
        for (name, bytes) in [
            ("modelDescription.xml", read(&src.join("modelDescription.xml"))?),
            (lib_name.as_str(), read(&lib)?),
        ] {
            zip.start_file(name, opts).map_err(|e| e.to_string())?;
            zip.write_all(&bytes).map_err(|e| e.to_string())?;
        }
        zip.finish().map_err(|e| e.to_string())?;
        std::fs::rename(&tmp, &fmu).map_err(|e| format!("{}: {e}", fmu.display()))
    }
}
