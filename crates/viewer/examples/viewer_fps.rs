//! Frames per second of the viewer's render path, measured in the real app (egui_kittest,
//! the app's own worker thread and renderer on a wgpu device): the Barth sextic with the
//! panels hidden so that the view fills a 768×654 window.
//!
//! ```sh
//! cargo run --release -p surfcast-viewer --example viewer_fps [-- --gpu]
//! ```
//!
//! *Still*: the scene changes every frame (the camera orbits by a small step, as the arrow
//! keys would) at full resolution; each new view waits for the previous one, as on screen.
//! *Dragging*: the mouse orbits the camera, so the viewer renders at half resolution. Both
//! count the views that reached the screen over 3 s of wall time. `--gpu` draws with the
//! kernels whatever the adapter (the default on a software adapter is the CPU fast path).

use std::time::{Duration, Instant};

use eframe::egui;
use egui_kittest::Harness;
use surfcast_core::gallery;
use surfcast_viewer::ViewerApp;

fn main() {
    let gpu = std::env::args().any(|a| a == "--gpu");
    let description = gallery::description("barth_sextic").expect("gallery");
    let setup = surfcast_viewer::with_surfcast_device(egui_kittest::wgpu::default_wgpu_setup());
    let mut h: Harness<'static, ViewerApp> = Harness::builder()
        .with_size(egui::vec2(768.0, 654.0))
        .with_max_steps(100_000)
        .wgpu_setup(setup)
        .build_eframe(move |cc| {
            let mut app = ViewerApp::new(cc, description.clone(), "gallery:barth_sextic");
            app.set_panels(false);
            app
        });
    if gpu {
        h.state_mut().set_cpu_frames(false).expect("gpu frames");
    }
    for _ in 0..20 {
        h.run();
        h.state_mut().finish_rendering();
    }
    let size = h.state().shown_frame().map(|f| f.size).expect("a frame");
    println!(
        "viewer, Barth sextic, window 768x654 (view {}x{}), frames on the {}",
        size[0],
        size[1],
        if h.state().cpu_frames() {
            "CPU fast path"
        } else {
            "GPU kernels"
        }
    );

    // Still: small orbit steps at full resolution.
    let start = h.state().renders();
    let t = Instant::now();
    let mut frame_ms = Vec::new();
    while t.elapsed() < Duration::from_secs(3) {
        h.state_mut().orbit_by(2.0, 0.0);
        h.step();
        h.state_mut().finish_rendering();
        if let Some(f) = h.state().shown_frame() {
            frame_ms.push(f.seconds * 1e3);
        }
    }
    let still = (h.state().renders() - start) as f64 / t.elapsed().as_secs_f64();
    frame_ms.sort_by(f64::total_cmp);
    let median = frame_ms
        .get(frame_ms.len() / 2)
        .copied()
        .unwrap_or(f64::NAN);
    let full = h.state().shown_frame().map(|f| f.size).expect("a frame");
    println!(
        "still: {still:.1} frames/s at {}x{} (render job median {median:.1} ms)",
        full[0], full[1]
    );

    // Dragging: the mouse held down and moved every frame.
    let centre = egui::pos2(384.0, 327.0);
    h.hover_at(centre);
    h.step();
    h.drag_at(centre);
    h.step();
    let start = h.state().renders();
    let t = Instant::now();
    let mut x = 0.0f32;
    let mut dragged = [0u32; 2];
    while t.elapsed() < Duration::from_secs(3) {
        x = (x + 3.0) % 200.0;
        h.hover_at(centre + egui::vec2(x - 100.0, 0.0));
        h.step();
        h.state_mut().finish_rendering();
        if let Some(f) = h.state().shown_frame() {
            dragged = f.size;
        }
    }
    let dragging = (h.state().renders() - start) as f64 / t.elapsed().as_secs_f64();
    h.drop_at(centre);
    println!(
        "dragging: {dragging:.1} frames/s at {}x{}",
        dragged[0], dragged[1]
    );
}
