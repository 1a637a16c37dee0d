//! The viewer driven headlessly by egui_kittest on the wgpu renderer (lavapipe in CI), on a
//! device created as surfcast asks (`with_surfcast_device`: f64 and timestamps where the
//! adapter has them).

use eframe::egui;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use surfcast_core::gallery;
use surfcast_viewer::ViewerApp;

fn build(name: &str, size: egui::Vec2, panels: bool) -> Option<Harness<'static, ViewerApp>> {
    surfcast_gpu::testing::context_or_skip(name)?;
    let description = gallery::description("torus").expect("gallery");
    let setup = surfcast_viewer::with_surfcast_device(egui_kittest::wgpu::default_wgpu_setup());
    let harness = Harness::builder()
        .with_size(size)
        // Each finished worker job wakes the UI once: bounded by the jobs sent.
        .with_max_steps(200)
        .wgpu_setup(setup)
        .build_eframe(move |cc| {
            let mut app = ViewerApp::new(cc, description.clone(), "gallery:torus");
            app.set_panels(panels);
            app
        });
    Some(harness)
}

fn harness(name: &str) -> Option<Harness<'static, ViewerApp>> {
    build(name, egui::vec2(720.0, 900.0), true)
}

/// Runs frames until the view on screen is of the current scene: the worker renders while
/// the harness steps frames, so the test waits for it between runs.
fn settle(h: &mut Harness<'static, ViewerApp>) {
    for _ in 0..20 {
        h.run();
        if !h.state().rendering_view() {
            return;
        }
        h.state_mut().finish_rendering();
    }
    panic!("the view did not settle");
}

#[test]
fn typing_an_equation_renders_it_and_an_invalid_one_keeps_the_image() {
    let Some(mut h) = harness("typing_an_equation_renders_it") else {
        return;
    };
    settle(&mut h);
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
    settle(&mut h);
    assert!(h.state().error().is_none(), "{:?}", h.state().error());
    assert_eq!(h.state().scene().map(|s| s.degree()), Some(4));
    assert!(
        h.state().renders() > first,
        "the edited equation is rendered"
    );
    // An invalid one: the error is shown, the scene (and its image) stays.
    let shown = h.state().scene().map(|s| s.polynomial.clone());
    let renders = h.state().renders();
    h.get_by_label("Equation").type_text("*(");
    settle(&mut h);
    let error = h.state().error().map(str::to_string).expect("an error");
    assert!(error.contains("equation"), "{error}");
    assert!(
        h.query_by_label(&error).is_some(),
        "the error is shown: {error}"
    );
    assert_eq!(h.state().scene().map(|s| s.polynomial.clone()), shown);
    assert_eq!(h.state().renders(), renders, "nothing new is rendered");
}

#[test]
fn dragging_the_image_orbits_the_camera() {
    let Some(mut h) = harness("dragging_the_image_orbits_the_camera") else {
        return;
    };
    settle(&mut h);
    let before = h.state().scene().map(|s| s.camera.eye).expect("scene");
    let start = egui::pos2(480.0, 180.0);
    h.hover_at(start);
    h.step();
    h.drag_at(start);
    h.step();
    h.hover_at(start + egui::vec2(60.0, 10.0));
    h.step();
    // While dragging, the view is rendered at half resolution.
    h.state_mut().finish_rendering();
    h.step();
    let dragged = h.state().shown_frame().map(|f| f.size).expect("a frame");
    h.drop_at(start + egui::vec2(60.0, 10.0));
    settle(&mut h);
    let after = h.state().scene().map(|s| s.camera.eye).expect("scene");
    assert!((after - before).length() > 0.1, "{before:?} -> {after:?}");
    let full = h.state().shown_frame().map(|f| f.size).expect("a frame");
    assert!(
        dragged[1] * 2 <= full[1] + 2,
        "half resolution while dragging: {dragged:?}, then {full:?}"
    );
}

#[test]
fn toggling_an_effect_changes_the_passes() {
    let Some(mut h) = harness("toggling_an_effect_changes_the_passes") else {
        return;
    };
    settle(&mut h);
    assert!(!h.state().passes().contains(&"fog"));
    h.get_by_label("Fog").click_accesskit();
    settle(&mut h);
    assert!(
        h.state().passes().contains(&"fog"),
        "{:?}",
        h.state().passes()
    );
}

#[test]
fn the_gallery_shows_a_thumbnail_of_every_scene_and_opens_one() {
    let Some(mut h) = harness("the_gallery_shows_a_thumbnail_of_every_scene") else {
        return;
    };
    settle(&mut h);
    h.state_mut().finish_thumbnails();
    h.run();
    let count = gallery::names().count() + gallery::effect_names().count();
    assert_eq!(h.state().thumbnails_ready(), count);
    // The line about each surface: degree and note.
    assert!(
        h.query_by_label_contains("degree 6 · 65 nodes").is_some(),
        "Barth's line"
    );
    let renders = h.state().renders();
    h.get_by_label("cayley_cubic").click_accesskit();
    settle(&mut h);
    assert_eq!(h.state().scene().map(|s| s.degree()), Some(3));
    assert!(h.state().renders() > renders);
}

#[test]
fn save_open_export_and_autosave() {
    let Some(mut h) = harness("save_open_export_and_autosave") else {
        return;
    };
    settle(&mut h);
    let dir = tempfile::tempdir().expect("temp dir");
    let scene = dir.path().join("torus.toml");
    h.state_mut().save_scene(&scene).expect("saves");
    let saved = surfcast_core::scene::SceneDescription::from_file(&scene).expect("parses");
    assert!(saved.surface.equation.contains("R^2-r^2"), "{saved:?}");
    assert_eq!(saved.surface.parameters.get("r"), Some(&0.4));
    // Open another scene file, then export it.
    let sphere = dir.path().join("sphere.toml");
    std::fs::write(&sphere, "[surface]\nequation = \"x^2+y^2+z^2-1\"\n").expect("writes");
    h.state_mut().open_scene(&sphere).expect("opens");
    settle(&mut h);
    assert_eq!(h.state().scene().map(|s| s.degree()), Some(2));
    let png = dir.path().join("sphere.png");
    h.state_mut().export(&png, [96, 64]).expect("exports");
    let image = image_size(&png);
    assert_eq!(image, (96, 64));
    // Too large: a clear error, and the file is untouched.
    let big = dir.path().join("big.png");
    let e = h
        .state_mut()
        .export(&big, [16384, 16384])
        .expect_err("too large");
    assert!(e.contains("too large"), "{e}");
    assert!(!big.exists());
    // Autosave: every valid change is written; the file always parses.
    let autosave = dir.path().join("state").join("last-scene.toml");
    h.state_mut().set_autosave(autosave.clone());
    h.get_by_label("Equation").focus();
    h.run();
    h.get_by_label("Equation").type_text("+y");
    settle(&mut h);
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
    settle(&mut h);
    assert!(!h.state().passes().contains(&"view_mode"));
    h.get_by_label("View").click();
    h.run();
    h.get_by_label("normals").click();
    settle(&mut h);
    assert!(
        h.state().passes().contains(&"view_mode"),
        "{:?}",
        h.state().passes()
    );
}

#[test]
fn the_error_view_compares_with_the_f64_reference() {
    let Some(mut h) = harness("the_error_view_compares_with_the_f64_reference") else {
        return;
    };
    settle(&mut h);
    assert!(h.state().error_stats().is_none());
    h.get_by_label("View").click();
    h.run();
    h.get_by_label("error vs f64 reference").click();
    settle(&mut h);
    let stats = h.state().error_stats().expect("the reference is computed");
    // The torus in f32 with the f64 polish: the masks agree but for silhouette pixels, and
    // depths to far better than a pixel's worth of depth.
    assert!(stats.mask_percent < 1.0, "{stats:?}");
    assert!(stats.depth_p99 < 1e-4, "{stats:?}");
    assert!(h.state().reference_is_current());
    assert!(
        h.query_by_label_contains("mask ").is_some(),
        "the numbers are shown"
    );
    // Another scene makes the reference stale; it is computed again.
    h.get_by_label("Fog").click_accesskit();
    settle(&mut h);
    assert!(h.state().reference_is_current());
    assert!(h.state().error_stats().is_some());
}

#[test]
fn the_shadows_toggle_adds_the_shadows_pass() {
    let Some(mut h) = harness("the_shadows_toggle_adds_the_shadows_pass") else {
        return;
    };
    settle(&mut h);
    assert!(!h.state().passes().contains(&"shadows"));
    h.get_by_label("Shadows").click_accesskit();
    settle(&mut h);
    assert!(
        h.state().passes().contains(&"shadows"),
        "{:?}",
        h.state().passes()
    );
}

#[test]
fn the_stats_strip_reports_iterations_and_the_precision_choice_changes_the_passes() {
    let Some(mut h) = harness("the_stats_strip_reports_iterations") else {
        return;
    };
    // The precision choice is the GPU kernels': draw with them whatever the adapter.
    h.state_mut().set_cpu_frames(false).expect("gpu frames");
    settle(&mut h);
    let frame = h.state().shown_frame().cloned().expect("a frame");
    assert!(frame.stats.rays_searched > 0);
    assert!(frame.stats.mean() > 1.0 && frame.stats.max_iterations > 0);
    assert!(h.query_by_label_contains("iterations mean").is_some());
    assert!(h.query_by_label_contains("GPU: ").is_some());
    // The harness's device was created with surfcast's features: lavapipe has f64, so the
    // roots are polished; f32 drops the pass.
    assert!(
        h.state().passes().contains(&"polish"),
        "{:?}",
        h.state().passes()
    );
    h.get_by_label("Precision").click_accesskit();
    h.run();
    h.get_by_label("f32").click_accesskit();
    settle(&mut h);
    assert!(
        !h.state().passes().contains(&"polish"),
        "{:?}",
        h.state().passes()
    );
}

/// On a software adapter (lavapipe) the view is drawn by the CPU fast path, as `surfcast
/// render --backend auto` renders; on hardware by the kernels. Either way frames arrive.
#[test]
fn software_adapters_draw_with_the_cpu_fast_path() {
    let Some(ctx) = surfcast_gpu::testing::context_or_skip("software_adapters_draw_with_the_cpu")
    else {
        return;
    };
    let Some(mut h) = harness("software_adapters_draw_with_the_cpu") else {
        return;
    };
    settle(&mut h);
    let software = !surfcast_gpu::is_hardware(&ctx.info);
    assert_eq!(h.state().cpu_frames(), software);
    assert_eq!(
        h.query_by_label_contains("frames on the CPU fast path")
            .is_some(),
        software
    );
    let frame = h.state().shown_frame().cloned().expect("a frame");
    assert!(frame.stats.rays_searched > 0);
    // The kernels' passes (clip) only where the kernels drew.
    assert_eq!(
        h.state().passes().contains(&"clip"),
        !software,
        "{:?}",
        h.state().passes()
    );
}

#[test]
fn parameters_get_sliders_that_animate() {
    let Some(mut h) = harness("parameters_get_sliders_that_animate") else {
        return;
    };
    settle(&mut h);
    // The gallery's torus has its radii as parameters: each gets a slider at once.
    for name in ["R", "r"] {
        assert!(
            h.query_by_label(&format!("animate {name}")).is_some(),
            "no slider for the torus's {name}"
        );
    }
    h.get_by_label("Equation").focus();
    h.run();
    h.get_by_label("Equation").type_text("+a*x");
    settle(&mut h);
    let a = |h: &Harness<'static, ViewerApp>| {
        h.state()
            .scene()
            .and_then(|s| s.description.surface.parameters.get("a").copied())
    };
    assert_eq!(a(&h), Some(1.0), "a new name becomes a parameter at 1");
    let renders = h.state().renders();
    h.get_by_label("animate a").click_accesskit();
    for _ in 0..4 {
        h.step();
        h.state_mut().finish_rendering();
    }
    let moved = a(&h).expect("a");
    assert!(moved > 1.0, "a sweeps upwards: {moved}");
    assert!(h.state().renders() > renders, "each step renders");
    h.get_by_label("animate a").click_accesskit();
    settle(&mut h);
    let stopped = a(&h).expect("a");
    h.step();
    assert_eq!(a(&h), Some(stopped), "stopped");
}

#[test]
fn lights_and_the_clip_box_are_edited_in_the_panels() {
    let Some(mut h) = harness("lights_and_the_clip_box_are_edited") else {
        return;
    };
    settle(&mut h);
    h.get_by_label("Edit the lights").click_accesskit();
    h.run();
    h.get_by_label("Add a light").click_accesskit();
    settle(&mut h);
    let lights = |h: &Harness<'static, ViewerApp>| h.state().scene().map(|s| s.lights.len());
    assert_eq!(lights(&h), Some(3));
    let renders = h.state().renders();
    h.get_by_label("Clip").click_accesskit();
    h.run();
    h.get_by_label("box").click_accesskit();
    settle(&mut h);
    assert!(matches!(
        h.state().scene().map(|s| s.clip_shape),
        Some(surfcast_core::ClipShape::Box { .. })
    ));
    assert!(h.state().renders() > renders);
}

#[test]
fn a_gpu_failure_is_shown_and_the_renderer_restarts() {
    let Some(mut h) = harness("a_gpu_failure_is_shown_and_the_renderer_restarts") else {
        return;
    };
    settle(&mut h);
    let renders = h.state().renders();
    // What the app does when a job or an export fails on the GPU.
    h.state_mut().restart_gpu("GPU error: simulated");
    settle(&mut h);
    assert!(h.query_by_label_contains("GPU error: simulated").is_some());
    assert!(h.state().gpu_error().is_some());
    assert!(
        h.state().renders() > renders,
        "the new renderer draws the view"
    );
}

/// Two small snapshots of the image alone (panels hidden with Tab): the torus shaded and as
/// normals. They fail when the picture changes (`UPDATE_SNAPSHOTS=1` rewrites them).
#[test]
fn snapshots_of_the_image() {
    let Some(mut h) = build("snapshots_of_the_image", egui::vec2(192.0, 160.0), false) else {
        return;
    };
    settle(&mut h);
    h.snapshot("torus_shaded");
    h.state_mut()
        .set_view_mode(surfcast_core::frame::ViewMode::Normals);
    settle(&mut h);
    h.snapshot("torus_normals");
}

/// A window of any size, resized to anything (1×1 included), keeps running, and its texture
/// is never larger than the device allows (a 300×200 window once asked for 64×11776).
#[test]
fn any_window_size_keeps_running() {
    let Some(ctx) = surfcast_gpu::testing::context_or_skip("any_window_size_keeps_running") else {
        return;
    };
    let max_side = ctx.device.limits().max_texture_dimension_2d;
    let Some(mut h) = build(
        "any_window_size_keeps_running",
        egui::vec2(300.0, 200.0),
        true,
    ) else {
        return;
    };
    settle(&mut h);
    let sizes = [
        (200.0, 200.0),
        (250.0, 250.0),
        (1.0, 1.0),
        (2.0, 700.0),
        (700.0, 2.0),
        (64.0, 3000.0),
        (1500.0, 1100.0),
        (90.0, 60.0),
        (300.0, 200.0),
    ];
    for (x, y) in sizes {
        h.set_size(egui::vec2(x, y));
        settle(&mut h);
        if let Some([w, height]) = h.state().shown_texture_size() {
            assert!(w <= max_side && height <= max_side, "{x}×{y}: {w}×{height}");
        }
        assert!(
            h.state().gpu_error().is_none(),
            "{x}×{y}: {:?}",
            h.state().gpu_error()
        );
    }
    // A small window with its panels open still shows the image (the controls take at most
    // half of it).
    let renders = h.state().renders();
    h.set_size(egui::vec2(320.0, 240.0));
    settle(&mut h);
    assert!(
        h.state().renders() > renders,
        "a 320×240 window with panels renders"
    );
    let [w, height] = h.state().shown_texture_size().expect("a view is shown");
    assert!(w >= 128, "the image gets half the window: {w}");
    assert!(
        height >= 100,
        "the stats strip leaves the image most of the height: {height}"
    );
    // With the panels hidden the image has the whole window again and renders.
    h.state_mut().set_panels(false);
    h.set_size(egui::vec2(300.0, 220.0));
    let renders = h.state().renders();
    settle(&mut h);
    assert!(
        h.state().renders() > renders,
        "the view renders after the soak"
    );
}

/// The root-finder menu starts at the default (no finder named: the GPU kernels then run
/// their own search), names any finder, knot insertion included, and goes back.
#[test]
fn the_root_finder_menu_names_a_finder_and_returns_to_the_default() {
    let Some(mut h) = harness("the_root_finder_menu_names_a_finder_and_returns_to_the_default")
    else {
        return;
    };
    settle(&mut h);
    let named = |h: &Harness<'static, ViewerApp>| {
        h.state()
            .scene()
            .and_then(|s| s.description.render.root_finder)
    };
    assert_eq!(named(&h), None);
    h.get_by_label("Root finder").click();
    h.run();
    h.get_by_label("knot_insertion").click();
    settle(&mut h);
    assert_eq!(named(&h), Some(surfcast_core::RootFinder::KnotInsertion));
    h.get_by_label("Root finder").click();
    h.run();
    h.get_by_label("default (the fastest exact)").click();
    settle(&mut h);
    assert_eq!(named(&h), None);
}
