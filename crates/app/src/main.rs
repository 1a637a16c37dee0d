//! `surfcast`: ray cast real algebraic surfaces f(x, y, z) = 0.
//!
//! A thin shell over surfcast-core: argument parsing, overrides of scene fields, output and
//! error reporting. Bad input ends with one line on stderr and exit status 2.

mod accuracy;
mod animate;
mod cli;
mod progress;

use std::process::ExitCode;

fn main() -> ExitCode {
    quiet_wayland_probe();
    match cli::run(std::env::args_os()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(cli::Failure::Usage(message)) => {
            eprintln!("{message}");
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
