//! Silhouette antialiasing against a 16×16-supersampled render of the edge pixels.

use surfcast_core::effects;
use surfcast_core::ray;
use surfcast_core::render::shade_hit;
use surfcast_core::roots::{RootScratch, smallest_root};
use surfcast_core::shade;
use surfcast_core::{Frame, FrustumForm, Scene, gallery, render_cpu};

pub fn scene_with_antialias(name: &str, size: u32, on: bool) -> Scene {
    let mut d = gallery::description(name).expect("gallery scene");
    d.image.width = Some(size);
    d.image.height = Some(size);
    d.effects.antialias = Some(on);
    Scene::new(d, name).expect("valid")
}

/// The 16×16 box-filtered sRGB colour of pixel i: sub-sample (s, t) at pixel offset
/// ((s + 1/2)/16 − 1/2, (t + 1/2)/16 − 1/2), each ray cast from scratch (direct ray
/// coefficients, clip, root, shading) in f64.
pub fn supersampled(scene: &Scene, i: usize) -> [f64; 3] {
    let fr = scene.frustum().expect("view");
    let form = FrustumForm::by_interpolation(&scene.polynomial, &fr);
    let lights: Vec<_> = scene.lights.iter().map(|l| l.resolve(&fr)).collect();
    let background = shade::to_rgba8(scene.background);
    let (col, row) = (
        (i % fr.width as usize) as f64,
        (i / fr.width as usize) as f64,
    );
    let mut sum = [0.0; 3];
    let mut scratch = RootScratch::default();
    for s in 0..16 {
        for t in 0..16 {
            let c = col + (f64::from(s) + 0.5) / 16.0 - 0.5;
            let r = row + (f64::from(t) + 0.5) / 16.0 - 0.5;
            let u = c / f64::from(fr.width - 1);
            let v = 1.0 - r / f64::from(fr.height - 1);
            let mut rgba = background;
            if let Some((w0, w1)) = fr.clip_interval(u, v) {
                let mut coeffs = ray::ray_coefficients_direct(&form, u, v);
                ray::restrict_to_clip(&mut coeffs, w0, w1);
                if let Some(w) = smallest_root(&coeffs, w0, w1, &scene.render, &mut scratch).root {
                    rgba = shade_hit(scene, &fr, &lights, u, v, w, 0).rgba;
                }
            }
            for k in 0..3 {
                sum[k] += f64::from(rgba[k]);
            }
        }
    }
    sum.map(|x| x / 256.0)
}

/// Mean absolute error (levels, over the three channels) of `frame` on `pixels`.
pub fn edge_error(frame: &Frame, reference: &[(usize, [f64; 3])]) -> f64 {
    let total: f64 = reference
        .iter()
        .map(|(i, c)| {
            (0..3)
                .map(|k| (f64::from(frame.rgba[4 * i + k]) - c[k]).abs())
                .sum::<f64>()
                / 3.0
        })
        .sum();
    total / reference.len() as f64
}

/// The edge pixels of a plain render and their supersampled colours.
pub fn edge_reference(scene_plain: &Scene, plain: &Frame) -> Vec<(usize, [f64; 3])> {
    effects::detect_edges(plain, scene_plain.effects.crease_cos)
        .into_iter()
        .map(|(i, _)| (i, supersampled(scene_plain, i)))
        .collect()
}

/// On the sphere, torus and Barth sextic at 64×64, antialiasing at least halves the mean
/// absolute error over the edge pixels against the supersampled reference, and works on
/// exactly the detected edge pixels.
#[test]
fn antialiasing_halves_the_edge_error() {
    for name in ["sphere", "torus", "barth_sextic"] {
        let plain_scene = scene_with_antialias(name, 128, false);
        let plain = render_cpu(&plain_scene).expect("render");
        let reference = edge_reference(&plain_scene, &plain);
        let aa = render_cpu(&scene_with_antialias(name, 128, true)).expect("render");
        let (before, after) = (edge_error(&plain, &reference), edge_error(&aa, &reference));
        println!(
            "{name}: {} edge pixels; mean |error| {before:.2} levels plain, {after:.2} antialiased ({:.0}% less)",
            reference.len(),
            100.0 * (1.0 - after / before)
        );
        assert_eq!(
            aa.edge_pixels as usize,
            reference.len(),
            "{name}: work on edge pixels only"
        );
        assert!(after <= 0.5 * before, "{name}: {after:.2} vs {before:.2}");
        // Pixels that are not edge pixels are untouched.
        let edges: std::collections::HashSet<usize> = reference.iter().map(|r| r.0).collect();
        for i in 0..plain.pixel_count() {
            if !edges.contains(&i) {
                assert_eq!(
                    plain.rgba[4 * i..4 * i + 4],
                    aa.rgba[4 * i..4 * i + 4],
                    "{name}: pixel {i}"
                );
            }
        }
    }
}
