//! The reference renderer against answers computed without the view frustum form: analytic
//! ray-sphere intersections, and an independent dense-sampling + bisection search on f itself.

use surfcast_core::scene::SceneDescription;
use surfcast_core::{Frame, RootFinder, Scene, gallery, render_cpu};

fn small(name: &str, size: u32) -> Scene {
    let mut d = gallery::description(name).expect("gallery scene");
    d.image.width = Some(size);
    d.image.height = Some(size);
    Scene::new(d, name).expect("valid")
}

/// First zero of f along the ray of pixel (p, r) inside the clip sphere, found without the
/// VFF: f(e + z D) sampled at `steps` points of the clipped depth interval, the first sign
/// change refined by 60 bisections. Returns the forward depth, or `None`.
fn independent_first_hit(scene: &Scene, p: u32, r: u32, steps: usize) -> Option<f64> {
    let fr = scene.frustum().expect("valid view");
    let (u, v) = (fr.u_of_column(p), fr.v_of_row(r));
    let (w0, w1) = fr.clip_interval(u, v)?;
    let (z0, z1) = (fr.depth(w0), fr.depth(w1));
    let d = fr.direction(u, v);
    let f = |z: f64| scene.polynomial.eval((fr.eye + d * z).to_array());
    let mut prev_z = z0;
    let mut prev = f(z0);
    if prev == 0.0 {
        return Some(z0);
    }
    for s in 1..=steps {
        let z = z0 + (z1 - z0) * s as f64 / steps as f64;
        let val = f(z);
        if val == 0.0 || (val > 0.0) != (prev > 0.0) {
            let (mut lo, mut hi) = (prev_z, z);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if (f(mid) > 0.0) == (prev > 0.0) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            return Some(0.5 * (lo + hi));
        }
        prev_z = z;
        prev = val;
    }
    None
}

struct Comparison {
    pixels: usize,
    mask_mismatches: usize,
    worst_depth_error: f64,
}

fn compare_with_independent(scene: &Scene, frame: &Frame) -> Comparison {
    let fr = scene.frustum().expect("valid view");
    let mut c = Comparison {
        pixels: 0,
        mask_mismatches: 0,
        worst_depth_error: 0.0,
    };
    for r in 0..frame.height {
        for p in 0..frame.width {
            let i = frame.index(p, r);
            let reference = independent_first_hit(scene, p, r, 4000);
            let got = frame.flags[i].hit().then(|| f64::from(frame.depth[i]));
            c.pixels += 1;
            match (reference, got) {
                (Some(a), Some(b)) => {
                    let e = (a - b).abs() / (fr.z_far - fr.z_near);
                    c.worst_depth_error = c.worst_depth_error.max(e);
                }
                (None, None) => {}
                _ => c.mask_mismatches += 1,
            }
        }
    }
    c
}

#[test]
fn sphere_matches_analytic_intersections() {
    // Unit sphere seen from distance 4 at 65x65: the central pixel's ray is fwd exactly.
    let mut d = SceneDescription::from_equation("x^2+y^2+z^2-1");
    d.camera.eye = Some([0.0, 0.0, 4.0]);
    d.clip.radius = Some(1.5);
    d.image.width = Some(65);
    d.image.height = Some(65);
    let scene = Scene::new(d, "sphere").expect("valid");
    let frame = render_cpu(&scene).expect("render");
    let fr = scene.frustum().expect("valid view");
    let mut hits = 0;
    for r in 0..65 {
        for p in 0..65 {
            let i = frame.index(p, r);
            let dir = fr.direction(fr.u_of_column(p), fr.v_of_row(r));
            // |e + z D|^2 = 1: a z^2 + 2 b z + c = 0.
            let (a, b, c) = (dir.dot(dir), dir.dot(fr.eye), fr.eye.dot(fr.eye) - 1.0);
            let disc = b * b - a * c;
            if disc.abs() < 1e-9 {
                continue; // tangent within rounding: either answer is right
            }
            assert_eq!(frame.flags[i].hit(), disc > 0.0, "pixel ({p}, {r})");
            if disc > 0.0 {
                hits += 1;
                let z = (-b - disc.sqrt()) / a;
                // f32 storage of depth ≈ 4: 2.4e-7 absolute; the f64 root is 1e-9 in w.
                assert!(
                    (f64::from(frame.depth[i]) - z).abs() < 1e-6,
                    "depth at ({p}, {r})"
                );
                let n = (fr.eye + dir * z).to_array();
                for k in 0..3 {
                    assert!((f64::from(frame.normal[i][k]) - n[k]).abs() < 1e-5);
                }
                assert!(!frame.flags[i].back(), "outside of a sphere is its front");
            } else {
                assert_eq!(frame.depth[i], f32::INFINITY);
            }
        }
    }
    // The statistics add up: every ray inside the clip sphere was searched once.
    let searched = (0..65u32)
        .flat_map(|r| (0..65u32).map(move |p| (p, r)))
        .filter(|&(p, r)| {
            fr.clip_interval(fr.u_of_column(p), fr.v_of_row(r))
                .is_some()
        })
        .count() as u64;
    assert_eq!(frame.stats.rays_searched, searched);
    assert_eq!(
        frame.stats.hits,
        frame.flags.iter().filter(|f| f.hit()).count() as u64
    );
    assert_eq!(
        frame.stats.total_iterations,
        frame.iterations.iter().map(|&i| u64::from(i)).sum::<u64>()
    );
    let centre = frame.index(32, 32);
    assert!((f64::from(frame.depth[centre]) - 3.0).abs() < 1e-6);
    assert!(hits > 500, "{hits} hits");
}

#[test]
fn camera_inside_a_sphere_sees_its_back_side() {
    let mut d = SceneDescription::from_equation("x^2+y^2+z^2-1");
    d.camera.eye = Some([0.0, 0.0, 0.2]);
    d.camera.target = Some([0.0, 0.0, 0.0]);
    d.camera.fov_y_deg = Some(70.0);
    d.clip.radius = Some(1.5);
    d.image.width = Some(24);
    d.image.height = Some(24);
    let scene = Scene::new(d, "inside").expect("valid");
    let frame = render_cpu(&scene).expect("render");
    assert!(frame.flags.iter().all(|f| f.hit() && f.back()));
}

#[test]
fn gallery_scenes_match_an_independent_search() {
    // Dense sampling (4000 steps per ray) misses roots closer together than a step and the
    // VFF route misses tangential double roots; both are rare at 40x40, so a small fraction
    // of mask disagreements is allowed, and none in the smooth scenes.
    for (name, max_mismatch_fraction) in [
        ("sphere", 0.0),
        ("torus", 0.0),
        ("tangle_cube", 0.0),
        ("cayley_cubic", 0.005),
        ("kummer_quartic", 0.005),
        ("barth_sextic", 0.005),
        ("chmutov_octic", 0.01),
    ] {
        let scene = small(name, 40);
        let frame = render_cpu(&scene).expect("render");
        let c = compare_with_independent(&scene, &frame);
        let fraction = c.mask_mismatches as f64 / c.pixels as f64;
        assert!(
            fraction <= max_mismatch_fraction,
            "{name}: {} of {} pixels disagree on hit/miss",
            c.mask_mismatches,
            c.pixels
        );
        // Depth: tolerance 1e-9 in w, plus f32 storage (6e-8 relative of depths ≲ 10 radii).
        assert!(
            c.worst_depth_error < 1e-6,
            "{name}: depth error {} of the depth range",
            c.worst_depth_error
        );
    }
}

#[test]
fn root_finders_agree_on_the_gallery() {
    for name in ["torus", "cayley_cubic", "heart", "barth_sextic"] {
        let mut scenes = RootFinder::EXACT.map(|finder| {
            let mut s = small(name, 48);
            s.render.finder = finder;
            s.render.max_iterations = 1000;
            s
        });
        let range = {
            let fr = scenes[0].frustum().expect("valid view");
            fr.z_far - fr.z_near
        };
        let a = render_cpu(&scenes[0]).expect("render");
        for other in &scenes[1..] {
            let b = render_cpu(other).expect("render");
            let finder = other.render.finder.name();
            let mut disagreements = 0;
            for i in 0..a.pixel_count() {
                match (a.flags[i].hit(), b.flags[i].hit()) {
                    (true, true) => {
                        let e = f64::from((a.depth[i] - b.depth[i]).abs()) / range;
                        assert!(e < 1e-6, "{name}: {finder} differs by {e} at pixel {i}");
                    }
                    (false, false) => {}
                    _ => disagreements += 1,
                }
            }
            // Rays that graze the surface (a polygon sign change that refinement removes) may
            // end differently; they are at most a handful of pixels.
            assert!(
                disagreements <= 3,
                "{name}: {finder}: {disagreements} hit/miss disagreements"
            );
        }
        scenes[0].render.finder = RootFinder::KnotInsertion;
    }
}

#[test]
fn scaling_the_equation_changes_nothing() {
    let base = small("kummer_quartic", 32);
    let reference = render_cpu(&base).expect("render");
    for s in [1e-6, 1e6] {
        let mut scaled = base.clone();
        scaled.polynomial = base.polynomial.scaled(s);
        let frame = render_cpu(&scaled).expect("render");
        assert_eq!(frame.flags, reference.flags, "scale {s}");
        for (a, b) in frame.depth.iter().zip(&reference.depth) {
            assert!(
                a == b || (a - b).abs() < 1e-6 * a.abs(),
                "scale {s}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn only_the_part_inside_the_clip_sphere_is_drawn() {
    // The plane z = 0 seen obliquely, clipped by the unit sphere: a pixel hits exactly when
    // its ray meets the plane inside the unit disk.
    let mut d = SceneDescription::from_equation("z");
    d.camera.eye = Some([0.5, -2.0, 1.5]);
    d.camera.up = Some([0.0, 0.0, 1.0]);
    d.camera.fov_y_deg = Some(50.0);
    d.clip.radius = Some(1.0);
    d.image.width = Some(48);
    d.image.height = Some(40);
    let scene = Scene::new(d, "clipped plane").expect("valid");
    let frame = render_cpu(&scene).expect("render");
    let fr = scene.frustum().expect("valid view");
    let mut hits = 0;
    for r in 0..40 {
        for p in 0..48 {
            let dir = fr.direction(fr.u_of_column(p), fr.v_of_row(r));
            let z = -fr.eye.z / dir.z;
            let radius = (fr.eye + dir * z).length();
            if (radius - 1.0).abs() < 1e-6 {
                continue; // on the clip circle within rounding
            }
            let expected = z > 0.0 && radius < 1.0;
            let i = frame.index(p, r);
            assert_eq!(frame.flags[i].hit(), expected, "pixel ({p}, {r})");
            if expected {
                hits += 1;
                assert!((f64::from(frame.depth[i]) - z).abs() < 1e-5);
            }
        }
    }
    assert!(hits > 100, "{hits}");
}
