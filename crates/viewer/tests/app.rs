//! The viewer driven headlessly by egui_kittest on the wgpu renderer (lavapipe in CI).

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use surfcast_core::gallery;
use surfcast_viewer::ViewerApp;

fn harness(name: &str) -> Option<Harness<'static, ViewerApp>> {
    surfcast_gpu::testing::context_or_skip(name)?;
    let description = gallery::description("torus").expect("gallery");
    let harness = Harness::builder()
        .with_size(egui::vec2(720.0, 900.0))
        .wgpu()
        .build_eframe(move |cc| ViewerApp::new(cc, description.clone(), "gallery:torus"));
    Some(harness)
}

use eframe::egui;

#[test]
fn typing_an_equation_renders_it_and_an_invalid_one_keeps_the_image() {
    let Some(mut h) = harness("typing_an_equation_renders_it") else {
        return;
    };
    h.run();
    let first = h.state().renders();
    assert!(first >= 1, "the first frame renders");
    assert!(
        h.state().passes().contains(&"roots"),
        "{:?}",
        h.state().passes()
    );
    // Edit the equation: the torus plus x, still of degree 4.
    h.get_by_label("Equation").focus();
    h.run();
    h.get_by_label("Equation").type_text("+x");
    h.run();
    assert!(h.state().error().is_none(), "{:?}", h.state().error());
    assert_eq!(h.state().scene().map(|s| s.degree()), Some(4));
    assert!(
        h.state().renders() > first,
        "the edited equation is rendered"
    );
    // An invalid one: the error is shown, the scene (and its image) stays.
    let shown = h.state().scene().map(|s| s.polynomial.clone());
    h.get_by_label("Equation").type_text("*(");
    h.run();
    let error = h.state().error().map(str::to_string).expect("an error");
    assert!(error.contains("equation"), "{error}");
    assert!(
        h.query_by_label(&error).is_some(),
        "the error is shown: {error}"
    );
    assert_eq!(h.state().scene().map(|s| s.polynomial.clone()), shown);
}

#[test]
fn dragging_the_image_orbits_the_camera() {
    let Some(mut h) = harness("dragging_the_image_orbits_the_camera") else {
        return;
    };
    h.run();
    let before = h.state().scene().map(|s| s.camera.eye).expect("scene");
    let start = egui::pos2(480.0, 180.0);
    h.hover_at(start);
    h.step();
    h.drag_at(start);
    h.step();
    h.hover_at(start + egui::vec2(60.0, 10.0));
    h.step();
    h.drop_at(start + egui::vec2(60.0, 10.0));
    h.run();
    let after = h.state().scene().map(|s| s.camera.eye).expect("scene");
    assert!((after - before).length() > 0.1, "{before:?} -> {after:?}");
}

#[test]
fn toggling_an_effect_changes_the_passes() {
    let Some(mut h) = harness("toggling_an_effect_changes_the_passes") else {
        return;
    };
    h.run();
    assert!(!h.state().passes().contains(&"fog"));
    h.get_by_label("Fog").click();
    h.run();
    assert!(
        h.state().passes().contains(&"fog"),
        "{:?}",
        h.state().passes()
    );
}

#[test]
fn choosing_a_gallery_scene_renders_it() {
    let Some(mut h) = harness("choosing_a_gallery_scene_renders_it") else {
        return;
    };
    h.run();
    let renders = h.state().renders();
    h.get_by_label("Gallery").click();
    h.run();
    h.get_by_label("cayley_cubic").click();
    h.run();
    assert_eq!(h.state().scene().map(|s| s.degree()), Some(3));
    assert!(h.state().renders() > renders);
}

#[test]
fn save_open_export_and_autosave() {
    let Some(mut h) = harness("save_open_export_and_autosave") else {
        return;
    };
    h.run();
    let dir = tempfile::tempdir().expect("temp dir");
    let scene = dir.path().join("torus.toml");
    h.state_mut().save_scene(&scene).expect("saves");
    let saved = surfcast_core::scene::SceneDescription::from_file(&scene).expect("parses");
    assert!(saved.surface.equation.contains("0.84"));
    // Open another scene file, then export it.
    let sphere = dir.path().join("sphere.toml");
    std::fs::write(&sphere, "[surface]\nequation = \"x^2+y^2+z^2-1\"\n").expect("writes");
    h.state_mut().open_scene(&sphere).expect("opens");
    h.run();
    assert_eq!(h.state().scene().map(|s| s.degree()), Some(2));
    let png = dir.path().join("sphere.png");
    h.state_mut().export(&png, [96, 64]).expect("exports");
    let image = image_size(&png);
    assert_eq!(image, (96, 64));
    // Autosave: every valid change is written; the file always parses.
    let autosave = dir.path().join("state").join("last-scene.toml");
    h.state_mut().set_autosave(autosave.clone());
    h.get_by_label("Equation").focus();
    h.run();
    h.get_by_label("Equation").type_text("+y");
    h.run();
    let last = surfcast_core::scene::SceneDescription::from_file(&autosave).expect("autosaved");
    assert!(
        last.surface.equation.ends_with("+y"),
        "{}",
        last.surface.equation
    );
}

/// Width and height from a PNG's IHDR chunk.
fn image_size(path: &std::path::Path) -> (u32, u32) {
    let bytes = std::fs::read(path).expect("png");
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    (be(16), be(20))
}

#[test]
fn a_view_mode_adds_its_pass() {
    let Some(mut h) = harness("a_view_mode_adds_its_pass") else {
        return;
    };
    h.run();
    assert!(!h.state().passes().contains(&"view_mode"));
    h.get_by_label("View").click();
    h.run();
    h.get_by_label("normals").click();
    h.run();
    assert!(
        h.state().passes().contains(&"view_mode"),
        "{:?}",
        h.state().passes()
    );
}

#[test]
fn the_shadows_toggle_adds_the_shadows_pass() {
    let Some(mut h) = harness("the_shadows_toggle_adds_the_shadows_pass") else {
        return;
    };
    h.run();
    assert!(!h.state().passes().contains(&"shadows"));
    h.get_by_label("Shadows").click();
    h.run();
    assert!(
        h.state().passes().contains(&"shadows"),
        "{:?}",
        h.state().passes()
    );
}
