//! What each digit of accuracy costs, from code: render one scene on the GPU at several
//! root-finder tolerances and compare each frame with the f64 reference (tolerance 1e-14 on
//! the CPU) — depth error percentiles, pixels whose hit/miss differs, iterations and time.
//!
//! `cargo run --release -p surfcast-examples --example accuracy_sweep -- [SCENE] [SIZE]`
//! (default: barth_sextic at 128 px).

use std::time::Instant;

use surfcast::core::accuracy;
use surfcast::{Renderer, RendererOptions, gallery};

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "barth_sextic".into());
    let size: u32 = args.next().map_or(Ok(128), |s| s.parse())?;
    let scene = gallery::scene(&name)?.with_size(size, size)?;
    let frustum = scene.frustum()?;
    let reference = Renderer::reference().render(&accuracy::reference_scene(&scene))?;
    // Every frame on the GPU (no automatic f64 fallback), without the f64 polish, so the
    // tolerance alone sets the accuracy; the CPU where there is no adapter.
    let renderer = surfcast::Context::new()
        .map_err(surfcast::Error::from)
        .and_then(|ctx| {
            Renderer::with_options(
                &ctx,
                RendererOptions {
                    polish: false,
                    ..RendererOptions::gpu_only()
                },
            )
        })
        .unwrap_or_else(|_| Renderer::reference());
    println!("{name} at {size}x{size} on {}", renderer.describe());
    println!("tolerance   mask %   depth p50   depth p99   iterations   ms");
    for tolerance in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6] {
        let mut s = scene.clone();
        s.render.tolerance = tolerance;
        renderer.render(&s)?; // warm-up: pipelines for this degree
        let t = Instant::now();
        let frame = renderer.render(&s)?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let e = accuracy::compare(&frame, &reference, &frustum);
        println!(
            "{tolerance:>9.0e}   {:>6.3}   {:>9.1e}   {:>9.1e}   {:>10.2}   {ms:.1}",
            e.mask_percent, e.depth_p50, e.depth_p99, e.iterations_mean
        );
    }
    Ok(())
}
