//! No ray on which f changes sign inside the clip region may be a miss. A dense f64 scan of f
//! itself along every ray of every gallery scene (no view frustum form involved) finds the
//! rays with a sign change; each exact finder must report a hit on all of them: the f64
//! reference renderer, the CPU fast path (f32 and f64 packets), and the GPU kernels.

use surfcast_core::packet::{FastOptions, Precision};
use surfcast_core::{Frame, RootFinder, Scene, gallery, render_cpu, render_fast_with};
use surfcast_gpu::{Renderer, RendererOptions, testing};

const SIZE: u32 = 32;
/// Samples per ray: sign changes closer together than (w1 − w0) / SAMPLES can hide from the
/// scan; the scan then asks less of the finders, never more.
const SAMPLES: usize = 600;

/// Pixels whose ray has a sign change of f on its clip interval, and whether the change is
/// robust in f32 (both samples above 1e-5 of the largest |f| on the ray: the coefficients'
/// f32 rounding, about 2 ε32 of that, cannot flip it).
fn sign_changes(scene: &Scene) -> Vec<(usize, bool)> {
    let fr = scene.frustum().expect("view");
    let mut out = Vec::new();
    for r in 0..fr.height {
        for p in 0..fr.width {
            let (u, v) = (fr.u_of_column(p), fr.v_of_row(r));
            let Some((w0, w1)) = fr.clip_interval(u, v) else {
                continue;
            };
            let f: Vec<f64> = (0..=SAMPLES)
                .map(|k| {
                    let w = w0 + (w1 - w0) * k as f64 / SAMPLES as f64;
                    scene.polynomial.eval(fr.map(u, v, w).to_array())
                })
                .collect();
            let scale = f.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let change = f
                .windows(2)
                .find(|s| (s[0] > 0.0 && s[1] < 0.0) || (s[0] < 0.0 && s[1] > 0.0));
            if let Some(s) = change {
                let robust = s[0].abs().min(s[1].abs()) > 1e-5 * scale;
                out.push(((r * fr.width + p) as usize, robust));
            }
        }
    }
    out
}

fn small(name: &str, finder: RootFinder) -> Scene {
    gallery::scene(name)
        .expect("gallery")
        .with_size(SIZE, SIZE)
        .expect("size")
        .with_finder(finder)
}

/// Rays with a sign change that `frame` misses: (all, robust ones).
fn misses(frame: &Frame, changes: &[(usize, bool)]) -> (usize, usize) {
    let missed: Vec<bool> = changes
        .iter()
        .filter(|(i, _)| !frame.flags[*i].hit())
        .map(|(_, robust)| *robust)
        .collect();
    (missed.len(), missed.iter().filter(|r| **r).count())
}

#[test]
fn no_ray_with_a_sign_change_is_a_miss() {
    let ctx = testing::context_or_skip("no_ray_with_a_sign_change_is_a_miss");
    let gpu = ctx
        .as_ref()
        .map(|c| Renderer::new(c, RendererOptions::gpu_only()).expect("shaders compile"));
    let mut total = 0;
    let mut gpu_fragile_misses = 0;
    for name in gallery::names() {
        let changes = sign_changes(&small(name, RootFinder::KnotInsertion));
        total += changes.len();
        for finder in RootFinder::EXACT {
            let scene = small(name, finder);
            let (all, _) = misses(&render_cpu(&scene).expect("cpu"), &changes);
            assert_eq!(
                all,
                0,
                "{name}, reference {finder:?}: {all} of {} missed",
                changes.len()
            );
            for precision in [Precision::F32, Precision::F64] {
                let options = FastOptions {
                    precision,
                    level: None,
                    ..FastOptions::default()
                };
                let fast = render_fast_with(&scene, &options).expect("fast").frame;
                let (all, _) = misses(&fast, &changes);
                assert_eq!(all, 0, "{name}, fast path {precision:?}: {all} missed");
            }
            if let Some(r) = &gpu {
                let (all, robust) = misses(&r.render(&scene).expect("gpu"), &changes);
                // f32 kernels: a change below the f32 noise of the coefficients may go unseen
                // (counted); a robust one never.
                assert_eq!(
                    robust, 0,
                    "{name}, gpu {finder:?}: {robust} robust changes missed"
                );
                gpu_fragile_misses += all;
            }
        }
    }
    println!(
        "{total} rays with a sign change; gpu (f32) missed {gpu_fragile_misses} below f32 noise over all finders"
    );
    assert!(
        total > 3000,
        "the scan found too few sign changes to mean much: {total}"
    );
}
