//! The accuracy dials do what they should, measured against the high-accuracy reference.

use surfcast_core::accuracy::{self, ErrorStats};
use surfcast_core::roots::{RootFinder, RootSettings};
use surfcast_core::scene::{Scene, SceneDescription};
use surfcast_core::{Frame, gallery, render_cpu};
use surfcast_gpu::{Renderer, RendererOptions, testing};

fn scene(text: &str) -> Scene {
    let d = SceneDescription::from_toml(text, "test").expect("toml parses");
    Scene::new(d, "test").expect("valid scene")
}

fn small(name: &str, size: u32) -> Scene {
    let mut d = gallery::description(name).expect("gallery");
    d.image.width = Some(size);
    d.image.height = Some(size);
    Scene::new(d, name).expect("valid")
}

/// `scene` with these dials, the finder named (so that the GPU runs it).
fn with(scene: &Scene, settings: RootSettings) -> Scene {
    scene.with_root_settings(settings)
}

fn errors(scene: &Scene, frame: &Frame) -> ErrorStats {
    let reference = render_cpu(&accuracy::reference_scene(scene)).expect("reference");
    accuracy::compare(frame, &reference, &scene.frustum().expect("view"))
}

fn settings(finder: RootFinder, tolerance: f64) -> RootSettings {
    RootSettings {
        finder,
        tolerance,
        ..RootSettings::default()
    }
}

/// On smooth scenes a tighter tolerance never raises the measured depth error beyond noise:
/// the f32 storage of depth (6e-8 of the range) on the CPU, and the f32 root floor (1e-6 in
/// w) on the GPU.
#[test]
fn tighter_tolerance_never_raises_the_error() {
    let ctx = testing::context_or_skip("tighter_tolerance_never_raises_the_error");
    let plain = RendererOptions {
        polish: false,
        ..RendererOptions::gpu_only()
    };
    let renderer = ctx
        .as_ref()
        .map(|c| Renderer::new(c, plain).expect("shaders compile"));
    for name in ["sphere", "torus", "cayley_cubic"] {
        let s = small(name, 48);
        for finder in RootFinder::EXACT {
            let mut previous = f64::INFINITY;
            for tol in [1e-3, 1e-5, 1e-7, 1e-9] {
                let e = errors(
                    &s,
                    &render_cpu(&with(&s, settings(finder, tol))).expect("cpu"),
                );
                assert!(
                    e.depth_p99 <= previous + 2e-7,
                    "{name} cpu {finder:?} tol {tol:e}: {} after {previous}",
                    e.depth_p99
                );
                assert_eq!(e.mask_percent, 0.0, "{name} cpu {finder:?} tol {tol:e}");
                previous = e.depth_p99;
            }
            let Some(r) = &renderer else { continue };
            let mut previous = f64::INFINITY;
            for tol in [1e-3, 1e-4, 1e-5, 1e-6] {
                let e = errors(
                    &s,
                    &r.render(&with(&s, settings(finder, tol))).expect("gpu"),
                );
                assert!(
                    e.depth_p99 <= previous + 2e-6,
                    "{name} gpu {finder:?} tol {tol:e}: {} after {previous}",
                    e.depth_p99
                );
                previous = e.depth_p99;
            }
        }
    }
}

/// A thin shell, two spheres 5e-5 apart, seen from outside: its ray polynomials have two roots
/// 1e-5 apart in w. In f32 the GPU loses the sign changes on many rays (it sees a double root
/// or none); in f64 the CPU misses none. The f64 polish cannot change a hit or miss, but it
/// brings the depth of the GPU's hits to the f32 storage floor.
#[test]
fn f64_beats_f32_on_a_thin_shell() {
    let s = scene(
        "[surface]\nequation = \"(x^2+y^2+z^2-1)*(x^2+y^2+z^2-1.0001)\"\n[camera]\neye = [0, 0, 3]\n[clip]\nradius = 1.2\n[image]\nwidth = 48\nheight = 48\n",
    );
    let f64_cpu = errors(
        &s,
        &render_cpu(&with(&s, settings(RootFinder::KnotInsertion, 1e-7))).expect("cpu"),
    );
    assert_eq!(f64_cpu.mask_percent, 0.0, "{f64_cpu:?}");
    assert!(f64_cpu.depth_p99 < 1e-6, "{f64_cpu:?}");
    let Some(ctx) = testing::context_or_skip("f64_beats_f32_on_a_thin_shell") else {
        return;
    };
    let plain = Renderer::new(
        &ctx,
        RendererOptions {
            polish: false,
            ..RendererOptions::gpu_only()
        },
    )
    .expect("shaders compile");
    let f32_gpu = errors(
        &s,
        &plain
            .render(&with(&s, settings(RootFinder::KnotInsertion, 1e-6)))
            .expect("gpu"),
    );
    println!("thin shell: cpu f64 {f64_cpu:?}\n            gpu f32 {f32_gpu:?}");
    assert!(f32_gpu.mask_percent > 5.0, "{f32_gpu:?}");
    if ctx.has_f64() {
        let polished = Renderer::new(&ctx, RendererOptions::gpu_only()).expect("shaders compile");
        let coarse = with(&s, settings(RootFinder::KnotInsertion, 1e-3));
        let before = errors(&s, &plain.render(&coarse).expect("gpu"));
        let after = errors(&s, &polished.render(&coarse).expect("gpu"));
        println!(
            "thin shell, tol 1e-3: f32 {before:?}\n                      f64 polish {after:?}"
        );
        assert!(
            after.depth_p50 * 100.0 < before.depth_p50,
            "{before:?} vs {after:?}"
        );
    }
}

/// A torus with a tube of radius 0.01: rays cross the tube over less than one step of 64-step
/// sign marching, so marching misses much of it; knot insertion finds every such ray.
#[test]
fn marching_misses_thin_features_that_knot_insertion_finds() {
    let s = scene(
        "[surface]\nequation = \"(x^2+y^2+z^2+1-0.0001)^2-4*(x^2+y^2)\"\n[camera]\neye = [0, -3, 1.5]\nup = [0, 0, 1]\n[clip]\nradius = 1.2\n[image]\nwidth = 96\nheight = 96\n",
    );
    let reference = render_cpu(&accuracy::reference_scene(&s)).expect("reference");
    let hits = reference.flags.iter().filter(|f| f.hit()).count();
    let missed = |frame: &Frame| {
        (0..frame.pixel_count())
            .filter(|&i| reference.flags[i].hit() && !frame.flags[i].hit())
            .count()
    };
    let marching = RootSettings {
        finder: RootFinder::SignMarching,
        marching_steps: 64,
        ..RootSettings::default()
    };
    let by_marching = missed(&render_cpu(&with(&s, marching)).expect("cpu"));
    let by_knots =
        missed(&render_cpu(&with(&s, settings(RootFinder::KnotInsertion, 1e-7))).expect("cpu"));
    println!(
        "thin torus: {hits} hit pixels; marching (64 steps) misses {by_marching}, knot insertion {by_knots}"
    );
    assert!(hits > 100, "{hits}");
    assert!(
        by_marching * 5 > hits,
        "marching missed only {by_marching} of {hits}"
    );
    assert_eq!(by_knots, 0);
    let Some(ctx) =
        testing::context_or_skip("marching_misses_thin_features_that_knot_insertion_finds")
    else {
        return;
    };
    let r = Renderer::new(&ctx, RendererOptions::gpu_only()).expect("shaders compile");
    let gpu_marching = missed(&r.render(&with(&s, marching)).expect("gpu"));
    let gpu_knots = missed(
        &r.render(&with(&s, settings(RootFinder::KnotInsertion, 1e-6)))
            .expect("gpu"),
    );
    println!("  on the GPU: marching misses {gpu_marching}, knot insertion {gpu_knots}");
    assert!(gpu_marching * 5 > hits && gpu_knots * 100 <= hits);
}

/// The viewer's overlays: an iteration image and an error image of the right size, black
/// where nothing was searched or hit, magenta where the masks differ.
#[test]
fn iteration_and_error_images() {
    let s = small("torus", 32);
    let fr = s.frustum().expect("view");
    let reference = render_cpu(&accuracy::reference_scene(&s)).expect("reference");
    let coarse = render_cpu(&with(
        &s,
        RootSettings {
            finder: RootFinder::SignMarching,
            marching_steps: 4,
            ..RootSettings::default()
        },
    ))
    .expect("cpu");
    let iterations = accuracy::iteration_image(&reference);
    assert_eq!(iterations.len(), 4 * reference.pixel_count());
    let error = accuracy::error_image(&coarse, &reference, &fr);
    assert_eq!(error.len(), 4 * reference.pixel_count());
    for i in 0..reference.pixel_count() {
        let px = &error[4 * i..4 * i + 4];
        match (coarse.flags[i].hit(), reference.flags[i].hit()) {
            (false, false) => assert_eq!(px, [0, 0, 0, 255]),
            (a, b) if a != b => assert_eq!(px, [255, 0, 255, 255]),
            _ => assert_ne!(px, [255, 0, 255, 255]),
        }
        if reference.iterations[i] == 0 {
            assert_eq!(&iterations[4 * i..4 * i + 4], [0, 0, 0, 255]);
        }
    }
}
