//! Host-side mirrors of the structs in `shaders/shared/layout.wgsl`.
//!
//! Every struct here is `#[repr(C)]` and [`Pod`], uses only 4-byte scalars and 16-byte
//! `[f32; 4]` vectors (no vec3 in buffers), and must match its WGSL twin field for field; the
//! test `layouts_match_naga` checks the sizes against naga's layout of the parsed shader.

use bytemuck::{Pod, Zeroable};
use surfcast_core::poly::Polynomial;
use surfcast_core::scene::Scene;
use surfcast_core::shade::{LightSource, Material, ResolvedLight, srgb_to_linear};
use surfcast_core::{ClipShape, Frustum};

/// Largest degree the kernels' fixed arrays hold; `shaders/shared/layout.wgsl` repeats it.
pub const MAX_DEGREE: u32 = 32;
/// Lights the shading uniform holds (`MAX_LIGHTS` in WGSL), as many as a scene may have.
pub const MAX_LIGHTS: usize = 8;

/// Floats per column of `Resource::Columns` for `n` = d + 1 coefficients: H_p's n² values
/// padded to whole vec4s, so that the fused pass loads a column four floats at a time (on
/// llvmpipe a per-lane storage load of a vec4 costs about what 2.5 single floats do).
/// Twin of `column_stride` in `shaders/shared/layout.wgsl`.
pub fn column_stride(n: u32) -> u32 {
    (n * n).next_multiple_of(4)
}

/// Floats per row of `Resource::RowBasis` (B_j^d(v_r), j ≤ d, for `n` = d + 1), padded to
/// whole vec4s for the same reason as [`column_stride`]. Twin of `row_basis_stride` in
/// `shaders/shared/layout.wgsl`.
pub fn row_basis_stride(n: u32) -> u32 {
    n.next_multiple_of(4)
}

/// `RootOut.status` bits.
pub const STATUS_SEARCHED: u32 = 1;
pub const STATUS_HIT: u32 = 2;
pub const STATUS_CONVERGED: u32 = 4;

/// The shading passes write each pixel's flags word with its root record's status from bit
/// `RECORD_SHIFT` and its iterations (saturated at 21 bits, above the scene's cap) from bit
/// `ITERATIONS_SHIFT`, above the `PixelFlags` byte, so that a frame's readback needs no root
/// records (`record_bits` in shaders/shared/layout.wgsl).
pub const RECORD_SHIFT: u32 = 8;
pub const ITERATIONS_SHIFT: u32 = 11;
// The flags word holds every iteration count a scene allows (record_bits saturates beyond).
const _: () = assert!(surfcast_core::scene::MAX_ITERATION_CAP < 1 << (32 - ITERATIONS_SHIFT));

/// The root record (status and iterations; w is not kept) that a flags word carries.
pub fn record_of_flags(flags: u32) -> RootOut {
    RootOut {
        w: 0.0,
        iterations: flags >> ITERATIONS_SHIFT,
        status: (flags >> RECORD_SHIFT) & 7,
        _pad: 0,
    }
}

/// Must match `View` in shaders/shared/layout.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct View {
    pub eye: [f32; 4],
    pub fwd: [f32; 4],
    pub right: [f32; 4],
    pub up: [f32; 4],
    /// Centre in xyz, radius in w.
    pub clip: [f32; 4],
    pub tx: f32,
    pub ty: f32,
    pub z_near: f32,
    pub z_far: f32,
    pub width: u32,
    pub height: u32,
    pub row_offset: u32,
    pub tile_rows: u32,
    pub degree: u32,
    pub term_count: u32,
    pub max_iterations: u32,
    pub light_count: u32,
    pub tolerance: f32,
    /// Packed RGBA8 of the background, red in the lowest byte.
    pub background: u32,
    /// Singularity test: ε · max|g_ijk| and ε (surfcast_core::effects); 0 when disabled.
    pub singular_threshold: f32,
    pub singular_epsilon: f32,
    /// Packed RGBA8 highlight of singular pixels.
    pub singular_rgba: u32,
    /// Antialiasing: neighbouring normals with n1·n2 below this are an edge.
    pub crease_cos: f32,
    /// Depth cueing: share of the fog colour at the far plane, packed sRGB fog colour.
    pub fog_density: f32,
    pub fog_rgba: u32,
    /// Clip box corners in xyz (`clip_kind` 1).
    pub clip_min: [f32; 4],
    pub clip_max: [f32; 4],
    /// [`ClipShape::code`]: 0 sphere, 1 box, 2 none.
    pub clip_kind: u32,
    /// Transparency: most layers per pixel.
    pub layers: u32,
    /// Shadow rays start this far (world units) off their surface.
    pub shadow_bias: f32,
    /// Steps of sign marching.
    pub marching_steps: u32,
    /// What the image shows ([`surfcast_core::frame::ViewMode::code`]).
    pub view_mode: u32,
    /// Empty-space skipping: each tile's bounds are widened by this (absolute).
    pub cull_margin: f32,
    /// 1 where a pass other than the fused coefficients-clip-roots pass reads the ray
    /// coefficients (`graph::ray_coefficients_read`): only then does the fused pass store
    /// them.
    pub keep_coefficients: u32,
    pub _pad: u32,
}

fn vec4(v: surfcast_core::Vec3, w: f64) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, w as f32]
}

/// A clip box's lowest or highest corner (zero for other shapes).
fn box_corner(frustum: &Frustum, high: bool) -> [f32; 4] {
    match frustum.shape {
        ClipShape::Box { min, max } => vec4(if high { max } else { min }, 0.0),
        _ => [0.0; 4],
    }
}

impl View {
    /// The view of a whole frame (`row_offset` 0, `tile_rows` = height).
    pub fn new(frustum: &Frustum, degree: u32) -> View {
        View {
            eye: vec4(frustum.eye, 1.0),
            fwd: vec4(frustum.fwd, 0.0),
            right: vec4(frustum.right, 0.0),
            up: vec4(frustum.up, 0.0),
            clip: vec4(frustum.clip.center, frustum.clip.radius),
            tx: frustum.tx as f32,
            ty: frustum.ty as f32,
            z_near: frustum.z_near as f32,
            z_far: frustum.z_far as f32,
            width: frustum.width,
            height: frustum.height,
            row_offset: 0,
            tile_rows: frustum.height,
            degree,
            term_count: 0,
            max_iterations: 0,
            light_count: 0,
            tolerance: 0.0,
            background: 0,
            singular_threshold: 0.0,
            singular_epsilon: 0.0,
            singular_rgba: 0,
            crease_cos: 0.0,
            fog_density: 0.0,
            fog_rgba: 0,
            clip_min: box_corner(frustum, false),
            clip_max: box_corner(frustum, true),
            clip_kind: frustum.shape.code(),
            layers: 1,
            shadow_bias: (surfcast_core::shadows::SHADOW_BIAS * frustum.clip.radius) as f32,
            marching_steps: surfcast_core::roots::DEFAULT_MARCHING_STEPS,
            view_mode: 0,
            cull_margin: 0.0,
            keep_coefficients: 0,
            _pad: 0,
        }
    }
}

/// Must match `RootOut` in shaders/shared/layout.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct RootOut {
    /// Frustum coordinate w of the hit (meaningful when `status` has [`STATUS_HIT`]).
    pub w: f32,
    pub iterations: u32,
    pub status: u32,
    pub _pad: u32,
}

impl RootOut {
    pub fn searched(&self) -> bool {
        self.status & STATUS_SEARCHED != 0
    }
    pub fn hit(&self) -> bool {
        self.status & STATUS_HIT != 0
    }
    pub fn converged(&self) -> bool {
        self.status & STATUS_CONVERGED != 0
    }
}

/// Must match `Term` in shaders/shared/layout.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Term {
    pub coefficient: f32,
    pub x: u32,
    pub y: u32,
    pub z: u32,
}

/// f's monomials for the shading kernel. A zero polynomial gets one zero term, so that the
/// buffer is never empty.
pub fn terms(f: &Polynomial) -> Vec<Term> {
    let mut out: Vec<Term> = f
        .terms()
        .iter()
        .map(|t| Term {
            coefficient: t.coefficient as f32,
            x: t.exponents[0],
            y: t.exponents[1],
            z: t.exponents[2],
        })
        .collect();
    if out.is_empty() {
        out.push(Term::zeroed());
    }
    out
}

/// Must match `Material` in shaders/shared/layout.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct MaterialUniform {
    /// Linear-light base colour in rgb, alpha (transparency) in w.
    pub color: [f32; 4],
    pub ambient: f32,
    pub diffuse: f32,
    pub specular: f32,
    pub shininess: f32,
}

impl From<&Material> for MaterialUniform {
    fn from(m: &Material) -> Self {
        let [r, g, b] = srgb_to_linear(m.color);
        MaterialUniform {
            color: [r as f32, g as f32, b as f32, m.alpha as f32],
            ambient: m.ambient as f32,
            diffuse: m.diffuse as f32,
            specular: m.specular as f32,
            shininess: m.shininess as f32,
        }
    }
}

/// Must match `Light` in shaders/shared/layout.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct LightUniform {
    /// A directional light's unit direction towards it (w = 0), or a point light's position
    /// (w = 1).
    pub direction: [f32; 4],
    /// Linear radiance; w = 1 when the light casts shadows.
    pub radiance: [f32; 4],
}

/// Must match `Shading` in shaders/shared/layout.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Shading {
    pub front: MaterialUniform,
    pub back: MaterialUniform,
    pub lights: [LightUniform; MAX_LIGHTS],
}

impl Shading {
    /// The scene's materials and its lights resolved for `frustum` (at most [`MAX_LIGHTS`],
    /// which scene validation enforces).
    pub fn new(scene: &Scene, lights: &[ResolvedLight]) -> Shading {
        let mut out = Shading {
            front: (&scene.front).into(),
            back: (&scene.back).into(),
            lights: [LightUniform::zeroed(); MAX_LIGHTS],
        };
        for (slot, l) in out.lights.iter_mut().zip(lights) {
            let [r, g, b] = l.radiance;
            *slot = LightUniform {
                direction: match l.source {
                    LightSource::Directional(d) => vec4(d, 0.0),
                    LightSource::Point(p) => vec4(p, 1.0),
                },
                radiance: [r as f32, g as f32, b as f32, f32::from(u8::from(l.shadows))],
            };
        }
        out
    }
}

/// Image rows one invocation of the fused pass works on (`RAY_ROWS` in
/// `shaders/shared/layout.wgsl`): the rays of one column in consecutive rows, which share the
/// column's data H_p. On llvmpipe each invocation's loads of H_p ((d + 1)² floats, a vec4
/// at a time) were most of the pass's time outside the search. Measured there (Barth sextic,
/// 512², fused pass minima): 13.1–13.9 ms with 2 rows, 11.2 with 4, 10.1–10.7 with 8; 4
/// keeps a 1024² frame at 262k invocations for GPUs that need them to fill their cores.
pub const RAY_ROWS: u32 = 4;

/// The columns of each group of [`RAY_ROWS`] consecutive rows (the last group may be
/// shorter) that the fused pass runs on: the smallest range holding every member row's
/// columns, `None` where no row has any. A ray in its group's range but outside its own
/// row's is outside the clip region (`Frustum::row_columns`), so the fused pass finds its
/// interval empty, as the cleared one is.
pub fn ray_groups(rows: &[Option<std::ops::Range<u32>>]) -> Vec<Option<std::ops::Range<u32>>> {
    rows.chunks(RAY_ROWS as usize)
        .map(|group| {
            group
                .iter()
                .flatten()
                .fold(None, |hull: Option<std::ops::Range<u32>>, c| {
                    Some(match hull {
                        Some(h) => h.start.min(c.start)..h.end.max(c.end),
                        None => c.clone(),
                    })
                })
        })
        .collect()
}

/// The span table of `shaders/shared/ray_spans.wgsl` for a tile whose rows (the renderer's
/// row groups, [`ray_groups`]) have the columns `rows`: per row r the entries on the rows
/// above it (then all of them), per row its first column, and per workgroup of 64 entries the
/// row of its first. Returns the entries' count.
pub fn ray_spans(rows: &[Option<std::ops::Range<u32>>], out: &mut Vec<u32>) -> u32 {
    let r = rows.len();
    out.clear();
    let mut total = 0u32;
    for columns in rows {
        out.push(total);
        total += columns.as_ref().map_or(0, |c| c.len() as u32);
    }
    out.push(total);
    out.extend(rows.iter().map(|c| c.as_ref().map_or(0, |c| c.start)));
    // Workgroup g starts at ray 64 g: the row whose rays hold it.
    let mut row = 0;
    for g in 0..total.div_ceil(64) {
        while out[row + 1] <= 64 * g {
            row += 1;
        }
        out.push(row as u32);
    }
    debug_assert_eq!(out.len(), 2 * r + 1 + total.div_ceil(64) as usize);
    total
}

/// The workgroup counts of 64 invocations for `count` items, as `list_dispatch` in
/// `shaders/shared/list_args.wgsl` writes them for an indirect dispatch: split into rows when
/// one row of workgroups would exceed 65535 (item i of a kernel is `list_index`).
pub fn list_dispatch(count: u32) -> (u32, u32) {
    let groups = count.div_ceil(64);
    let rows = groups.div_ceil(65535).max(1);
    (groups.div_ceil(rows), rows)
}

/// Packs RGBA8 into one u32, red in the lowest byte (the order the shading kernel writes).
pub fn pack_rgba8(c: [u8; 4]) -> u32 {
    u32::from_le_bytes(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `span_pixel` of `shaders/shared/ray_spans.wgsl`, step for step.
    fn span_pixel(spans: &[u32], rows: usize, i: u32) -> (u32, u32) {
        let mut r = spans[2 * rows + 1 + (i / 64) as usize] as usize;
        while spans[r + 1] <= i {
            r += 1;
        }
        (spans[rows + 1 + r] + (i - spans[r]), r as u32)
    }

    /// The kernel's walk over the table visits every column of every row's range once, row
    /// by row, and nothing else: rows without columns, rows shorter and longer than a
    /// workgroup, a workgroup ending on a row's end, an empty tile.
    #[test]
    fn ray_spans_enumerate_the_rows_columns() {
        let tiles: Vec<Vec<Option<std::ops::Range<u32>>>> = vec![
            vec![
                None,
                Some(3..9),
                None,
                Some(0..200),
                Some(5..6),
                None,
                Some(10..74),
            ],
            vec![Some(0..64), Some(0..64), Some(7..71)],
            (0..50)
                .map(|r| (r % 3 != 0).then(|| r..r + 2 * r))
                .collect(),
            vec![None, None],
        ];
        let mut spans = Vec::new();
        for rows in tiles {
            let total = ray_spans(&rows, &mut spans);
            let expected: Vec<(u32, u32)> = rows
                .iter()
                .enumerate()
                .flat_map(|(r, c)| c.clone().into_iter().flatten().map(move |p| (p, r as u32)))
                .collect();
            assert_eq!(total as usize, expected.len());
            let walked: Vec<(u32, u32)> = (0..total)
                .map(|i| span_pixel(&spans, rows.len(), i))
                .collect();
            assert_eq!(walked, expected, "{rows:?}");
            // Each group's range is the hull of its rows' ranges.
            let groups = ray_groups(&rows);
            assert_eq!(groups.len(), rows.len().div_ceil(RAY_ROWS as usize));
            for (g, hull) in groups.iter().enumerate() {
                let ranges: Vec<_> = rows[g * RAY_ROWS as usize..]
                    .iter()
                    .take(RAY_ROWS as usize)
                    .flatten()
                    .collect();
                match hull {
                    None => assert!(ranges.is_empty(), "{rows:?} {g}"),
                    Some(h) => {
                        assert!(ranges.iter().all(|c| h.start <= c.start && c.end <= h.end));
                        assert!(ranges.iter().any(|c| c.start == h.start));
                        assert!(ranges.iter().any(|c| c.end == h.end));
                    }
                }
            }
            let (x, y) = list_dispatch(total);
            assert!(u64::from(x) * u64::from(y) * 64 >= u64::from(total) && x <= 65535);
        }
        // Past 65535 workgroups the dispatch takes rows, as list_args.wgsl's does.
        assert_eq!(list_dispatch(64 * 65535), (65535, 1));
        assert_eq!(list_dispatch(64 * 65535 + 1), (32768, 2));
        assert_eq!(list_dispatch(0), (0, 1));
    }
}
