//! The roofline: the adapter's attainable multiply-add rate and bandwidth (the micro-benchmarks
//! in `shaders/roofline/`), and what each counted pass of a 512×512 frame achieves against
//! them (`surfcast_gpu::roofline::pass_flops` counts the flops analytically).
//!
//! `cargo bench -p surfcast-benches --bench roofline`. Before measuring, it prints the
//! attainable rates and, per scene, each pass's median time over 5 frames (after a warm-up
//! frame; GPU timestamps where the adapter has them), its flops, GFLOP/s and % of the
//! attainable rate, and its storage traffic in GB/s and % of the attainable bandwidth. Criterion then times `roofline/micro_benchmarks` (one run of both) and
//! `roofline_frame/<scene>`.

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use surfcast_core::scene::Scene;
use surfcast_core::{RootFinder, gallery};
use surfcast_gpu::roofline::{pass_bytes, pass_flops};
use surfcast_gpu::{Context, Renderer, RendererOptions};

const SCENES: [&str; 3] = ["torus", "barth_sextic", "sarti_dodecic"];

fn scene(name: &str) -> Scene {
    gallery::scene(name)
        .and_then(|s| s.with_size(512, 512))
        .expect("gallery scene")
}

fn roofline(c: &mut Criterion) {
    let context = match Context::new() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("roofline: no GPU ({e}); nothing to measure");
            return;
        }
    };
    let renderer = Renderer::new(&context, RendererOptions::gpu_only()).expect("shaders");
    let attainable = renderer.attainable().expect("micro-benchmarks");
    eprintln!(
        "roofline on {}: attainable {:.1} GFLOP/s (f32 fma), {:.1} GB/s (copy)",
        context.adapter_description(),
        attainable.gflops,
        attainable.bandwidth_gb_s
    );
    // The separate passes too, for the generated search's own share.
    let separate = Renderer::new(
        &context,
        RendererOptions {
            fused_roots: false,
            ..RendererOptions::gpu_only()
        },
    )
    .expect("shaders");
    // The kernels' default search (Bézier subdivision), and knot insertion named.
    for (name, finder) in SCENES
        .iter()
        .flat_map(|&n| [(n, None), (n, Some(RootFinder::KnotInsertion))])
    {
        let s = match finder {
            None => scene(name),
            Some(f) => scene(name).with_finder(f),
        };
        let finder = renderer.finder(&s);
        renderer.render(&s).expect("warm-up");
        separate.render(&s).expect("warm-up");
        let mut frames: Vec<_> = (0..5)
            .map(|_| renderer.render(&s).expect("frame"))
            .collect();
        frames.extend((0..5).map(|_| separate.render(&s).expect("frame")));
        let passes = [
            "column_coefficients",
            "coefficients_clip_roots",
            "ray_coefficients",
            "clip",
            "roots",
            "shade",
        ];
        eprintln!(
            "  {name} (degree {}), 512x512, {}:",
            s.degree(),
            finder.name()
        );
        for pass in passes {
            let mut times: Vec<f64> = frames
                .iter()
                .map(|f| {
                    f.timings
                        .iter()
                        .filter(|t| t.stage == pass)
                        .map(|t| t.seconds)
                        .sum()
                })
                .filter(|&t| t > 0.0)
                .collect();
            if times.is_empty() {
                continue;
            }
            times.sort_by(f64::total_cmp);
            let seconds = times[times.len() / 2];
            let Some(frame) = frames
                .iter()
                .find(|f| f.timings.iter().any(|t| t.stage == pass))
            else {
                continue;
            };
            // The generated search's roots pass, counted as the fused pass counts its search:
            // every operation of a steady-state step.
            if pass == "roots"
                && let Some(step) = surfcast_gpu::generated::search_ops_per_step(finder, s.degree())
            {
                let ops = frame.stats.total_iterations as f64 * step as f64;
                eprintln!(
                    "    {pass:20} {:8.2} ms {ops:10.3e} ops {:7.2} Gop/s {:6.2}% of the fma roof (every operation of the generated step)",
                    seconds * 1e3,
                    ops / seconds * 1e-9,
                    100.0 * ops / seconds * 1e-9 / attainable.gflops
                );
            }
            let Some(flops) = pass_flops(
                pass,
                frame,
                s.degree() as usize,
                s.polynomial.terms().len(),
                s.lights.len(),
                finder,
            ) else {
                continue;
            };
            let bytes = pass_bytes(pass, frame, s.degree() as usize, s.polynomial.terms().len())
                .unwrap_or(0.0);
            let gflops = flops / seconds * 1e-9;
            let gb_s = bytes / seconds * 1e-9;
            eprintln!(
                "    {pass:20} {:8.2} ms {:10.3e} flop {:7.2} GFLOP/s {:6.2}% of the fma roof; {:6.2} GB/s {:6.1}% of the copy roof",
                seconds * 1e3,
                flops,
                gflops,
                100.0 * gflops / attainable.gflops,
                gb_s,
                100.0 * gb_s / attainable.bandwidth_gb_s
            );
        }
    }
    let mut group = c.benchmark_group("roofline");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    group.bench_function("micro_benchmarks", |b| {
        b.iter(|| renderer.attainable().expect("micro-benchmarks"))
    });
    group.finish();
    let mut frames = c.benchmark_group("roofline_frame");
    frames
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for name in SCENES {
        let s = scene(name);
        frames.bench_function(name, |b| b.iter(|| renderer.render(&s).expect("frame")));
    }
    frames.finish();
}

criterion_group!(benches, roofline);
criterion_main!(benches);
