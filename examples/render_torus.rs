//! Render a torus with surfcast as a library and write a PNG: headless, on the GPU where
//! there is an adapter, else on the CPU.
//!
//! `cargo run -p surfcast-examples --example render_torus -- torus.png`

use surfcast::{Renderer, Scene, SceneDescription};

fn main() -> anyhow::Result<()> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "torus.png".into());
    let mut d = SceneDescription::from_equation("(x^2+y^2+z^2+R^2-r^2)^2 - 4*R^2*(x^2+y^2)");
    d.surface.parameters.insert("R".into(), 1.0);
    d.surface.parameters.insert("r".into(), 0.4);
    d.camera.eye = Some([0.0, -3.0, 2.5]);
    d.camera.up = Some([0.0, 0.0, 1.0]);
    d.clip.radius = Some(1.6);
    d.image.width = Some(256);
    d.image.height = Some(192);
    let scene = Scene::new(d, "render_torus example")?;
    let renderer = Renderer::gpu_or_cpu();
    let frame = renderer.render(&scene)?;
    // The PNG carries the scene: `surfcast render torus.png` renders it again.
    frame.write_png_with_scene(out.as_ref(), &scene.description)?;
    println!(
        "wrote {out} on {}: {:.1}% hit, {:.2} root-finder iterations per ray",
        renderer.describe(),
        100.0 * frame.hit_fraction(),
        frame.stats.mean()
    );
    Ok(())
}
