//! Fetches the MuJoCo 3.17.0 runtime so that `cargo run` and `cargo test` need no set-up.
//!
//! mujoco-rs links `-lmujoco` through pkg-config (`.mujoco/pkgconfig/mujoco.pc`, found via
//! `PKG_CONFIG_PATH` from `.cargo/config.toml`); pkg-config does not check that the library
//! exists, so this script puts it there before anything links:
//!
//! 1. `<workspace>/.mujoco/lib/libmujoco.so.3.17.0` present with the expected SHA-256: done.
//! 2. Otherwise `python3 -m pip download` the official `mujoco==3.17.0` wheel (PyPI), take the
//!    one file `mujoco/libmujoco.so.3.17.0` out of it, verify its SHA-256, move it into place
//!    atomically, and add the `libmujoco.so` link that the linker looks for.
//!
//! It then emits an rpath to that folder for this crate's binaries, tests and benches, and
//! passes the folder to dependents as `DEP_MUJOCO_RUNTIME_LIBDIR` (the root package's
//! build script emits the same rpath for the suite's binary and end-to-end tests).
//!
//! `MUJOCO_DYNAMIC_LINK_DIR=/abs/path/to/mujoco-3.17.0/lib` (mujoco-rs's own variable) uses
//! your MuJoCo instead: no fetch, and the rpath points there.
//!
//! It also captures the build's git commit (`GANTRY_GIT_COMMIT`, "unknown" outside a git
//! checkout), which every log records: the commit the binary was built from, not the one the
//! checkout happens to be at when it runs.
use std::env;
use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

use sha2::{Digest, Sha256};

const VERSION: &str = "3.17.0";
const LIB_NAME: &str = "libmujoco.so.3.17.0";
/// SHA-256 of `mujoco/libmujoco.so.3.17.0` in the manylinux x86_64 wheel of mujoco==3.17.0.
const LIB_SHA256: &str = "23496b023ee80fb61ab71167e94bc649f9941710fde96b18bb8204fb332523ad";
const WHEEL_PLATFORM: &str = "manylinux_2_28_x86_64";

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    println!("cargo::rerun-if-env-changed=PYTHON");

    build_info();
    if env::var("DOCS_RS").is_ok() {
        return;
    }
    let libdir = match env::var("MUJOCO_DYNAMIC_LINK_DIR") {
        Ok(dir) if !dir.is_empty() => PathBuf::from(dir),
        _ => {
            let ws = PathBuf::from(env::var("CARGO_MANIFEST_DIR").unwrap())
                .parent()
                .unwrap()
                .to_path_buf();
            let libdir = ws.join(".mujoco").join("lib");
            if let Err(msg) = ensure_runtime(&libdir) {
                fail(&msg);
            }
            println!("cargo::rerun-if-changed={}", libdir.join(LIB_NAME).display());
            libdir
        }
    };
    println!("cargo::rustc-link-arg=-Wl,-rpath,{}", libdir.display());
    println!("cargo::metadata=libdir={}", libdir.display());
}

/// `GANTRY_GIT_COMMIT`: `git rev-parse HEAD` of the workspace, rerun when HEAD moves.
///
/// Only files that exist are watched (`git_files`, build/git_watch.rs): the git folder's
/// `HEAD`, the branch's loose ref where there is one, else `packed-refs` and the folder the
/// next loose ref goes into. The git folder is found as git finds it: `.git` itself, or the
/// folder a `.git` file points to (a worktree, a submodule), whose refs live in its common
/// folder (`commondir`).
fn build_info() {
    let ws = PathBuf::from(env::var("CARGO_MANIFEST_DIR").unwrap())
        .parent()
        .unwrap()
        .to_path_buf();
    let commit = Command::new("git")
        .arg("-C")
        .arg(&ws)
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into());
    println!("cargo::rustc-env=GANTRY_GIT_COMMIT={commit}");
    for watched in git_files(&ws) {
        println!("cargo::rerun-if-changed={}", watched.display());
    }
}

// The files to watch, in a file of its own so that `tests/it/architecture.rs` can check them
// on a `git init` repository, a packed clone and a worktree.
include!("build/git_watch.rs");

fn fail(msg: &str) -> ! {
    eprintln!(
        "\nerror: could not set up the MuJoCo {VERSION} runtime: {msg}\n\n\
         The build fetches it from PyPI's official mujoco=={VERSION} wheel with\n  \
         python3 -m pip download --no-deps --only-binary=:all: --platform {WHEEL_PLATFORM} \
         --python-version 3.11 mujoco=={VERSION}\n\
         To supply it by hand instead, either\n  \
         - put mujoco/{LIB_NAME} from that wheel at .mujoco/lib/{LIB_NAME} (sha256 {LIB_SHA256}), or\n  \
         - set MUJOCO_DYNAMIC_LINK_DIR=/absolute/path/to/mujoco-{VERSION}/lib (a folder with libmujoco.so).\n"
    );
    std::process::exit(1);
}

fn sha256_of(path: &Path) -> Result<String, String> {
    let mut file = fs::File::open(path).map_err(|e| format!("cannot open {}: {e}", path.display()))?;
    let mut hasher = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = file
            .read(&mut buf)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
    }
    Ok(hasher.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

fn ensure_link(libdir: &Path) -> Result<(), String> {
    let link = libdir.join("libmujoco.so");
    if fs::read_link(&link).is_ok_and(|t| t == Path::new(LIB_NAME)) {
        return Ok(());
    }
    let _ = fs::remove_file(&link);
    #[cfg(unix)]
    {
        match std::os::unix::fs::symlink(LIB_NAME, &link) {
            Ok(()) => Ok(()),
            // Another build created it meanwhile.
            Err(_) if fs::read_link(&link).is_ok() => Ok(()),
            Err(e) => Err(format!("cannot create {}: {e}", link.display())),
        }
    }
    #[cfg(not(unix))]
    Err("only Linux x86_64 is supported by the automatic fetch".into())
}

fn ensure_runtime(libdir: &Path) -> Result<(), String> {
    let lib = libdir.join(LIB_NAME);
    if lib.is_file() && sha256_of(&lib)? == LIB_SHA256 {
        return ensure_link(libdir);
    }
    if env::var("CARGO_CFG_TARGET_OS").as_deref() != Ok("linux")
        || env::var("CARGO_CFG_TARGET_ARCH").as_deref() != Ok("x86_64")
    {
        return Err("the automatic fetch supports linux x86_64 only".into());
    }
    fs::create_dir_all(libdir).map_err(|e| format!("cannot create {}: {e}", libdir.display()))?;
    let out = PathBuf::from(env::var("OUT_DIR").unwrap()).join("mujoco-wheel");
    let _ = fs::remove_dir_all(&out);
    fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;

    let python = env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    println!("cargo::warning=fetching the MuJoCo {VERSION} runtime from PyPI (mujoco=={VERSION} wheel)");
    let status = Command::new(&python)
        .args([
            "-m",
            "pip",
            "download",
            "--no-deps",
            "--only-binary=:all:",
            "--platform",
        ])
        .arg(WHEEL_PLATFORM)
        .args(["--python-version", "3.11", "--disable-pip-version-check", "-q", "-d"])
        .arg(&out)
        .arg(format!("mujoco=={VERSION}"))
        .status()
        .map_err(|e| format!("cannot run `{python} -m pip` ({e}); is Python 3 with pip installed?"))?;
    if !status.success() {
        return Err(format!(
            "`{python} -m pip download mujoco=={VERSION}` failed ({status})"
        ));
    }
    let wheel = fs::read_dir(&out)
        .map_err(|e| format!("cannot list {}: {e}", out.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|x| x == "whl"))
        .ok_or_else(|| format!("pip produced no wheel in {}", out.display()))?;
    let file = fs::File::open(&wheel).map_err(|e| format!("cannot open {}: {e}", wheel.display()))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("{} is not a wheel: {e}", wheel.display()))?;
    let mut entry = zip
        .by_name(&format!("mujoco/{LIB_NAME}"))
        .map_err(|e| format!("{} has no mujoco/{LIB_NAME}: {e}", wheel.display()))?;
    let tmp = libdir.join(format!(".{LIB_NAME}.partial-{}", std::process::id()));
    {
        let mut dst = fs::File::create(&tmp).map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
        std::io::copy(&mut entry, &mut dst).map_err(|e| format!("cannot extract to {}: {e}", tmp.display()))?;
    }
    let got = sha256_of(&tmp)?;
    if got != LIB_SHA256 {
        let _ = fs::remove_file(&tmp);
        return Err(format!(
            "checksum mismatch for {LIB_NAME}: expected {LIB_SHA256}, got {got}"
        ));
    }
    fs::rename(&tmp, &lib).map_err(|e| format!("cannot move into {}: {e}", lib.display()))?;
    let _ = fs::remove_dir_all(&out);
    ensure_link(libdir)
}
