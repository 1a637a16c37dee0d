//! On a headless machine the library writes nothing on its caller's stderr: Mesa's Vulkan
//! layer `device_select` made libwayland print "error: XDG_RUNTIME_DIR is invalid or not set
//! in the environment." twice per context when `XDG_RUNTIME_DIR` was unset.

use std::process::Command;

const CHILD: &str = "SURFCAST_HEADLESS_CHILD";

/// Runs in a child process with the Wayland variables removed (the environment cannot be
/// changed safely inside a test binary's threads): creates two contexts and renders a frame,
/// while the parent reads the child's stderr.
#[test]
fn a_context_prints_nothing_without_xdg_runtime_dir() {
    if std::env::var_os(CHILD).is_some() {
        for _ in 0..2 {
            let Some(ctx) = surfcast_gpu::testing::context_or_skip("headless child") else {
                return;
            };
            let scene = surfcast_core::gallery::scene("torus")
                .expect("gallery scene")
                .with_size(16, 16)
                .expect("size");
            let renderer =
                surfcast_gpu::Renderer::new(&ctx, surfcast_gpu::RendererOptions::gpu_only())
                    .expect("shaders");
            renderer.render(&scene).expect("frame");
        }
        return;
    }
    let out = Command::new(std::env::current_exe().expect("test binary"))
        .args([
            "--exact",
            "a_context_prints_nothing_without_xdg_runtime_dir",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD, "1")
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .output()
        .expect("run the child");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "child failed: {stderr}");
    assert!(
        !stderr.contains("XDG_RUNTIME_DIR"),
        "the library printed on stderr: {stderr}"
    );
}
