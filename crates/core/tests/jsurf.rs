//! SURFER `.jsurf` import: the camera, clip sphere, lights and materials come out as the
//! mapping in `surfcast_core::jsurf` says, and SURFER-style equations parse. The files in
//! `tests/data/` were written for these tests.

use std::path::PathBuf;

use surfcast_core::scene::{Scene, SceneDescription};
use surfcast_core::shade::LightSpace;
use surfcast_core::{Vec3, jsurf, render_cpu};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= tol)
}

#[test]
fn a_perspective_file_maps_camera_clip_lights_and_materials() {
    let d = SceneDescription::from_file(&data("sphere_perspective.jsurf")).expect("loads");
    assert_eq!(d.surface.equation, "x^2+y^2+z^2-0.25");
    let eye = d.camera.eye.expect("eye");
    assert!(close(eye, [0.0, 0.0, 3.0], 1e-12), "{eye:?}");
    let target = d.camera.target.expect("target");
    let fwd = (Vec3::from_array(target) - Vec3::from_array(eye))
        .try_normalize()
        .expect("a direction");
    assert!(close(fwd.to_array(), [0.0, 0.0, -1.0], 1e-12), "{fwd:?}");
    assert!(close(d.camera.up.expect("up"), [0.0, 1.0, 0.0], 1e-12));
    assert_eq!(d.camera.fov_y_deg, Some(30.0));
    assert_eq!(d.clip.radius, Some(1.0));
    assert!(close(d.clip.center.expect("centre"), [0.0; 3], 0.0));
    assert_eq!(d.image.background, Some([0.2, 0.3, 0.4]));
    // Light 1 is OFF: one light, a point light in camera space.
    assert_eq!(d.lights.len(), 1);
    let light = &d.lights[0];
    assert_eq!(light.position, Some([-10.0, 10.0, 10.0]));
    assert_eq!(light.space, LightSpace::Camera);
    assert_eq!(light.color, [1.0, 0.9, 0.8]);
    assert_eq!(light.intensity, 0.7);
    let front = d.materials.front.expect("front material");
    assert_eq!(front.color, Some([0.9, 0.5, 0.1]));
    assert_eq!(
        (
            front.ambient,
            front.diffuse,
            front.specular,
            front.shininess
        ),
        (Some(0.3), Some(0.8), Some(0.4), Some(20.0))
    );
    assert_eq!(
        d.materials.back.and_then(|b| b.color),
        Some([0.1, 0.4, 0.9])
    );
    // A valid scene: the sphere of radius 0.5 seen from 3 units.
    let mut d = d;
    d.image.width = Some(48);
    d.image.height = Some(48);
    let scene = Scene::new(d, "sphere_perspective.jsurf").expect("valid scene");
    let frame = render_cpu(&scene).expect("render");
    // The sphere's angular radius is asin(0.5 / 3); the image spans 30° vertically.
    let expected_rows = 47.0 * (0.5f64 / 3.0).asin().tan() / 15f64.to_radians().tan();
    let hit_rows = (0..48)
        .filter(|&r| (0..48).any(|c| frame.flags[frame.index(c, r)].hit()))
        .count() as f64;
    assert!(
        (hit_rows - expected_rows).abs() <= 2.0,
        "{hit_rows} rows hit, {expected_rows:.1} expected"
    );
}

#[test]
fn rotation_and_scale_factor_move_the_eye_and_the_clip_sphere() {
    let d = SceneDescription::from_file(&data("kummer_rotated.jsurf")).expect("loads");
    let k = 10f64.powf(0.3);
    let eye = d.camera.eye.expect("eye");
    assert!(close(eye, [-2.5 * k, 0.0, 0.0], 1e-12), "{eye:?}");
    let fwd = (Vec3::from_array(d.camera.target.expect("target")) - Vec3::from_array(eye))
        .try_normalize()
        .expect("a direction");
    assert!(close(fwd.to_array(), [1.0, 0.0, 0.0], 1e-12), "{fwd:?}");
    assert!((d.clip.radius.expect("radius") - k).abs() < 1e-12);
    assert_eq!(d.surface.parameters.get("a"), Some(&1.3));
    // SURFER's equation forms (1* prefixes, sqrt, pi, stray spaces) parse, to degree 4.
    let scene = Scene::new(d, "kummer_rotated.jsurf").expect("valid scene");
    assert_eq!(scene.degree(), 4);
}

#[test]
fn an_orthographic_view_shows_camera_height() {
    let mut d = SceneDescription::from_file(&data("sphere_orthographic.jsurf")).expect("loads");
    assert_eq!(d.camera.fov_y_deg, Some(0.5));
    d.image.width = Some(48);
    d.image.height = Some(48);
    let scene = Scene::new(d, "sphere_orthographic.jsurf").expect("valid scene");
    let frame = render_cpu(&scene).expect("render");
    // The view is 2 units tall and the sphere 1 unit across: half of the 47 row spacings.
    let hit_rows = (0..48)
        .filter(|&r| (0..48).any(|c| frame.flags[frame.index(c, r)].hit()))
        .count() as f64;
    assert!((hit_rows - 23.5).abs() <= 2.0, "{hit_rows} rows hit");
}

#[test]
fn surfer_equation_forms_parse() {
    for (equation, degree) in [
        ("1*x^2 + 1*y^2 +z^2 - 1", 2),
        ("x^2+y^2+z^2-sqrt(2)*pi", 2),
        (" ( x^2 + y^2 ) ^ 2 - cos(0)*z", 4),
        ("-x^2*y+ 2*a*z", 3),
        ("x^2 + y^2 = 1 - z^2", 2),
    ] {
        let text = format!("surface_equation={equation}\nsurface_parameter_a=0.5\n");
        let d = jsurf::from_jsurf(&text, "inline").expect("imports");
        let scene = Scene::new(d, "inline").unwrap_or_else(|e| panic!("{equation}: {e}"));
        assert_eq!(scene.degree(), degree, "{equation}");
    }
}

#[test]
fn bad_files_are_one_line_errors_with_the_line() {
    for (text, needle) in [
        ("camera_fov_y=30\n", "no surface_equation"),
        (
            "surface_equation=x\ncamera_transform=1 0 0\n",
            "inline:2: camera_transform",
        ),
        (
            "surface_equation=x\ncamera_type=FISHEYE\n",
            "expected PERSPECTIVE_CAMERA or ORTHOGRAPHIC_CAMERA",
        ),
        (
            "surface_equation=x\nsurface_transform_matrix=1 0 0 0 0 2 0 0 0 0 1 0 0 0 0 1\n",
            "not a similarity",
        ),
        (
            "surface_equation=x\nsurface_parameter_a=big\n",
            "expected a number",
        ),
        (
            "surface_equation=x\nlight_status_0=MAYBE\n",
            "expected ON or OFF",
        ),
    ] {
        let err = jsurf::from_jsurf(text, "inline")
            .expect_err(text)
            .to_string();
        assert!(err.contains(needle), "{text:?}: {err}");
        assert!(!err.contains('\n'), "{err}");
    }
}

/// Found by libFuzzer: a parameter key with an escaped newline (`\n`) made a two-line error.
/// Keys from the file are escaped in messages.
#[test]
fn a_key_with_a_newline_stays_one_line() {
    let err = jsurf::from_jsurf(
        "surface_equation=x\nsurface_parameter_a\\nb=big\n",
        "inline",
    )
    .expect_err("not a number")
    .to_string();
    assert!(!err.contains('\n'), "{err}");
    assert!(err.contains("surface_parameter_a\\nb"), "{err}");
}

/// The SURFER files the project ships (`docs/surfer/`, used by the guide) load, and each
/// shows its surface.
#[test]
fn the_shipped_surfer_files_render() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/surfer");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).expect("docs/surfer") {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|e| e != "jsurf") {
            continue;
        }
        let d = SceneDescription::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        let scene = Scene::new(d, &path.display().to_string())
            .and_then(|s| s.with_size(48, 48))
            .unwrap_or_else(|e| panic!("{e}"));
        let frame = render_cpu(&scene).expect("renders");
        assert!(
            frame.hit_fraction() > 0.1,
            "{}: {}",
            path.display(),
            frame.hit_fraction()
        );
        count += 1;
    }
    assert_eq!(count, 3);
}
