//! Thread priorities on Linux: the real-time threads (the app's haptic thread, the device's
//! control loop) run under `SCHED_FIFO` where the system grants it, and a CPU rasteriser's worker
//! threads (Mesa's llvmpipe, under lavapipe or GL, when the window has no GPU) are given a lower
//! priority, so that on a machine with two cores the frames never take the CPU from the ticks.
//!
//! Lowering is always allowed, and for the rasteriser it goes further than a nice value:
//! `SCHED_IDLE`. Measured on a 2-core VM (issue 22, BENCHMARKS.md), a waking haptic thread still
//! waited behind llvmpipe threads at nice 19 (the scheduler lets a running thread finish its
//! slice, whatever its weight), while a `SCHED_IDLE` thread is preempted by any other at once.
//! Raising a real-time thread's nice value (−10) changed nothing measurable in the same runs; what
//! is left of its late ticks is waiting behind the other nice-0 threads (zenoh's, the window's),
//! which only a real-time class preempts at once. So the real-time threads ask for `SCHED_FIFO`
//! at a low real-time priority ([`REALTIME_PRIORITY`]; [`RealtimePolicy`]): granted to root or
//! `CAP_SYS_NICE`, and to a user whose `RLIMIT_RTPRIO` allows it (`rtprio` in
//! `/etc/security/limits.conf`, as audio workstations set it); refused otherwise, in which case the
//! thread stays as it was and the log says so once. A bug that made such a thread spin cannot
//! freeze the machine: Linux's real-time throttling (`/proc/sys/kernel/sched_rt_runtime_us`, by
//! default 0.95 s of every second) leaves the rest to the other threads.

/// The `SCHED_FIFO` priority (1–99) of the real-time threads: low among real-time ones, so the
/// kernel's own (threaded interrupts at 50) stay above them.
pub const REALTIME_PRIORITY: i32 = 10;

/// How a real-time thread asks for the CPU (`--haptic-priority` of `rehab`, `--loop-priority` of
/// `rehab-device`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum RealtimePolicy {
    /// `SCHED_FIFO` at [`REALTIME_PRIORITY`] where the system grants it, as it was otherwise.
    #[default]
    Fifo,
    /// The normal time-sharing class, as the thread started.
    Normal,
}

/// Applies `policy` to the calling thread, `what` naming it in the log (once, never per tick):
/// returns whether it now runs under `SCHED_FIFO`. A refusal is a warning, not an error: the
/// thread runs on at its normal priority.
pub fn apply_realtime_policy(policy: RealtimePolicy, what: &str) -> bool {
    if policy == RealtimePolicy::Normal {
        return false;
    }
    match make_current_thread_realtime(REALTIME_PRIORITY) {
        Ok(()) => {
            tracing::info!("{what}: SCHED_FIFO at real-time priority {REALTIME_PRIORITY}");
            true
        }
        Err(e) => {
            tracing::warn!(
                "{what}: runs at its normal priority, {e}; its ticks may be late while other \
                 threads take the cores"
            );
            false
        }
    }
}

/// The nice value given to a CPU rasteriser's worker threads by default.
pub const RASTERISER_NICE: i32 = 10;

/// The name prefix of Mesa's llvmpipe rasteriser threads (`llvmpipe-0`, `llvmpipe-1`, …).
pub const LLVMPIPE_THREADS: &str = "llvmpipe-";

/// Why a priority was not set.
#[derive(Debug, thiserror::Error)]
pub enum PriorityError {
    /// The nice value is outside −20…19.
    #[error("nice value {0} is outside -20..=19")]
    OutOfRange(i32),
    /// The system refused (raising needs CAP_SYS_NICE or RLIMIT_NICE).
    #[error(
        "the system refused nice {nice}: {source} (raising a priority needs CAP_SYS_NICE or an \
         RLIMIT_NICE for this user)"
    )]
    Refused {
        /// The value asked for.
        nice: i32,
        /// The system's error.
        source: std::io::Error,
    },
    /// The real-time priority is outside 1…99.
    #[error("real-time priority {0} is outside 1..=99")]
    RealtimeOutOfRange(i32),
    /// The system refused the real-time class.
    #[error(
        "the system refused SCHED_FIFO at priority {priority}: {source} (it needs root, \
         CAP_SYS_NICE or an RLIMIT_RTPRIO of at least {priority} for this user)"
    )]
    RealtimeRefused {
        /// The priority asked for.
        priority: i32,
        /// The system's error.
        source: std::io::Error,
    },
    /// This system has no per-thread nice value.
    #[error("per-thread priorities are not supported on this system")]
    Unsupported,
}

fn check_realtime(priority: i32) -> Result<(), PriorityError> {
    if (1..=99).contains(&priority) {
        Ok(())
    } else {
        Err(PriorityError::RealtimeOutOfRange(priority))
    }
}

fn check(nice: i32) -> Result<(), PriorityError> {
    if (-20..=19).contains(&nice) {
        Ok(())
    } else {
        Err(PriorityError::OutOfRange(nice))
    }
}

/// Sets the calling thread's nice value.
#[cfg(target_os = "linux")]
pub fn set_current_thread_nice(nice: i32) -> Result<(), PriorityError> {
    check(nice)?;
    let tid = rustix::thread::gettid();
    rustix::process::setpriority_process(Some(tid), nice).map_err(|e| PriorityError::Refused {
        nice,
        source: e.into(),
    })
}

/// Sets the calling thread's nice value (not supported here).
#[cfg(not(target_os = "linux"))]
pub fn set_current_thread_nice(nice: i32) -> Result<(), PriorityError> {
    check(nice)?;
    Err(PriorityError::Unsupported)
}

/// The calling thread's nice value.
#[cfg(target_os = "linux")]
pub fn current_thread_nice() -> Result<i32, PriorityError> {
    let tid = rustix::thread::gettid();
    rustix::process::getpriority_process(Some(tid)).map_err(|e| PriorityError::Refused {
        nice: 0,
        source: e.into(),
    })
}

/// The calling thread's nice value (not supported here).
#[cfg(not(target_os = "linux"))]
pub fn current_thread_nice() -> Result<i32, PriorityError> {
    Err(PriorityError::Unsupported)
}

/// A lower priority for threads that must not take the CPU from the real-time ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LowerPriority {
    /// A nice value, 0…19.
    Nice(i32),
    /// `SCHED_IDLE`: runs only when no other thread wants the core.
    Idle,
}

impl std::fmt::Display for LowerPriority {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Nice(n) => write!(f, "nice {n}"),
            Self::Idle => f.write_str("SCHED_IDLE"),
        }
    }
}

/// Gives every thread of this process whose name starts with `prefix` the nice value `nice`;
/// returns how many it changed (Linux keeps the first 15 bytes of a thread's name). Threads that
/// end while it runs are skipped.
pub fn set_threads_nice(prefix: &str, nice: i32) -> Result<usize, PriorityError> {
    check(nice)?;
    lower_threads(prefix, LowerPriority::Nice(nice))
}

/// Gives every thread of this process whose name starts with `prefix` the priority `lower`;
/// returns how many it changed. Threads that end while it runs are skipped.
#[cfg(target_os = "linux")]
pub fn lower_threads(prefix: &str, lower: LowerPriority) -> Result<usize, PriorityError> {
    let nice = match lower {
        LowerPriority::Nice(n) => {
            check(n)?;
            n
        }
        LowerPriority::Idle => 19,
    };
    let tasks = std::fs::read_dir("/proc/self/task")
        .map_err(|source| PriorityError::Refused { nice, source })?;
    let mut changed = 0;
    for task in tasks.flatten() {
        let Some(tid) = task
            .file_name()
            .to_str()
            .and_then(|s| s.parse::<i32>().ok())
            .and_then(rustix::process::Pid::from_raw)
        else {
            continue;
        };
        let Ok(name) = std::fs::read_to_string(task.path().join("comm")) else {
            continue;
        };
        if !name.trim_end().starts_with(prefix) {
            continue;
        }
        let set = match lower {
            LowerPriority::Nice(n) => {
                rustix::process::setpriority_process(Some(tid), n).map_err(std::io::Error::from)
            }
            LowerPriority::Idle => set_idle_policy(tid.as_raw_nonzero().get()),
        };
        match set {
            Ok(()) => changed += 1,
            // The thread ended in between.
            Err(e) if e.raw_os_error() == Some(rustix::io::Errno::SRCH.raw_os_error()) => {}
            Err(source) => return Err(PriorityError::Refused { nice, source }),
        }
    }
    Ok(changed)
}

/// `sched_setscheduler(tid, SCHED_IDLE)`: neither rustix nor nix wraps it.
#[cfg(target_os = "linux")]
#[allow(unsafe_code)]
fn set_idle_policy(tid: i32) -> std::io::Result<()> {
    let param = libc::sched_param { sched_priority: 0 };
    // SAFETY: `param` is a valid, initialised `sched_param` that outlives the call, which only
    // reads it; a `tid` that names no thread is reported as ESRCH, not undefined behaviour.
    let r = unsafe { libc::sched_setscheduler(tid, libc::SCHED_IDLE, &param) };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// Puts the calling thread under `SCHED_FIFO` at `priority` (1…99).
#[cfg(target_os = "linux")]
#[allow(unsafe_code)]
pub fn make_current_thread_realtime(priority: i32) -> Result<(), PriorityError> {
    check_realtime(priority)?;
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: `param` is a valid, initialised `sched_param` that outlives the call, which only
    // reads it; pid 0 is the calling thread.
    let r = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
    if r == 0 {
        Ok(())
    } else {
        Err(PriorityError::RealtimeRefused {
            priority,
            source: std::io::Error::last_os_error(),
        })
    }
}

/// Puts the calling thread under `SCHED_FIFO` (not supported here).
#[cfg(not(target_os = "linux"))]
pub fn make_current_thread_realtime(priority: i32) -> Result<(), PriorityError> {
    check_realtime(priority)?;
    Err(PriorityError::Unsupported)
}

/// Whether the calling thread runs under `SCHED_IDLE`.
#[cfg(target_os = "linux")]
#[allow(unsafe_code)]
pub fn current_thread_is_idle() -> bool {
    // SAFETY: no arguments but a pid (0: the calling thread); returns the policy or -1.
    unsafe { libc::sched_getscheduler(0) == libc::SCHED_IDLE }
}

/// Gives threads named `prefix…` a lower priority (not supported here).
#[cfg(not(target_os = "linux"))]
pub fn lower_threads(_prefix: &str, lower: LowerPriority) -> Result<usize, PriorityError> {
    if let LowerPriority::Nice(n) = lower {
        check(n)?;
    }
    Err(PriorityError::Unsupported)
}

#[cfg(all(test, target_os = "linux"))]
mod tests {
    use super::*;

    #[test]
    fn a_named_thread_is_lowered_and_others_are_not() {
        let (ready_tx, ready_rx) = std::sync::mpsc::channel();
        let (done_tx, done_rx) = std::sync::mpsc::channel::<()>();
        let (seen_tx, seen_rx) = std::sync::mpsc::channel();
        let worker = std::thread::Builder::new()
            .name("prio-worker".into())
            .spawn(move || {
                ready_tx.send(()).unwrap();
                done_rx.recv().unwrap();
                seen_tx.send(current_thread_nice().unwrap()).unwrap();
            })
            .unwrap();
        ready_rx.recv().unwrap();
        let before = current_thread_nice().unwrap();
        assert_eq!(set_threads_nice("prio-worker", 12).unwrap(), 1);
        done_tx.send(()).unwrap();
        assert_eq!(seen_rx.recv().unwrap(), 12);
        worker.join().unwrap();
        // The calling thread kept its own.
        assert_eq!(current_thread_nice().unwrap(), before);
        assert_eq!(set_threads_nice("no-such-thread-", 12).unwrap(), 0);
        assert!(matches!(
            set_threads_nice("x", 25),
            Err(PriorityError::OutOfRange(25))
        ));
    }

    #[test]
    fn an_idle_thread_is_made_idle_and_others_are_not() {
        let (ready_tx, ready_rx) = std::sync::mpsc::channel();
        let (done_tx, done_rx) = std::sync::mpsc::channel::<()>();
        let (seen_tx, seen_rx) = std::sync::mpsc::channel();
        let worker = std::thread::Builder::new()
            .name("idle-worker".into())
            .spawn(move || {
                ready_tx.send(current_thread_is_idle()).unwrap();
                done_rx.recv().unwrap();
                seen_tx.send(current_thread_is_idle()).unwrap();
            })
            .unwrap();
        assert!(!ready_rx.recv().unwrap());
        assert_eq!(
            lower_threads("idle-worker", LowerPriority::Idle).unwrap(),
            1
        );
        done_tx.send(()).unwrap();
        assert!(seen_rx.recv().unwrap());
        worker.join().unwrap();
        assert!(!current_thread_is_idle());
    }

    /// The calling thread's `SCHED_FIFO` priority, if it runs under that class.
    #[allow(unsafe_code)]
    fn current_thread_realtime_priority() -> Option<i32> {
        // SAFETY: pid 0 is the calling thread; `param` is written by the call on success only.
        unsafe {
            if libc::sched_getscheduler(0) != libc::SCHED_FIFO {
                return None;
            }
            let mut param = libc::sched_param { sched_priority: 0 };
            (libc::sched_getparam(0, &mut param) == 0).then_some(param.sched_priority)
        }
    }

    /// Runs `f` on a thread of its own (its scheduling class is per thread) and returns its result.
    #[allow(clippy::unwrap_used)] // A test's helper: a failed spawn or a panic fails the test.
    fn on_thread<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
        std::thread::Builder::new()
            .name("rt-test".into())
            .spawn(f)
            .unwrap()
            .join()
            .unwrap()
    }

    /// Whether this process may raise a thread to `SCHED_FIFO` at `priority` without a capability
    /// (its `RLIMIT_RTPRIO`).
    #[allow(unsafe_code)]
    fn rlimit_allows(priority: i32) -> bool {
        let mut limit = libc::rlimit {
            rlim_cur: 0,
            rlim_max: 0,
        };
        // SAFETY: `limit` is a valid `rlimit` the call writes.
        let r = unsafe { libc::getrlimit(libc::RLIMIT_RTPRIO, &mut limit) };
        r == 0 && limit.rlim_cur >= priority as libc::rlim_t
    }

    /// Drops `CAP_SYS_NICE` from the calling thread's effective capabilities (Linux keeps them
    /// per thread), as an unprivileged user's thread is.
    #[allow(unsafe_code)]
    fn drop_sys_nice() {
        const CAP_SYS_NICE: u32 = 23;
        const VERSION_3: u32 = 0x2008_0522;
        #[repr(C)]
        struct Header {
            version: u32,
            pid: i32,
        }
        #[repr(C)]
        #[derive(Clone, Copy)]
        struct Data {
            effective: u32,
            permitted: u32,
            inheritable: u32,
        }
        let mut header = Header {
            version: VERSION_3,
            pid: 0,
        };
        let mut data = [Data {
            effective: 0,
            permitted: 0,
            inheritable: 0,
        }; 2];
        // SAFETY: the header and the two data words of version 3 are what capget and capset take;
        // both outlive the calls.
        unsafe {
            assert_eq!(
                libc::syscall(libc::SYS_capget, &mut header, data.as_mut_ptr()),
                0
            );
            data[0].effective &= !(1 << CAP_SYS_NICE);
            assert_eq!(libc::syscall(libc::SYS_capset, &header, data.as_ptr()), 0);
        }
    }

    #[test]
    fn a_real_time_thread_is_granted_sched_fifo_where_it_may_and_told_where_not() {
        let privileged = on_thread(|| {
            let granted = apply_realtime_policy(RealtimePolicy::Fifo, "test thread");
            (granted, current_thread_realtime_priority())
        });
        // Root (as CI runs) or a user with the rlimit is granted; anyone else is refused.
        match privileged {
            (true, Some(REALTIME_PRIORITY)) => {}
            (false, None) => assert!(!rlimit_allows(REALTIME_PRIORITY)),
            other => panic!("SCHED_FIFO applied but not in force, or the reverse: {other:?}"),
        }
        // The same request from a thread without CAP_SYS_NICE: refused, saying what it needs,
        // and the thread runs on in its normal class.
        let unprivileged = on_thread(|| {
            drop_sys_nice();
            let r = make_current_thread_realtime(REALTIME_PRIORITY);
            let granted = apply_realtime_policy(RealtimePolicy::Fifo, "test thread");
            (r, granted, current_thread_realtime_priority())
        });
        if rlimit_allows(REALTIME_PRIORITY) {
            assert!(unprivileged.0.is_ok() && unprivileged.1);
        } else {
            let (r, granted, priority) = unprivileged;
            let e = r.unwrap_err();
            assert!(matches!(
                e,
                PriorityError::RealtimeRefused { priority: 10, .. }
            ));
            assert!(e.to_string().contains("RLIMIT_RTPRIO"), "{e}");
            assert!(!granted);
            assert_eq!(priority, None);
        }
        // Normal asks for nothing; priorities out of 1..=99 are refused before the system sees them.
        let normal = on_thread(|| {
            (
                apply_realtime_policy(RealtimePolicy::Normal, "test thread"),
                current_thread_realtime_priority(),
            )
        });
        assert_eq!(normal, (false, None));
        for p in [0, 100] {
            assert!(matches!(
                make_current_thread_realtime(p),
                Err(PriorityError::RealtimeOutOfRange(q)) if q == p
            ));
        }
    }

    #[test]
    fn lowering_the_own_thread_is_always_granted() {
        std::thread::Builder::new()
            .name("prio-own".into())
            .spawn(|| {
                set_current_thread_nice(5).unwrap();
                assert_eq!(current_thread_nice().unwrap(), 5);
            })
            .unwrap()
            .join()
            .unwrap();
    }
}
