//! The worker's limits, set by the worker on itself before it loads any foreign code (so the
//! suite's own start-up is not constrained, and nothing runs between `fork` and `exec`).
//! Least privilege: the controller may do what a control law needs (compute, read its own
//! files, write its temporary files and the run's log) and nothing else.
//! - **memory**: `RLIMIT_AS`, the address space, so an allocation past it fails (a C
//!   library's `malloc` returns NULL, Rust's aborts); the parent tells `out_of_memory` from
//!   another crash by the worker's peak address space ([`super`]);
//! - **files** ([`landlock`]): writes only under the folders the job names (the run's log
//!   folder, the worker's own temporary folder, where an FMU is unpacked); reads only of the
//!   system's libraries and the loader's files ([`SYSTEM_EXEC`], [`SYSTEM_READ`]), the
//!   worker's own `/proc/PID`, the program's runtime ([`set_runtime_reads`]: a Python's
//!   prefix and site-packages), the files the scenario names ([`Limits::read`]: the model and
//!   its folder, the controller's file, a recorded reference) and what `--allow-read` and the
//!   scenario's `[sandbox] allow_read` add; programs start only from the system's folders;
//! - **sockets** ([`seccomp`]): `socket()` of every family refused, `AF_UNIX` included;
//!   Landlock's TCP rules (ABI 4) refuse bind and connect besides;
//! - **scopes**: no signal to, and no abstract UNIX socket of, a process outside the worker
//!   (Landlock ABI 6; on older kernels seccomp keeps signals to the worker's own pid);
//! - **other processes**: `ptrace`, `process_vm_readv`/`writev`, `pidfd_getfd` refused
//!   (seccomp), `/proc/PID/mem` of another process unreadable (Landlock);
//! - **privileges**: `PR_SET_NO_NEW_PRIVS` (a set-uid program gains nothing), every
//!   capability dropped (a worker started as root keeps uid 0 but no power over the machine);
//! - **parent**: `PR_SET_PDEATHSIG`, the worker is killed if the suite dies.
//!
//! What held is reported in [`Enforced`] and, for the run's record, [`Sandbox`]: a run
//! whose limits did not all hold is `contained: false`, and `--require-sandbox` refuses to
//! run foreign code where the kernel lacks what they need ([`Kernel::lacks`]).
//!
//! The worker applies the limits on its main thread with no other thread running (the
//! worker's stop signal is a plain handler, not a thread: `src/lib.rs`): Landlock restricts
//! the calling thread and what it starts afterwards; the seccomp filter is set on every thread
//! at once.
#![allow(unsafe_code)]

pub mod landlock;
pub mod seccomp;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub use crate::run::outcome::Sandbox;

/// The test-only switch that stands in for a kernel without Landlock (`tests/it/escape.rs`):
/// where it is set, Landlock is not used, and every run's record says so.
pub const NO_LANDLOCK_ENV: &str = "GANTRY_TEST_KERNEL_WITHOUT_LANDLOCK";

/// The folders the system's programs and libraries come from: read and executed.
pub const SYSTEM_EXEC: &[&str] = &["/usr", "/bin", "/sbin", "/lib", "/lib64", "/lib32", "/libx32"];

/// The loader's files and the few system files a runtime reads: read only.
pub const SYSTEM_READ: &[&str] = &[
    "/etc/ld.so.cache",
    "/etc/ld.so.conf",
    "/etc/ld.so.conf.d",
    "/etc/ld.so.preload",
    "/etc/localtime",
    "/dev/zero",
    "/dev/urandom",
    "/dev/random",
    "/sys/devices/system/cpu",
];

/// What the job asks of the worker's sandbox.
#[derive(Clone, Debug, Default)]
pub struct Limits {
    /// The address-space limit (bytes); none: no limit.
    pub memory: Option<u64>,
    /// Whether the file, socket and process limits are set (not for a test of the worker
    /// itself; every run the suite starts sets them).
    pub sandbox: bool,
    /// Where the worker may write (and read).
    pub write: Vec<PathBuf>,
    /// What it may read besides the system's files: the files the scenario names and the
    /// folders `--allow-read` adds.
    pub read: Vec<PathBuf>,
}

/// Which limits the worker could set on itself.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Enforced {
    /// The address-space limit was set.
    pub memory: bool,
    /// The kernel's Landlock ABI version (0: none).
    pub landlock_abi: i64,
    /// Landlock's write rules held.
    pub writes: bool,
    /// Landlock's read (and execute) rules held.
    pub reads: bool,
    /// The seccomp filter is set.
    pub seccomp: bool,
    /// `socket()` is refused for every family (the seccomp filter).
    pub sockets: bool,
    /// Signals and abstract UNIX sockets are scoped to the worker: by Landlock (ABI 6 on) or,
    /// for signals, by the seccomp filter.
    pub scopes: bool,
    /// `ptrace` and the cross-process memory calls are refused (the seccomp filter).
    pub ptrace: bool,
    /// `PR_SET_NO_NEW_PRIVS` is set.
    pub no_new_privs: bool,
    /// No capability is left in the effective, permitted or bounding set.
    pub no_capabilities: bool,
}

impl Enforced {
    /// What did not hold, as phrases for a message (empty: every limit held).
    pub fn missing(&self, memory_asked: bool) -> Vec<String> {
        let mut out = vec![];
        if self.landlock_abi < 1 {
            out.push("Landlock (the kernel reports no Landlock ABI: writes and reads are not restricted)".to_string());
        } else {
            if !self.writes {
                out.push(format!("Landlock's write rules (ABI {})", self.landlock_abi));
            }
            if !self.reads {
                out.push(format!("Landlock's read rules (ABI {})", self.landlock_abi));
            }
        }
        let checks = [
            (self.seccomp, "the seccomp filter"),
            (self.sockets, "socket() refused"),
            (self.scopes, "signals and abstract sockets scoped to the worker"),
            (self.ptrace, "ptrace refused"),
            (self.no_new_privs, "no new privileges"),
            (self.no_capabilities, "capabilities dropped"),
            (self.memory || !memory_asked, "the address-space limit"),
        ];
        out.extend(
            checks
                .iter()
                .filter(|(held, _)| !held)
                .map(|(_, what)| what.to_string()),
        );
        out
    }
}

/// The record (`crate::run::outcome::Sandbox`) of an isolated run is made here, from what
/// the worker held.
impl Sandbox {
    /// The record of an isolated run whose worker held `on`, with `memory` bytes asked and
    /// `widened` reads added.
    pub fn isolated(on: &Enforced, memory: Option<u64>, widened: &[PathBuf]) -> Self {
        let missing = on.missing(memory.is_some());
        Self {
            isolated: true,
            contained: missing.is_empty(),
            landlock_abi: on.landlock_abi,
            writes: on.writes,
            reads: on.reads,
            sockets: on.sockets,
            scopes: on.scopes,
            ptrace: on.ptrace,
            seccomp: on.seccomp,
            no_privileges: on.no_new_privs && on.no_capabilities,
            memory_limit_mb: memory.filter(|_| on.memory).map(|b| b >> 20),
            widened_reads: widened.iter().map(|p| p.display().to_string()).collect(),
            missing,
        }
    }
}

/// What this machine's kernel offers the sandbox, for `--require-sandbox` before a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Kernel {
    /// Its Landlock ABI (0: none).
    pub landlock_abi: i64,
    /// Whether it has seccomp.
    pub seccomp: bool,
}

impl Kernel {
    /// This machine's.
    pub fn probe() -> Self {
        #[cfg(target_os = "linux")]
        {
            // SAFETY: PR_GET_SECCOMP takes no pointer; it fails with EINVAL without seccomp.
            let seccomp = unsafe { libc::prctl(libc::PR_GET_SECCOMP) } >= 0;
            Self {
                landlock_abi: landlock::abi(),
                seccomp,
            }
        }
        #[cfg(not(target_os = "linux"))]
        Self {
            landlock_abi: 0,
            seccomp: false,
        }
    }

    /// What the kernel lacks for a contained run, as phrases (empty: nothing).
    pub fn lacks(&self) -> Vec<String> {
        let mut out = vec![];
        if self.landlock_abi < 1 {
            out.push("Landlock (Linux 5.13 or later, with `landlock` in the kernel's LSM list): without it the controller may read and write every file the user can".to_string());
        }
        if !self.seccomp {
            out.push(
                "seccomp filters: without them the controller may open sockets and trace other processes".to_string(),
            );
        }
        out
    }
}

static RUNTIME_READS: OnceLock<Vec<PathBuf>> = OnceLock::new();

/// What the worker's own runtime reads after the limits are set, beside the system's files:
/// a Python's prefix and its `sys.path` (the wheel's command line sets it before it serves a
/// worker). Set once; later calls are ignored.
pub fn set_runtime_reads(paths: Vec<PathBuf>) {
    let _ = RUNTIME_READS.set(paths);
}

/// Whether `dir` is too wide to allow as a whole: the file system's root, or the home folder
/// or a folder above it (a scenario kept in the home folder must not open all of it).
pub fn too_wide(dir: &Path) -> bool {
    let home = std::env::var_os("HOME").map(PathBuf::from);
    let canon = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let d = canon(dir);
    d.parent().is_none() || home.is_some_and(|h| canon(&h).starts_with(&d))
}

/// What a controller entry's own files add to the reads, its `settings` relative to the
/// scenario's folder `dir`: its `path` and, for a Python file, that file's folder; for a
/// Python `module`, `dir` (imports resolve from them). A folder that is [`too_wide`] is not
/// added: a scenario kept in the home folder names its files, not the home folder.
pub fn controller_reads(dir: &Path, settings: &toml::Table) -> Vec<PathBuf> {
    let mut out = vec![];
    if let Some(p) = settings.get("path").and_then(|v| v.as_str()) {
        let file = dir.join(p);
        if p.ends_with(".py") {
            out.extend(file.parent().filter(|d| !too_wide(d)).map(Path::to_path_buf));
        }
        out.push(file);
    }
    if settings.contains_key("module") && !too_wide(dir) {
        out.push(dir.to_path_buf());
    }
    out
}

/// Sets the limits (see the module comment) on this process.
pub fn apply(limits: &Limits) -> Enforced {
    let mut on = Enforced::default();
    #[cfg(target_os = "linux")]
    {
        // SAFETY: prctl with PR_SET_PDEATHSIG only sets the signal this process gets when its
        // parent ends.
        unsafe { libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) };
        if let Some(bytes) = limits.memory {
            let lim = libc::rlimit {
                rlim_cur: bytes as libc::rlim_t,
                rlim_max: bytes as libc::rlim_t,
            };
            // SAFETY: setrlimit reads the struct it is given, which lives across the call.
            on.memory = unsafe { libc::setrlimit(libc::RLIMIT_AS, &lim) } == 0;
        }
        if limits.sandbox {
            on.no_new_privs = no_new_privs();
            on.no_capabilities = drop_capabilities();
            let (read, exec) = reads(limits);
            // /dev/null is written to as well (a shell's `> /dev/null`, Python's DEVNULL).
            let mut write = limits.write.clone();
            write.push(PathBuf::from("/dev/null"));
            let held = landlock::restrict(&write, &read, &exec);
            on.landlock_abi = held.abi;
            on.writes = held.writes;
            on.reads = held.reads;
            on.seccomp = seccomp::install(!held.scopes);
            on.sockets = on.seccomp;
            on.ptrace = on.seccomp;
            on.scopes = held.scopes || on.seccomp;
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = limits;
    on
}

/// What the worker may read (besides its write folders), and the folders it may also execute
/// from.
fn reads(limits: &Limits) -> (Vec<PathBuf>, Vec<PathBuf>) {
    let mut read: Vec<PathBuf> = SYSTEM_READ.iter().map(PathBuf::from).collect();
    // Its own /proc/PID (where /proc/self and /proc/thread-self lead), no other process's.
    read.push(PathBuf::from(format!("/proc/{}", std::process::id())));
    read.extend(RUNTIME_READS.get().into_iter().flatten().cloned());
    read.extend(limits.read.iter().cloned());
    (read, SYSTEM_EXEC.iter().map(PathBuf::from).collect())
}

#[cfg(target_os = "linux")]
fn no_new_privs() -> bool {
    // SAFETY: prctl with PR_SET_NO_NEW_PRIVS takes plain integers.
    unsafe { libc::prctl(libc::PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) == 0 }
}

/// Drops every capability: the securebits that keep uid 0 from regaining them on `exec`
/// (where the worker may set them), the bounding and ambient sets, then the effective,
/// permitted and inheritable ones. Whether none is left.
#[cfg(target_os = "linux")]
fn drop_capabilities() -> bool {
    #[repr(C)]
    struct Header {
        version: u32,
        pid: i32,
    }
    #[repr(C)]
    #[derive(Clone, Copy, Default)]
    struct Data {
        effective: u32,
        permitted: u32,
        inheritable: u32,
    }
    const VERSION_3: u32 = 0x2008_0522;
    // SECBIT_NOROOT, SECBIT_NO_SETUID_FIXUP, SECBIT_KEEP_CAPS off, and each one locked.
    const SECUREBITS: libc::c_ulong = 0b1 | 0b10 | 0b100 | 0b1000 | 0b10_0000;
    // SAFETY: prctl and capset/capget take plain integers or structs that live across the
    // call; a call this process may not make fails and changes nothing.
    unsafe {
        libc::prctl(libc::PR_SET_SECUREBITS, SECUREBITS);
        for cap in 0..64 {
            libc::prctl(libc::PR_CAPBSET_DROP, cap);
        }
        libc::prctl(libc::PR_CAP_AMBIENT, libc::PR_CAP_AMBIENT_CLEAR_ALL, 0, 0, 0);
        let mut header = Header {
            version: VERSION_3,
            pid: 0,
        };
        let zero = [Data::default(); 2];
        libc::syscall(libc::SYS_capset, &mut header as *mut Header, zero.as_ptr());
        let mut now = [Data::default(); 2];
        let read = libc::syscall(libc::SYS_capget, &mut header as *mut Header, now.as_mut_ptr()) == 0;
        let bounding_empty = (0..41).all(|cap| libc::prctl(libc::PR_CAPBSET_READ, cap) != 1);
        read && now.iter().all(|d| d.effective == 0 && d.permitted == 0) && bounding_empty
    }
}

/// The peak address space (bytes) of a /proc/PID/status text.
pub fn vm_peak(status: &str) -> Option<u64> {
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmPeak:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        .map(|kb| kb * 1024)
}
