//! Hostile input, round two (SECURITY.md): outputs a failed run must not damage, input that
//! must be refused, what is echoed to the terminal, and signals during a render.

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;

use common::{stderr, surfcast, surfcast_command};

/// Exit status 2 and one line on stderr containing `needle`, without control characters.
fn refused(o: &Output, needle: &str) -> String {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "not one line: {err:?}");
    assert!(err.contains(needle), "{err:?} lacks {needle:?}");
    assert!(
        !err.trim_end().chars().any(char::is_control),
        "control characters reach the terminal: {err:?}"
    );
    err
}

fn utf8(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

#[test]
fn a_failed_run_replaces_none_of_its_outputs() {
    let dir = tempfile::tempdir().expect("tempdir");
    let good = dir.path().join("good.png");
    std::fs::write(&good, b"previous picture").expect("write");
    let exr = dir.path().join("missing-dir/out.exr");
    // A large render: refused before it starts (stdout stays empty), not a minute later.
    let o = surfcast(&[
        "render",
        "--gallery",
        "barth_sextic",
        "--size",
        "4096x4096",
        "--backend",
        "reference",
        "-o",
        utf8(&good),
        "--exr",
        utf8(&exr),
    ]);
    refused(&o, "does not exist");
    assert!(
        o.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert_eq!(std::fs::read(&good).expect("read"), b"previous picture");
    // A directory given as the output.
    let o = surfcast(&["render", "--gallery", "sphere", "-o", utf8(dir.path())]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(temporaries(dir.path()).is_empty());
}

#[test]
fn animate_refuses_to_overwrite_its_input_scene() {
    let dir = tempfile::tempdir().expect("tempdir");
    let first = dir.path().join("frame_0000.png");
    let o = surfcast(&[
        "render",
        "--gallery",
        "sphere",
        "--size",
        "32x32",
        "--backend",
        "cpu",
        "-o",
        utf8(&first),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = std::fs::read(&first).expect("read");
    let o = surfcast(&[
        "animate",
        utf8(&first),
        "--orbit",
        "90",
        "--frames",
        "3",
        "--backend",
        "cpu",
        "-o",
        utf8(dir.path()),
    ]);
    refused(&o, "would be overwritten");
    assert_eq!(std::fs::read(&first).expect("read"), before);
    // Elsewhere, the same scene animates; frames are streamed into animation.png.
    let out = dir.path().join("frames");
    let o = surfcast(&[
        "animate",
        utf8(&first),
        "--orbit",
        "90",
        "--frames",
        "3",
        "--backend",
        "cpu",
        "-o",
        utf8(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let apng = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(out.join("animation.png")).expect("open"),
    ))
    .read_info()
    .expect("an APNG");
    assert_eq!(
        apng.info().animation_control().map(|a| a.num_frames),
        Some(3)
    );
    assert!(out.join("frame_0002.png").exists());
    assert!(temporaries(&out).is_empty());
}

#[test]
fn malformed_triples_and_views_are_refused() {
    let dir = tempfile::tempdir().expect("tempdir");
    let cases: &[(&str, &str)] = &[
        (
            "[surface]\nequation = \"x^2+y^2+z^2-1\"\n[camera]\neye = [0, 5, 1, 2]\n",
            "expected an array of 3 numbers, found 4 elements",
        ),
        (
            "[surface]\nequation = \"x^2+y^2+z^2-1\"\n[camera]\nup = [0, 1, 0, \"junk\"]\n",
            "",
        ),
        (
            "[surface]\nequation = \"x^2+y^2+z^2-1\"\n[materials.front]\ncolor = [0.5, 0.5, 0.5, nan]\n",
            "found 4 elements",
        ),
        (
            "[surface]\nequation = \"x^2+y^2+z^2-1\"\n[camera]\neye = [0, 5]\n",
            "found 2 elements",
        ),
        (
            "[surface]\nequation = \"x^2+y^2+z^2-1\"\n[[lights]]\ndirection = [1, 1, 1, 1]\n",
            "found 4 elements",
        ),
    ];
    for (i, (toml, needle)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("case{i}.toml"));
        std::fs::write(&path, toml).expect("write");
        let o = surfcast(&["render", utf8(&path), "--backend", "cpu"]);
        refused(&o, needle);
    }
    let jsurf = dir.path().join("flat.jsurf");
    std::fs::write(
        &jsurf,
        "surface_equation=x^2+y^2+z^2-1\ncamera_type=ORTHOGRAPHIC_CAMERA\ncamera_height=0\n",
    )
    .expect("write");
    let o = surfcast(&["render", utf8(&jsurf), "--backend", "cpu"]);
    refused(&o, "camera_height = 0: expected a positive number");
    // Extreme values name the field they come from.
    for (flag, value, needle) in [
        ("--eye", "1e300,0,0", "camera.eye"),
        ("--clip-radius", "1e-300", "clip.radius"),
        ("--clip-center", "1e300,0,0", "clip.center"),
    ] {
        let o = surfcast(&[
            "render",
            "--gallery",
            "sphere",
            flag,
            value,
            "--backend",
            "cpu",
        ]);
        refused(&o, needle);
    }
}

#[test]
fn a_fifo_without_a_writer_is_refused_not_waited_for() {
    let dir = tempfile::tempdir().expect("tempdir");
    let fifo = dir.path().join("scene.toml");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("skipped: no mkfifo");
        return;
    }
    for args in [
        vec!["render", utf8(&fifo)],
        vec!["render", "--equation-file", utf8(&fifo)],
    ] {
        let mut child = surfcast_command()
            .args(&args)
            .stderr(Stdio::piped())
            .stdout(Stdio::null())
            .spawn()
            .expect("spawn");
        let start = Instant::now();
        let status = loop {
            if let Some(status) = child.try_wait().expect("wait") {
                break status;
            }
            if start.elapsed() > Duration::from_secs(60) {
                let _ = child.kill();
                panic!("{args:?}: still waiting for the FIFO after a minute");
            }
            std::thread::sleep(Duration::from_millis(50));
        };
        let out = child.wait_with_output().expect("output");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(status.code(), Some(2), "{err}");
        assert!(err.contains("not a regular file"), "{err}");
    }
    // A PNG scene must be a file (it is read with seeks).
    let png_fifo = dir.path().join("scene.png");
    assert!(
        Command::new("mkfifo")
            .arg(&png_fifo)
            .status()
            .expect("mkfifo")
            .success()
    );
    let o = surfcast(&["render", utf8(&png_fifo)]);
    refused(&o, "not a regular file");
}

#[test]
fn control_characters_and_huge_quotes_are_not_echoed() {
    let dir = tempfile::tempdir().expect("tempdir");
    // An unknown key that would set the terminal's title.
    let title = dir.path().join("title.toml");
    std::fs::write(
        &title,
        "[surface]\nequation = \"x^2+y^2+z^2-1\"\n\"\\u001b]0;pwned\\u0007\" = 1\n",
    )
    .expect("write");
    let err = refused(
        &surfcast(&["render", utf8(&title), "--backend", "cpu"]),
        "unknown field",
    );
    assert!(err.contains("\\u{1b}]0;pwned\\u{7}"), "{err}");
    // NUL, ESC and BS in an equation file.
    let equation = dir.path().join("eq.txt");
    std::fs::write(&equation, b"x^2+\x1b[2J\x00\x08").expect("write");
    refused(
        &surfcast(&["render", "--equation-file", utf8(&equation)]),
        "unexpected character '\\u{1b}'",
    );
    // A 5 MB unknown key makes a short line.
    let huge = dir.path().join("huge.toml");
    std::fs::write(
        &huge,
        format!(
            "[surface]\nequation = \"x^2+y^2+z^2-1\"\n{} = 1\n",
            "k".repeat(5 << 20)
        ),
    )
    .expect("write");
    let err = refused(
        &surfcast(&["render", utf8(&huge), "--backend", "cpu"]),
        "characters]",
    );
    assert!(err.len() < 2000, "{} bytes", err.len());
    // Errors of an equation file name the file.
    let q = dir.path().join("q.txt");
    std::fs::write(&q, "x^2 + q").expect("write");
    refused(
        &surfcast(&["render", "--equation-file", utf8(&q)]),
        &format!("{}: equation: unknown name 'q' at 6", q.display()),
    );
}

#[test]
fn an_expansion_too_costly_is_refused_at_once() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("powers.txt");
    std::fs::write(&path, vec!["(x+y+z+1)^32"; 1000].join("+")).expect("write");
    let o = surfcast(&["render", "--equation-file", utf8(&path), "--backend", "cpu"]);
    refused(&o, "term operations");
}

#[test]
fn an_unknown_wgpu_backend_is_an_error() {
    let o = surfcast_command()
        .args(["render", "--gallery", "sphere", "--size", "32x32"])
        .env("WGPU_BACKEND", "nonsense")
        .output()
        .expect("run");
    refused(&o, "WGPU_BACKEND=nonsense: unknown backend 'nonsense'");
}

#[test]
fn a_long_title_reads_back() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scene = dir.path().join("long.toml");
    std::fs::write(
        &scene,
        format!(
            "[surface]\nequation = \"x^2+y^2+z^2-1\"\ntitle = \"{}\"\n",
            "t".repeat(5_000_000)
        ),
    )
    .expect("write");
    let first = dir.path().join("first.png");
    let o = surfcast(&[
        "render",
        utf8(&scene),
        "--size",
        "32x32",
        "--backend",
        "cpu",
        "-o",
        utf8(&first),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let again = dir.path().join("again.png");
    let o = surfcast(&[
        "render",
        utf8(&first),
        "--backend",
        "cpu",
        "-o",
        utf8(&again),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// SIGTERM (and SIGINT) during a render remove the staged output; the target stays as it
/// was, and the exit status says which signal ended the process.
#[cfg(unix)]
#[test]
fn a_signal_during_a_render_leaves_no_temporary_file() {
    for signal in ["TERM", "INT"] {
        let dir = tempfile::tempdir().expect("tempdir");
        let target = dir.path().join("target.png");
        std::fs::write(&target, b"previous picture").expect("write");
        let mut child = surfcast_command()
            .args([
                "render",
                "--gallery",
                "sarti_dodecic",
                "--size",
                "4096x4096",
                "--backend",
                "reference",
                "-o",
                utf8(&target),
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn");
        // The output is staged before the render starts.
        let start = Instant::now();
        while temporaries(dir.path()).is_empty() {
            assert!(
                start.elapsed() < Duration::from_secs(30),
                "no staged file appeared"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        let killed = Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .expect("kill");
        assert!(killed.success());
        let status = child.wait().expect("wait");
        let number = if signal == "TERM" { 15 } else { 2 };
        assert_eq!(status.code(), Some(128 + number), "{status:?}");
        assert!(
            temporaries(dir.path()).is_empty(),
            "{:?}",
            temporaries(dir.path())
        );
        assert_eq!(std::fs::read(&target).expect("read"), b"previous picture");
    }
}
