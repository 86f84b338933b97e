//! The worker's limits, set by the worker on itself before it loads any foreign code (so the
//! suite's own start-up is not constrained, and nothing runs between `fork` and `exec`):
//! - **memory**: `RLIMIT_AS`, the address space, so an allocation past it fails (a C
//!   library's `malloc` returns NULL, Rust's aborts); the parent tells `out_of_memory` from
//!   another crash by the worker's peak address space ([`super`]);
//! - **files**: Landlock (Linux 5.13 on), every kind of write (create, write, truncate,
//!   remove, rename in, link) refused outside the folders the job names (the run's log
//!   folder, the worker's own temporary folder, where an FMU is unpacked); reading is free;
//! - **network**: a seccomp filter, `socket()` of any family but `AF_UNIX` fails with
//!   `EACCES` (no TCP, UDP, raw or netlink socket);
//! - **parent**: `PR_SET_PDEATHSIG`, the worker is killed if the suite dies.
//!
//! Landlock and seccomp restrict the calling thread and the threads it starts afterwards:
//! the worker runs the whole closed loop on its main thread, which sets them first. What a
//! kernel does not offer is reported in [`Enforced`] and not enforced; the worker runs on.
//! The x32 system-call ABI of x86-64 is not filtered (a program would have to be built for
//! it), nor are sockets already open (the worker inherits none).
#![allow(unsafe_code)]

use std::path::PathBuf;

/// Which limits the worker could set on itself.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Enforced {
    /// The address-space limit.
    pub memory: bool,
    /// Landlock's write rules (the kernel's Landlock ABI version, 0 without).
    pub landlock_abi: i64,
    /// The seccomp filter against network sockets.
    pub no_network: bool,
}

/// Sets the limits (see the module comment): `memory` bytes of address space, writes only
/// under `write_dirs`, no network socket.
pub fn apply(memory: Option<u64>, write_dirs: &[PathBuf], files_and_network: bool) -> Enforced {
    let mut on = Enforced::default();
    #[cfg(target_os = "linux")]
    {
        // SAFETY: prctl with PR_SET_PDEATHSIG only sets the signal this process gets when its
        // parent ends.
        unsafe { libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) };
        if let Some(bytes) = memory {
            let lim = libc::rlimit {
                rlim_cur: bytes as libc::rlim_t,
                rlim_max: bytes as libc::rlim_t,
            };
            // SAFETY: setrlimit reads the struct it is given, which lives across the call.
            on.memory = unsafe { libc::setrlimit(libc::RLIMIT_AS, &lim) } == 0;
        }
        if files_and_network {
            on.landlock_abi = landlock(write_dirs);
            on.no_network = no_network();
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (memory, write_dirs, files_and_network);
    on
}

#[cfg(target_os = "linux")]
fn no_new_privs() -> bool {
    // SAFETY: prctl with PR_SET_NO_NEW_PRIVS takes plain integers.
    unsafe { libc::prctl(libc::PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) == 0 }
}

/// Landlock's write rights of ABI `abi`: v1's, plus REFER (v2) and TRUNCATE (v3).
#[cfg(target_os = "linux")]
fn write_rights(abi: i64) -> u64 {
    // WRITE_FILE, then REMOVE_DIR .. MAKE_SYM (bits 4 to 12).
    let mut r: u64 = 1 << 1;
    for bit in 4..=12 {
        r |= 1 << bit;
    }
    if abi >= 2 {
        r |= 1 << 13;
    }
    if abi >= 3 {
        r |= 1 << 14;
    }
    r
}

/// Writes only under `dirs`; the kernel's Landlock ABI version, or 0 where it has none (or
/// a step failed: then nothing is restricted).
#[cfg(target_os = "linux")]
fn landlock(dirs: &[PathBuf]) -> i64 {
    use std::os::unix::ffi::OsStrExt;
    const CREATE_RULESET_VERSION: u32 = 1;
    const RULE_PATH_BENEATH: u32 = 1;
    #[repr(C)]
    struct RulesetAttr {
        handled_access_fs: u64,
    }
    #[repr(C, packed)]
    struct PathBeneath {
        allowed_access: u64,
        parent_fd: i32,
    }
    // SAFETY: the version query passes no struct.
    let abi = unsafe {
        libc::syscall(
            libc::SYS_landlock_create_ruleset,
            std::ptr::null::<RulesetAttr>(),
            0usize,
            CREATE_RULESET_VERSION,
        )
    };
    if abi < 1 {
        return 0;
    }
    let rights = write_rights(abi);
    let attr = RulesetAttr {
        handled_access_fs: rights,
    };
    // SAFETY: `attr` lives across the call, its size is passed with it.
    let fd = unsafe {
        libc::syscall(
            libc::SYS_landlock_create_ruleset,
            &attr as *const RulesetAttr,
            std::mem::size_of::<RulesetAttr>(),
            0u32,
        )
    };
    if fd < 0 {
        return 0;
    }
    let fd = fd as i32;
    let mut ok = true;
    for d in dirs {
        let Ok(c) = std::ffi::CString::new(d.as_os_str().as_bytes()) else {
            continue;
        };
        // SAFETY: `c` is a NUL-terminated path that lives across the call.
        let dir = unsafe { libc::open(c.as_ptr(), libc::O_PATH | libc::O_CLOEXEC) };
        if dir < 0 {
            continue;
        }
        let rule = PathBeneath {
            allowed_access: rights,
            parent_fd: dir,
        };
        // SAFETY: `rule` lives across the call; both descriptors are open.
        let r = unsafe {
            libc::syscall(
                libc::SYS_landlock_add_rule,
                fd,
                RULE_PATH_BENEATH,
                &rule as *const PathBeneath,
                0u32,
            )
        };
        ok &= r == 0;
        // SAFETY: `dir` is ours, closed once.
        unsafe { libc::close(dir) };
    }
    // SAFETY: `fd` is the ruleset made above.
    let restricted = ok && no_new_privs() && unsafe { libc::syscall(libc::SYS_landlock_restrict_self, fd, 0u32) } == 0;
    // SAFETY: `fd` is ours, closed once.
    unsafe { libc::close(fd) };
    if restricted { abi } else { 0 }
}

/// The seccomp filter: `socket(family, ..)` fails with EACCES unless `family` is AF_UNIX.
#[cfg(target_os = "linux")]
fn no_network() -> bool {
    #[cfg(target_arch = "x86_64")]
    const ARCH: u32 = 0xC000_003E;
    #[cfg(target_arch = "aarch64")]
    const ARCH: u32 = 0xC000_00B7;
    #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
    return false;
    #[cfg(any(target_arch = "x86_64", target_arch = "aarch64"))]
    {
        const LD_W_ABS: u16 = 0x20;
        const JEQ_K: u16 = 0x15;
        const RET_K: u16 = 0x06;
        const ALLOW: u32 = 0x7fff_0000;
        const ERRNO: u32 = 0x0005_0000;
        let stmt = |code, k| libc::sock_filter { code, jt: 0, jf: 0, k };
        let jump = |k, jt, jf| libc::sock_filter { code: JEQ_K, jt, jf, k };
        // seccomp_data: nr at 0, arch at 4, args[0] at 16 (its low half, little-endian).
        let filter = [
            stmt(LD_W_ABS, 4),
            jump(ARCH, 1, 0),
            stmt(RET_K, ALLOW),
            stmt(LD_W_ABS, 0),
            jump(libc::SYS_socket as u32, 1, 0),
            stmt(RET_K, ALLOW),
            stmt(LD_W_ABS, 16),
            jump(libc::AF_UNIX as u32, 0, 1),
            stmt(RET_K, ALLOW),
            stmt(RET_K, ERRNO | libc::EACCES as u32),
        ];
        let prog = libc::sock_fprog {
            len: filter.len() as u16,
            filter: filter.as_ptr() as *mut libc::sock_filter,
        };
        // SAFETY: `prog` and the filter it points to live across the call; the kernel copies them.
        no_new_privs()
            && unsafe {
                libc::prctl(
                    libc::PR_SET_SECCOMP,
                    libc::SECCOMP_MODE_FILTER,
                    &prog as *const libc::sock_fprog,
                )
            } == 0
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
