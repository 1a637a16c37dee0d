//! The viewer driven headlessly by egui_kittest on the wgpu renderer (lavapipe in CI).

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use surfcast_core::gallery;
use surfcast_viewer::ViewerApp;

fn harness(name: &str) -> Option<Harness<'static, ViewerApp>> {
    surfcast_gpu::testing::context_or_skip(name)?;
    let description = gallery::description("torus").expect("gallery");
    let harness = Harness::builder()
        .with_size(egui::vec2(640.0, 400.0))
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
