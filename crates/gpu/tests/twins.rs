//! Each GPU pass against its CPU twin in surfcast-core, on the same inputs, with stated
//! tolerances. Runs on lavapipe in CI; see `surfcast_gpu::testing::context_or_skip`.

use surfcast_core::bernstein;
use surfcast_core::frame::PixelFlags;
use surfcast_core::ray;
use surfcast_core::render::shade_hit;
use surfcast_core::roots::{self, RootFinder, RootScratch, RootSettings};
use surfcast_core::scene::Scene;
use surfcast_core::{Frustum, FrustumForm, gallery};
use surfcast_gpu::layout::{RootOut, STATUS_CONVERGED, STATUS_HIT, STATUS_SEARCHED};
use surfcast_gpu::{ConstantSpace, Renderer, RendererOptions, testing};

const EPS32: f64 = f32::EPSILON as f64;

fn scene(name: &str, width: u32, height: u32) -> Scene {
    let mut s = gallery::scene(name).expect("gallery scene");
    s.width = width;
    s.height = height;
    s
}

fn renderer(test: &str) -> Option<Renderer> {
    let ctx = testing::context_or_skip(test)?;
    Some(Renderer::new(&ctx, RendererOptions::gpu_only()).expect("shaders compile"))
}

fn form_of(scene: &Scene) -> (Frustum, FrustumForm) {
    let fr = scene.frustum().expect("valid view");
    let form = FrustumForm::by_interpolation(&scene.polynomial, &fr);
    (fr, form)
}

/// (u, v) of every pixel in row-major order.
fn pixels(fr: &Frustum) -> impl Iterator<Item = (f64, f64)> + '_ {
    (0..fr.height)
        .flat_map(move |r| (0..fr.width).map(move |p| (fr.u_of_column(p), fr.v_of_row(r))))
}

/// Column and pixel passes vs `ray::column_coefficients` / `ray::pixel_coefficients` in f64.
///
/// Bound: c_k = Σ_ij g_ijk B_i(u) B_j(v) with g, B_i(u) and B_j(v) each rounded to f32 (3
/// roundings), then n products and sums in each of two passes (2n + 2 more): |Δc_k| ≤
/// (2n + 5) ε32 S_k with S_k = Σ_ij |g_ijk| B_i(u) B_j(v) (standard γ_m bound, first order).
#[test]
fn ray_coefficients_match_the_cpu_twin() {
    let Some(r) = renderer("ray_coefficients_match_the_cpu_twin") else {
        return;
    };
    for name in ["torus", "barth_sextic", "chmutov_octic"] {
        let s = scene(name, 37, 23);
        let (fr, form) = form_of(&s);
        let gpu = r.ray_coefficients(&s, &fr, &form).expect("gpu pass");
        let d = form.degree();
        let n = d + 1;
        let abs_form = FrustumForm::from_coefficients(
            d,
            form.coefficients().iter().map(|g| g.abs()).collect(),
        )
        .expect("same size");
        let (mut col, mut abs_col) = (vec![0.0; n * n], vec![0.0; n * n]);
        let (mut c, mut bound) = (vec![0.0; n], vec![0.0; n]);
        let mut worst: f64 = 0.0;
        for (q, (u, v)) in pixels(&fr).enumerate() {
            ray::column_coefficients(&form, u, &mut col);
            ray::pixel_coefficients(&col, d, v, &mut c);
            ray::column_coefficients(&abs_form, u, &mut abs_col);
            ray::pixel_coefficients(&abs_col, d, v, &mut bound);
            for k in 0..n {
                let err = (f64::from(gpu[q * n + k]) - c[k]).abs();
                let tol = (2 * n + 5) as f64 * EPS32 * bound[k];
                assert!(err <= tol, "{name} pixel {q} k {k}: {err:e} > {tol:e}");
                worst = worst.max(err / bound[k].max(f64::MIN_POSITIVE));
            }
        }
        println!("{name}: worst |Δc| / S = {:.2} ε32", worst / EPS32);
    }
}

/// Clip pass vs `Frustum::clip_interval` and `ray::restrict_to_clip`.
///
/// Intervals: the f32 quadratic solve has relative error about 10 ε32 in z away from grazing
/// rays (disc ≥ 1e-3 a R² here), 1e-5 in w leaves room for the f32 view. Coefficients: the
/// CPU restricts the same f32 input to the GPU's own interval in f64, leaving only the two
/// de Casteljau passes' rounding, 2n ε32 Σ|c| (each level is a convex combination).
#[test]
fn clip_matches_the_cpu_twin() {
    let Some(r) = renderer("clip_matches_the_cpu_twin") else {
        return;
    };
    let s = scene("kummer_quartic", 41, 29);
    let (fr, form) = form_of(&s);
    let input = r.ray_coefficients(&s, &fr, &form).expect("gpu pass");
    let (clipped, intervals) = r.clip(&s, &fr, &form, &input).expect("gpu pass");
    let n = form.degree() + 1;
    let (mut inside, mut checked) = (0, 0);
    for (q, (u, v)) in pixels(&fr).enumerate() {
        let [g0, g1] = intervals[q];
        let cpu = fr.clip_interval(u, v);
        // Grazing rays: decided by the sign of a nearly zero discriminant; skip them.
        let d = fr.direction(u, v);
        let oc = fr.eye - fr.clip.center;
        let disc = d.dot(oc).powi(2) - d.dot(d) * (oc.dot(oc) - fr.clip.radius.powi(2));
        if disc.abs() < 1e-3 * d.dot(d) * fr.clip.radius.powi(2) {
            continue;
        }
        checked += 1;
        match cpu {
            None => assert!(g0 >= g1, "pixel {q}: gpu interval {g0}..{g1}, cpu none"),
            Some((w0, w1)) => {
                inside += 1;
                assert!(
                    (f64::from(g0) - w0).abs() < 1e-5 && (f64::from(g1) - w1).abs() < 1e-5,
                    "pixel {q}: gpu {g0}..{g1}, cpu {w0}..{w1}"
                );
                let mut c: Vec<f64> = input[q * n..(q + 1) * n]
                    .iter()
                    .map(|&x| f64::from(x))
                    .collect();
                let size: f64 = c.iter().map(|x| x.abs()).sum();
                ray::restrict_to_clip(&mut c, f64::from(g0), f64::from(g1));
                for k in 0..n {
                    let err = (f64::from(clipped[q * n + k]) - c[k]).abs();
                    assert!(
                        err <= 2.0 * n as f64 * EPS32 * size,
                        "pixel {q} k {k}: {err:e}"
                    );
                }
            }
        }
    }
    assert!(
        inside > checked / 3,
        "the view must be mostly inside the sphere"
    );
}

/// The pixels the passes that work on some pixels run on: the fused pass, over each row's
/// columns that can meet the clip region, writes every pixel's interval (the clip pass's bit
/// for bit where it is not empty, an empty one elsewhere) and record (searched inside, the
/// empty record outside, whatever stale values the buffers held), and lists exactly its
/// hits; the hit list pass lists each hit exactly once and nothing else (searched misses and
/// unsearched pixels included in the input).
#[test]
fn lists_hold_exactly_the_pixels_their_passes_need() {
    let Some(r) = renderer("lists_hold_exactly_the_pixels_their_passes_need") else {
        return;
    };
    let s = scene("kummer_quartic", 41, 29);
    let (fr, form) = form_of(&s);
    let input = r.ray_coefficients(&s, &fr, &form).expect("gpu pass");
    let (_, clip_intervals) = r.clip(&s, &fr, &form, &input).expect("gpu pass");
    let stale = RootOut {
        w: 0.7,
        iterations: 9,
        status: STATUS_SEARCHED | STATUS_HIT | STATUS_CONVERGED,
        _pad: 0,
    };
    let out = r
        .fused_roots(&s, &fr, &form, (stale, [0.25, 0.5]))
        .expect("gpu pass");
    let (intervals, records, mut listed) = (out.intervals, out.records, out.hits);
    let bits = |i: &[f32; 2]| [i[0].to_bits(), i[1].to_bits()];
    let empty = |i: &[f32; 2]| i[0].partial_cmp(&i[1]) != Some(std::cmp::Ordering::Less);
    for (q, (ours, clip)) in intervals.iter().zip(&clip_intervals).enumerate() {
        if empty(clip) {
            assert!(
                empty(ours),
                "pixel {q}: {ours:?} where the clip pass has none"
            );
        } else {
            assert_eq!(bits(ours), bits(clip), "pixel {q}: interval");
        }
    }
    let inside: Vec<u32> = (0..intervals.len() as u32)
        .filter(|&q| !empty(&intervals[q as usize]))
        .collect();
    assert!(
        !inside.is_empty() && inside.len() < intervals.len(),
        "the view must have rays inside and outside the clip sphere"
    );
    for (q, record) in records.iter().enumerate() {
        if inside.binary_search(&(q as u32)).is_ok() {
            assert!(
                record.status & STATUS_SEARCHED != 0,
                "pixel {q}: {record:?}"
            );
        } else {
            assert_eq!(*record, RootOut::default(), "pixel {q}: record");
        }
    }
    listed.sort_unstable();
    let hits: Vec<u32> = (0..records.len() as u32)
        .filter(|&q| records[q as usize].status & STATUS_HIT != 0)
        .collect();
    assert!(!hits.is_empty(), "the view must have hits");
    assert_eq!(listed, hits, "the fused pass's hit list");

    let roots: Vec<RootOut> = (0..intervals.len())
        .map(|q| RootOut {
            w: 0.5,
            iterations: q as u32 % 7,
            status: match q % 3 {
                0 => STATUS_SEARCHED | STATUS_HIT | STATUS_CONVERGED,
                1 => STATUS_SEARCHED,
                _ => 0,
            },
            _pad: 0,
        })
        .collect();
    let mut hits = r.hit_list(&s, &fr, &form, &roots).expect("gpu pass");
    hits.sort_unstable();
    let expected: Vec<u32> = (0..roots.len() as u32).filter(|q| q % 3 == 0).collect();
    assert_eq!(hits, expected, "the hit list");
}

/// How far an f32 root may be from the f64 root x of the same coefficients c on [a, b]: the
/// asked tolerance plus the root's f32 conditioning. Evaluating p in f32 by convex
/// combinations has error δ ≤ n ε32 Σ|c| (n - 1 levels, one rounding each, plus the inputs);
/// a value error δ moves a root of multiplicity m by about (m! δ / |p^(m)(x)|)^(1/m). The
/// bound takes the smallest over m = 1..3 with δ = 4 n ε32 Σ|c|, a factor 4 for the rounding
/// of the estimates themselves.
fn root_bound(c: &[f64], a: f64, b: f64, x: f64, tol: f64) -> f64 {
    let n = c.len() as f64;
    let delta = 4.0 * n * EPS32 * c.iter().map(|v| v.abs()).sum::<f64>();
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    let mut derivative = c.to_vec();
    let mut best = f64::INFINITY;
    let mut factorial = 1.0;
    for m in 1..=3 {
        if derivative.len() < 2 {
            break;
        }
        derivative = bernstein::derivative(&derivative);
        factorial *= f64::from(m);
        // d^m/dw^m = (d^m/dt^m) / (b - a)^m.
        let slope = bernstein::eval(&derivative, t).abs() / (b - a).powi(m);
        if slope > 0.0 {
            best = best.min((factorial * delta / slope).powf(1.0 / f64::from(m)));
        }
    }
    tol + best
}

/// Pixel `q`'s ray polynomial (n coefficients) from the clip pass's f32 output, in f64 for
/// the CPU twin.
fn ray_of(clipped: &[f32], n: usize, q: usize) -> Vec<f64> {
    clipped[q * n..(q + 1) * n]
        .iter()
        .map(|&x| f64::from(x))
        .collect()
}

/// The clip pass's output for `scene`, as the roots pass sees it.
fn roots_input(r: &Renderer, s: &Scene) -> (Frustum, FrustumForm, Vec<f32>, Vec<[f32; 2]>) {
    let (fr, form) = form_of(s);
    let input = r.ray_coefficients(s, &fr, &form).expect("gpu pass");
    let (clipped, intervals) = r.clip(s, &fr, &form, &input).expect("gpu pass");
    (fr, form, clipped, intervals)
}

/// Roots pass vs `roots::smallest_root` in f64 on the very same f32 inputs, both finders.
///
/// Hit or miss must agree on all but 0.5% of searched rays (near-tangent rays, where f32 and
/// f64 rounding can make or remove a sign change). Where both hit, |Δw| must stay within
/// [`root_bound`]; 99% must meet it (the rest: rays where a nearby second root or a flat
/// crossing lets f32 rounding pick a different zero of the polygon).
#[test]
fn roots_match_the_cpu_twin() {
    let Some(r) = renderer("roots_match_the_cpu_twin") else {
        return;
    };
    for name in [
        "torus",
        "barth_sextic",
        "chmutov_octic",
        "cayley_cubic",
        "heart",
    ] {
        let s = scene(name, 48, 40);
        let (fr, form, clipped, intervals) = roots_input(&r, &s);
        let n = form.degree() + 1;
        for finder in RootFinder::ALL {
            let settings = RootSettings {
                finder,
                tolerance: 1e-5,
                max_iterations: 300,
                ..Default::default()
            };
            let gpu = r
                .roots(&s, &fr, &form, &settings, &clipped, &intervals)
                .expect("gpu pass");
            let mut scratch = RootScratch::default();
            let (mut searched, mut disagree, mut both, mut close) = (0, 0, 0, 0);
            let mut worst: f64 = 0.0;
            for q in 0..gpu.len() {
                let [a, b] = intervals[q].map(f64::from);
                if a >= b {
                    assert!(
                        !gpu[q].searched(),
                        "{name} pixel {q}: searched outside the sphere"
                    );
                    continue;
                }
                searched += 1;
                let c = ray_of(&clipped, n, q);
                let cpu = roots::smallest_root(&c, a, b, &settings, &mut scratch);
                assert!(gpu[q].searched(), "{name} pixel {q}: not searched");
                match (cpu.root, gpu[q].hit()) {
                    (Some(x), true) => {
                        both += 1;
                        let err = (f64::from(gpu[q].w) - x).abs();
                        worst = worst.max(err);
                        if err <= root_bound(&c, a, b, x, settings.tolerance) {
                            close += 1;
                        }
                    }
                    (None, false) => {}
                    _ => disagree += 1,
                }
            }
            println!(
                "{name} {finder:?}: {searched} rays, {disagree} hit/miss disagreements, \
                 {close}/{both} roots within the bound, worst |Δw| {worst:.2e}"
            );
            assert!(both > 0, "{name}: no hits to compare");
            assert!(
                disagree as f64 <= 0.005 * searched as f64,
                "{name} {finder:?}: {disagree}/{searched}"
            );
            assert!(
                close as f64 >= 0.99 * both as f64,
                "{name} {finder:?}: {close}/{both}"
            );
        }
    }
}

/// The generated searches (the ray in registers, `surfcast_gpu::generated`) against the
/// hand-written array kernels they replace, on the same inputs: the same arithmetic in the
/// same order, so the same root records, bit for bit (root, iterations, status). Degrees 3 to
/// 12 reach every stage of the window's barrel shifter up to 16 and its right drop.
#[test]
fn generated_searches_match_the_hand_written_kernels_bit_for_bit() {
    let Some((generated, hand_written)) =
        generated_and_hand_written("generated_searches_match_the_hand_written_kernels_bit_for_bit")
    else {
        return;
    };
    for name in [
        "cayley_cubic",
        "kummer_quartic",
        "barth_sextic",
        "heart",
        "chmutov_octic",
        "barth_decic",
        "sarti_dodecic",
    ] {
        let s = scene(name, 40, 32);
        let (fr, form, clipped, intervals) = roots_input(&generated, &s);
        for finder in RootFinder::ALL {
            for (tolerance, max_iterations) in [(1e-5, 300), (1e-7, 40), (1e-4, 4)] {
                let settings = RootSettings {
                    finder,
                    tolerance,
                    max_iterations,
                    ..Default::default()
                };
                let run = |r: &Renderer| {
                    r.roots(&s, &fr, &form, &settings, &clipped, &intervals)
                        .expect("gpu pass")
                };
                let (ours, theirs) = (run(&generated), run(&hand_written));
                assert!(ours.iter().any(|r| r.hit()), "{name}: no hits");
                assert_same_records(
                    &ours,
                    &theirs,
                    &format!("{name} {finder:?} tol {tolerance:e} cap {max_iterations}"),
                );
            }
        }
    }
    let s = scene("cayley_cubic", 4, 2);
    let (fr, form) = form_of(&s);
    let cases = planted_cubics();
    let coefficients: Vec<f32> = cases.iter().flatten().map(|&x| x as f32).collect();
    let intervals = vec![[0.0f32, 1.0]; cases.len()];
    for finder in RootFinder::ALL {
        for max_iterations in [3, 200] {
            let settings = RootSettings {
                finder,
                tolerance: 1e-6,
                max_iterations,
                ..Default::default()
            };
            let run = |r: &Renderer| {
                r.roots(&s, &fr, &form, &settings, &coefficients, &intervals)
                    .expect("gpu pass")
            };
            let (ours, theirs) = (run(&generated), run(&hand_written));
            assert_same_records(
                &ours[..cases.len()],
                &theirs[..cases.len()],
                &format!("planted cubics {finder:?} cap {max_iterations}"),
            );
        }
    }
}

/// The generated searches at the highest degrees, against the CPU twin on the same f32 inputs:
/// hit or miss agree on all but 0.5% of the searched rays, for every finder. (Here the
/// hand-written kernels are no reference: lavapipe runs the hand-written hybrid wrongly at
/// d = 32, and an `else if` chain as long as knot insertion's window was miscompiled from
/// d = 28 on before the generated search used selects.)
#[test]
fn generated_searches_at_high_degree_agree_with_the_cpu_twin() {
    let Some(r) = renderer("generated_searches_at_high_degree_agree_with_the_cpu_twin") else {
        return;
    };
    for d in [28u32, 32] {
        let mut s = Scene::from_equation(&format!("x^{d} + y^{d} + z^{d} - 1")).expect("scene");
        s.width = 32;
        s.height = 32;
        let (fr, form, clipped, intervals) = roots_input(&r, &s);
        let n = d as usize + 1;
        for finder in RootFinder::ALL {
            let settings = RootSettings {
                finder,
                tolerance: 1e-6,
                max_iterations: 200,
                ..Default::default()
            };
            let gpu = r
                .roots(&s, &fr, &form, &settings, &clipped, &intervals)
                .expect("gpu pass");
            let (mut searched, mut disagree, mut hits) = (0, 0, 0);
            for q in 0..gpu.len() {
                let [a, b] = intervals[q].map(f64::from);
                if a >= b {
                    continue;
                }
                searched += 1;
                let c = ray_of(&clipped, n, q);
                let cpu = roots::smallest_root(&c, a, b, &settings, &mut RootScratch::default());
                hits += usize::from(cpu.root.is_some());
                if cpu.root.is_some() != gpu[q].hit() {
                    disagree += 1;
                }
            }
            assert!(hits > 0, "degree {d} {finder:?}: no hits");
            assert!(
                disagree as f64 <= 0.005 * searched as f64,
                "degree {d} {finder:?}: {disagree} of {searched} rays disagree on hit or miss"
            );
        }
    }
}

/// Whole frames from the generated kernels (the ray in registers, f's terms as straight-line
/// code, the fused coefficients-clip-roots pass) against the hand-written kernels sized for
/// the degree: the same frame bit for bit (image, depth, normals, flags, iterations), with
/// every pass that evaluates f or searches a ray (polish, shadows, shading, transparency,
/// singular points, fog, antialiasing) in the plan, for both generated finders.
#[test]
fn generated_kernels_give_the_hand_written_frames_bit_for_bit() {
    let Some((generated, hand_written)) =
        generated_and_hand_written("generated_kernels_give_the_hand_written_frames_bit_for_bit")
    else {
        return;
    };
    for (name, effects) in [
        ("barth_sextic", false),
        ("kummer_quartic", true),
        ("chmutov_octic", true),
        ("sarti_dodecic", false),
    ] {
        for finder in RootFinder::ALL {
            let mut s = scene(name, 40, 32).with_finder(finder);
            if effects {
                s.lights[0].shadows = true;
                s.effects.transparency = true;
                s.effects.singularities = true;
                s.effects.fog = true;
                s.effects.antialias = true;
            }
            let (a, b) = (
                generated.render(&s).expect("render"),
                hand_written.render(&s).expect("render"),
            );
            let what = format!("{name} {finder:?}");
            assert!(a.stats.hits > 0, "{what}: nothing hit");
            let differ =
                |n: usize, same: &dyn Fn(usize) -> bool| (0..n).filter(|&i| !same(i)).count();
            let n = a.pixel_count();
            let counts = [
                ("image", differ(4 * n, &|i| a.rgba[i] == b.rgba[i])),
                (
                    "depth",
                    differ(n, &|i| a.depth[i].to_bits() == b.depth[i].to_bits()),
                ),
                (
                    "normals",
                    differ(n, &|i| {
                        a.normal[i].map(f32::to_bits) == b.normal[i].map(f32::to_bits)
                    }),
                ),
                ("flags", differ(n, &|i| a.flags[i] == b.flags[i])),
                (
                    "iterations",
                    differ(n, &|i| a.iterations[i] == b.iterations[i]),
                ),
            ];
            for (buffer, count) in counts {
                assert_eq!(count, 0, "{what}: {count} entries of {buffer} differ");
            }
        }
    }
}

/// The default renderer (generated kernels) and one with the hand-written kernels sized for
/// the degree, as three separate passes.
fn generated_and_hand_written(test: &str) -> Option<(Renderer, Renderer)> {
    let ctx = testing::context_or_skip(test)?;
    let generated = Renderer::new(
        &ctx,
        RendererOptions {
            polynomial_kernel_min_pixels: 0,
            ..RendererOptions::gpu_only()
        },
    )
    .expect("shaders");
    let hand_written = Renderer::new(
        &ctx,
        RendererOptions {
            generated_kernels: false,
            fused_roots: false,
            ..RendererOptions::gpu_only()
        },
    )
    .expect("shaders");
    Some((generated, hand_written))
}

/// Root records equal bit for bit: root, iterations and status.
fn assert_same_records(ours: &[RootOut], theirs: &[RootOut], what: &str) {
    assert_eq!(ours.len(), theirs.len(), "{what}");
    for (q, (a, b)) in ours.iter().zip(theirs).enumerate() {
        assert!(
            a.w.to_bits() == b.w.to_bits() && a.iterations == b.iterations && a.status == b.status,
            "{what} pixel {q}: generated {a:?}, hand-written {b:?}"
        );
    }
}

/// Cubic Bernstein polynomials on [0, 1] (the interval given to the kernel) that reach every
/// exit of the searches: the right drop of the window (many iterations near a cluster), the
/// iteration cap, a root at the left end and a miss.
/// The Bernstein coefficients on [0, 1] of the product of `factors` (each in the power
/// basis, constant term first).
fn planted(factors: &[&[f64]]) -> Vec<f64> {
    let mut power = vec![1.0];
    for factor in factors {
        let mut next = vec![0.0; power.len() + factor.len() - 1];
        for (i, x) in power.iter().enumerate() {
            for (j, y) in factor.iter().enumerate() {
                next[i + j] += x * y;
            }
        }
        power = next;
    }
    bernstein::from_power(&power)
}

fn planted_cubics() -> Vec<Vec<f64>> {
    let power = |roots: &[f64]| {
        let factors: Vec<[f64; 2]> = roots.iter().map(|&z| [-z, 1.0]).collect();
        planted(&factors.iter().map(|f| &f[..]).collect::<Vec<_>>())
    };
    vec![
        power(&[0.3, 0.31, 0.9]),    // a cluster
        power(&[0.0, 0.5, 0.7]),     // p(a) = 0
        power(&[1.5, 1.6, -0.4]),    // no root in [0, 1]
        power(&[0.62, 0.625, 0.63]), // three close roots: long search
        power(&[0.25, 0.75, 0.5]),
        power(&[0.999, 2.0, 3.0]),
        vec![1.0, -1.0, 1.0, -1.0], // (1 - 2t)^3: alternating polygon, triple root
        vec![0.5, 0.5, 0.5, 0.5],   // constant
    ]
}

/// Ray polynomials that reach every exit of the kernels: the right drop of the window (many
/// iterations near a cluster), the iteration cap, a root at the left end and a miss. Inputs
/// are planted in Bernstein form; the GPU must agree with the CPU twin on each.
#[test]
fn roots_edge_cases_match_the_cpu_twin() {
    let Some(r) = renderer("roots_edge_cases_match_the_cpu_twin") else {
        return;
    };
    let s = scene("cayley_cubic", 4, 2);
    let (fr, form) = form_of(&s);
    let cases = planted_cubics();
    let coefficients: Vec<f32> = cases.iter().flatten().map(|&x| x as f32).collect();
    let intervals = vec![[0.0f32, 1.0]; 8];
    for finder in RootFinder::ALL {
        for max_iterations in [3, 200] {
            let settings = RootSettings {
                finder,
                tolerance: 1e-6,
                max_iterations,
                ..Default::default()
            };
            let gpu = r
                .roots(&s, &fr, &form, &settings, &coefficients, &intervals)
                .expect("gpu pass");
            for (i, case) in cases.iter().enumerate() {
                let c: Vec<f64> = case.iter().map(|&x| f64::from(x as f32)).collect();
                let cpu =
                    roots::smallest_root(&c, 0.0, 1.0, &settings, &mut RootScratch::default());
                let g = gpu[i];
                let what =
                    format!("case {i} {finder:?} cap {max_iterations}: gpu {g:?}, cpu {cpu:?}");
                assert_eq!(cpu.root.is_some(), g.hit(), "{what}");
                assert_eq!(cpu.converged, g.converged(), "{what}");
                if let Some(x) = cpu.root {
                    let bound = root_bound(&c, 0.0, 1.0, x, settings.tolerance);
                    assert!(
                        (f64::from(g.w) - x).abs() <= bound,
                        "{what}, bound {bound:e}"
                    );
                }
            }
        }
    }
}

/// Knot insertion's restart on a piece (see `surfcast_core::roots::knot_insertion`): zeros at
/// 0.308 and 0.377 behind a complex pair 0.1999 ± 1e-3 i, where the estimates past the pair
/// overshoot and the window fills before they come back. (The core test's pair, ± 1e-4 i, is
/// below f32's rounding level: in f32 its minimum passes as a double zero.) The CPU twin
/// restarts on these f32 inputs; the generated and hand-written kernels give the same record
/// bit for bit, and converge to the twin's root.
#[test]
fn knot_insertion_restarts_match_the_cpu_twin() {
    let Some((generated, hand_written)) =
        generated_and_hand_written("knot_insertion_restarts_match_the_cpu_twin")
    else {
        return;
    };
    // (t - 0.3079)(t - 0.3769)((t - 0.1953)^2 + 0.0333^2)((t - 0.1999)^2 + 1e-6), in
    // Bernstein form on [0, 1].
    let product = planted(&[
        &[-0.30787144721065896, 1.0],
        &[-0.3769490508364802, 1.0],
        &[
            0.1952753179342908f64.powi(2) + 0.03327176327788897f64.powi(2),
            -2.0 * 0.1952753179342908,
            1.0,
        ],
        &[
            0.1998896613694694f64.powi(2) + 1e-6,
            -2.0 * 0.1998896613694694,
            1.0,
        ],
    ]);
    let planted: Vec<f32> = product.iter().map(|&x| x as f32).collect();
    let s = scene("barth_sextic", 4, 2);
    let (fr, form) = form_of(&s);
    let mut coefficients = planted.clone();
    coefficients.resize(8 * 7, 0.5);
    let intervals = vec![[0.0f32, 1.0]; 8];
    let settings = RootSettings {
        finder: RootFinder::KnotInsertion,
        tolerance: 1e-6,
        max_iterations: 200,
        ..Default::default()
    };
    let run = |r: &Renderer| {
        r.roots(&s, &fr, &form, &settings, &coefficients, &intervals)
            .expect("gpu pass")
    };
    let (ours, theirs) = (run(&generated), run(&hand_written));
    assert_same_records(&ours[..1], &theirs[..1], "the restart case");
    let c: Vec<f64> = planted.iter().map(|&x| f64::from(x)).collect();
    let mut scratch = RootScratch::default();
    let cpu = roots::smallest_root(&c, 0.0, 1.0, &settings, &mut scratch);
    assert!(scratch.restarts > 0, "the twin does not restart: {cpu:?}");
    let g = ours[0];
    let x = cpu.root.expect("the twin finds the zero");
    assert!(
        cpu.converged && g.hit() && g.converged(),
        "gpu {g:?}, cpu {cpu:?}"
    );
    assert!((x - 0.30787144721065896).abs() < 1e-5, "cpu {cpu:?}");
    let bound = root_bound(&c, 0.0, 1.0, x, settings.tolerance);
    assert!(
        (f64::from(g.w) - x).abs() <= bound,
        "gpu {g:?}, cpu {cpu:?}, bound {bound:e}"
    );
}

/// Shading pass vs `render::shade_hit` at the CPU's own roots.
///
/// Normals: ∇f in f32 from the monomials, at a point with relative error ~ε32 (the f32 view
/// and w); 1 - n_gpu·n_cpu ≤ 1e-4 (0.8°) where ‖∇f‖ is not small. Colours: a normal off by
/// 1e-2 rad moves a channel by under 2/255, so ≤ 2 levels; depth to 4 ε32 relative.
#[test]
fn shading_matches_the_cpu_twin() {
    let Some(r) = renderer("shading_matches_the_cpu_twin") else {
        return;
    };
    for name in ["sphere", "barth_sextic", "clebsch_cubic"] {
        let s = scene(name, 40, 32);
        let (fr, form) = form_of(&s);
        let lights: Vec<_> = s.lights.iter().map(|l| l.resolve(&fr)).collect();
        let mut cpu_roots = vec![RootOut::default(); (fr.width * fr.height) as usize];
        let mut scratch = RootScratch::default();
        let n = form.degree() + 1;
        let (mut col, mut c) = (vec![0.0; n * n], vec![0.0; n]);
        for (q, (u, v)) in pixels(&fr).enumerate() {
            let Some((w0, w1)) = fr.clip_interval(u, v) else {
                continue;
            };
            ray::column_coefficients(&form, u, &mut col);
            ray::pixel_coefficients(&col, n - 1, v, &mut c);
            ray::restrict_to_clip(&mut c, w0, w1);
            let res = roots::smallest_root(&c, w0, w1, &s.render, &mut scratch);
            cpu_roots[q] = RootOut {
                w: res.root.unwrap_or(0.0) as f32,
                iterations: res.iterations,
                status: STATUS_SEARCHED
                    | if res.root.is_some() { STATUS_HIT } else { 0 }
                    | if res.converged { STATUS_CONVERGED } else { 0 },
                _pad: 0,
            };
        }
        let gpu = r.shade(&s, &fr, &form, &cpu_roots).expect("gpu pass");
        let background = surfcast_core::shade::to_rgba8(s.background);
        let (mut hits, mut compared) = (0, 0);
        for (q, (u, v)) in pixels(&fr).enumerate() {
            let root = cpu_roots[q];
            let flags = PixelFlags(gpu.flags[q] as u8);
            assert_eq!(flags.hit(), root.hit(), "{name} pixel {q}");
            if !root.hit() {
                assert_eq!(gpu.rgba[4 * q..4 * q + 4], background, "{name} pixel {q}");
                assert!(gpu.depth[q].is_infinite());
                continue;
            }
            hits += 1;
            let w = f64::from(root.w);
            let cpu = shade_hit(&s, &fr, &lights, u, v, w, 0);
            let depth_err = (f64::from(gpu.depth[q]) - cpu.depth).abs();
            assert!(
                depth_err <= 4.0 * EPS32 * cpu.depth,
                "{name} pixel {q}: depth {depth_err:e}"
            );
            let (_, grad) = s.polynomial.eval_with_gradient(fr.map(u, v, w).to_array());
            let scale: f64 = s
                .polynomial
                .terms()
                .iter()
                .map(|t| t.coefficient.abs() * f64::from(t.exponents.iter().sum::<u32>()))
                .sum();
            let norm = grad.iter().map(|g| g * g).sum::<f64>().sqrt();
            if norm < 1e-2 * scale {
                continue; // near a singular point the normal is ill-conditioned
            }
            compared += 1;
            let dot: f64 = (0..3)
                .map(|i| f64::from(gpu.normal[q][i]) * cpu.normal.to_array()[i])
                .sum();
            assert!(1.0 - dot <= 1e-4, "{name} pixel {q}: n·n = {dot}");
            assert_eq!(flags.back(), cpu.back, "{name} pixel {q}: side");
            for ch in 0..3 {
                let diff = gpu.rgba[4 * q + ch].abs_diff(cpu.rgba[ch]);
                assert!(diff <= 2, "{name} pixel {q} channel {ch}: {diff} levels");
            }
        }
        assert!(
            compared > hits / 2,
            "{name}: {compared} of {hits} hits compared"
        );
    }
}

/// Tiles of a few rows give exactly the frame that one tile gives (same kernels, same
/// inputs), the per-degree and run-time-degree pipelines agree, and so do the roots kernels'
/// workgroup shapes.
#[test]
fn tiles_and_specialisation_do_not_change_the_frame() {
    let Some(ctx) = testing::context_or_skip("tiles_and_specialisation_do_not_change_the_frame")
    else {
        return;
    };
    let s = scene("barth_sextic", 50, 37);
    let whole = Renderer::new(&ctx, RendererOptions::gpu_only())
        .expect("shaders")
        .render(&s)
        .expect("render");
    let tiled_renderer = Renderer::new(
        &ctx,
        RendererOptions {
            max_tile_pixels: Some(50 * 5),
            ..Default::default()
        },
    )
    .expect("shaders");
    assert_eq!(tiled_renderer.tile_rows(50, 37, 6), 5);
    let tiled = tiled_renderer.render(&s).expect("render");
    assert_eq!(whole.rgba, tiled.rgba);
    assert_eq!(whole.depth, tiled.depth);
    assert_eq!(whole.flags, tiled.flags);
    assert_eq!(whole.iterations, tiled.iterations);
    assert_eq!(whole.stats, tiled.stats);

    let generic = Renderer::new(
        &ctx,
        RendererOptions {
            specialize_degree: false,
            ..Default::default()
        },
    )
    .expect("shaders")
    .render(&s)
    .expect("render");
    let hits = whole.flags.iter().filter(|f| f.hit()).count();
    let differ = whole
        .flags
        .iter()
        .zip(&generic.flags)
        .filter(|(a, b)| a != b)
        .count();
    assert!(differ * 200 <= hits, "{differ} of {hits} flags differ");
    for (a, b) in whole.depth.iter().zip(&generic.depth) {
        if a.is_finite() && b.is_finite() {
            assert!((a - b).abs() <= 1e-4 * a, "{a} vs {b}");
        }
    }
    // The roots kernels' workgroup shape changes only which invocations share a workgroup:
    // every shape gives the same frame, bit for bit.
    for group in [[16, 4], [64, 1], [4, 4]] {
        let shaped = Renderer::new(
            &ctx,
            RendererOptions {
                roots_workgroup: group,
                ..RendererOptions::gpu_only()
            },
        )
        .expect("shaders")
        .render(&s)
        .expect("render");
        assert_eq!(whole.rgba, shaped.rgba, "{group:?}");
        assert_eq!(whole.depth, shaped.depth, "{group:?}");
        assert_eq!(whole.iterations, shaped.iterations, "{group:?}");
    }
    // The fused coefficients-clip-roots kernel does the three passes' arithmetic in one
    // invocation: the same frame.
    let fused_renderer = Renderer::new(
        &ctx,
        RendererOptions {
            fused_roots: true,
            ..RendererOptions::gpu_only()
        },
    )
    .expect("shaders");
    assert!(
        fused_renderer.plan(&s).iter().any(
            |p| p.kernel == surfcast_gpu::shaders::Kernel::fused(RootFinder::BezierSubdivision)
        )
    );
    let fused = fused_renderer.render(&s).expect("render");
    assert_eq!(whole.rgba, fused.rgba, "fused");
    assert_eq!(whole.depth, fused.depth, "fused");
    assert_eq!(whole.flags, fused.flags, "fused");
    assert_eq!(whole.iterations, fused.iterations, "fused");
}

/// A scene that names no finder gets the renderer's `default_finder` (Bézier subdivision
/// unless set otherwise) in every search kernel; a finder named in the description or set in
/// code runs as named.
#[test]
fn a_named_finder_runs_as_named() {
    let Some(ctx) = testing::context_or_skip("a_named_finder_runs_as_named") else {
        return;
    };
    use surfcast_gpu::shaders::Kernel;
    let mut s = scene("barth_sextic", 16, 16);
    s.lights[0].shadows = true;
    s.effects.transparency = true;
    let searches = |r: &Renderer, s: &Scene| -> Vec<Kernel> {
        r.plan(s)
            .iter()
            .map(|p| p.kernel)
            .filter(|k| k.search().is_some())
            .collect()
    };
    let all_of = |f: RootFinder| vec![Kernel::fused(f), Kernel::shadows(f), Kernel::layers(f)];
    let default = Renderer::new(&ctx, RendererOptions::gpu_only()).expect("renderer");
    assert_eq!(default.finder(&s), RootFinder::BezierSubdivision);
    assert_eq!(
        searches(&default, &s),
        all_of(RootFinder::BezierSubdivision)
    );
    for finder in RootFinder::ALL {
        let named = s.with_finder(finder);
        assert_eq!(searches(&default, &named), all_of(finder), "{finder:?}");
    }
    let mut in_code = s.clone();
    in_code.render.finder = RootFinder::Hybrid;
    assert_eq!(default.finder(&in_code), RootFinder::Hybrid);
    let knot_insertion = Renderer::new(
        &ctx,
        RendererOptions {
            default_finder: RootFinder::KnotInsertion,
            ..RendererOptions::gpu_only()
        },
    )
    .expect("renderer");
    assert_eq!(
        searches(&knot_insertion, &s),
        all_of(RootFinder::KnotInsertion)
    );
}

/// A view the GPU's f32 cannot resolve (the Sarti dodecic's, by the f32 risk estimate) is
/// rendered by the CPU fast path: the frame is the fast path's, bit for bit, with the remedy
/// recorded.
#[test]
fn views_f32_cannot_resolve_are_the_fast_paths_frames() {
    let Some(ctx) = testing::context_or_skip("views_f32_cannot_resolve_are_the_fast_paths_frames")
    else {
        return;
    };
    let s = scene("sarti_dodecic", 64, 48);
    let frame = Renderer::new(&ctx, RendererOptions::default())
        .expect("renderer")
        .render(&s)
        .expect("render");
    let remedy = frame
        .remedy
        .expect("f32 cannot resolve the Sarti dodecic's view");
    assert!(remedy.ambiguous_rays > 0, "{remedy:?}");
    let fast = surfcast_core::render_fast(&s).expect("fast path");
    assert_eq!(frame.rgba, fast.rgba);
    assert_eq!(frame.depth, fast.depth);
    assert_eq!(frame.flags, fast.flags);
    assert_eq!(frame.iterations, fast.iterations);
}

/// Polishing pass vs `render::polish_root` from the same f32 roots: both run the same
/// safeguarded Newton iteration in f64, so they agree to f64 rounding of φ/φ' near the root
/// (1e-9 in w leaves room for the different summation order of f's terms), and where the
/// safeguard keeps the start, both keep it.
#[test]
fn polishing_matches_the_cpu_twin() {
    let Some(r) = renderer("polishing_matches_the_cpu_twin") else {
        return;
    };
    if !r.context().has_f64() {
        eprintln!("polishing_matches_the_cpu_twin: skipped, the adapter has no SHADER_F64");
        return;
    }
    for name in ["heart", "barth_decic"] {
        let s = scene(name, 40, 32);
        let (fr, form, clipped, intervals) = roots_input(&r, &s);
        let raw = r
            .roots(&s, &fr, &form, &s.render, &clipped, &intervals)
            .expect("gpu pass");
        let polished = r
            .polish(&s, &fr, &form, &raw, &intervals)
            .expect("gpu pass");
        let (mut hits, mut moved) = (0, 0);
        for (q, (u, v)) in pixels(&fr).enumerate() {
            assert_eq!(raw[q].status, polished[q].status);
            if !raw[q].hit() {
                continue;
            }
            hits += 1;
            let [a, b] = intervals[q].map(f64::from);
            let cpu = surfcast_core::render::polish_root(
                &s.polynomial,
                &fr,
                u,
                v,
                f64::from(raw[q].w),
                (a, b),
            );
            let gpu = f64::from(polished[q].w);
            // The GPU stores w in f32: half an ulp of w ≤ 1 is 6e-8.
            assert!(
                (gpu - cpu).abs() <= 1e-7,
                "{name} pixel {q}: gpu {gpu} cpu {cpu}"
            );
            moved += usize::from(polished[q].w != raw[q].w);
        }
        println!("{name}: {moved} of {hits} roots moved by polishing");
        assert!(moved > 0, "{name}: polishing changed nothing");
    }
}

/// The kernels read the same constant structs whether they are bound as uniform or as
/// storage buffers (`ConstantSpace`): the layout is the same, so every frame is the same bit
/// for bit — checked on scenes that run every kind of pass (shadows, transparency,
/// singular points, antialiasing, fog).
#[test]
fn uniform_and_storage_constants_give_the_same_frame() {
    let Some(ctx) = testing::context_or_skip("uniform_and_storage_constants_give_the_same_frame")
    else {
        return;
    };
    let with = |space| {
        Renderer::new(
            &ctx,
            RendererOptions {
                constant_space: Some(space),
                ..RendererOptions::gpu_only()
            },
        )
        .expect("shaders")
    };
    let (uniform, storage) = (with(ConstantSpace::Uniform), with(ConstantSpace::Storage));
    assert_eq!(
        Renderer::new(&ctx, RendererOptions::gpu_only())
            .expect("shaders")
            .constant_space(),
        ConstantSpace::Storage,
        "the test context asks for the adapter's storage-buffer limits"
    );
    for name in gallery::effect_names().chain(["barth_sextic"]) {
        let s = scene(name, 40, 32);
        let (a, b) = (
            uniform.render(&s).expect("render"),
            storage.render(&s).expect("render"),
        );
        assert_eq!(a.rgba, b.rgba, "{name}");
        assert_eq!(a.depth, b.depth, "{name}");
        assert_eq!(a.flags, b.flags, "{name}");
        assert_eq!(a.iterations, b.iterations, "{name}");
    }
}
