//! The hard-case catalogue: scenes known to break algebraic-surface renderers, each with what
//! it stresses and asserted bounds against the f64 reference (knot insertion at 1e-14 in w).
//!
//! Every case runs on the CPU (f64, default settings) and, where there is an adapter, on the
//! GPU with its defaults (f32 roots, f64 polish, automatic f64 fallback). Checks on every
//! frame: no NaN anywhere and finite depth and unit normals on hits; no isolated speckle (a
//! pixel whose hit status differs from all 8 neighbours where the reference has none);
//! iterations within the cap; hit-mask disagreement and depth error within the case's bounds;
//! and the same frame for f and c·f (c = 1e-8, 1e8). `cargo test -p surfcast-tests hard --
//! --nocapture` prints the table of docs/hard-cases.md.

use std::time::Instant;

use surfcast_core::accuracy::{self, ErrorStats};
use surfcast_core::scene::{Scene, SceneDescription};
use surfcast_core::{Frame, PixelFlags, gallery, render_cpu};
use surfcast_gpu::{Renderer, RendererOptions, testing};

/// Hit-mask (% of pixels) and depth-p99 bounds for one backend.
#[derive(Clone, Copy, Debug)]
struct Bounds {
    mask: f64,
    depth_p99: f64,
}

/// f64 on the CPU: the default tolerance 1e-9 in w plus f32 storage of depth (6e-8 of the
/// range) bounds the depth; a handful of grazing pixels may differ from the reference.
const CPU: Bounds = Bounds {
    mask: 0.5,
    depth_p99: 1e-6,
};
/// The GPU with its defaults: the acceptance bounds of the GPU pipeline.
const GPU: Bounds = Bounds {
    mask: 1.0,
    depth_p99: 1e-4,
};

struct Case {
    name: &'static str,
    stresses: &'static str,
    scene: Scene,
    cpu: Bounds,
    gpu: Bounds,
}

fn scene_from(text: &str, name: &str) -> Scene {
    let d = SceneDescription::from_toml(text, name).expect("toml parses");
    Scene::new(d, name).unwrap_or_else(|e| panic!("{e}"))
}

fn gallery_small(name: &str, size: u32) -> Scene {
    let mut d = gallery::description(name).expect("gallery");
    d.image.width = Some(size);
    d.image.height = Some(size);
    Scene::new(d, name).expect("valid")
}

/// T_n(x) written out in the power basis, from T_{k+1} = 2x T_k − T_{k−1}.
fn chebyshev(n: usize, var: &str) -> String {
    let (mut a, mut b) = (vec![1.0f64], vec![0.0, 1.0]);
    for _ in 1..n {
        let mut next = vec![0.0; b.len() + 1];
        for (i, c) in b.iter().enumerate() {
            next[i + 1] += 2.0 * c;
        }
        for (i, c) in a.iter().enumerate() {
            next[i] -= c;
        }
        (a, b) = (b, next);
    }
    let coefficients = if n == 0 { a } else { b };
    coefficients
        .iter()
        .enumerate()
        .filter(|(_, c)| **c != 0.0)
        .map(|(i, c)| format!("({c})*{var}^{i}"))
        .collect::<Vec<_>>()
        .join("+")
}

fn small(equation: &str, extra: &str) -> String {
    format!("[surface]\nequation = \"{equation}\"\n{extra}\n[image]\nwidth = 48\nheight = 48\n")
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    let mut add = |name, stresses, scene, cpu, gpu| {
        out.push(Case {
            name,
            stresses,
            scene,
            cpu,
            gpu,
        })
    };
    for (n, name) in [
        (8, "chmutov_t8"),
        (12, "chmutov_t12"),
        (16, "chmutov_t16"),
        (20, "chmutov_t20"),
    ] {
        let eq = format!(
            "{}+{}+{}",
            chebyshev(n, "x"),
            chebyshev(n, "y"),
            chebyshev(n, "z")
        );
        add(
            name,
            "high degree: T_n(x)+T_n(y)+T_n(z) = 0",
            scene_from(
                &small(&eq, "[camera]\neye = [2.2, 1.7, 3.1]\n[clip]\nradius = 1.1"),
                name,
            ),
            // At degree 20 the rounding of G itself (κ∞(Ω) ≈ 9e5) moves roots: the same
            // surface with f scaled by 1e-6 differs from the reference by p99 2.4e-4, max 9e-4
            // in depth (measured), so that is the CPU bound there.
            if n == 20 {
                Bounds {
                    mask: 0.5,
                    depth_p99: 1e-3,
                }
            } else {
                CPU
            },
            GPU,
        );
    }
    for name in ["sarti_dodecic", "barth_decic"] {
        add(name, "high degree", gallery_small(name, 48), CPU, GPU);
    }
    for name in ["cayley_cubic", "kummer_quartic", "barth_sextic"] {
        add(
            name,
            "nodes (cones of singular points)",
            gallery_small(name, 48),
            CPU,
            GPU,
        );
    }
    add(
        "cuspidal_cylinder",
        "a cusp line: x² = y³",
        scene_from(
            &small(
                "x^2 - y^3",
                "[camera]\neye = [1.5, 0.8, 3]\n[clip]\nradius = 1",
            ),
            "cusp",
        ),
        CPU,
        GPU,
    );
    add(
        "whitney_umbrella",
        "the handle line (z < 0) and the self-intersection line (z > 0)",
        gallery_small("whitney_umbrella", 48),
        CPU,
        GPU,
    );
    add(
        "ray_near_a_node",
        "the central ray passes 1e-4 from a node of the Cayley cubic",
        scene_from(
            "[surface]\nequation = \"4*(x^2+y^2+z^2)+16*x*y*z-1\"\n[camera]\neye = [-3.5, -2.5, -1.5]\ntarget = [-0.5, -0.4999, -0.5]\n[clip]\nradius = 1.8\n[image]\nwidth = 49\nheight = 49\n",
            "near_node",
        ),
        CPU,
        GPU,
    );
    add(
        "sphere_silhouette",
        "tangent rays at the silhouette (near-double roots)",
        scene_from(&small("x^2+y^2+z^2-1", "[clip]\nradius = 1.5"), "sphere"),
        CPU,
        GPU,
    );
    add(
        "ray_along_a_ruling",
        "the central ray lies in the hyperboloid x²+y²−z² = 1 (p ≡ 0)",
        scene_from(
            "[surface]\nequation = \"x^2+y^2-z^2-1\"\n[camera]\neye = [1, -3, -3]\ntarget = [1, 0, 0]\nup = [1, 0, 0]\n[clip]\nradius = 2\n[image]\nwidth = 49\nheight = 49\n",
            "ruling",
        ),
        CPU,
        GPU,
    );
    for name in ["steiner_roman", "cyclide"] {
        add(
            name,
            "self-intersection curves (double roots without sign change)",
            gallery_small(name, 48),
            CPU,
            GPU,
        );
    }
    for delta in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6] {
        let r2 = (1.0 + delta) * (1.0f64 + delta);
        let name: &'static str = Box::leak(format!("shells_delta_{delta:.0e}").into_boxed_str());
        add(
            name,
            "clustered roots: spheres of radius 1 and 1 + δ",
            scene_from(
                &small(
                    &format!("(x^2+y^2+z^2-1)*(x^2+y^2+z^2-{r2})"),
                    "[camera]\neye = [0, 0, 3]\n[clip]\nradius = 1.2",
                ),
                name,
            ),
            CPU,
            GPU,
        );
    }
    add(
        "plane_cut_by_the_clip_sphere",
        "roots at the ends of the clip interval",
        scene_from(
            &small(
                "z",
                "[camera]\neye = [0, -4, 3]\nup = [0, 0, 1]\n[clip]\nradius = 1",
            ),
            "plane",
        ),
        CPU,
        GPU,
    );
    add(
        "camera_on_the_surface",
        "eye on the unit sphere: a root at depth 0, before the near plane",
        scene_from(
            &small(
                "x^2+y^2+z^2-1",
                "[camera]\neye = [0, 0, 1]\ntarget = [0, 0, 0]\nfov_y_deg = 60\n[clip]\nradius = 2",
            ),
            "on_surface",
        ),
        CPU,
        GPU,
    );
    add(
        "camera_inside",
        "eye inside a closed surface",
        scene_from(
            &small(
                "x^2+y^2+z^2-1",
                "[camera]\neye = [0.2, 0, 0]\ntarget = [1, 0, 0]\nfov_y_deg = 90\n[clip]\nradius = 2",
            ),
            "inside",
        ),
        CPU,
        GPU,
    );
    let torus = "(x^2+y^2+z^2+0.84)^2-4*(x^2+y^2)";
    add(
        "torus_far_away",
        "placement: translated by (1000, 0, 0), the camera following",
        scene_from(
            &small(
                "((x-1000)^2+y^2+z^2+0.84)^2-4*((x-1000)^2+y^2)",
                "[camera]\neye = [1000, -3.5, 2]\ntarget = [1000, 0, 0]\nup = [0, 0, 1]\n[clip]\ncenter = [1000, 0, 0]\nradius = 1.6",
            ),
            "far",
        ),
        // Expanded about the world origin, f would have terms of 1e12 that cancel to O(1)
        // near the surface (f64 kept about 4 digits, depth p99 8e-4 under scaling, and the
        // f64 polish made GPU depth worse, p99 4.3e-4). Scenes are expanded about the bounding
        // sphere's centre, so this case meets the default bounds.
        CPU,
        GPU,
    );
    add(
        "zoom_on_a_node",
        "a 0.01° field of view on a node of the Cayley cubic",
        scene_from(
            "[surface]\nequation = \"4*(x^2+y^2+z^2)+16*x*y*z-1\"\n[camera]\neye = [-3.5, -2.5, -1.5]\ntarget = [-0.5, -0.5, -0.5]\nfov_y_deg = 0.01\n[clip]\nradius = 1.8\n[image]\nwidth = 48\nheight = 48\n",
            "zoom",
        ),
        CPU,
        GPU,
    );
    add(
        "torus_scaled",
        "the torus (scaling is checked on every case)",
        scene_from(
            &small(
                torus,
                "[camera]\neye = [0, -3.5, 2]\nup = [0, 0, 1]\n[clip]\nradius = 1.6",
            ),
            "torus",
        ),
        CPU,
        GPU,
    );
    add(
        "g_cubed_times_h",
        "non-reduced: g³·h with g a sphere and h a plane (g³ changes sign)",
        scene_from(
            &small(
                "(x^2+y^2+z^2-1)^3*(z-0.3)",
                "[camera]\neye = [0, -3, 2]\nup = [0, 0, 1]\n[clip]\nradius = 1.5",
            ),
            "g3h",
        ),
        // g³ has a triple root on g's sheet: rounding δ of the coefficients moves it by about
        // (6δ/|p‴|)^(1/3), i.e. (1e-13)^(1/3) ≈ 5e-5 in f64 (measured: scaling f moves
        // depth by p99 6.4e-5) and (1e-5)^(1/3) ≈ 2e-2 in f32.
        Bounds {
            mask: 0.5,
            depth_p99: 2e-4,
        },
        Bounds {
            mask: 1.0,
            depth_p99: 5e-2,
        },
    );
    add(
        "two_planes",
        "degenerate: z² = 1/4",
        scene_from(
            &small(
                "z^2-0.25",
                "[camera]\neye = [0, -4, 2]\nup = [0, 0, 1]\n[clip]\nradius = 1",
            ),
            "planes",
        ),
        CPU,
        GPU,
    );
    add(
        "no_real_points",
        "degenerate: x²+y²+z²+1 > 0 everywhere",
        scene_from(&small("x^2+y^2+z^2+1", "[clip]\nradius = 1"), "empty"),
        CPU,
        GPU,
    );
    out
}

/// Pixels whose hit status differs from all 8 neighbours.
fn speckles(frame: &Frame) -> Vec<usize> {
    let (w, h) = (frame.width as usize, frame.height as usize);
    let mut out = Vec::new();
    for r in 1..h.saturating_sub(1) {
        for p in 1..w.saturating_sub(1) {
            let hit = |rr: usize, pp: usize| frame.flags[rr * w + pp].hit();
            let me = hit(r, p);
            let mut all_differ = true;
            for dr in [0, 1, 2] {
                for dp in [0, 1, 2] {
                    if (dr, dp) != (1, 1) && hit(r + dr - 1, p + dp - 1) == me {
                        all_differ = false;
                    }
                }
            }
            if all_differ {
                out.push(r * w + p);
            }
        }
    }
    out
}

/// The per-frame checks that do not depend on the case's bounds; returns the isolated
/// speckles the reference does not have.
fn check_frame(name: &str, what: &str, frame: &Frame, reference: &Frame, cap: u32) -> Vec<usize> {
    for i in 0..frame.pixel_count() {
        let z = frame.depth[i];
        let n = frame.normal[i];
        assert!(
            !z.is_nan() && n.iter().all(|x| x.is_finite()),
            "{name} {what}: NaN at {i}"
        );
        if frame.flags[i].hit() {
            assert!(z.is_finite(), "{name} {what}: hit with depth {z} at {i}");
            let len = n.iter().map(|x| x * x).sum::<f32>();
            assert!(
                (len - 1.0).abs() < 1e-3,
                "{name} {what}: normal {n:?} at {i}"
            );
        } else {
            assert!(z == f32::INFINITY, "{name} {what}: miss with depth {z}");
        }
        assert!(
            frame.iterations[i] <= cap,
            "{name} {what}: {} iterations",
            frame.iterations[i]
        );
    }
    let theirs = speckles(reference);
    speckles(frame)
        .into_iter()
        .filter(|i| !theirs.contains(i))
        .collect()
}

/// [`check_frame`], and no speckles.
fn check_clean(name: &str, what: &str, frame: &Frame, reference: &Frame, cap: u32) {
    let new = check_frame(name, what, frame, reference, cap);
    assert!(
        new.is_empty(),
        "{name} {what}: isolated speckles at {new:?}"
    );
}

fn within(name: &str, what: &str, e: &ErrorStats, b: Bounds) {
    assert!(
        e.mask_percent <= b.mask && e.depth_p99 <= b.depth_p99,
        "{name} {what}: mask {:.3}% (≤ {}), depth p99 {:.2e} (≤ {:.0e})",
        e.mask_percent,
        b.mask,
        e.depth_p99,
        b.depth_p99
    );
}

fn timed(f: impl Fn() -> Frame) -> (Frame, f64) {
    f();
    let t = Instant::now();
    let frame = f();
    (frame, t.elapsed().as_secs_f64() * 1e3)
}

#[test]
fn hard_cases_stay_within_their_bounds() {
    let ctx = testing::context_or_skip("hard_cases_stay_within_their_bounds");
    let renderers = ctx.as_ref().map(|c| {
        let f32_only = RendererOptions {
            polish: false,
            ..RendererOptions::gpu_only()
        };
        (
            Renderer::new(c, RendererOptions::default()).expect("shaders compile"),
            Renderer::new(c, f32_only).expect("shaders compile"),
            Renderer::new(c, RendererOptions::gpu_only()).expect("shaders compile"),
        )
    });
    println!(
        "| case | stresses | cpu f64: mask %, depth p99, ms | cpu fast path | gpu f32: mask %, depth p99, ms | gpu f32 + f64 polish | gpu default (auto f64) |"
    );
    println!("|---|---|---|---|---|---|---|");
    let fmt =
        |e: &ErrorStats, ms: f64| format!("{:.2}, {:.1e}, {ms:.1}", e.mask_percent, e.depth_p99);
    // GPU bounds are checked after the whole table is printed.
    let mut deferred = Vec::new();
    for case in cases() {
        let s = &case.scene;
        let name = case.name;
        let fr = s.frustum().expect("view");
        let reference = render_cpu(&accuracy::reference_scene(s)).expect("reference");
        let cap = s.render.max_iterations;
        let (cpu, cpu_ms) = timed(|| render_cpu(s).expect("cpu"));
        check_clean(name, "cpu", &cpu, &reference, cap);
        let e_cpu = accuracy::compare(&cpu, &reference, &fr);
        within(name, "cpu", &e_cpu, case.cpu);
        // c·f: the same picture to within the case's bounds (rounding of G differs, so at high
        // degree roots move within the conditioning).
        for c in [1e-8, 1e8] {
            let mut scaled = s.clone();
            scaled.polynomial = scaled.polynomial.scaled(c);
            let f = render_cpu(&scaled).expect("cpu");
            check_clean(name, "cpu c·f", &f, &reference, cap);
            within(
                name,
                &format!("cpu f·{c:e}"),
                &accuracy::compare(&f, &reference, &fr),
                case.cpu,
            );
        }
        // The CPU fast path (packets, f32 search by default, f64 proofs and polish)
        // within the same bounds as the reference.
        let (fast, fast_ms) = timed(|| surfcast_core::render_fast(s).expect("fast"));
        check_clean(name, "cpu fast", &fast, &reference, cap);
        let e_fast = accuracy::compare(&fast, &reference, &fr);
        within(name, "cpu fast", &e_fast, case.cpu);
        let mut row = format!(
            "| {name} | {} | {} | {} |",
            case.stresses,
            fmt(&e_cpu, cpu_ms),
            fmt(&e_fast, fast_ms)
        );
        if let Some((auto, f32_only, polished)) = &renderers {
            let (g32, ms32) = timed(|| f32_only.render(s).expect("gpu"));
            let (g64, ms64) = timed(|| polished.render(s).expect("gpu"));
            let (ga, msa) = timed(|| auto.render(s).expect("gpu"));
            // Plain f32 and the polish may speckle (the table counts it); the default, with
            // its automatic f64 fallback, must not.
            let s32 = check_frame(name, "gpu f32", &g32, &reference, cap).len();
            let s64 = check_frame(name, "gpu polish", &g64, &reference, cap).len();
            check_clean(name, "gpu default", &ga, &reference, cap);
            let e_auto = accuracy::compare(&ga, &reference, &fr);
            deferred.push((name, e_auto, case.gpu));
            let remedy = if ga.remedy.is_some() {
                " (f64 fallback)"
            } else {
                ""
            };
            let speckled = |n: usize| {
                if n > 0 {
                    format!(", {n} speckles")
                } else {
                    String::new()
                }
            };
            row += &format!(
                " {}{} | {}{} | {}{remedy} |",
                fmt(&accuracy::compare(&g32, &reference, &fr), ms32),
                speckled(s32),
                fmt(&accuracy::compare(&g64, &reference, &fr), ms64),
                speckled(s64),
                fmt(&e_auto, msa)
            );
        }
        println!("{row}");
    }
    for (name, e, bounds) in deferred {
        within(name, "gpu default", &e, bounds);
    }
}

/// Clustered roots: the first hit is the outer shell (radius 1 + δ), checked against exact
/// ray–sphere intersection; f32 loses the outer shell from some δ on, f64 never in the range.
#[test]
fn clustered_shells_hit_the_outer_one_first() {
    for delta in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6] {
        let r = 1.0 + delta;
        let s = scene_from(
            &small(
                &format!("(x^2+y^2+z^2-1)*(x^2+y^2+z^2-{})", r * r),
                "[camera]\neye = [0, 0, 3]\n[clip]\nradius = 1.2",
            ),
            "shells",
        );
        let fr = s.frustum().expect("view");
        let frame = render_cpu(&s).expect("cpu");
        let mut worst: f64 = 0.0;
        for row in 0..s.height {
            for p in 0..s.width {
                let i = frame.index(p, row);
                let d = fr.direction(fr.u_of_column(p), fr.v_of_row(row));
                // |e + z d|² = r²: the nearer root z.
                let (a, b, c) = (d.dot(d), 2.0 * d.dot(fr.eye), fr.eye.dot(fr.eye) - r * r);
                let disc = b * b - 4.0 * a * c;
                if disc < 0.0 {
                    continue;
                }
                let z = (-b - disc.sqrt()) / (2.0 * a);
                if !frame.flags[i].hit() {
                    // Only rays grazing the outer shell may miss.
                    assert!(disc < 1e-3 * b * b, "δ {delta:e}: missed pixel {i}");
                    continue;
                }
                worst = worst.max((f64::from(frame.depth[i]) - z).abs() / (fr.z_far - fr.z_near));
            }
        }
        // The two shells are δ apart in depth: the error must stay far below that, down to the
        // f32 storage of depth (2e-7 of the range).
        let bound = (delta / (fr.z_far - fr.z_near) / 10.0).max(2e-7);
        assert!(worst < bound, "δ {delta:e}: worst {worst:e}");
    }
}

/// Non-reduced equations: f = g² has no sign change anywhere. Its control polygons may still
/// dip below zero near the double root, so knot insertion draws part of the sheet (accepted as
/// an even zero where |p| is at rounding level) and misses the rest; the singularity effect
/// (|g| + ‖∇g‖ small, and both vanish on g's sheet) reveals all of it.
#[test]
fn squared_sheets_are_revealed_by_the_singularity_effect() {
    let plain = scene_from(&small("x^2+y^2+z^2-1", "[clip]\nradius = 1.5"), "g");
    let squared = scene_from(&small("(x^2+y^2+z^2-1)^2", "[clip]\nradius = 1.5"), "g2");
    let with_effect = scene_from(
        &small(
            "(x^2+y^2+z^2-1)^2",
            "[clip]\nradius = 1.5\n[effects]\nsingularities = true",
        ),
        "g2s",
    );
    let disc = render_cpu(&plain).expect("cpu");
    let partial = render_cpu(&squared).expect("cpu");
    let sphere: Vec<usize> = (0..disc.pixel_count())
        .filter(|&i| disc.flags[i].hit())
        .collect();
    let drawn = (0..partial.pixel_count())
        .filter(|&i| partial.flags[i].hit())
        .count();
    let on_sheet = sphere.iter().filter(|&&i| partial.flags[i].hit()).count();
    assert_eq!(drawn, on_sheet, "g²: every pixel drawn is on g's sheet");
    assert!(
        drawn < sphere.len(),
        "g²: the root finder alone does not draw all of it"
    );
    let revealed = render_cpu(&with_effect).expect("cpu");
    let shown = sphere
        .iter()
        .filter(|&&i| revealed.flags[i].hit() || revealed.flags[i].has(PixelFlags::SINGULAR))
        .count();
    println!(
        "g²: {drawn} of the sphere's {} pixels drawn by the root finder, {shown} with the singularity effect",
        sphere.len()
    );
    assert!(
        shown * 20 >= sphere.len() * 19,
        "{shown} of {}",
        sphere.len()
    );
}

/// Degenerate input: a constant equation and a clip sphere behind the camera are errors
/// naming the problem.
#[test]
fn degenerate_input_is_an_error() {
    let d = SceneDescription::from_toml("[surface]\nequation = \"1\"", "constant").expect("toml");
    let e = Scene::new(d, "constant").expect_err("constant");
    assert!(e.to_string().contains("constant"), "{e}");
    let d = SceneDescription::from_toml(
        "[surface]\nequation = \"x\"\n[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 10]\n[clip]\nradius = 1",
        "behind",
    )
    .expect("toml");
    let e = Scene::new(d, "behind").expect_err("behind the camera");
    assert!(e.to_string().contains("behind the camera"), "{e}");
}
