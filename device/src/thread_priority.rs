//! Thread priorities on Linux: a CPU rasteriser's worker threads (Mesa's llvmpipe, under lavapipe
//! or GL, when the window has no GPU) are given a lower one, so that on a machine with two cores
//! the frames never take the CPU from the ticks of the app's haptic thread and the device's loop.
//!
//! Lowering is always allowed, and for the rasteriser it goes further than a nice value:
//! `SCHED_IDLE`. Measured on a 2-core VM (issue 22, BENCHMARKS.md), a waking haptic thread still
//! waited behind llvmpipe threads at nice 19 (the scheduler lets a running thread finish its
//! slice, whatever its weight), while a `SCHED_IDLE` thread is preempted by any other at once.
//! Raising the real-time threads instead (nice −10, which needs `CAP_SYS_NICE` or an
//! `RLIMIT_NICE`) changed nothing measurable in the same runs, so nothing is raised; `SCHED_FIFO`
//! (a class a bug or a spinning wait could turn into a frozen machine, never granted to an
//! unprivileged user) is not used.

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
    /// This system has no per-thread nice value.
    #[error("per-thread priorities are not supported on this system")]
    Unsupported,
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
