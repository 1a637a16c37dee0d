//! Progress of long work: a bar (indicatif) on a terminal, a plain line per step otherwise,
//! nothing with `--quiet`.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

static QUIET: AtomicBool = AtomicBool::new(false);

/// `--quiet`: no progress and no summaries, only errors.
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

pub fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// Progress over `total` steps of `what` ("frames", "runs").
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    plain: bool,
    what: &'static str,
    total: u64,
    done: u64,
}

impl Progress {
    pub fn new(total: u64, what: &'static str) -> Progress {
        let terminal = std::io::stderr().is_terminal();
        let bar = (!quiet() && terminal).then(|| {
            let bar = indicatif::ProgressBar::new(total);
            bar.set_style(
                indicatif::ProgressStyle::with_template(&format!(
                    "{{bar:30}} {{pos}}/{{len}} {what}, {{elapsed}} (eta {{eta}}) {{msg}}"
                ))
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            bar
        });
        Progress {
            bar,
            plain: !quiet() && !terminal,
            what,
            total,
            done: 0,
        }
    }

    /// A spinner for one long step of unknown length (a large render).
    pub fn spinner(message: String) -> Progress {
        let terminal = std::io::stderr().is_terminal();
        let bar = (!quiet() && terminal).then(|| {
            let bar = indicatif::ProgressBar::new_spinner();
            bar.set_message(message.clone());
            bar.enable_steady_tick(Duration::from_millis(120));
            bar
        });
        if !quiet() && !terminal {
            eprintln!("surfcast: {message}");
        }
        Progress {
            bar,
            plain: false,
            what: "",
            total: 1,
            done: 0,
        }
    }

    /// One step done; `message` says what it was.
    pub fn step(&mut self, message: &str) {
        self.done += 1;
        if let Some(bar) = &self.bar {
            bar.set_message(message.to_string());
            bar.inc(1);
        } else if self.plain {
            eprintln!(
                "surfcast: {}/{} {}: {message}",
                self.done, self.total, self.what
            );
        }
    }

    pub fn finish(self) {
        if let Some(bar) = self.bar {
            bar.finish_and_clear();
        }
    }
}
