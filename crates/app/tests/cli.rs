//! The `surfcast` binary end to end: outputs, overrides, and bad input.

use std::path::Path;
use std::process::Command;

mod common;

use common::{stderr, surfcast, surfcast_command};

/// Exit status 2, exactly one line on stderr containing `needle`, no cause repeated (no
/// ": "-separated part twice), no panic.
fn assert_bad_input(args: &[&str], needle: &str) {
    let o = surfcast(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: not one line: {err:?}");
    assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle:?}");
    let parts: Vec<&str> = err.trim().split(": ").collect();
    for (i, part) in parts.iter().enumerate() {
        assert!(
            !parts[i + 1..].contains(part),
            "{args:?}: {part:?} repeated in {err:?}"
        );
    }
    assert!(!err.contains("panicked"), "{args:?}: {err}");
}

#[test]
fn a_closed_output_pipe_is_not_a_failure() {
    use std::io::Read;
    let mut child = surfcast_command()
        .arg("gallery")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn");
    // Close our end of stdout at once, like `surfcast gallery | head -0`.
    drop(child.stdout.take());
    let status = child.wait().expect("wait");
    let mut err = String::new();
    child
        .stderr
        .take()
        .expect("stderr")
        .read_to_string(&mut err)
        .expect("read");
    assert!(
        status.success() && !err.contains("panicked"),
        "{status:?}: {err}"
    );
    // The help goes through clap's printer, not our output: the pipe closed before the
    // process starts, so that every write fails.
    for args in [&["--help"][..], &["render", "--help"], &["--version"]] {
        let (reader, writer) = std::io::pipe().expect("pipe");
        drop(reader);
        let o = surfcast_command()
            .args(args)
            .stdout(writer)
            .output()
            .expect("run");
        let err = stderr(&o);
        assert!(
            o.status.success() && !err.contains("panicked"),
            "{args:?}: {:?}: {err}",
            o.status
        );
    }
}

#[test]
fn gallery_lists_the_built_in_scenes() {
    let o = surfcast(&["gallery"]);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    for name in [
        "sphere",
        "torus",
        "cayley_cubic",
        "barth_sextic",
        "zitrus",
        "steiner_roman",
    ] {
        assert!(
            out.lines().any(|l| l.starts_with(name)),
            "{name} missing:\n{out}"
        );
    }
    assert!(out.lines().count() >= 12);
}

#[test]
fn renders_png_and_exr_from_the_gallery() {
    let dir = tempfile::tempdir().expect("tempdir");
    let png = dir.path().join("s.png");
    let exr = dir.path().join("s.exr");
    let o = surfcast(&[
        "render",
        "--gallery",
        "sphere",
        "--size",
        "33x21",
        "-o",
        png.to_str().expect("utf8"),
        "--exr",
        exr.to_str().expect("utf8"),
        "--backend",
        "cpu",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("gallery:sphere") && out.contains("ray_coefficients") && out.contains("roots")
    );
    let img = image::open(&png).expect("png").to_rgba8();
    assert_eq!(img.dimensions(), (33, 21));
    let layers = exr::prelude::read_all_flat_layers_from_file(&exr).expect("exr");
    let layer = &layers.layer_data[0];
    assert_eq!((layer.size.0, layer.size.1), (33, 21));
    let z: Vec<f32> = layer
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == "Z")
        .expect("Z channel")
        .sample_data
        .values_as_f32()
        .collect();
    // The gallery sphere is the unit sphere seen from its centre's direction, so the central
    // ray (pixel 16, 10) hits at forward depth |eye| - 1; corners miss (+inf). Tolerance: f32
    // depth (2.4e-7 at 3.8) plus the 1e-9 root tolerance in w.
    let eye = surfcast_core::gallery::scene("sphere")
        .expect("scene")
        .camera
        .eye;
    let expected = (eye.length() - 1.0) as f32;
    assert!(
        (z[10 * 33 + 16] - expected).abs() < 1e-6,
        "{} vs {expected}",
        z[10 * 33 + 16]
    );
    assert_eq!(z[0], f32::INFINITY);
}

#[test]
fn flags_override_the_scene() {
    let dir = tempfile::tempdir().expect("tempdir");
    let png = dir.path().join("e.png");
    let o = surfcast(&[
        "render",
        "--equation",
        "x^2+y^2+z^2-r^2",
        "--param",
        "r=0.5",
        "--size",
        "16x16",
        "--eye",
        "0,0,-3",
        "--up",
        "0,1,0",
        "--fov",
        "30",
        "--clip-radius",
        "1",
        "--clip-center",
        "0,0,0",
        "--front-color",
        "1,0,0",
        "--back-color",
        "0,0,1",
        "--background",
        "0,1,0",
        "-o",
        png.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&png).expect("png").to_rgba8();
    // Corner: background green. Centre: the front (red) side of the sphere.
    assert_eq!(img.get_pixel(0, 0).0, [0, 255, 0, 255]);
    let c = img.get_pixel(8, 8).0;
    assert!(c[0] > 100 && c[1] < 60 && c[2] < 60, "{c:?}");

    // The same with the equation negated: ∇f now points inwards, so we see the back (blue).
    let eq = dir.path().join("eq.txt");
    std::fs::write(&eq, "r^2 - x^2 - y^2 - z^2\n").expect("write");
    let o = surfcast(&[
        "render",
        "--equation-file",
        eq.to_str().expect("utf8"),
        "--param",
        "r=0.5",
        "--size",
        "16x16",
        "--eye",
        "0,0,-3",
        "--clip-radius",
        "1",
        "--front-color",
        "1,0,0",
        "--back-color",
        "0,0,1",
        "-o",
        png.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let c = image::open(&png).expect("png").to_rgba8().get_pixel(8, 8).0;
    assert!(c[2] > 100 && c[0] < 60, "{c:?}");
}

#[test]
fn scene_files_render_and_unknown_keys_fail() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scene = dir.path().join("scene.toml");
    std::fs::write(
        &scene,
        "[surface]\nequation = \"(x^2+y^2+z^2+0.84)^2-4*(x^2+y^2)\"\n[clip]\nradius = 1.6\n[image]\nwidth = 20\nheight = 12\n[render]\nroot_finder = \"bezier_subdivision\"\n",
    )
    .expect("write");
    let png = dir.path().join("t.png");
    let o = surfcast(&[
        "render",
        scene.to_str().expect("utf8"),
        "-o",
        png.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("bezier_subdivision"));
    std::fs::write(&scene, "[surface]\nequation = \"x\"\ncolour = 1\n").expect("write");
    assert_bad_input(
        &["render", scene.to_str().expect("utf8")],
        "unknown field `colour`",
    );
    assert_bad_input(&["render", scene.to_str().expect("utf8")], "scene.toml:3:1");
}

/// Hostile inputs, each refused before any work with one line: an expansion that would not
/// fit (`(x+y+z+1)^200`), 100 000 nested parentheses, an equation over the length limit,
/// endless files as scene or equation file, NaN parameters and degenerate cameras.
#[test]
fn hostile_inputs_fail_fast_with_one_line() {
    let dir = tempfile::tempdir().expect("tempdir");
    let nested = format!("{}x{}", "(".repeat(100_000), ")".repeat(100_000));
    let long = format!("x^2+y^2+z^2-1{}", "+0".repeat(600_000));
    let long_file = dir.path().join("long.txt");
    std::fs::write(&long_file, &long).expect("write");
    // Too long for a command-line argument: from a file.
    let nested_file = dir.path().join("nested.txt");
    std::fs::write(&nested_file, &nested).expect("write");
    let cases: &[(&[&str], &str)] = &[
        (
            &["render", "--equation", "(x+y+z+1)^200"],
            "degree 200 is above the supported maximum 32",
        ),
        (
            &[
                "render",
                "--equation-file",
                nested_file.to_str().expect("utf8"),
            ],
            "nested too deeply",
        ),
        (
            &[
                "render",
                "--equation-file",
                long_file.to_str().expect("utf8"),
            ],
            "longer than the 1048576 bytes allowed",
        ),
        (
            &["render", "/dev/zero"],
            "longer than the 8388608 bytes allowed",
        ),
        (
            &["render", "--equation-file", "/dev/zero"],
            "longer than the 1048576 bytes allowed",
        ),
        (
            &[
                "render",
                "--equation",
                "a*x^2+y^2+z^2-1",
                "--param",
                "a=nan",
            ],
            "NAME=VALUE",
        ),
        (
            &[
                "render",
                "--gallery",
                "sphere",
                "--up",
                "0,0,1",
                "--eye",
                "0,0,5",
            ],
            "up",
        ),
        (
            &["view", "--backend", "reference"],
            "--backend auto, gpu or cpu",
        ),
    ];
    for (args, needle) in cases {
        assert_bad_input(args, needle);
    }
}

#[test]
fn bad_input_is_one_line_and_status_2_and_leaves_outputs_untouched() {
    let dir = tempfile::tempdir().expect("tempdir");
    let png = dir.path().join("keep.png");
    std::fs::write(&png, b"previous contents").expect("write");
    let p = png.to_str().expect("utf8");
    let cases: &[(&[&str], &str)] = &[
        (
            &["render", "--equation", "x^2 + q", "-o", p],
            "unknown name 'q' at 6",
        ),
        (
            &["render", "--equation", "1 + sqrt(1 + x)", "-o", p],
            "x inside sqrt is not a polynomial at 13",
        ),
        (
            &["render", "--equation", "x^-1", "-o", p],
            "exponent must be a non-negative integer",
        ),
        (
            &["render", "--equation", "x - x", "-o", p],
            "zero polynomial",
        ),
        (
            &["render", "--equation", "x^40", "-o", p],
            "above the supported maximum",
        ),
        (
            &["render", "missing.toml", "-o", p],
            "cannot read missing.toml",
        ),
        (
            &["render", "--gallery", "no_such", "-o", p],
            "no such gallery scene",
        ),
        (
            &[
                "render",
                "--gallery",
                "sphere",
                "--size",
                "100000x100000",
                "-o",
                p,
            ],
            "too large",
        ),
        (
            &["render", "--gallery", "sphere", "--size", "1x5", "-o", p],
            "at least 2",
        ),
        (
            &["render", "--gallery", "sphere", "--size", "big", "-o", p],
            "WIDTHxHEIGHT",
        ),
        (
            &["render", "--gallery", "sphere", "--eye", "1,2", "-o", p],
            "X,Y,Z",
        ),
        (
            &[
                "render",
                "--gallery",
                "sphere",
                "--eye",
                "0,0,0",
                "--target",
                "0,0,0",
                "-o",
                p,
            ],
            "eye and target coincide",
        ),
        (
            &[
                "render",
                "--gallery",
                "sphere",
                "--clip-radius",
                "-1",
                "-o",
                p,
            ],
            "clip radius",
        ),
        (
            &[
                "render",
                "--gallery",
                "sphere",
                "--front-color",
                "2,0,0",
                "-o",
                p,
            ],
            "[0, 1]",
        ),
        (
            &["render", "--gallery", "sphere", "--param", "a", "-o", p],
            "NAME=VALUE",
        ),
        (
            &[
                "render",
                "--gallery",
                "sphere",
                "--backend",
                "metal",
                "-o",
                p,
            ],
            "invalid value 'metal'",
        ),
        (
            &["render", "--gallery", "sphere", "-o", "out.jpg"],
            "must end in .png",
        ),
        (&["render", "-o", p], "nothing to render"),
        (&["render", "--bogus"], "unexpected argument '--bogus'"),
        (&["frobnicate"], "unrecognized subcommand"),
    ];
    for (args, needle) in cases {
        assert_bad_input(args, needle);
    }
    assert_eq!(std::fs::read(&png).expect("read"), b"previous contents");
    // An unwritable output: the directory does not exist.
    let missing = dir.path().join("no/such/dir/x.png");
    assert_bad_input(
        &[
            "render",
            "--gallery",
            "sphere",
            "--size",
            "8x8",
            "-o",
            missing.to_str().expect("utf8"),
        ],
        "cannot write",
    );
    assert!(!Path::new(&missing).exists());
    // Only the file we kept is in the directory: no temporary files were left.
    assert_eq!(std::fs::read_dir(dir.path()).expect("list").count(), 1);
}

/// Fraction of pixels whose channels differ by more than `levels` between two PNGs.
fn png_difference(a: &Path, b: &Path, levels: u8) -> f64 {
    let (a, b) = (
        image::open(a).expect("png").to_rgba8(),
        image::open(b).expect("png").to_rgba8(),
    );
    assert_eq!(a.dimensions(), b.dimensions());
    let differ = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p.0.iter().zip(q.0).any(|(x, y)| x.abs_diff(y) > levels))
        .count();
    differ as f64 / f64::from(a.width() * a.height())
}

/// `render` runs on the GPU unless told otherwise, says so, and draws the CPU's picture:
/// at most 1% of pixels differ by more than 3 levels (silhouette pixels where f32 and f64
/// disagree on a hit, and rounding of the shading; the frame comparisons in the tests
/// package hold the depth and mask figures).
#[test]
fn gpu_backend_draws_the_cpu_picture_and_auto_picks_by_adapter() {
    let Some(ctx) = surfcast_gpu::testing::context_or_skip("gpu_backend_draws_the_cpu_picture")
    else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let (gpu, cpu) = (dir.path().join("gpu.png"), dir.path().join("cpu.png"));
    let common = [
        "render",
        "--gallery",
        "barth_sextic",
        "--size",
        "96x96",
        "-o",
    ];
    // The default, auto: the GPU on hardware, the CPU fast path on a software adapter.
    let o = surfcast(&[&common[..], &[cpu.to_str().expect("utf-8")]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    if surfcast_gpu::is_hardware(&ctx.info) {
        assert!(out.contains("backend auto: gpu ("), "{out}");
    } else {
        // Either the software adapter was probed, or (Linux without a GPU device node) it
        // was never made.
        assert!(
            out.contains("backend auto: cpu, as ")
                && out.contains("software renderer")
                && out.contains(" on cpu (f"),
            "{out}"
        );
    }
    let o = surfcast(
        &[
            &common[..],
            &[gpu.to_str().expect("utf-8"), "--backend", "gpu"],
        ]
        .concat(),
    );
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    let label = if ctx.has_f64() {
        " on gpu (f32, f64 polish) "
    } else {
        " on gpu (f32) "
    };
    assert!(out.contains(label), "{out}");
    // The kernels' own search for a scene that names none; a named finder runs as named.
    assert!(out.contains(", bezier_subdivision tolerance "), "{out}");
    let o = surfcast(
        &[
            &common[..],
            &[
                gpu.to_str().expect("utf-8"),
                "--backend",
                "gpu",
                "--root-finder",
                "knot-insertion",
            ],
        ]
        .concat(),
    );
    let named = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(named.contains(", knot_insertion tolerance "), "{named}");
    let o = surfcast(&[
        "render",
        "--gallery",
        "sphere",
        "--size",
        "16x16",
        "--backend",
        "gpu",
        "--gpu-precision",
        "f32",
        "-o",
        dir.path().join("f32.png").to_str().expect("utf-8"),
    ]);
    let f32_only = String::from_utf8_lossy(&o.stdout);
    assert!(
        f32_only.contains(" on gpu (f32) ") && !f32_only.contains("polish "),
        "{f32_only}"
    );
    assert!(
        out.contains("roots") && out.contains("shade"),
        "pass times: {out}"
    );
    let o = surfcast(
        &[
            &common[..],
            &[cpu.to_str().expect("utf-8"), "--backend", "cpu"],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let differ = png_difference(&gpu, &cpu, 3);
    assert!(differ <= 0.01, "{:.2}% of pixels differ", 100.0 * differ);
}

/// Without any adapter (here: only a backend this platform lacks is allowed) `--backend
/// gpu` renders on the CPU fast path after one warning line that says how to get a driver;
/// the default, auto, says in its output why it chose the CPU, and warns of nothing.
#[cfg(target_os = "linux")]
#[test]
fn without_an_adapter_the_cpu_renders_after_one_warning() {
    let dir = tempfile::tempdir().expect("tempdir");
    let png = dir.path().join("out.png");
    let o = surfcast_command()
        .args(["render", "--gallery", "sphere", "--size", "24x24"])
        .args(["--backend", "gpu", "-o"])
        .arg(&png)
        .env("WGPU_BACKEND", "metal")
        .output()
        .expect("run surfcast");
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("warning: no GPU adapter"), "{err}");
    assert!(err.contains("apt-get install mesa-vulkan-drivers"), "{err}");
    assert!(String::from_utf8_lossy(&o.stdout).contains(" on cpu (f"));
    assert!(png.exists());
    std::fs::remove_file(&png).expect("remove");
    let o = surfcast_command()
        .args(["render", "--gallery", "sphere", "--size", "24x24", "-o"])
        .arg(&png)
        .env("WGPU_BACKEND", "metal")
        .output()
        .expect("run surfcast");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success() && stderr(&o).is_empty(),
        "{}",
        stderr(&o)
    );
    assert!(out.contains("backend auto: cpu, as "), "{out}");
    assert!(png.exists());
}

/// A GPU fault during the frame (here a device lost after setup, injected) ends with one line
/// and status 2, and writes no file.
#[test]
fn a_lost_gpu_device_exits_with_status_2_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let png = dir.path().join("out.png");
    let o = surfcast_command()
        .args(["render", "--gallery", "sphere", "--size", "24x24"])
        .args(["--backend", "gpu", "-o"])
        .arg(&png)
        .env("SURFCAST_INJECT_FAULT", "device-lost")
        .output()
        .expect("run surfcast");
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("GPU device was lost"), "{err}");
    assert!(!png.exists());
}

/// `--singularities` runs the singular pass (on whichever backend renders) and reports it.
#[test]
fn singularities_flag_runs_the_pass() {
    let dir = tempfile::tempdir().expect("tempdir");
    let exr = dir.path().join("c.exr");
    let o = surfcast(&[
        "render",
        "--gallery",
        "cayley_cubic",
        "--size",
        "64x64",
        "--singularities",
        "--exr",
        exr.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("singularities"), "{out}");
    assert!(exr.exists());
    let o = surfcast(&["render", "--gallery", "cayley_cubic", "--size", "64x64"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        !out.contains("singularities"),
        "ran without being asked: {out}"
    );
}

/// `--explain` lists the passes: the default ones for a plain scene, plus exactly the
/// effects' passes when they are enabled (on whichever backend renders).
#[test]
fn explain_lists_the_passes_of_the_scene() {
    // `render --explain` of the Kummer quartic at 32×32, with `extra` flags.
    let explain = |extra: &[&str]| {
        let mut args = vec![
            "render",
            "--gallery",
            "kummer_quartic",
            "--size",
            "32x32",
            "--explain",
            "--backend",
            "gpu",
        ];
        args.extend_from_slice(extra);
        surfcast(&args)
    };
    let plain = explain(&[]);
    assert!(plain.status.success(), "{}", stderr(&plain));
    let plain = String::from_utf8_lossy(&plain.stdout).into_owned();
    assert!(plain.contains("passes ("), "{plain}");
    for absent in ["singular", "edges", "antialias"] {
        assert!(
            !plain.contains(absent),
            "{absent} listed for a plain scene: {plain}"
        );
    }
    let o = explain(&["--singularities", "--antialias"]);
    let with = String::from_utf8_lossy(&o.stdout);
    assert!(
        with.contains("singular") && with.contains("antialias"),
        "{with}"
    );
    // Shadows and transparency add exactly their two passes.
    let o = explain(&["--shadows", "--transparency"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let with = String::from_utf8_lossy(&o.stdout).into_owned();
    let listing = |text: &str| -> Vec<String> {
        text.lines()
            .skip_while(|l| !l.starts_with("passes ("))
            .skip(1)
            .take_while(|l| l.starts_with("  "))
            .map(|l| l.split_whitespace().next().unwrap_or("").to_string())
            .collect()
    };
    let (before, after) = (listing(&plain), listing(&with));
    let added: Vec<&String> = after.iter().filter(|p| !before.contains(p)).collect();
    assert_eq!(added, ["shadows", "transparency"], "{with}");
    assert_eq!(after.len(), before.len() + 2, "{with}");
    // --cull adds the tile bounds pass, before the ray coefficients (on the GPU backend).
    if before.iter().any(|p| p == "ray_coefficients") {
        let o = explain(&["--cull"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let culled = listing(&String::from_utf8_lossy(&o.stdout));
        assert_eq!(culled[1], "tile_bounds", "{culled:?}");
        assert_eq!(culled.len(), before.len() + 1, "{culled:?}");
    }
}

/// `surfcast accuracy`, smallest sweep: the CSV, the report, a plot and a heatmap per scene;
/// an unknown scene is a one-line error.
#[test]
fn accuracy_smoke_run_writes_its_outputs() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("acc");
    let o = surfcast(&[
        "accuracy",
        "sphere",
        "--quick",
        "--size",
        "16",
        "--runs",
        "1",
        "--out",
        out.to_str().expect("utf-8 path"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("results.csv")).expect("csv");
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("scene,degree,precision,finder,tolerance"));
    assert!(lines.len() >= 3, "{csv}");
    assert!(lines[1..].iter().all(|l| l.starts_with("sphere,2,")));
    let report = std::fs::read_to_string(out.join("report.md")).expect("report");
    assert!(report.contains("## Summary") && report.contains("| sphere | 2 |"));
    assert!(out.join("plots/sphere.png").exists());
    assert!(out.join("heatmaps/sphere_worst.png").exists());
    let bad = surfcast(&[
        "accuracy",
        "no_such_scene",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert_eq!(stderr(&bad).lines().count(), 1, "{}", stderr(&bad));
}

/// An output that is an input of the render (here the equation file, named like a PNG) is
/// refused, and the input stays as it was.
#[test]
fn an_output_never_overwrites_an_input() {
    let dir = tempfile::tempdir().expect("temp dir");
    let equation = dir.path().join("sphere.png");
    std::fs::write(&equation, "x^2+y^2+z^2-1").expect("writes");
    let path = equation.display().to_string();
    assert_bad_input(
        &[
            "render",
            "--equation-file",
            &path,
            "--size",
            "8x8",
            "-o",
            &path,
        ],
        "refusing to overwrite it",
    );
    assert_eq!(
        std::fs::read_to_string(&equation).expect("reads"),
        "x^2+y^2+z^2-1"
    );
}

/// A PNG surfcast wrote carries its scene: rendering the PNG renders the same picture, on the
/// CPU bit for bit; a PNG without a scene is refused in one line.
#[test]
fn a_written_png_renders_its_scene_again() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (first, second) = (dir.path().join("first.png"), dir.path().join("second.png"));
    let path = |p: &Path| p.to_str().expect("utf8").to_string();
    let o = surfcast(&[
        "render",
        "--gallery",
        "torus",
        "--size",
        "24x16",
        "--backend",
        "cpu",
        "--eye",
        "1,2,4",
        "-o",
        &path(&first),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = surfcast(&[
        "render",
        &path(&first),
        "--backend",
        "cpu",
        "-o",
        &path(&second),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(png_difference(&first, &second, 0), 0.0, "the same picture");
    // The eye given on the command line travelled with the picture.
    let d = surfcast_core::scene::SceneDescription::from_png(&first).expect("scene");
    assert_eq!(d.camera.eye, Some([1.0, 2.0, 4.0]));
    // An output over its input picture is refused.
    assert_bad_input(&["render", &path(&first), "-o", &path(&first)], "first.png");
    let plain = dir.path().join("plain.png");
    image::RgbaImage::new(2, 2).save(&plain).expect("write");
    assert_bad_input(&["render", &path(&plain)], "carries no surfcast scene");
}

/// A SURFER file renders, with its camera: the sphere test file's view.
#[test]
fn a_jsurf_file_renders() {
    let dir = tempfile::tempdir().expect("tempdir");
    let png = dir.path().join("s.png");
    let jsurf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../core/tests/data/sphere_perspective.jsurf"
    );
    let o = surfcast(&[
        "render",
        jsurf,
        "--size",
        "32x32",
        "-o",
        png.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("degree 2, 32x32"), "{out}");
    // The sphere of radius 0.5 seen from 3 units in a 30° view: a disc of radius
    // tan(asin(1/6)) / tan(15°) = 0.63 half-heights, π 0.63² / 4 = 31% of the image.
    let hit: f64 = out
        .split_whitespace()
        .find_map(|w| w.strip_suffix('%').and_then(|p| p.parse().ok()))
        .expect("hit percentage");
    assert!((27.0..35.0).contains(&hit), "{hit}% hit");
}

fn stages_per_frame(stdout: &str) -> f64 {
    stdout
        .lines()
        .next()
        .unwrap_or("")
        .split(", ")
        .find_map(|part| part.strip_suffix(" stages per frame on average"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no stage count in {stdout}"))
}

/// `animate` writes the frames, each carrying its own scene, and an APNG; a parameter sweep
/// runs from A to B; on the GPU (which reuses passes between frames) turning only the lights
/// re-runs fewer stages per frame than a sweep of the equation's parameter, which re-runs
/// everything.
#[test]
fn animate_writes_frames_and_an_apng_and_reuses_stages() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = |name: &str| dir.path().join(name).to_str().expect("utf8").to_string();
    let o = surfcast(&[
        "animate",
        "--equation",
        "x^2+y^2+z^2-a",
        "--param",
        "a=0.25..1",
        "--frames",
        "4",
        "--size",
        "32x24",
        "--backend",
        "gpu",
        "-o",
        &path("sweep"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let sweep_stages = stages_per_frame(&String::from_utf8_lossy(&o.stdout));
    for (i, a) in [(0, 0.25), (3, 1.0)] {
        let frame = dir.path().join(format!("sweep/frame_{i:04}.png"));
        let d = surfcast_core::scene::SceneDescription::from_png(&frame).expect("scene");
        assert_eq!(d.surface.parameters.get("a"), Some(&a), "frame {i}");
    }
    let apng = std::fs::File::open(dir.path().join("sweep/animation.png")).expect("apng");
    let decoder = png::Decoder::new(std::io::BufReader::new(apng));
    let reader = decoder.read_info().expect("png");
    let control = reader.info().animation_control.expect("an animated PNG");
    assert_eq!(control.num_frames, 4);

    let o = surfcast(&[
        "animate",
        "--gallery",
        "torus",
        "--light-orbit",
        "180",
        "--frames",
        "4",
        "--size",
        "32x24",
        "--backend",
        "gpu",
        "-o",
        &path("light"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let light_stages = stages_per_frame(&String::from_utf8_lossy(&o.stdout));
    assert!(
        light_stages < sweep_stages,
        "light orbit {light_stages} stages per frame, sweep {sweep_stages}"
    );
    let first = image::open(dir.path().join("light/frame_0000.png")).expect("png");
    let third = image::open(dir.path().join("light/frame_0002.png")).expect("png");
    assert_ne!(first.as_bytes(), third.as_bytes(), "the lights moved");

    // --quiet: nothing on stdout or stderr.
    let o = surfcast(&[
        "-q",
        "animate",
        "--gallery",
        "sphere",
        "--orbit",
        "90",
        "--frames",
        "2",
        "--size",
        "16x16",
        "--no-apng",
        "-o",
        &path("quiet"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty() && o.stderr.is_empty(), "{o:?}");
    assert!(dir.path().join("quiet/frame_0001.png").exists());
    assert!(!dir.path().join("quiet/animation.png").exists());

    assert_bad_input(
        &["animate", "--gallery", "sphere", "-o", &path("none")],
        "nothing to animate",
    );
    std::fs::write(dir.path().join("file"), b"x").expect("write");
    assert_bad_input(
        &[
            "animate",
            "--gallery",
            "sphere",
            "--orbit",
            "10",
            "-o",
            &path("file"),
        ],
        "not a directory",
    );
    assert_bad_input(
        &["render", "--gallery", "sphere", "--param", "a=0..1"],
        "a sweep needs `surfcast animate`",
    );
}

/// Flags replace the scene's fields: `--equation` with `--gallery` replaces the equation and
/// says so; `--clip-kind box` (or `--clip-min`/`--clip-max`) replaces a gallery scene's clip
/// sphere instead of complaining about its centre.
#[test]
fn flags_say_what_they_override() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("o.png");
    let o = surfcast(&[
        "render",
        "--gallery",
        "torus",
        "--equation",
        "x^2+y^2+z^2-1",
        "--size",
        "32x32",
        "--backend",
        "cpu",
        "-o",
        out.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("gallery:torus with the equation of --equation (degree 2"),
        "{text}"
    );
    let o = surfcast(&[
        "render",
        "--gallery",
        "torus",
        "--clip-min",
        "-1,-1,-0.2",
        "--clip-max",
        "1,1,0.2",
        "--size",
        "32x32",
        "--backend",
        "cpu",
        "-o",
        out.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_bad_input(
        &["render", "--gallery", "torus", "--clip-kind", "box"],
        "needs min and max (--clip-min, --clip-max)",
    );
}

/// Without a usable Vulkan adapter (the driver hidden, or GL only) every backend still
/// renders, on the CPU, with at most one warning line: the README's first command works on a
/// machine with Mesa's EGL and no Vulkan driver.
#[test]
fn no_vulkan_driver_still_renders_on_the_cpu() {
    let dir = tempfile::tempdir().expect("tempdir");
    for (backend, env) in [
        ("auto", ("VK_ICD_FILENAMES", "/nonexistent")),
        ("gpu", ("VK_ICD_FILENAMES", "/nonexistent")),
        ("auto", ("WGPU_BACKEND", "gl")),
        ("gpu", ("WGPU_BACKEND", "gl")),
    ] {
        let out = dir.path().join(format!("{backend}-{}.png", env.0));
        let o = surfcast_command()
            .args([
                "render",
                "--gallery",
                "sphere",
                "--size",
                "32x32",
                "--backend",
                backend,
            ])
            .arg("-o")
            .arg(&out)
            .env(env.0, env.1)
            .output()
            .expect("run");
        let err = stderr(&o);
        assert!(o.status.success(), "{backend} {env:?}: {err}");
        assert!(err.lines().count() <= 1, "{backend} {env:?}: {err}");
        if backend == "gpu" {
            assert!(err.contains("rendering on the CPU"), "{err}");
        }
        assert!(
            String::from_utf8_lossy(&o.stdout).contains(" on cpu ("),
            "{backend} {env:?}"
        );
        assert!(out.exists());
    }
}

/// Without -o or --exr, `render` writes NAME.png in the current directory and says so; a
/// PNG scene gets NAME-render.png instead of being overwritten.
#[test]
fn render_without_an_output_writes_the_scene_name() {
    let dir = tempfile::tempdir().expect("tempdir");
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_surfcast"))
            .args(args)
            .current_dir(dir.path())
            .output()
            .expect("run")
    };
    let o = run(&[
        "render",
        "--gallery",
        "torus",
        "--size",
        "32x32",
        "--backend",
        "cpu",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("wrote torus.png (no -o given)"), "{text}");
    let torus = dir.path().join("torus.png");
    let before = std::fs::read(&torus).expect("torus.png written");
    let o = run(&["render", "torus.png", "--backend", "cpu"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("wrote torus-render.png"));
    assert_eq!(
        std::fs::read(&torus).expect("read"),
        before,
        "the input is untouched"
    );
    let o = run(&[
        "render",
        "--equation",
        "x^2+y^2+z^2-1",
        "--size",
        "32x32",
        "--backend",
        "cpu",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join("surface.png").exists());
}
