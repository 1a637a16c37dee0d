//! The zero set of c f does not depend on the constant c, so neither may the picture: on the
//! reference renderer, the CPU fast path and the GPU kernels, across the whole exponent
//! range of f64 (each scene's polynomial is normalised by a power of two before anything is
//! computed).

use surfcast_core::scene::{Scene, SceneDescription};
use surfcast_core::{Frame, packet, render_cpu};
use surfcast_gpu::{Renderer, RendererOptions, testing};

const EQUATIONS: &[&str] = &[
    "x^2+y^2+z^2-1",
    "x^2+y^2-1",
    "(x^2+y^2+z^2+0.75)^2-4*(x^2+y^2)",
];

/// c from 1e-307 to 1e307, and powers of two at the ends of the range. 1e-310 is subnormal,
/// with 44 significant bits left, enough for these zero sets; at 1e-320 (10 bits) the
/// coefficients c f_ijk themselves are rounded to another surface, which is not a
/// rendering question.
fn factors() -> Vec<String> {
    let mut out: Vec<String> = (-307..=307).step_by(23).map(|k| format!("1e{k}")).collect();
    out.extend(
        [
            "1e-310", "1e-45", "1e-38", "1e38", "1e300", "1e307", "2^-1000", "2^1000",
        ]
        .map(String::from),
    );
    out
}

fn scene(equation: &str, factor: &str) -> Scene {
    let text = format!("{factor}*({equation})");
    let mut d = SceneDescription::from_equation(&text);
    d.image.width = Some(48);
    d.image.height = Some(48);
    d.clip.radius = Some(2.0);
    Scene::new(d, "test").unwrap_or_else(|e| panic!("{text}: {e}"))
}

fn mask(frame: &Frame) -> Vec<bool> {
    frame.flags.iter().map(|f| f.hit()).collect()
}

/// Pixels hit in one frame and not in the other.
fn mask_difference(a: &Frame, b: &Frame) -> usize {
    mask(a)
        .iter()
        .zip(mask(b))
        .filter(|(x, y)| **x != *y)
        .count()
}

#[test]
fn a_constant_factor_does_not_change_the_picture_on_the_cpu() {
    for equation in EQUATIONS {
        let plain = scene(equation, "1");
        let reference = render_cpu(&plain).expect("render");
        let fast = packet::render_fast(&plain).expect("render");
        assert!(reference.hit_fraction() > 0.05, "{equation}");
        for factor in factors() {
            let s = scene(equation, &factor);
            let r = render_cpu(&s).expect("render");
            let f = packet::render_fast(&s).expect("render");
            assert_eq!(
                mask_difference(&r, &reference),
                0,
                "{factor}*({equation}) reference"
            );
            assert_eq!(
                mask_difference(&f, &fast),
                0,
                "{factor}*({equation}) fast path"
            );
            for (a, b) in r.depth.iter().zip(&reference.depth) {
                assert!(
                    a == b || (a - b).abs() <= 1e-6 || (a.is_nan() && b.is_nan()),
                    "{factor}: {a} {b}"
                );
            }
        }
    }
}

#[test]
fn a_constant_factor_does_not_change_the_picture_on_the_gpu() {
    let Some(ctx) =
        testing::context_or_skip("a_constant_factor_does_not_change_the_picture_on_the_gpu")
    else {
        return;
    };
    let renderer = Renderer::new(&ctx, RendererOptions::gpu_only()).expect("shaders compile");
    for equation in EQUATIONS {
        let plain = renderer.render(&scene(equation, "1")).expect("render");
        assert!(plain.hit_fraction() > 0.05, "{equation}");
        for factor in factors() {
            let g = renderer.render(&scene(equation, &factor)).expect("render");
            assert_eq!(
                mask_difference(&g, &plain),
                0,
                "{factor}*({equation}) on the GPU"
            );
        }
    }
}
