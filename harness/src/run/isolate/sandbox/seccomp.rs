//! The worker's seccomp filter (classic BPF over the system call's number and first
//! argument), set on every thread of the worker at once (`SECCOMP_FILTER_FLAG_TSYNC`) and
//! inherited by every process it starts:
//! - `socket()` of **every** family fails with `EACCES` (`AF_UNIX` included: a pathname UNIX
//!   socket on the machine may be the desktop's D-Bus, an ssh-agent or docker.sock). The
//!   worker's channel to the suite is its stdin and stdout, pipes made before the filter.
//!   `socketpair()` stays allowed: both of its ends are the worker's own (Python's asyncio
//!   makes its wake-up channel with it), and no socket reaches outside;
//! - `io_uring` fails (its operations open sockets and files outside this filter's sight);
//! - `ptrace`, `process_vm_readv` and `process_vm_writev`, `pidfd_getfd` fail: no process's
//!   memory or descriptors but its own;
//! - the system calls a contained process has no use for, which a worker run as root could
//!   otherwise turn against the machine, fail: kernel modules, kexec, reboot, swap, mounts
//!   and the new mount API, chroot, namespaces (`unshare`, `setns`), `open_by_handle_at`,
//!   the kernel's key rings, BPF, `perf_event_open`, `userfaultfd`;
//! - `memfd_create` (and `memfd_secret`) fail: a file in memory has no path, so Landlock's
//!   rule that code runs only from the system's folders would not see a program copied into
//!   one and executed (`fexecve`);
//! - where Landlock's scopes are missing (ABI < 6), signals too: `kill`, `tkill`, `tgkill`
//!   and the `sigqueue` calls reach only the worker itself (their first argument its pid),
//!   `pidfd_send_signal` none;
//! - another architecture's system calls (x86-64's `int 0x80`, i386 numbers) and x86-64's
//!   x32 ABI (numbers with bit 30 set) fail, so that no second table of numbers passes
//!   around the filter.
#![allow(unsafe_code)]

#[cfg(target_arch = "x86_64")]
const ARCH: u32 = 0xC000_003E;
#[cfg(target_arch = "aarch64")]
const ARCH: u32 = 0xC000_00B7;

const LD_W_ABS: u16 = 0x20;
const JEQ_K: u16 = 0x15;
const JGE_K: u16 = 0x35;
const RET_K: u16 = 0x06;
const ALLOW: u32 = 0x7fff_0000;
const ERRNO: u32 = 0x0005_0000;
/// seccomp_data: the number at 0, the architecture at 4, the first argument at 16 (its low
/// half, little-endian).
const NR: u32 = 0;
const ARCH_AT: u32 = 4;
const ARG0: u32 = 16;

/// The system calls refused, with their errno.
#[cfg(any(target_arch = "x86_64", target_arch = "aarch64"))]
fn refused() -> Vec<(libc::c_long, i32)> {
    use libc::*;
    let mut v = vec![(SYS_socket, EACCES)];
    for nr in [
        SYS_io_uring_setup,
        SYS_io_uring_enter,
        SYS_io_uring_register,
        SYS_ptrace,
        SYS_process_vm_readv,
        SYS_process_vm_writev,
        SYS_pidfd_getfd,
        SYS_init_module,
        SYS_finit_module,
        SYS_delete_module,
        SYS_kexec_load,
        SYS_kexec_file_load,
        SYS_reboot,
        SYS_swapon,
        SYS_swapoff,
        SYS_mount,
        SYS_umount2,
        SYS_pivot_root,
        SYS_chroot,
        SYS_open_tree,
        SYS_move_mount,
        SYS_fsopen,
        SYS_fsconfig,
        SYS_fsmount,
        SYS_fspick,
        SYS_mount_setattr,
        SYS_unshare,
        SYS_setns,
        SYS_open_by_handle_at,
        SYS_keyctl,
        SYS_add_key,
        SYS_request_key,
        SYS_bpf,
        SYS_perf_event_open,
        SYS_userfaultfd,
        SYS_memfd_create,
        SYS_memfd_secret,
    ] {
        v.push((nr, EPERM));
    }
    v
}

/// The signal calls whose first argument names the target process (or thread group).
#[cfg(any(target_arch = "x86_64", target_arch = "aarch64"))]
fn signal_calls() -> [libc::c_long; 5] {
    use libc::*;
    [
        SYS_kill,
        SYS_tkill,
        SYS_tgkill,
        SYS_rt_sigqueueinfo,
        SYS_rt_tgsigqueueinfo,
    ]
}

/// The filter's program: `signals` adds the rules for signals (where Landlock's scopes are
/// missing), `pid` the worker's own process id.
#[cfg(any(target_arch = "x86_64", target_arch = "aarch64"))]
fn program(signals: bool, pid: u32) -> Vec<libc::sock_filter> {
    let stmt = |code, k| libc::sock_filter { code, jt: 0, jf: 0, k };
    let jump = |code, k, jt, jf| libc::sock_filter { code, jt, jf, k };
    let mut p = vec![
        stmt(LD_W_ABS, ARCH_AT),
        jump(JEQ_K, ARCH, 1, 0),
        stmt(RET_K, ERRNO | libc::ENOSYS as u32),
        stmt(LD_W_ABS, NR),
    ];
    if cfg!(target_arch = "x86_64") {
        // x32: the same architecture, numbers from 0x4000_0000.
        p.push(jump(JGE_K, 0x4000_0000, 0, 1));
        p.push(stmt(RET_K, ERRNO | libc::ENOSYS as u32));
    }
    let mut refused = refused();
    if signals {
        refused.push((libc::SYS_pidfd_send_signal, libc::EPERM));
    }
    for (nr, errno) in refused {
        p.push(jump(JEQ_K, nr as u32, 0, 1));
        p.push(stmt(RET_K, ERRNO | errno as u32));
    }
    if signals {
        for nr in signal_calls() {
            // Not this call: on to the next block (4 on); else its target must be `pid`.
            p.push(stmt(LD_W_ABS, NR));
            p.push(jump(JEQ_K, nr as u32, 0, 4));
            p.push(stmt(LD_W_ABS, ARG0));
            p.push(jump(JEQ_K, pid, 1, 0));
            p.push(stmt(RET_K, ERRNO | libc::EPERM as u32));
            p.push(stmt(RET_K, ALLOW));
        }
    }
    p.push(stmt(RET_K, ALLOW));
    p
}

/// Sets the filter on every thread of this process (see the module comment); `signals`: also
/// the signal rules. Whether it holds.
pub fn install(signals: bool) -> bool {
    #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
    {
        let _ = signals;
        return false;
    }
    #[cfg(any(target_arch = "x86_64", target_arch = "aarch64"))]
    {
        const SET_MODE_FILTER: libc::c_long = 1;
        const FLAG_TSYNC: libc::c_long = 1;
        let filter = program(signals, std::process::id());
        let prog = libc::sock_fprog {
            len: filter.len() as u16,
            filter: filter.as_ptr() as *mut libc::sock_filter,
        };
        if !super::no_new_privs() {
            return false;
        }
        // SAFETY: `prog` and the filter it points to live across the call; the kernel copies
        // them. With TSYNC the call returns 0, or the id of a thread it could not reach.
        unsafe {
            libc::syscall(
                libc::SYS_seccomp,
                SET_MODE_FILTER,
                FLAG_TSYNC,
                &prog as *const libc::sock_fprog,
            ) == 0
        }
    }
}

#[cfg(all(test, any(target_arch = "x86_64", target_arch = "aarch64")))]
mod tests {
    use super::*;

    /// Runs the program over one system call, as the kernel's interpreter would.
    fn run(p: &[libc::sock_filter], arch: u32, nr: u32, arg0: u32) -> u32 {
        let mut acc = 0u32;
        let mut pc = 0usize;
        loop {
            let i = p[pc];
            match i.code {
                LD_W_ABS => {
                    acc = match i.k {
                        NR => nr,
                        ARCH_AT => arch,
                        ARG0 => arg0,
                        k => panic!("load at {k}"),
                    };
                    pc += 1;
                }
                JEQ_K | JGE_K => {
                    let hit = if i.code == JEQ_K { acc == i.k } else { acc >= i.k };
                    pc += 1 + if hit { i.jt } else { i.jf } as usize;
                }
                RET_K => return i.k,
                c => panic!("instruction {c:#x}"),
            }
        }
    }

    #[test]
    fn the_program_refuses_what_it_says_and_allows_the_rest() {
        let eacces = ERRNO | libc::EACCES as u32;
        let eperm = ERRNO | libc::EPERM as u32;
        for signals in [false, true] {
            let p = program(signals, 4242);
            assert!(p.len() < 4096);
            assert_eq!(run(&p, ARCH, libc::SYS_socket as u32, libc::AF_UNIX as u32), eacces);
            assert_eq!(run(&p, ARCH, libc::SYS_socket as u32, libc::AF_INET as u32), eacces);
            assert_eq!(run(&p, ARCH, libc::SYS_ptrace as u32, 0), eperm);
            assert_eq!(run(&p, ARCH, libc::SYS_memfd_create as u32, 0), eperm);
            assert_eq!(run(&p, ARCH, libc::SYS_read as u32, 0), ALLOW);
            assert_eq!(run(&p, ARCH, libc::SYS_socketpair as u32, 1), ALLOW);
            assert_eq!(
                run(&p, 0x4000_0003, libc::SYS_read as u32, 0),
                ERRNO | libc::ENOSYS as u32
            );
            let kill_parent = run(&p, ARCH, libc::SYS_kill as u32, 1);
            assert_eq!(kill_parent, if signals { eperm } else { ALLOW });
            assert_eq!(run(&p, ARCH, libc::SYS_kill as u32, 4242), ALLOW);
            assert_eq!(run(&p, ARCH, libc::SYS_tgkill as u32, 4242), ALLOW);
        }
        #[cfg(target_arch = "x86_64")]
        assert_eq!(
            run(&program(false, 1), ARCH, 0x4000_0000 | libc::SYS_socket as u32, 1),
            ERRNO | libc::ENOSYS as u32
        );
    }
}
