//! Helpers of the CLI's end-to-end tests.

use std::process::{Command, Output};

/// The binary, run in a scratch directory of this test process: a render without `-o` writes
/// NAME.png into the current directory, which must not be the repository.
pub fn surfcast_command() -> Command {
    static SCRATCH: std::sync::OnceLock<tempfile::TempDir> = std::sync::OnceLock::new();
    let dir = SCRATCH.get_or_init(|| tempfile::tempdir().expect("scratch dir"));
    let mut command = Command::new(env!("CARGO_BIN_EXE_surfcast"));
    command.current_dir(dir.path());
    command
}

/// The binary's output for `args`.
pub fn surfcast(args: &[&str]) -> Output {
    surfcast_command()
        .args(args)
        .output()
        .expect("run surfcast")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
