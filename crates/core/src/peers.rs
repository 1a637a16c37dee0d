//! A scene as the established renderers read it: a script for surf (the renderer behind the
//! original SURFER) and a POV-Ray 3.7 scene, same surface, camera, clip sphere and size, for
//! side-by-side comparisons (`benches/examples/compare_peers.rs`).
//!
//! **surf.** Its screen coordinates are (x right, y up, z towards the viewer); the eye is at
//! (0, 0, spec_z), central projection onto the plane z = 0, whose visible part is
//! [−10, 10]² sampled at pixel centres, x = −10 + 20 (p + ½)/W (measured with surf 1.0.6: a
//! disc of radius 5 at z = 0 covers columns 128..=383 of 512). surfcast samples pixel p at
//! u = p/(W − 1), the half-extent h = D tan(fov_y/2) at distance D spanning the outer pixel
//! centres, so the two grids coincide when surf's half-extent is H = h W/(W − 1): surf units
//! are k = 10/H times surfcast's, the eye is at spec_z = k D, and the surface is written in
//! surf's screen coordinates through `poly u, v, w` (world = (x right + y up − z fwd)/k,
//! as SURFER writes its rotations). The camera must look at the clip sphere's centre (surf's
//! clip sphere is centred on the screen's origin) and the image must be square.
//!
//! **POV-Ray.** `poly { d, <coefficients> } sturm`, the coefficients in POV-Ray's order
//! (x's exponent from d down, then y's, then z's), clipped by the sphere, translated to its
//! centre, under a perspective camera at the same eye and target with
//! `right -x` (POV-Ray is left-handed) and the horizontal angle 2 atan(H/D) for the same
//! pixel-centre grid. The surface is flat white (ambient 1) on black, so its hit mask is
//! exact.

use std::fmt::Write as _;

use crate::poly::Polynomial;
use crate::scene::Scene;

/// Why a scene cannot be written for a peer renderer.
#[derive(Debug, thiserror::Error)]
pub enum PeerError {
    #[error("the peers' scenes need a square image (this one is {0}x{1})")]
    NotSquare(u32, u32),
    #[error("the peers' scenes need a clip sphere (this scene clips with a box or not at all)")]
    NotASphere,
    #[error("surf needs the camera to look at the clip sphere's centre")]
    OffCentre,
    #[error(transparent)]
    View(#[from] crate::camera::ViewError),
}

/// How the scene's view maps onto surf's screen: surf units per scene unit, the eye's
/// distance to the screen plane (scene units) and the half-extent of the view there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeerView {
    pub k: f64,
    pub distance: f64,
    /// H: the half-width of the image plane at `distance` from pixel edge to edge.
    pub half_extent: f64,
    /// The scene's frustum (coordinates centred on the clip sphere).
    pub frustum: crate::camera::Frustum,
}

/// The mapping of [`PeerView`] for `scene`.
pub fn peer_view(scene: &Scene) -> Result<PeerView, PeerError> {
    if scene.width != scene.height {
        return Err(PeerError::NotSquare(scene.width, scene.height));
    }
    if !matches!(scene.clip_shape, crate::camera::ClipShape::Sphere) {
        return Err(PeerError::NotASphere);
    }
    let f = scene.frustum()?;
    // Frustum coordinates put the clip centre at the origin.
    let distance = -f.eye.dot(f.fwd);
    let axis_point = f.eye + f.fwd * distance;
    if axis_point.length() > 1e-9 * f.clip.radius.max(1.0) {
        return Err(PeerError::OffCentre);
    }
    let w = f64::from(scene.width);
    let half_extent = distance * f.ty * w / (w - 1.0);
    Ok(PeerView {
        k: 10.0 / half_extent,
        distance,
        half_extent,
        frustum: f,
    })
}

/// A float as both peers parse it: plain decimal, 17 significant digits.
fn number(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let digits = (16 - x.abs().log10().floor() as i32).clamp(0, 60) as usize;
    let s = format!("{x:.digits$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" { "0".into() } else { s }
}

/// f as an expression in the variables `names` (surf syntax: `*`, `^`).
fn expression(f: &Polynomial, names: [&str; 3]) -> String {
    let mut out = String::new();
    for t in f.terms() {
        let c = t.coefficient;
        out.push_str(if c < 0.0 { " - " } else { " + " });
        out.push_str(&number(c.abs()));
        for (name, e) in names.iter().zip(t.exponents) {
            if e > 0 {
                let _ = write!(out, "*{name}^{e}");
            }
        }
    }
    if out.is_empty() {
        return "0".into();
    }
    out.trim_start_matches(" + ").to_string()
}

/// A surf script that renders `scene` into the PPM file `image`.
pub fn surf_script(scene: &Scene, image: &str) -> Result<String, PeerError> {
    let view = peer_view(scene)?;
    let f = view.frustum;
    let k = view.k;
    let mut s = String::new();
    let _ = writeln!(s, "// {} for surf, written by surfcast", scene.origin);
    let _ = writeln!(s, "width = {};\nheight = {};", scene.width, scene.height);
    let _ = writeln!(
        s,
        "perspective = central;\nspec_z = {};",
        number(k * view.distance)
    );
    // world = (x right + y up - z fwd) / k, in the coordinates f is expanded in.
    let back = f.fwd * -1.0;
    for (name, i) in [("u", 0), ("v", 1), ("w", 2)] {
        let c = |v: crate::Vec3| number(v.to_array()[i] / k);
        let _ = writeln!(
            s,
            "poly {name} = {}*x + ({})*y + ({})*z;",
            c(f.right),
            c(f.up),
            c(back)
        );
    }
    let _ = writeln!(s, "clip = sphere;\nradius = {};", number(k * f.clip.radius));
    let _ = writeln!(
        s,
        "surface = {};",
        expression(&scene.polynomial, ["u", "v", "w"])
    );
    let _ = writeln!(
        s,
        "draw_surface;\nfilename = \"{image}\";\ncolor_file_format = ppm;\nsave_color_image;"
    );
    Ok(s)
}

/// f's coefficients in POV-Ray's `poly` order for `order` ≥ deg f: for i from the order down
/// to 0, j from order − i down to 0, k from order − i − j down to 0, the coefficient of
/// x^i y^j z^k.
pub fn povray_coefficients(f: &Polynomial, order: u32) -> Vec<f64> {
    let mut out = Vec::new();
    for i in (0..=order).rev() {
        for j in (0..=order - i).rev() {
            for k in (0..=order - i - j).rev() {
                let c = f
                    .terms()
                    .iter()
                    .find(|t| t.exponents == [i, j, k])
                    .map_or(0.0, |t| t.coefficient);
                out.push(c);
            }
        }
    }
    out
}

/// A POV-Ray 3.7 scene of `scene`: the surface flat white on black (an exact hit mask).
pub fn povray_scene(scene: &Scene) -> Result<String, PeerError> {
    let view = peer_view(scene)?;
    let f = view.frustum;
    let c = f.world_origin;
    let v3 = |v: crate::Vec3| format!("<{}, {}, {}>", number(v.x), number(v.y), number(v.z));
    let eye = f.eye + c;
    let target = f.eye + f.fwd * view.distance + c;
    let angle = 2.0 * (view.half_extent / view.distance).atan().to_degrees();
    // POV-Ray's poly starts at order 2: a plane is written with zero quadratic terms.
    let order = scene.polynomial.degree().max(2);
    let coefficients: Vec<String> = povray_coefficients(&scene.polynomial, order)
        .into_iter()
        .map(number)
        .collect();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "// {} for POV-Ray 3.7, written by surfcast",
        scene.origin
    );
    let _ = writeln!(s, "#version 3.7;\nglobal_settings {{ assumed_gamma 1.0 }}");
    let _ = writeln!(s, "background {{ rgb 0 }}");
    let _ = writeln!(
        s,
        "camera {{\n  perspective\n  location {}\n  sky {}\n  up y\n  right -x\n  angle {}\n  look_at {}\n}}",
        v3(eye),
        v3(f.up),
        number(angle),
        v3(target)
    );
    let _ = writeln!(
        s,
        "poly {{\n  {order},\n  <{}>\n  sturm\n  clipped_by {{ sphere {{ <0, 0, 0>, {} }} }}\n  pigment {{ rgb 1 }}\n  finish {{ ambient 1 diffuse 0 }}\n  translate {}\n}}",
        coefficients.join(", "),
        number(f.clip.radius),
        v3(c)
    );
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn povray_order_lists_every_monomial_once_as_its_documentation_says() {
        // POV-Ray's quadric order: x², xy, xz, x, y², yz, y, z², z, 1.
        let f = Polynomial::from_terms([
            ([2, 0, 0], 1.0),
            ([1, 1, 0], 2.0),
            ([1, 0, 1], 3.0),
            ([1, 0, 0], 4.0),
            ([0, 2, 0], 5.0),
            ([0, 1, 1], 6.0),
            ([0, 1, 0], 7.0),
            ([0, 0, 2], 8.0),
            ([0, 0, 1], 9.0),
            ([0, 0, 0], 10.0),
        ]);
        assert_eq!(
            povray_coefficients(&f, 2),
            [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0]
        );
        let g = Polynomial::random_dense(6, 3);
        assert_eq!(povray_coefficients(&g, 6).len(), 7 * 8 * 9 / 6);
    }

    #[test]
    fn surf_screen_points_land_on_the_scene_rays() {
        // The surf screen point of pixel p's centre, mapped back through u, v, w, lies on
        // surfcast's ray of pixel p at the plane through the clip centre.
        let mut d = crate::gallery::description("cayley_cubic").expect("gallery");
        d.image.width = Some(64);
        d.image.height = Some(64);
        let scene = Scene::new(d, "t").expect("valid");
        let view = peer_view(&scene).expect("square, centred");
        let f = view.frustum;
        for (p, r) in [(0u32, 0u32), (63, 0), (17, 40), (63, 63)] {
            let w = 64.0;
            let xs = -10.0 + 20.0 * (f64::from(p) + 0.5) / w;
            let ys = 10.0 - 20.0 * (f64::from(r) + 0.5) / w;
            let world = (f.right * xs + f.up * ys) * (1.0 / view.k);
            let dir = f.direction(f.u_of_column(p), f.v_of_row(r));
            let on_ray = f.eye + dir * view.distance;
            assert!((world - on_ray).length() < 1e-9, "pixel ({p}, {r})");
        }
    }

    #[test]
    fn numbers_are_plain_decimals_that_round_trip() {
        for x in [1.0, -2.5, 1e-7, 123456.789, 2.618033988749895, -0.000123] {
            let s = number(x);
            assert!(!s.contains('e'), "{s}");
            let back: f64 = s.parse().expect("parses");
            assert!((back - x).abs() <= 1e-15 * x.abs(), "{x} -> {s}");
        }
    }
}
