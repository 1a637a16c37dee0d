//! Transparency: every surface layer along a ray inside the clip interval, blended with its
//! side's alpha. The CPU twin of `shaders/shared/layers.wgsl`.
//!
//! The layers are the roots w_1 < w_2 < … of the ray polynomial on the clip interval [a, b],
//! found one after the other by the scene's root finder: after w_k the polynomial is restricted
//! to [w_k + [`LAYER_GAP`], b] and searched again, at most `layers` times. Each layer is shaded
//! like an opaque hit (normal turned to the eye, the side's material; shadows on the first
//! layer only) and has the side's alpha α_k. They are composited with the "over" operator in
//! linear light, back to front over the pixel's background:
//!
//! ```text
//! C = α_1 c_1 + (1 − α_1)(α_2 c_2 + (1 − α_2)(… + (1 − α_L) background)),
//! ```
//!
//! evaluated front to back — C = Σ_k T_k α_k c_k + T_{L+1} background with transmittance
//! T_1 = 1, T_{k+1} = T_k (1 − α_k), the same sum — so that the search stops once
//! T < [`MIN_TRANSMITTANCE`], where no further layer can change an 8-bit channel.

use crate::bernstein;
use crate::camera::Frustum;
use crate::hit::surface_color;
use crate::poly::Polynomial;
use crate::roots::{self, RootScratch, RootSettings};
use crate::scene::Scene;
use crate::shade::{self, ResolvedLight};

/// Gap in w between a layer and the start of the search for the next: two layers closer than
/// this along a ray merge. It is 100 times the f32 tolerance floor of the GPU, so that the
/// f32 search cannot find the same root again.
pub const LAYER_GAP: f64 = 1e-4;

/// Transmittance below which further layers change no 8-bit channel by more than half a level.
pub const MIN_TRANSMITTANCE: f64 = 1.0 / 512.0;

/// The layers of one ray: w of each, from its restricted coefficients `c` on [a, b] and its
/// first root `first` (the main search's, so that the first layer is the opaque hit).
pub fn layer_roots(
    c: &[f64],
    (a, b): (f64, f64),
    first: Option<f64>,
    max_layers: u32,
    settings: &RootSettings,
    scratch: &mut RootScratch,
) -> Vec<f64> {
    let mut out = Vec::new();
    let mut c = c.to_vec();
    let mut a = a;
    let mut w = first;
    while let Some(x) = w {
        out.push(x);
        if out.len() as u32 >= max_layers {
            break;
        }
        let next = x + LAYER_GAP;
        if next >= b {
            break;
        }
        bernstein::keep_right_in_place(&mut c, (next - a) / (b - a));
        a = next;
        w = roots::smallest_root(&c, a, b, settings, scratch).root;
    }
    out
}

/// The transparency pass's twin for one pixel: its composited sRGB colour. `shadowed` is the
/// shadow mask of the first layer, `background` the pixel's sRGB background.
#[allow(clippy::too_many_arguments)]
pub fn composite(
    scene: &Scene,
    frustum: &Frustum,
    lights: &[ResolvedLight],
    (u, v): (f64, f64),
    c: &[f64],
    interval: (f64, f64),
    first: Option<f64>,
    shadowed: u32,
    background: [f64; 3],
    scratch: &mut RootScratch,
) -> [u8; 4] {
    let mut color = [0.0; 3];
    let mut transmittance = 1.0;
    // The GPU stops searching once the transmittance is negligible; the twin finds all the
    // layers and stops shading at the same point, which gives the same colour.
    let found = layer_roots(
        c,
        interval,
        first,
        scene.effects.layers,
        &scene.render,
        scratch,
    );
    for (k, &x) in found.iter().enumerate() {
        let shadowed = if k == 0 { shadowed } else { 0 };
        let (hit, linear) = surface_color(scene, frustum, lights, u, v, x, shadowed);
        let alpha = if hit.back {
            scene.back.alpha
        } else {
            scene.front.alpha
        };
        for k in 0..3 {
            color[k] += transmittance * alpha * linear[k];
        }
        transmittance *= 1.0 - alpha;
        if transmittance < MIN_TRANSMITTANCE {
            break;
        }
    }
    let bg = shade::srgb_to_linear(background);
    for k in 0..3 {
        color[k] += transmittance * bg[k];
    }
    shade::to_rgba8(shade::linear_to_srgb(color))
}

/// Number of points where the line of (u, v) meets the surface inside the clip interval,
/// counted independently of the root finder: sign changes of f sampled at `samples` points
/// (a lower bound for simple roots that are further apart than the sampling step).
pub fn sign_changes_along_ray(
    f: &Polynomial,
    frustum: &Frustum,
    (u, v): (f64, f64),
    (a, b): (f64, f64),
    samples: usize,
) -> usize {
    let value = |w: f64| f.eval(frustum.map(u, v, w).to_array());
    let mut count = 0;
    let mut previous = value(a);
    for i in 1..=samples {
        let w = a + (b - a) * i as f64 / samples as f64;
        let next = value(w);
        if (previous < 0.0 && next > 0.0) || (previous > 0.0 && next < 0.0) {
            count += 1;
        }
        if next != 0.0 {
            previous = next;
        }
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layers_of_a_polynomial_with_four_roots() {
        // (t - 0.1)(t - 0.35)(t - 0.6)(t - 0.9) on [0, 1].
        let p = |t: f64| (t - 0.1) * (t - 0.35) * (t - 0.6) * (t - 0.9);
        let power = {
            let r = [0.1, 0.35, 0.6, 0.9];
            let mut a = vec![1.0];
            for root in r {
                let mut next = vec![0.0; a.len() + 1];
                for (i, x) in a.iter().enumerate() {
                    next[i] -= root * x;
                    next[i + 1] += x;
                }
                a = next;
            }
            a
        };
        let c = bernstein::from_power(&power);
        assert!((bernstein::eval(&c, 0.42) - p(0.42)).abs() < 1e-14);
        let settings = RootSettings::default();
        let mut scratch = RootScratch::default();
        let first = roots::smallest_root(&c, 0.0, 1.0, &settings, &mut scratch).root;
        let all = layer_roots(&c, (0.0, 1.0), first, 8, &settings, &mut scratch);
        assert_eq!(all.len(), 4, "{all:?}");
        for (x, r) in all.iter().zip([0.1, 0.35, 0.6, 0.9]) {
            assert!((x - r).abs() < 1e-8, "{x} vs {r}");
        }
        let capped = layer_roots(&c, (0.0, 1.0), first, 2, &settings, &mut scratch);
        assert_eq!(capped.len(), 2);
    }
}
