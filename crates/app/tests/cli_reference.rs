//! docs/cli.md is the `--help` text of every command, checked here against the binary:
//! a flag added, removed or reworded without the reference fails this test.
//! `SURFCAST_BLESS=1 cargo test -p surfcast-cli --test cli_reference` rewrites the file.

use std::process::Command;

const COMMANDS: [&str; 6] = ["", "render", "view", "animate", "gallery", "accuracy"];

fn help(command: &str) -> String {
    let mut c = Command::new(env!("CARGO_BIN_EXE_surfcast"));
    if !command.is_empty() {
        c.arg(command);
    }
    let o = c
        .arg("--help")
        .env("COLUMNS", "100")
        .output()
        .expect("run surfcast");
    assert!(o.status.success(), "{command} --help failed");
    String::from_utf8(o.stdout).expect("utf8")
}

fn reference() -> String {
    let mut md = String::from(
        "# surfcast command-line reference\n\n\
         The `--help` text of every command, as the binary prints it (a test checks that this \
         file matches; `SURFCAST_BLESS=1 cargo test -p surfcast-cli --test cli_reference` \
         rewrites it). The [user guide](guide.md) shows the commands at work; \
         [scene-format.md](scene-format.md) lists every scene key.\n",
    );
    for command in COMMANDS {
        let title = if command.is_empty() {
            "surfcast".to_string()
        } else {
            format!("surfcast {command}")
        };
        md.push_str(&format!("\n## {title}\n\n```text\n{}```\n", help(command)));
    }
    md
}

#[test]
fn the_cli_reference_matches_the_binary() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/cli.md");
    let want = reference();
    if std::env::var("SURFCAST_BLESS").as_deref() == Ok("1") {
        std::fs::write(path, &want).expect("write docs/cli.md");
        return;
    }
    let have = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        have == want,
        "docs/cli.md is out of date: run SURFCAST_BLESS=1 cargo test -p surfcast-cli --test \
         cli_reference"
    );
}
