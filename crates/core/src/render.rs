//! The CPU reference renderer: the whole chain in f64, parallel over image rows with rayon.
//!
//! Stages, each the CPU twin of a GPU kernel and each timed:
//! 1. `frustum_form`: G by Chebyshev interpolation (once per view);
//! 2. `ray_coefficients`: the column pass H_p = Σ_i g_ijk B_i(u_p), then c = Σ_j H_p\[j\] B_j(v_r)
//!    per pixel;
//! 3. `roots`: the clip-sphere interval [w0, w1], restriction of the ray polynomial to it, and
//!    the smallest root there;
//! 4. `shade`: hit point, ∇f, two-sided Blinn-Phong, AOVs;
//! 5. `singularities`, only when the scene enables it: the singular-point test of
//!    [`effects`] on every searched ray, flagged pixels highlighted.
//!
//! Rows are processed in bands so that the per-pixel coefficient buffer stays small whatever
//! the image size.

use std::time::Instant;

use rayon::prelude::*;

use crate::camera::{Frustum, ViewError};
use crate::effects;
use crate::frame::{Frame, IterationStats, PixelFlags, StageTiming};
use crate::ray;
use crate::roots::{self, RootScratch};
use crate::scene::Scene;
use crate::shade::{self, ResolvedLight};
use crate::vec3::Vec3;
use crate::vff::FrustumForm;
use crate::{layers, shadows};

pub use crate::hit::{ShadedHit, hit_geometry, shade_hit, surface_color};

/// Rows per band: bounds the coefficient buffer to BAND_ROWS · W · (d+1) f64.
const BAND_ROWS: usize = 64;

/// The result of one ray's root search.
#[derive(Clone, Copy, Debug, Default)]
struct RaySearch {
    /// Frustum coordinate w of the first hit.
    w: Option<f64>,
    iterations: u32,
    searched: bool,
    converged: bool,
    /// Set by the singularities stage.
    singular: bool,
    /// Set by the shadows stage: bit i when light i is blocked at the hit.
    shadowed: u32,
    /// Set by the transparency stage: the composited colour.
    layered: Option<[u8; 4]>,
}

/// Renders `scene` on the CPU in f64. Fails only if the scene's view is invalid (possible
/// when its public fields were changed after [`Scene::new`]).
pub fn render_cpu(scene: &Scene) -> Result<Frame, ViewError> {
    let frustum = scene.frustum()?;
    let t0 = Instant::now();
    let form = FrustumForm::by_interpolation(&scene.polynomial, &frustum);
    let vff_seconds = t0.elapsed().as_secs_f64();
    let mut frame = render_with_form(scene, &frustum, &form);
    finish_frame(scene, &frustum, &mut frame);
    frame.timings.insert(
        0,
        StageTiming {
            stage: "frustum_form",
            seconds: vff_seconds,
        },
    );
    Ok(frame)
}

/// The whole-frame effects after shading, in the GPU's order and only where the scene enables
/// them: fog, antialiasing, the view mode. Each appends its timing.
pub fn finish_frame(scene: &Scene, frustum: &Frustum, frame: &mut Frame) {
    if scene.effects.fog {
        let t = Instant::now();
        effects::apply_fog(frustum, &scene.effects, scene.background, frame);
        frame.timings.push(StageTiming {
            stage: "fog",
            seconds: t.elapsed().as_secs_f64(),
        });
    }
    if scene.effects.antialias {
        let t = Instant::now();
        frame.edge_pixels =
            effects::antialias(&scene.polynomial, frustum, frame, scene.effects.crease_cos) as u64;
        frame.timings.push(StageTiming {
            stage: "antialias",
            seconds: t.elapsed().as_secs_f64(),
        });
    }
    if scene.view_mode != crate::frame::ViewMode::Shaded {
        let t = Instant::now();
        crate::frame::apply_view_mode(
            frame,
            scene.view_mode,
            (frustum.z_near, frustum.z_far),
            scene.render.max_iterations,
        );
        frame.timings.push(StageTiming {
            stage: "view_mode",
            seconds: t.elapsed().as_secs_f64(),
        });
    }
}

/// Renders with a precomputed view frustum form (which must belong to `frustum`).
pub fn render_with_form(scene: &Scene, frustum: &Frustum, form: &FrustumForm) -> Frame {
    let (width, height) = (frustum.width as usize, frustum.height as usize);
    let n = form.degree() + 1;
    let background = shade::to_rgba8(scene.background);
    let mut frame = Frame::new(frustum.width, frustum.height, background);
    if scene.background_top.is_some() {
        for (r, row) in frame.rgba.chunks_mut(4 * width).enumerate() {
            let c = scene.background_rgba8(r as u32);
            for px in row.chunks_mut(4) {
                px.copy_from_slice(&c);
            }
        }
    }
    let lights: Vec<ResolvedLight> = scene.lights.iter().map(|l| l.resolve(frustum)).collect();
    let shadows = shadows::any_shadows(&lights);

    // ray_coefficients, roots, shade, singularities, shadows, transparency.
    let mut seconds = [0.0f64; 6];
    let singular_scale = scene.effects.singularities.then(|| form.max_abs());
    // Column pass: (d+1)^2 values per image column, once per frame.
    let t = Instant::now();
    let mut columns = vec![0.0; width * n * n];
    columns
        .par_chunks_mut(n * n)
        .enumerate()
        .for_each(|(p, out)| ray::column_coefficients(form, frustum.u_of_column(p as u32), out));
    seconds[0] += t.elapsed().as_secs_f64();

    let mut coeffs = vec![0.0; BAND_ROWS * width * n];
    let mut searches = vec![RaySearch::default(); BAND_ROWS * width];
    for band_start in (0..height).step_by(BAND_ROWS) {
        let rows = BAND_ROWS.min(height - band_start);
        let coeffs = &mut coeffs[..rows * width * n];
        let searches = &mut searches[..rows * width];

        let t = Instant::now();
        coeffs
            .par_chunks_mut(width * n)
            .enumerate()
            .for_each(|(dr, row)| {
                let v = frustum.v_of_row((band_start + dr) as u32);
                for (p, c) in row.chunks_mut(n).enumerate() {
                    ray::pixel_coefficients(&columns[p * n * n..(p + 1) * n * n], n - 1, v, c);
                }
            });
        seconds[0] += t.elapsed().as_secs_f64();

        let t = Instant::now();
        searches
            .par_chunks_mut(width)
            .zip(coeffs.par_chunks_mut(width * n))
            .enumerate()
            .for_each_init(RootScratch::default, |scratch, (dr, (out, row))| {
                let v = frustum.v_of_row((band_start + dr) as u32);
                for (p, (search, c)) in out.iter_mut().zip(row.chunks_mut(n)).enumerate() {
                    *search =
                        search_ray(scene, frustum, frustum.u_of_column(p as u32), v, c, scratch);
                }
            });
        seconds[1] += t.elapsed().as_secs_f64();

        if shadows {
            let t = Instant::now();
            searches.par_chunks_mut(width).enumerate().for_each_init(
                RootScratch::default,
                |scratch, (dr, out)| {
                    let v = frustum.v_of_row((band_start + dr) as u32);
                    for (p, search) in out.iter_mut().enumerate() {
                        let Some(w) = search.w else { continue };
                        let u = frustum.u_of_column(p as u32);
                        let (q, normal, _, _) = hit_geometry(&scene.polynomial, frustum, u, v, w);
                        search.shadowed = shadows::shadow_mask(
                            &scene.polynomial,
                            frustum,
                            &lights,
                            &scene.render,
                            q,
                            normal,
                            scratch,
                        );
                    }
                },
            );
            seconds[4] += t.elapsed().as_secs_f64();
        }

        if scene.effects.transparency {
            let t = Instant::now();
            searches
                .par_chunks_mut(width)
                .zip(coeffs.par_chunks(width * n))
                .enumerate()
                .for_each_init(RootScratch::default, |scratch, (dr, (out, row))| {
                    let r = (band_start + dr) as u32;
                    let v = frustum.v_of_row(r);
                    // As the GPU reads it: the row's colour in 8 bits.
                    let [red, green, blue, _] = scene.background_rgba8(r);
                    let row_background = [red, green, blue].map(|x| f64::from(x) / 255.0);
                    for (p, (search, c)) in out.iter_mut().zip(row.chunks(n)).enumerate() {
                        let u = frustum.u_of_column(p as u32);
                        let Some(interval) = frustum.clip_interval(u, v) else {
                            continue;
                        };
                        if search.w.is_none() {
                            continue;
                        }
                        search.layered = Some(layers::composite(
                            scene,
                            frustum,
                            &lights,
                            (u, v),
                            c,
                            interval,
                            search.w,
                            search.shadowed,
                            row_background,
                            scratch,
                        ));
                    }
                });
            seconds[5] += t.elapsed().as_secs_f64();
        }

        if let Some(scale) = singular_scale {
            let t = Instant::now();
            let epsilon = effects::frame_epsilon(&scene.effects, frustum);
            searches
                .par_chunks_mut(width)
                .zip(coeffs.par_chunks(width * n))
                .enumerate()
                .for_each(|(dr, (out, row))| {
                    let v = frustum.v_of_row((band_start + dr) as u32);
                    for (p, (search, c)) in out.iter_mut().zip(row.chunks(n)).enumerate() {
                        let u = frustum.u_of_column(p as u32);
                        let Some(interval) = frustum.clip_interval(u, v) else {
                            continue;
                        };
                        search.singular = effects::ray_is_singular(
                            &scene.polynomial,
                            frustum,
                            scale,
                            epsilon,
                            u,
                            v,
                            c,
                            interval,
                            search.w,
                        );
                    }
                });
            seconds[3] += t.elapsed().as_secs_f64();
        }

        let t = Instant::now();
        let start = band_start * width;
        let end = start + rows * width;
        let band_stats = shade_band(
            scene,
            frustum,
            &lights,
            band_start,
            searches,
            &mut frame,
            start..end,
        );
        frame.stats.merge(&band_stats);
        seconds[2] += t.elapsed().as_secs_f64();
    }
    // In the GPU's pass order; effects only when enabled.
    frame.timings = [
        ("ray_coefficients", seconds[0], true),
        ("roots", seconds[1], true),
        ("shadows", seconds[4], shadows),
        ("shade", seconds[2], true),
        ("transparency", seconds[5], scene.effects.transparency),
        ("singularities", seconds[3], scene.effects.singularities),
    ]
    .into_iter()
    .filter(|(_, _, enabled)| *enabled)
    .map(|(stage, seconds, _)| StageTiming { stage, seconds })
    .collect();
    frame
}

/// Clip interval, restriction and root search for one ray (the roots kernel's twin).
fn search_ray(
    scene: &Scene,
    frustum: &Frustum,
    u: f64,
    v: f64,
    coeffs: &mut [f64],
    scratch: &mut RootScratch,
) -> RaySearch {
    let Some((w0, w1)) = frustum.clip_interval(u, v) else {
        return RaySearch::default();
    };
    ray::restrict_to_clip(coeffs, w0, w1);
    let r = roots::smallest_root(coeffs, w0, w1, &scene.render, scratch);
    RaySearch {
        w: r.root,
        iterations: r.iterations,
        searched: true,
        converged: r.converged,
        ..RaySearch::default()
    }
}

/// The shading kernel's twin over one band of rows.
fn shade_band(
    scene: &Scene,
    frustum: &Frustum,
    lights: &[ResolvedLight],
    band_start: usize,
    searches: &[RaySearch],
    frame: &mut Frame,
    range: std::ops::Range<usize>,
) -> IterationStats {
    let width = frustum.width as usize;
    let singular_rgba = shade::to_rgba8(scene.effects.singular_color);
    let rgba = &mut frame.rgba[4 * range.start..4 * range.end];
    let depth = &mut frame.depth[range.clone()];
    let normal = &mut frame.normal[range.clone()];
    let iterations = &mut frame.iterations[range.clone()];
    let flags = &mut frame.flags[range];
    rgba.par_chunks_mut(4 * width)
        .zip(depth.par_chunks_mut(width))
        .zip(normal.par_chunks_mut(width))
        .zip(iterations.par_chunks_mut(width))
        .zip(flags.par_chunks_mut(width))
        .zip(searches.par_chunks(width))
        .enumerate()
        .map(
            |(dr, (((((rgba, depth), normal), iterations), flags), searches))| {
                let v = frustum.v_of_row((band_start + dr) as u32);
                let mut stats = IterationStats::default();
                for p in 0..width {
                    let s = searches[p];
                    iterations[p] = s.iterations;
                    if s.searched {
                        stats.add(s.iterations, s.w.is_some(), s.converged);
                    }
                    if s.singular {
                        flags[p].0 |= PixelFlags::SINGULAR;
                        rgba[4 * p..4 * p + 4].copy_from_slice(&singular_rgba);
                    }
                    let Some(w) = s.w else { continue };
                    let u = frustum.u_of_column(p as u32);
                    let hit = shade_hit(scene, frustum, lights, u, v, w, s.shadowed);
                    depth[p] = hit.depth as f32;
                    normal[p] = hit.normal.to_array().map(|x| x as f32);
                    flags[p].0 |= PixelFlags::HIT | if hit.back { PixelFlags::BACK } else { 0 };
                    if s.shadowed != 0 {
                        flags[p].0 |= PixelFlags::SHADOWED;
                    }
                    if !s.singular {
                        rgba[4 * p..4 * p + 4].copy_from_slice(&s.layered.unwrap_or(hit.rgba));
                    }
                }
                stats
            },
        )
        .reduce(IterationStats::default, |mut a, b| {
            a.merge(&b);
            a
        })
}

/// Largest move of a root by [`polish_root`], in w: 3% of the depth range, far more than
/// the f32 root finder's error (at most about 1e-2 on the gallery, on flat crossings).
pub const POLISH_RADIUS: f64 = 3e-2;
/// Most Newton steps of [`polish_root`].
pub const POLISH_STEPS: u32 = 8;
/// A Newton step this small (in w) ends [`polish_root`]. The iterate it returns is the one
/// after that step, within about C·step² of a simple root (C = φ''/2φ'), so at 1e-9 the
/// result is far below the f32 the GPU stores w in (and below any tolerance the scene can
/// ask for), while from the f32 root (off by about 1e-6) it usually takes two evaluations
/// of f and ∇f where 1e-12 took three.
pub const POLISH_CONVERGED: f64 = 1e-9;

/// Refines an approximate root `start` of φ(w) = f(L(u, v, w)) on the ray of (u, v) by
/// Newton's method, φ'(w) = (z_far - z_near) ∇f · D(u, v), in f64: the CPU twin of the GPU's
/// f64 polishing pass, which removes the f32 root finder's rounding error.
///
/// Safeguarded: the iteration stops when a step would leave ±[`POLISH_RADIUS`] around `start`
/// or `interval`, when φ or φ' is 0, or after [`POLISH_STEPS`] evaluations, and returns the
/// evaluated iterate (`start` included) with the smallest |φ|; a step below
/// [`POLISH_CONVERGED`] ends it with the new iterate.
/// Near a root of multiplicity m Newton gains only a factor (m - 1)/m per step, which still
/// helps: the heart's near-triple roots are where f32 is worst.
pub fn polish_root(
    f: &crate::Polynomial,
    frustum: &Frustum,
    u: f64,
    v: f64,
    start: f64,
    interval: (f64, f64),
) -> f64 {
    let dir = frustum.direction(u, v);
    let span = frustum.z_far - frustum.z_near;
    let lo = (start - POLISH_RADIUS).max(interval.0);
    let hi = (start + POLISH_RADIUS).min(interval.1);
    let mut w = start;
    let (mut best, mut best_residual) = (start, f64::INFINITY);
    for _ in 0..POLISH_STEPS {
        let (value, grad) = f.eval_with_gradient(frustum.map(u, v, w).to_array());
        if value.abs() < best_residual {
            (best, best_residual) = (w, value.abs());
        }
        let slope = span * Vec3::from_array(grad).dot(dir);
        if value == 0.0 || slope == 0.0 {
            break;
        }
        let step = value / slope;
        let next = w - step;
        if !(next >= lo && next <= hi) {
            break;
        }
        w = next;
        if step.abs() <= POLISH_CONVERGED {
            // Within POLISH_CONVERGED of an evaluated iterate: taken without evaluating.
            return w;
        }
    }
    best
}
