//! Criterion group `accuracy`: frame time of each accuracy dial on two surfaces (torus, Barth
//! sextic) at 128×128, for regressions. The sweep with errors is `surfcast accuracy`.
//!
//! `cargo bench -p surfcast-benches --bench accuracy`. IDs:
//! `accuracy/<scene>/<precision>/<finder>/<dial>`.

use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use surfcast_core::roots::{RootFinder, RootSettings};
use surfcast_core::scene::Scene;
use surfcast_core::{gallery, render_cpu};
use surfcast_gpu::{Context, Renderer, RendererOptions};

fn scene(name: &str, settings: RootSettings) -> Scene {
    let mut d = gallery::description(name).expect("gallery scene");
    d.image.width = Some(128);
    d.image.height = Some(128);
    // Named, so that the GPU runs the dial's finder (not its default search).
    Scene::new(d, name)
        .expect("valid")
        .with_root_settings(settings)
}

fn dials() -> Vec<(String, RootSettings)> {
    let mut out = Vec::new();
    for finder in RootFinder::EXACT {
        for tolerance in [1e-3, 1e-6] {
            out.push((
                format!("{}/tol_{tolerance:.0e}", finder.name()),
                RootSettings {
                    finder,
                    tolerance,
                    ..RootSettings::default()
                },
            ));
        }
    }
    for steps in [64, 256] {
        out.push((
            format!("sign_marching/{steps}_steps"),
            RootSettings {
                finder: RootFinder::SignMarching,
                marching_steps: steps,
                ..RootSettings::default()
            },
        ));
    }
    out.push((
        "knot_insertion/cap_16".into(),
        RootSettings {
            max_iterations: 16,
            tolerance: 1e-6,
            ..RootSettings::default()
        },
    ));
    out
}

fn accuracy(c: &mut Criterion) {
    let mut group = c.benchmark_group("accuracy");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    let renderers = match Context::new() {
        Ok(ctx) => {
            let f32_only = RendererOptions {
                polish: false,
                ..RendererOptions::gpu_only()
            };
            let mut list = vec![("gpu_f32", Renderer::new(&ctx, f32_only).expect("shaders"))];
            if ctx.has_f64() {
                let polished = Renderer::new(&ctx, RendererOptions::gpu_only()).expect("shaders");
                list.push(("gpu_f64_polish", polished));
            }
            list
        }
        Err(e) => {
            eprintln!("accuracy: no GPU ({e}); CPU only");
            Vec::new()
        }
    };
    for name in ["torus", "barth_sextic"] {
        for (dial, settings) in dials() {
            let s = scene(name, settings);
            for (precision, renderer) in &renderers {
                renderer.render(&s).expect("warm-up");
                group.bench_function(BenchmarkId::new(name, format!("{precision}/{dial}")), |b| {
                    b.iter(|| renderer.render(&s).expect("gpu frame"))
                });
            }
            group.bench_function(BenchmarkId::new(name, format!("cpu_f64/{dial}")), |b| {
                b.iter(|| render_cpu(&s).expect("cpu frame"))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, accuracy);
criterion_main!(benches);
