//! `surfcast`: ray cast real algebraic surfaces f(x, y, z) = 0.
//!
//! A thin shell over surfcast-core: argument parsing, overrides of scene fields, output and
//! error reporting. Bad input ends with one line on stderr and exit status 2.

mod accuracy;
mod animate;
mod cli;
mod progress;

use std::process::ExitCode;

/// The longest error line printed, in characters.
const MAX_LINE_CHARS: usize = 1000;

fn main() -> ExitCode {
    keep_freed_memory();
    quiet_wayland_probe();
    remove_staged_outputs_on_signals();
    match cli::run(std::env::args_os()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(cli::Failure::Usage(message)) => {
            // Usage errors quote the arguments: escaped, and each line shortened.
            let lines: Vec<String> = message
                .lines()
                .map(|l| surfcast_core::quote::for_terminal(l, MAX_LINE_CHARS))
                .collect();
            eprintln!("{}", lines.join("\n"));
            ExitCode::from(2)
        }
        Err(cli::Failure::Error(e)) => {
            // One line: the cause chain joined, never a backtrace. Library errors often
            // quote their source already; a cause the line holds is not repeated.
            let mut line = String::new();
            for cause in e.chain().map(|c| c.to_string()) {
                if !line.contains(&cause) {
                    if !line.is_empty() {
                        line.push_str(": ");
                    }
                    line.push_str(&cause);
                }
            }
            // The line quotes input (equations, keys, file names): no control character
            // reaches the terminal, and a megabyte key makes no megabyte line.
            let line = surfcast_core::quote::for_terminal(&line, MAX_LINE_CHARS);
            eprintln!("surfcast: error: {line}");
            ExitCode::from(2)
        }
    }
}

/// Creating a Vulkan instance makes libwayland look for a compositor, and when
/// XDG_RUNTIME_DIR is unset (headless machines, CI) it prints "error: XDG_RUNTIME_DIR is
/// invalid or not set" twice, which would break our one-line error messages. libwayland only
/// checks that the variable holds an absolute path; the temporary directory is one, and the
/// probe then fails quietly.
fn quiet_wayland_probe() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // SAFETY: called first thing in main, before any other thread exists, so nothing
        // can read the environment concurrently.
        #[allow(unsafe_code)]
        unsafe {
            std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
        }
    }
}

/// glibc's malloc with buffers up to 32 MiB (a 2048² frame's image) from its heaps and
/// freed memory kept there: by default every buffer from 128 KiB up (a 512² frame's image,
/// the renderer's per-thread scratch) was a fresh mapping, unmapped again when freed, each
/// unmapping a flush of the TLB on every core a thread of the process ran on. Whole 512²
/// renders took 4–5% less time for the Barth sextic and 3% for the Sarti dodecic.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn keep_freed_memory() {
    // SAFETY: mallopt only sets malloc's parameters; called first thing in main, before
    // any other thread exists.
    #[allow(unsafe_code)]
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 64 << 20);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn keep_freed_memory() {}

/// SIGINT, SIGTERM and SIGHUP end the process, but first remove the temporary files of the
/// outputs being written (their targets stay as they were): the signals are blocked in every
/// thread (threads inherit the mask, so this runs before any is made) and waited for by one
/// thread, which cleans up in ordinary code, not in a signal handler, then exits with
/// 128 + the signal's number, as a shell reports a death by that signal.
#[cfg(unix)]
fn remove_staged_outputs_on_signals() {
    // SAFETY: sigset_t is plain data that sigemptyset initialises; pthread_sigmask and
    // sigwait get a valid set; called before any other thread exists.
    #[allow(unsafe_code)]
    unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
            libc::sigaddset(&mut set, signal);
        }
        if libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut()) != 0 {
            return;
        }
        let waiter = std::thread::Builder::new()
            .name("surfcast-signals".into())
            .spawn(move || {
                let mut signal = 0;
                if libc::sigwait(&set, &mut signal) == 0 {
                    surfcast_core::output::remove_staged_files();
                    std::process::exit(128 + signal);
                }
            });
        if waiter.is_err() {
            libc::pthread_sigmask(libc::SIG_UNBLOCK, &set, std::ptr::null_mut());
        }
    }
}

#[cfg(not(unix))]
fn remove_staged_outputs_on_signals() {}
