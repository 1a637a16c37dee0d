//! What each post-processing effect costs on the GPU at 512×512: frames with and without it,
//! and its own passes' time, on gallery scenes. Also prints the edge-pixel counts.
//!
//! `cargo bench -p surfcast-benches --bench effects`. IDs: `effects/<scene>/plain`,
//! `.../singularities`, `.../antialias` (whole frames) and `effect_pass/<scene>/<pass>` (GPU
//! time of the `singularities`, `edges` and `antialias` passes, from timestamp queries where
//! the adapter has them).

use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use surfcast_core::gallery;
use surfcast_core::scene::Scene;
use surfcast_gpu::{Context, Renderer, RendererOptions};

const SCENES: [&str; 5] = [
    "sphere",
    "cayley_cubic",
    "whitney_umbrella",
    "kummer_quartic",
    "barth_sextic",
];

fn scene(name: &str, singularities: bool, antialias: bool) -> Scene {
    let mut d = gallery::description(name).expect("gallery scene");
    d.image.width = Some(512);
    d.image.height = Some(512);
    d.effects.singularities = Some(singularities);
    d.effects.antialias = Some(antialias);
    Scene::new(d, name).expect("valid")
}

fn effects(c: &mut Criterion) {
    let context = match Context::new() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("effects: no GPU ({e}); nothing to measure");
            return;
        }
    };
    eprintln!("effects: adapter {}", context.adapter_description());
    let renderer = Renderer::new(&context, RendererOptions::default()).expect("shaders");
    let mut frames = c.benchmark_group("effects");
    frames
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for name in SCENES {
        for (label, s) in [
            ("plain", scene(name, false, false)),
            ("singularities", scene(name, true, false)),
            ("antialias", scene(name, false, true)),
        ] {
            let frame = renderer.render(&s).expect("warm-up");
            if label == "antialias" {
                eprintln!(
                    "effects: {name}: {} edge pixels of {} ({:.1}%)",
                    frame.edge_pixels,
                    frame.pixel_count(),
                    100.0 * frame.edge_pixels as f64 / frame.pixel_count() as f64
                );
            }
            frames.bench_function(BenchmarkId::new(name, label), |b| {
                b.iter(|| renderer.render(&s).expect("gpu frame"))
            });
        }
    }
    frames.finish();

    let mut passes = c.benchmark_group("effect_pass");
    passes
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    for name in SCENES {
        let s = scene(name, true, true);
        for stage in ["singularities", "edges", "antialias"] {
            passes.bench_function(BenchmarkId::new(name, stage), |b| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    for _ in 0..iters {
                        let frame = renderer.render(&s).expect("gpu frame");
                        let t = frame.timings.iter().find(|t| t.stage == stage);
                        total += Duration::from_secs_f64(t.map_or(0.0, |t| t.seconds));
                    }
                    total
                })
            });
        }
    }
    passes.finish();
}

criterion_group!(benches, effects);
criterion_main!(benches);
