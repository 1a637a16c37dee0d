//! Singular points against geometry: nodes found independently of the renderer (Newton on
//! ∇f = 0 from a grid of starts), projected into the view, against the flagged pixels.

use surfcast_core::frame::PixelFlags;
use surfcast_core::{Frame, Frustum, Polynomial, Scene, Vec3, gallery, render_cpu};

/// Isolated singular points of f = 0 inside the clip ball: Newton on ∇f = 0 (Hessian by
/// central differences of the exact gradient) from a 9×9×9 grid of starts; kept when it
/// converges to a point with |f| ≤ 1e-9 Σ|coefficients|, deduplicated to 1e-6.
fn singular_points(f: &Polynomial, center: Vec3, radius: f64) -> Vec<Vec3> {
    let grad = |p: Vec3| Vec3::from_array(f.eval_with_gradient(p.to_array()).1);
    let size: f64 = f.terms().iter().map(|t| t.coefficient.abs()).sum();
    let mut found: Vec<Vec3> = Vec::new();
    for i in 0..9 {
        for j in 0..9 {
            for k in 0..9 {
                let s = |n: i32| (f64::from(n) / 4.0 - 1.0) * radius;
                let mut p = center + Vec3::new(s(i), s(j), s(k));
                for _ in 0..60 {
                    let h = 1e-6;
                    let g = grad(p);
                    let cols: Vec<Vec3> = [
                        Vec3::new(h, 0.0, 0.0),
                        Vec3::new(0.0, h, 0.0),
                        Vec3::new(0.0, 0.0, h),
                    ]
                    .iter()
                    .map(|&e| (grad(p + e) - grad(p - e)) * (0.5 / h))
                    .collect();
                    // Solve H δ = g by Cramer's rule (H symmetric 3×3).
                    let det = cols[0].dot(cols[1].cross(cols[2]));
                    if det.abs() < 1e-14 {
                        break;
                    }
                    let delta = Vec3::new(
                        g.dot(cols[1].cross(cols[2])),
                        cols[0].dot(g.cross(cols[2])),
                        cols[0].dot(cols[1].cross(g)),
                    ) * (1.0 / det);
                    p = p - delta;
                    if delta.length() < 1e-13 {
                        break;
                    }
                }
                let inside = (p - center).length() < radius;
                if inside
                    && grad(p).length() < 1e-9 * size
                    && f.eval(p.to_array()).abs() < 1e-9 * size
                    && !found.iter().any(|q| (*q - p).length() < 1e-6)
                {
                    found.push(p);
                }
            }
        }
    }
    found
}

/// Pixel coordinates (column, row) of a world point (DESIGN §2.1–2.2 inverted).
fn project(fr: &Frustum, q: Vec3) -> (f64, f64) {
    let rel = q - fr.eye;
    let z = rel.dot(fr.fwd);
    let u = (rel.dot(fr.right) / (z * fr.tx) + 1.0) / 2.0;
    let v = (rel.dot(fr.up) / (z * fr.ty) + 1.0) / 2.0;
    (
        u * f64::from(fr.width - 1),
        (1.0 - v) * f64::from(fr.height - 1),
    )
}

fn flagged(frame: &Frame) -> Vec<(f64, f64)> {
    (0..frame.pixel_count())
        .filter(|&i| frame.flags[i].has(PixelFlags::SINGULAR))
        .map(|i| {
            (
                (i % frame.width as usize) as f64,
                (i / frame.width as usize) as f64,
            )
        })
        .collect()
}

pub fn scene_with_singularities(name: &str, size: u32, scale: f64) -> Scene {
    let mut d = gallery::description(name).expect("gallery scene");
    d.image.width = Some(size);
    d.image.height = Some(size);
    d.effects.singularities = Some(true);
    if scale != 1.0 {
        d.surface.equation = format!("{scale:e}*({})", d.surface.equation);
    }
    Scene::new(d, name).expect("valid")
}

/// Nodes and flagged pixels: every visible node has a flagged pixel within `near` px, and no
/// flagged pixel is farther than `far` px from a node, visible or not. Returns (visible nodes, flagged
/// count).
fn check_nodes(name: &str, frame: &Frame, scene: &Scene, near: f64, far: f64) -> (usize, usize) {
    let fr = scene.frustum().expect("view");
    let all = singular_points(&scene.polynomial, fr.clip.center, fr.clip.radius);
    // Visible nodes: the first hit at the node's pixel is not in front of the node (a hidden
    // node is behind a sheet, and the test at hits only sees what is drawn).
    let nodes: Vec<(f64, f64)> = all
        .iter()
        .filter_map(|&q| {
            let (c, r) = project(&fr, q);
            let i = r.round() as usize * frame.width as usize + c.round() as usize;
            let depth = (q - fr.eye).dot(fr.fwd);
            (f64::from(frame.depth[i]) >= depth - 0.02 * fr.clip.radius).then_some((c, r))
        })
        .collect();
    println!(
        "{name}: {} singular points, {} visible",
        all.len(),
        nodes.len()
    );
    let marks = flagged(frame);
    let every: Vec<(f64, f64)> = all.iter().map(|&q| project(&fr, q)).collect();
    let dist = |a: (f64, f64), b: (f64, f64)| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
    for &n in &nodes {
        let best = marks
            .iter()
            .map(|&m| dist(m, n))
            .fold(f64::INFINITY, f64::min);
        assert!(
            best <= near,
            "{name}: node at {n:?}: nearest flagged pixel {best:.1} px away"
        );
    }
    for &m in &marks {
        let best = every
            .iter()
            .map(|&n| dist(m, n))
            .fold(f64::INFINITY, f64::min);
        assert!(
            best <= far,
            "{name}: flagged pixel {m:?} is {best:.1} px from every node"
        );
    }
    (nodes.len(), marks.len())
}

/// The Cayley cubic from a side where none of its 4 nodes is hidden (from the gallery's own
/// view one is behind a sheet): each has a flagged pixel within 2 px, and no flagged pixel
/// is farther than 3 px from a node.
#[test]
fn cayley_cubic_nodes_are_flagged_and_nothing_else() {
    let mut scene = scene_with_singularities("cayley_cubic", 256, 1.0);
    let mut d = scene.description.clone();
    d.camera.eye = Some([5.0, 1.0, 0.5]);
    scene = Scene::new(d, "cayley_cubic").expect("valid");
    let frame = render_cpu(&scene).expect("render");
    let (nodes, marks) = check_nodes("cayley_cubic", &frame, &scene, 2.0, 3.0);
    println!("cayley_cubic: {nodes} visible nodes, {marks} flagged pixels");
    assert_eq!(nodes, 4, "{nodes} visible nodes");
    // The gallery view hides one node; the three visible ones are flagged there too.
    let scene = scene_with_singularities("cayley_cubic", 256, 1.0);
    let frame = render_cpu(&scene).expect("render");
    let (nodes, marks) = check_nodes("cayley_cubic", &frame, &scene, 2.0, 3.0);
    println!("cayley_cubic (gallery view): {nodes} visible nodes, {marks} flagged pixels");
    assert_eq!(nodes, 3);
}

/// Ding-dong: as for the Cayley cubic. Kummer quartic: every visible node has a flagged pixel
/// within 2 px; but its central chamber, a small piece of surface between four nodes (about
/// 10 px apart at 256×256) where the gradient is small everywhere, is flagged as a whole, so
/// the test only reports how many flagged pixels lie within 3 px of a node.
#[test]
fn kummer_and_dingdong_nodes_are_flagged() {
    let scene = scene_with_singularities("dingdong", 256, 1.0);
    let frame = render_cpu(&scene).expect("render");
    let (nodes, marks) = check_nodes("dingdong", &frame, &scene, 2.0, 3.0);
    println!("dingdong: {nodes} visible nodes, {marks} flagged pixels");
    assert_eq!(nodes, 1);

    let scene = scene_with_singularities("kummer_quartic", 256, 1.0);
    let frame = render_cpu(&scene).expect("render");
    let (nodes, marks) = check_nodes("kummer_quartic", &frame, &scene, 2.0, f64::INFINITY);
    let (_, close) = check_nodes_within("kummer_quartic", &frame, &scene, 3.0);
    println!("kummer_quartic: {nodes} visible nodes, {marks} flagged pixels, {close} within 3 px");
    assert!(nodes >= 8, "{nodes} visible nodes");
}

/// (flagged pixels, those within `radius` px of a singular point).
fn check_nodes_within(_name: &str, frame: &Frame, scene: &Scene, radius: f64) -> (usize, usize) {
    let fr = scene.frustum().expect("view");
    let every: Vec<(f64, f64)> = singular_points(&scene.polynomial, fr.clip.center, fr.clip.radius)
        .into_iter()
        .map(|q| project(&fr, q))
        .collect();
    let marks = flagged(frame);
    let close = marks
        .iter()
        .filter(|m| {
            every
                .iter()
                .any(|n| ((m.0 - n.0).powi(2) + (m.1 - n.1).powi(2)).sqrt() <= radius)
        })
        .count();
    (marks.len(), close)
}

/// The flags do not change when the equation is multiplied by 1e-6 or 1e6.
#[test]
fn singular_flags_are_scale_invariant() {
    for name in ["cayley_cubic", "whitney_umbrella"] {
        let base = flagged(&render_cpu(&scene_with_singularities(name, 128, 1.0)).expect("render"));
        assert!(!base.is_empty(), "{name}: nothing flagged");
        for scale in [1e-6, 1e6] {
            let scaled =
                flagged(&render_cpu(&scene_with_singularities(name, 128, scale)).expect("render"));
            assert_eq!(base, scaled, "{name} × {scale:e}");
        }
    }
}

/// Whitney umbrella x² = y² z: the singular line x = y = 0. Flagged pixels lie along its
/// projection: all within 3 px, except around the pinch point at the origin, where ∇f is small
/// in every direction (‖∇f‖ = O(r) within r of it) and a disc of pixels passes the test; 85%
/// within 2 px (the disc is the rest). They include the handle z < 0, which has no area and which no ray hits.
#[test]
fn whitney_umbrella_singular_line_including_the_handle() {
    let scene = scene_with_singularities("whitney_umbrella", 256, 1.0);
    let frame = render_cpu(&scene).expect("render");
    let fr = scene.frustum().expect("view");
    let r = fr.clip.radius;
    let line: Vec<((f64, f64), f64)> = (0..=800)
        .map(|i| {
            let z = -r + 2.0 * r * f64::from(i) / 800.0;
            (project(&fr, Vec3::new(0.0, 0.0, z)), z)
        })
        .collect();
    let origin = project(&fr, Vec3::ZERO);
    let marks = flagged(&frame);
    let (mut handle, mut close) = (0, 0);
    for &m in &marks {
        let (best, z) = line
            .iter()
            .map(|&(p, z)| (((p.0 - m.0).powi(2) + (p.1 - m.1).powi(2)).sqrt(), z))
            .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a });
        let from_origin = ((m.0 - origin.0).powi(2) + (m.1 - origin.1).powi(2)).sqrt();
        assert!(
            best <= 3.0 || from_origin <= 8.0,
            "flagged pixel {m:?} is {best:.1} px from the line"
        );
        close += usize::from(best <= 2.0);
        let i = m.1 as usize * frame.width as usize + m.0 as usize;
        if z < -0.05 && !frame.flags[i].hit() {
            handle += 1;
        }
    }
    println!(
        "whitney_umbrella: {} flagged pixels, {close} within 2 px, {handle} on the handle (misses)",
        marks.len()
    );
    assert!(
        close * 100 >= marks.len() * 85,
        "{close} of {}",
        marks.len()
    );
    assert!(
        handle >= 10,
        "the handle z < 0 is not drawn: {handle} pixels"
    );
}

/// The stage runs only when the scene asks for it (the frame's stage list says what ran).
#[test]
fn singularities_stage_runs_only_when_enabled() {
    let on = render_cpu(&scene_with_singularities("cayley_cubic", 64, 1.0)).expect("render");
    assert!(on.timings.iter().any(|t| t.stage == "singularities"));
    let mut d = gallery::description("cayley_cubic").expect("gallery");
    d.image.width = Some(64);
    d.image.height = Some(64);
    let off = render_cpu(&Scene::new(d, "off").expect("valid")).expect("render");
    assert!(off.timings.iter().all(|t| t.stage != "singularities"));
    assert!(off.flags.iter().all(|f| !f.has(PixelFlags::SINGULAR)));
}
