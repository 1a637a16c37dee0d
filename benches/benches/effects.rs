//! What each post-processing effect costs on the GPU at 512×512: frames with and without it,
//! and its own passes' time, on gallery scenes. Also prints the edge-pixel counts.
//!
//! `cargo bench -p surfcast-benches --bench effects`. IDs: `effects/<scene>/plain`,
//! `.../singularities`, `.../antialias` (whole frames) and `effect_pass/<scene>/<pass>` (GPU
//! time of the `singularities`, `edges` and `antialias` passes, from timestamp queries where
//! the adapter has them).
//!
//! `barth_effects/<effect>`: the Barth sextic at 512×512 with no effect, each effect alone
//! (shadows from both default lights, transparency, singularities, fog, antialiasing, a clip
//! box) and all together; `barth_effect_pass/<pass>` the GPU time of each effect's passes in
//! the all-effects frame. Before measuring it prints each configuration's pass list, so a
//! disabled effect is seen to add no pass.
//!
//! `barth_reuse/<change>`: frames through a `FrameCache` alternating between two scenes that
//! differ in a colour, the crease threshold or the camera (antialiasing on).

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
    let renderer = Renderer::new(&context, RendererOptions::gpu_only()).expect("shaders");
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

/// The Barth sextic at 512×512 with the effects `edit` enables.
fn barth(edit: impl FnOnce(&mut surfcast_core::scene::SceneDescription)) -> Scene {
    let mut d = gallery::description("barth_sextic").expect("gallery scene");
    d.image.width = Some(512);
    d.image.height = Some(512);
    edit(&mut d);
    Scene::new(d, "barth_sextic").expect("valid")
}

fn barth_effects(c: &mut Criterion) {
    let Ok(context) = Context::new() else {
        eprintln!("barth_effects: no GPU; nothing to measure");
        return;
    };
    let renderer = Renderer::new(&context, RendererOptions::gpu_only()).expect("shaders");
    let shadows = |d: &mut surfcast_core::scene::SceneDescription| {
        d.lights = surfcast_core::shade::Light::defaults();
        for l in &mut d.lights {
            l.shadows = true;
        }
    };
    let all = |d: &mut surfcast_core::scene::SceneDescription| {
        shadows(d);
        d.effects.transparency = Some(true);
        d.effects.singularities = Some(true);
        d.effects.fog = Some(true);
        d.effects.antialias = Some(true);
    };
    let configs: Vec<(&str, Scene)> = vec![
        ("none", barth(|_| {})),
        ("shadows", barth(shadows)),
        (
            "transparency",
            barth(|d| d.effects.transparency = Some(true)),
        ),
        (
            "singularities",
            barth(|d| d.effects.singularities = Some(true)),
        ),
        ("fog", barth(|d| d.effects.fog = Some(true))),
        ("antialias", barth(|d| d.effects.antialias = Some(true))),
        (
            "clip_box",
            barth(|d| {
                d.clip.kind = Some(surfcast_core::scene::ClipKind::Box);
                d.clip.radius = None;
                d.clip.center = None;
                d.clip.min = Some([-1.2; 3]);
                d.clip.max = Some([1.2; 3]);
            }),
        ),
        ("all", barth(all)),
    ];
    let mut frames = c.benchmark_group("barth_effects");
    frames
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(4));
    for (label, s) in &configs {
        let frame = renderer.render(s).expect("warm-up");
        let passes: Vec<&str> = frame.timings.iter().map(|t| t.stage).collect();
        eprintln!("barth_effects: {label}: {}", passes.join(" "));
        frames.bench_function(*label, |b| {
            b.iter(|| renderer.render(s).expect("gpu frame"))
        });
    }
    frames.finish();

    let mut passes = c.benchmark_group("barth_effect_pass");
    passes
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(3));
    let s = barth(all);
    for stage in [
        "roots",
        "shadows",
        "shade",
        "transparency",
        "singularities",
        "fog",
        "edges",
        "antialias",
    ] {
        passes.bench_function(stage, |b| {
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
    passes.finish();
}

/// Frames through a [`surfcast_gpu::FrameCache`] that alternate between two scenes differing
/// in one setting: only the passes after the change run.
fn barth_reuse(c: &mut Criterion) {
    let Ok(context) = Context::new() else {
        eprintln!("barth_reuse: no GPU; nothing to measure");
        return;
    };
    let renderer = Renderer::new(&context, RendererOptions::gpu_only()).expect("shaders");
    let mut group = c.benchmark_group("barth_reuse");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(4));
    let colour = |c: [f64; 3]| {
        barth(move |d| {
            d.effects.antialias = Some(true);
            d.materials.front.get_or_insert_default().color = Some(c);
        })
    };
    let crease = |x: f64| {
        barth(move |d| {
            d.effects.antialias = Some(true);
            d.effects.crease_cos = Some(x);
        })
    };
    let eye = |e: [f64; 3]| {
        barth(move |d| {
            d.effects.antialias = Some(true);
            d.camera.eye = Some(e);
        })
    };
    let pairs = [
        ("colour", colour([0.9, 0.2, 0.2]), colour([0.2, 0.9, 0.2])),
        ("crease_threshold", crease(0.5), crease(0.7)),
        ("camera", eye([3.4, 2.7, 5.8]), eye([3.5, 2.6, 5.8])),
    ];
    for (label, a, b) in &pairs {
        let mut cache = surfcast_gpu::FrameCache::new();
        renderer.render_reusing(a, &mut cache).expect("warm-up");
        let frame = renderer.render_reusing(b, &mut cache).expect("warm-up");
        let ran: Vec<&str> = frame.timings.iter().map(|t| t.stage).collect();
        eprintln!("barth_reuse: {label}: {}", ran.join(" "));
        let mut flip = false;
        group.bench_function(*label, |bench| {
            bench.iter(|| {
                flip = !flip;
                let s = if flip { a } else { b };
                renderer.render_reusing(s, &mut cache).expect("gpu frame")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, effects, barth_effects, barth_reuse);
criterion_main!(benches);
