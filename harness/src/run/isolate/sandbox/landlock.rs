//! Landlock (Linux 5.13 on): the worker's file system, TCP and scopes.
//!
//! One ruleset handles every right the kernel's ABI knows, so each is refused but where a
//! rule grants it:
//! - **files** (ABI 1 on): every write right (write, create, remove, rename in, link, and
//!   REFER from ABI 2, TRUNCATE from ABI 3, device ioctls from ABI 5) only under the folders
//!   the job writes to; reading (`READ_FILE`, `READ_DIR`) only of the paths the job names
//!   (the system's libraries, the worker's own `/proc/PID`, the controller's files, ...);
//!   `EXECUTE` only from the read-only system folders, never from a folder the worker can
//!   write (write xor execute: a program written to the temporary folder, or to a
//!   `memfd_create` file, cannot be started);
//! - **TCP** (ABI 4 on): bind and connect refused (seccomp refuses the socket itself);
//! - **scopes** (ABI 6 on): no connection to an abstract UNIX socket made outside the worker
//!   and no signal to a process outside it.
//!
//! A Landlock domain also bars `ptrace` of, and `/proc/PID/mem` access to, any process
//! outside it. The ruleset restricts the calling thread and the threads and processes it
//! starts afterwards.
#![allow(unsafe_code)]

use std::os::unix::ffi::OsStrExt as _;
use std::path::{Path, PathBuf};

const EXECUTE: u64 = 1 << 0;
const WRITE_FILE: u64 = 1 << 1;
const READ_FILE: u64 = 1 << 2;
const READ_DIR: u64 = 1 << 3;
const REFER: u64 = 1 << 13;
const TRUNCATE: u64 = 1 << 14;
const IOCTL_DEV: u64 = 1 << 15;
/// The rights a rule on a file (not a folder) may hold.
const FILE_RIGHTS: u64 = EXECUTE | WRITE_FILE | READ_FILE | TRUNCATE | IOCTL_DEV;
const NET_BIND_TCP: u64 = 1 << 0;
const NET_CONNECT_TCP: u64 = 1 << 1;
const SCOPE_ABSTRACT_UNIX_SOCKET: u64 = 1 << 0;
const SCOPE_SIGNAL: u64 = 1 << 1;

/// What the ruleset held, as [`restrict`] set it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Held {
    /// The kernel's Landlock ABI (0: none, or a step failed and nothing was restricted).
    pub abi: i64,
    /// Writes only under the write folders.
    pub writes: bool,
    /// Reads only of the named paths.
    pub reads: bool,
    /// TCP bind and connect refused (ABI 4 on).
    pub tcp: bool,
    /// Abstract UNIX sockets and signals scoped to the worker (ABI 6 on).
    pub scopes: bool,
}

/// Every file right of ABI `abi`.
fn fs_rights(abi: i64) -> u64 {
    let mut r: u64 = (1 << 13) - 1; // EXECUTE .. MAKE_SYM (ABI 1)
    if abi >= 2 {
        r |= REFER;
    }
    if abi >= 3 {
        r |= TRUNCATE;
    }
    if abi >= 5 {
        r |= IOCTL_DEV;
    }
    r
}

/// The kernel's Landlock ABI version, 0 where it has none. The test-only environment
/// variable [`super::NO_LANDLOCK_ENV`] stands in for a kernel without Landlock.
pub fn abi() -> i64 {
    if std::env::var_os(super::NO_LANDLOCK_ENV).is_some() {
        return 0;
    }
    const CREATE_RULESET_VERSION: u32 = 1;
    // SAFETY: the version query passes no struct.
    let abi = unsafe {
        libc::syscall(
            libc::SYS_landlock_create_ruleset,
            std::ptr::null::<u64>(),
            0usize,
            CREATE_RULESET_VERSION,
        )
    };
    abi.max(0)
}

#[repr(C)]
struct RulesetAttr {
    handled_access_fs: u64,
    handled_access_net: u64,
    scoped: u64,
}

#[repr(C, packed)]
struct PathBeneath {
    allowed_access: u64,
    parent_fd: i32,
}

/// Adds a rule granting `rights` beneath `path` (a file's rule keeps its file rights); a path
/// that does not exist is skipped. Whether the kernel took it.
fn add_rule(ruleset: i32, path: &Path, rights: u64) -> bool {
    const RULE_PATH_BENEATH: u32 = 1;
    let Ok(c) = std::ffi::CString::new(path.as_os_str().as_bytes()) else {
        return false;
    };
    // SAFETY: `c` is a NUL-terminated path that lives across the call.
    let fd = unsafe { libc::open(c.as_ptr(), libc::O_PATH | libc::O_CLOEXEC) };
    if fd < 0 {
        return true;
    }
    // SAFETY: fstat writes into the zeroed struct it is given, on our own descriptor.
    let is_dir = unsafe {
        let mut st: libc::stat = std::mem::zeroed();
        libc::fstat(fd, &mut st) == 0 && st.st_mode & libc::S_IFMT == libc::S_IFDIR
    };
    let rule = PathBeneath {
        allowed_access: if is_dir { rights } else { rights & FILE_RIGHTS },
        parent_fd: fd,
    };
    // SAFETY: `rule` lives across the call; both descriptors are open.
    let r = unsafe {
        libc::syscall(
            libc::SYS_landlock_add_rule,
            ruleset,
            RULE_PATH_BENEATH,
            &rule as *const PathBeneath,
            0u32,
        )
    };
    // SAFETY: `fd` is ours, closed once.
    unsafe { libc::close(fd) };
    r == 0
}

/// Restricts this thread (and what it starts): every write right only under `write`
/// (reading there too), reading only of `read`, executing only from `exec` (read-only
/// folders), no TCP, scoped signals and abstract sockets.
pub fn restrict(write: &[PathBuf], read: &[PathBuf], exec: &[PathBuf]) -> Held {
    let abi = abi();
    if abi < 1 {
        return Held::default();
    }
    let fs = fs_rights(abi);
    let attr = RulesetAttr {
        handled_access_fs: fs,
        handled_access_net: if abi >= 4 { NET_BIND_TCP | NET_CONNECT_TCP } else { 0 },
        scoped: if abi >= 6 {
            SCOPE_ABSTRACT_UNIX_SOCKET | SCOPE_SIGNAL
        } else {
            0
        },
    };
    // The struct's size as the ABI knows it: 8 bytes (ABI 1-3), 16 (4-5), 24 (6 on).
    let size = match abi {
        1..=3 => 8,
        4 | 5 => 16,
        _ => 24,
    };
    // SAFETY: `attr` lives across the call; the size passed is at most its own.
    let ruleset = unsafe {
        libc::syscall(
            libc::SYS_landlock_create_ruleset,
            &attr as *const RulesetAttr,
            size as usize,
            0u32,
        )
    };
    if ruleset < 0 {
        return Held { abi, ..Held::default() };
    }
    let ruleset = ruleset as i32;
    let read_rights = READ_FILE | READ_DIR;
    let mut ok = true;
    for d in write {
        ok &= add_rule(ruleset, d, fs & !EXECUTE);
    }
    for p in read {
        ok &= add_rule(ruleset, p, read_rights);
    }
    for p in exec {
        ok &= add_rule(ruleset, p, read_rights | EXECUTE);
    }
    // SAFETY: `ruleset` is the ruleset made above.
    let restricted =
        ok && super::no_new_privs() && unsafe { libc::syscall(libc::SYS_landlock_restrict_self, ruleset, 0u32) } == 0;
    // SAFETY: `ruleset` is ours, closed once.
    unsafe { libc::close(ruleset) };
    if !restricted {
        return Held { abi, ..Held::default() };
    }
    Held {
        abi,
        writes: true,
        reads: true,
        tcp: abi >= 4,
        scopes: abi >= 6,
    }
}
