//! How frame time scales with resolution and degree on this machine's adapter, with the
//! fitted exponents and a log-log plot (`docs/scaling.png`).
//!
//! ```sh
//! cargo run --release -p surfcast-benches --example scaling -- [OUT.png]
//! ```
//!
//! Resolution: the Barth sextic at 256² … 2048². Degree: the surfaces x^d + y^d + z^d = 1
//! (d even, 2 … 20: closed, convex, the same silhouette size) at 512². Each point is the
//! median of 5 whole frames (`Renderer::render`, readback included) after a warm-up frame.
//! Exponents are least-squares slopes of log time against log pixels and log degree.

use std::time::Instant;

use anyhow::Context as _;
use surfcast_core::scene::{Scene, SceneDescription};
use surfcast_core::{Frame, gallery};
use surfcast_gpu::{Context, Renderer, RendererOptions};

fn median_frame_ms(renderer: &Renderer, scene: &Scene) -> anyhow::Result<f64> {
    renderer.render(scene)?;
    let mut times = Vec::new();
    for _ in 0..5 {
        let t = Instant::now();
        let _: Frame = renderer.render(scene)?;
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    Ok(times[2])
}

/// Least-squares slope of log y against log x.
fn exponent(points: &[(f64, f64)]) -> f64 {
    let logs: Vec<(f64, f64)> = points.iter().map(|(x, y)| (x.ln(), y.ln())).collect();
    let n = logs.len() as f64;
    let (mx, my) = logs
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let sxy: f64 = logs.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = logs.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    sxy / sxx
}

fn main() -> anyhow::Result<()> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/scaling.png").into());
    let context = Context::new()?;
    let renderer = Renderer::new(&context, RendererOptions::gpu_only())?;
    println!("scaling on {}", context.adapter_description());
    let mut by_pixels = Vec::new();
    for side in [256u32, 512, 1024, 2048] {
        let scene = gallery::scene("barth_sextic")?.with_size(side, side)?;
        let ms = median_frame_ms(&renderer, &scene)?;
        println!("  barth_sextic {side:4}x{side:<4} {ms:9.1} ms");
        by_pixels.push((f64::from(side * side), ms));
    }
    let mut by_degree = Vec::new();
    for degree in (2..=20).step_by(2) {
        let mut d = SceneDescription::from_equation(&format!("x^{degree}+y^{degree}+z^{degree}-1"));
        d.clip.radius = Some(1.5);
        d.image.width = Some(512);
        d.image.height = Some(512);
        let ms = median_frame_ms(&renderer, &Scene::new(d, "fermat")?)?;
        println!("  x^d+y^d+z^d=1 d = {degree:2} 512x512 {ms:9.1} ms");
        by_degree.push((f64::from(degree), ms));
    }
    let (a, b) = (exponent(&by_pixels), exponent(&by_degree));
    let high = exponent(&by_degree[4..]);
    println!(
        "fitted: time ∝ pixels^{a:.2}; time ∝ degree^{b:.2} (degree 2 to 20), degree^{high:.2} (10 to 20)"
    );
    plot(&out, &by_pixels, &by_degree, a, b).context("plot")?;
    println!("wrote {out}");
    Ok(())
}

fn plot(
    path: &str,
    by_pixels: &[(f64, f64)],
    by_degree: &[(f64, f64)],
    a: f64,
    b: f64,
) -> anyhow::Result<()> {
    use plotters::prelude::*;
    // Bundled with egui; the plot needs no system fonts.
    let _ = plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        epaint_default_fonts::UBUNTU_LIGHT,
    );
    let (w, h) = (1000u32, 420u32);
    let mut buffer = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        let (left, right) = root.split_horizontally(500);
        for (area, points, title, x_desc, slope) in [
            (
                &left,
                by_pixels,
                format!("Barth sextic: time ~ pixels^{a:.2}"),
                "pixels",
                a,
            ),
            (
                &right,
                by_degree,
                format!("x^d+y^d+z^d=1 at 512x512: time ~ d^{b:.2}"),
                "degree d",
                b,
            ),
        ] {
            let (x0, x1) = (points[0].0, points[points.len() - 1].0);
            let (y0, y1) = points.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
                (lo.min(p.1), hi.max(p.1))
            });
            let mut chart = ChartBuilder::on(area)
                .caption(title, ("sans-serif", 20))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(
                    (x0 * 0.8..x1 * 1.25).log_scale(),
                    (y0 * 0.7..y1 * 1.4).log_scale(),
                )?;
            chart
                .configure_mesh()
                .x_desc(x_desc)
                .y_desc("median frame time, ms")
                .x_label_formatter(&|x| format!("{x:.0}"))
                .y_label_formatter(&|y| format!("{y:.0}"))
                .label_style(("sans-serif", 13))
                .draw()?;
            chart.draw_series(LineSeries::new(
                points.iter().copied(),
                BLUE.stroke_width(2),
            ))?;
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, BLUE.filled())))?;
            // The fitted power law through the points' geometric mean.
            let n = points.len() as f64;
            let (mx, my) = points.iter().fold((0.0, 0.0), |(s, t), (x, y)| {
                (s + x.ln() / n, t + y.ln() / n)
            });
            let fit = |x: f64| (my + slope * (x.ln() - mx)).exp();
            chart.draw_series(LineSeries::new(
                [(x0, fit(x0)), (x1, fit(x1))],
                RED.stroke_width(1),
            ))?;
        }
        root.present()?;
    }
    image::RgbImage::from_raw(w, h, buffer)
        .context("plot buffer")?
        .save(path)?;
    Ok(())
}
