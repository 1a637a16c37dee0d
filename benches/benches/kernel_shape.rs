//! Kernel shapes on the roots pass, the frame's dominant cost: the workgroup shape of the
//! roots kernels (`RendererOptions::roots_workgroup`), one fused kernel for the coefficients,
//! clip and roots passes (`fused_roots`), kernels compiled for the scene's degree against
//! one kernel sized for the maximum (`specialize_degree`), and the frame's constants in
//! uniform buffers instead of storage buffers (`constant_space`; the default 8×8 variant
//! reads them from storage where the device allows).
//!
//! `cargo bench -p surfcast-benches --bench kernel_shape`. Before measuring, it prints per
//! variant the median time of the ray coefficients, clip and roots passes together over 5
//! frames of the Barth sextic and the Sarti dodecic
//! at 512×512 (after a warm-up frame; GPU timestamps where the adapter has them). Criterion
//! then times whole frames: `kernel_shape/<scene>/<variant>`.

use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use surfcast_core::gallery;
use surfcast_core::scene::Scene;
use surfcast_gpu::{Context, Renderer, RendererOptions};

const SCENES: [&str; 2] = ["barth_sextic", "sarti_dodecic"];

fn variants() -> Vec<(String, RendererOptions)> {
    let mut v: Vec<(String, RendererOptions)> =
        [[8, 8], [16, 4], [4, 16], [32, 2], [64, 1], [16, 16], [4, 4]]
            .into_iter()
            .map(|g| {
                (
                    format!("separate_passes_group_{}x{}", g[0], g[1]),
                    RendererOptions {
                        roots_workgroup: g,
                        fused_roots: false,
                        ..RendererOptions::gpu_only()
                    },
                )
            })
            .collect();
    v.push((
        "fused_coefficients_clip_roots_(default)".into(),
        RendererOptions {
            fused_roots: true,
            ..RendererOptions::gpu_only()
        },
    ));
    v.push((
        "uniform_constants".into(),
        RendererOptions {
            constant_space: Some(surfcast_gpu::ConstantSpace::Uniform),
            ..RendererOptions::gpu_only()
        },
    ));
    v.push((
        "hand_written_arrays_sized_for_degree".into(),
        RendererOptions {
            generated_kernels: false,
            fused_roots: false,
            ..RendererOptions::gpu_only()
        },
    ));
    v.push((
        "max_degree_arrays".into(),
        RendererOptions {
            specialize_degree: false,
            ..RendererOptions::gpu_only()
        },
    ));
    v
}

fn scene(name: &str) -> Scene {
    gallery::scene(name)
        .and_then(|s| s.with_size(512, 512))
        .expect("gallery scene")
}

fn kernel_shape(c: &mut Criterion) {
    let context = match Context::new() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("kernel_shape: no GPU ({e}); nothing to measure");
            return;
        }
    };
    eprintln!("kernel_shape on {}", context.adapter_description());
    let renderers: Vec<(String, Renderer)> = variants()
        .into_iter()
        .map(|(name, o)| (name, Renderer::new(&context, o).expect("shaders")))
        .collect();
    for name in SCENES {
        let s = scene(name);
        for (variant, r) in &renderers {
            r.render(&s).expect("warm-up");
            // The passes a fused kernel replaces, summed, so the variants compare.
            let replaced = [
                "ray_coefficients",
                "clip",
                "roots",
                "coefficients_clip_roots",
            ];
            let mut roots: Vec<f64> = (0..5)
                .map(|_| {
                    let f = r.render(&s).expect("frame");
                    f.timings
                        .iter()
                        .filter(|t| replaced.contains(&t.stage))
                        .map(|t| t.seconds * 1e3)
                        .sum()
                })
                .collect();
            roots.sort_by(f64::total_cmp);
            eprintln!(
                "  {name:14} {variant:30} coefficients + clip + roots {:8.1} ms",
                roots[2]
            );
        }
    }
    let mut group = c.benchmark_group("kernel_shape");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for name in SCENES {
        let s = scene(name);
        for (variant, r) in &renderers {
            group.bench_with_input(BenchmarkId::new(name, variant), &s, |b, s| {
                b.iter(|| r.render(s).expect("frame"))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, kernel_shape);
criterion_main!(benches);
