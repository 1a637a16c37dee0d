// Buffer layouts shared by all kernels. Must match crates/gpu/src/layout.rs (a test checks the
// sizes against naga's layout).

// Largest degree the kernels hold in their fixed arrays (= surfcast_core::MAX_DEGREE).
const MAX_DEGREE: u32 = 32u;
const MAX_COEFFS: u32 = 33u;
// Knot-insertion window: 3 (d + 1) coefficients (surfcast_core::roots::window_capacity) and
// d + 1 more knots than coefficients.
const WINDOW: u32 = 99u;
const WINDOW_KNOTS: u32 = 132u;
// Empty-space skipping: screen tiles of CULL_TILE × CULL_TILE pixels
// (surfcast_core::cull::TILE); one w-slice of the frustum form holds (d + 1)^2 coefficients.
const CULL_TILE: u32 = 8u;
const TILE_SLICE: u32 = 1089u;
const F32_EPSILON: f32 = 1.1920929e-7;
// Image rows one invocation of the fused pass works on: the rays of one column in
// consecutive rows, which share its column data (surfcast_gpu::layout::RAY_ROWS).
const RAY_ROWS: u32 = 4u;

// Degree specialisation: 0 means "read the degree from View at run time"; a pipeline
// created for one degree sets it, so that loop bounds are constants the compiler can unroll.
override DEGREE: u32 = 0u;

// The camera, clip sphere, image tile and root-finder dials (DESIGN §2).
struct View {
    eye: vec4<f32>,
    fwd: vec4<f32>,
    right: vec4<f32>,
    up: vec4<f32>,
    // Centre in xyz, radius in w.
    clip: vec4<f32>,
    tx: f32,
    ty: f32,
    z_near: f32,
    z_far: f32,
    width: u32,
    height: u32,
    // First image row of this tile and its number of rows.
    row_offset: u32,
    tile_rows: u32,
    degree: u32,
    term_count: u32,
    max_iterations: u32,
    light_count: u32,
    tolerance: f32,
    background: u32,
    // Singularity test: ε · max|g_ijk| and ε (surfcast_core::effects), 0 when disabled.
    singular_threshold: f32,
    singular_epsilon: f32,
    // Packed RGBA8 highlight of singular pixels.
    singular_rgba: u32,
    // Antialiasing: neighbouring normals with n1·n2 below this are an edge.
    crease_cos: f32,
    // Depth cueing: share of the fog colour at the far plane, and the packed sRGB fog colour.
    fog_density: f32,
    fog_rgba: u32,
    // Clip box corners in xyz (clip_kind = 1).
    clip_min: vec4<f32>,
    clip_max: vec4<f32>,
    // 0 sphere, 1 box, 2 none (shared/clip_region.wgsl).
    clip_kind: u32,
    // Transparency: most layers per pixel.
    layers: u32,
    // Shadow rays start this far (world units) off their surface.
    shadow_bias: f32,
    // Steps of sign marching.
    marching_steps: u32,
    // What the image shows (surfcast_core::frame::ViewMode::code); 0 the shaded surface.
    view_mode: u32,
    // Empty-space skipping: the bounds of each tile's restricted form are widened by this
    // (absolute; surfcast_core::cull).
    cull_margin: f32,
    // 1 where a later pass reads the ray coefficients (transparency, singular points): only
    // then does the fused pass store them.
    keep_coefficients: u32,
    _pad: u32,
}

// The w-range of the screen tile holding tile pixel `id` (tile_bounds.wgsl); (1, 0) when no
// ray of the tile can hit.
// Screen tiles are fixed in the image (from its top-left corner), whatever the row tiles: a
// row tile holds the screen-tile rows from its first row's down to its last row's.
fn tile_index(view: View, id: vec3<u32>) -> u32 {
    let across = (view.width + CULL_TILE - 1u) / CULL_TILE;
    let tile_row = (view.row_offset + id.y) / CULL_TILE - view.row_offset / CULL_TILE;
    return tile_row * across + id.x / CULL_TILE;
}

// One ray's root search (written by the roots kernels, read by shading and the readback).
struct RootOut {
    w: f32,
    iterations: u32,
    status: u32,
    _pad: u32,
}

const STATUS_SEARCHED: u32 = 1u;
const STATUS_HIT: u32 = 2u;
const STATUS_CONVERGED: u32 = 4u;

// The shading passes keep each pixel's root status (from bit RECORD_SHIFT) and iterations
// (from bit ITERATIONS_SHIFT, saturated) in its flags word above the PixelFlags byte, so that
// a frame's readback needs no root records. Twin: surfcast_gpu::layout::record_of_flags.
const RECORD_SHIFT: u32 = 8u;
const ITERATIONS_SHIFT: u32 = 11u;

fn record_bits(root: RootOut) -> u32 {
    return ((root.status & 7u) << RECORD_SHIFT) | (min(root.iterations, 0x1fffffu) << ITERATIONS_SHIFT);
}

// A monomial c x^i y^j z^k of f (for the normal at a hit).
struct Term {
    coefficient: f32,
    x: u32,
    y: u32,
    z: u32,
}

// Linear-light base colour in rgb, alpha (transparency) in w.
struct Material {
    color: vec4<f32>,
    ambient: f32,
    diffuse: f32,
    specular: f32,
    shininess: f32,
}

// direction: unit direction towards a directional light (w = 0) or a point light's position
// (w = 1), world space; radiance: linear radiance in xyz, w = 1 when the light casts shadows.
struct Light {
    direction: vec4<f32>,
    radiance: vec4<f32>,
}

const MAX_LIGHTS: u32 = 8u;

struct Shading {
    front: Material,
    back: Material,
    lights: array<Light, 8>,
}

fn degree_of(view: View) -> u32 {
    if DEGREE != 0u {
        return DEGREE;
    }
    return view.degree;
}

// Floats per column of `columns` (H_p, DESIGN §1.4): its (d + 1)^2 values padded to whole
// vec4s, so that the fused pass loads a column four floats at a time. Twin:
// surfcast_gpu::layout::column_stride.
fn column_stride(n: u32) -> u32 {
    return (n * n + 3u) / 4u * 4u;
}

// Floats per image row of `row_basis` (B_j^d(v_r), j ≤ d), padded to whole vec4s as columns
// are. Twin: surfcast_gpu::layout::row_basis_stride.
fn row_basis_stride(n: u32) -> u32 {
    return (n + 3u) / 4u * 4u;
}

// Whether invocation `id` (x = column, y = row within the tile) is a pixel of the tile.
fn in_tile(view: View, id: vec3<u32>) -> bool {
    return id.x < view.width && id.y < view.tile_rows;
}

// A list of tile pixels that a pass works on (the rays to search, `ray_list.wgsl`; the hits,
// `hit_list.wgsl`): the count, then the first `count` entries of `pixels` are tile pixel
// indices (row * width + column), in no particular order.
struct PixelList {
    count: u32,
    pixels: array<u32>,
}

// The same, as the list kernels append to it.
struct PixelListOut {
    count: atomic<u32>,
    pixels: array<u32>,
}

// The list index of invocation `id` of a pass dispatched over a pixel list
// (`shared/list_args.wgsl`: `groups` workgroups of 64, in rows).
fn list_index(id: vec3<u32>, groups: vec3<u32>) -> u32 {
    return id.y * groups.x * 64u + id.x;
}

// The invocation id (x = column, y = row within the tile) of tile pixel `pixel`.
fn pixel_id(view: View, pixel: u32) -> vec3<u32> {
    return vec3<u32>(pixel % view.width, pixel / view.width, 0u);
}

// Frustum coordinates of image column p and row r (DESIGN §2.1).
fn u_of_column(view: View, p: u32) -> f32 {
    return f32(p) / f32(view.width - 1u);
}

fn v_of_row(view: View, r: u32) -> f32 {
    return 1.0 - f32(r) / f32(view.height - 1u);
}

// (u, v) of the tile pixel of invocation `id`.
fn tile_uv(view: View, id: vec3<u32>) -> vec2<f32> {
    return vec2<f32>(u_of_column(view, id.x), v_of_row(view, view.row_offset + id.y));
}

// D(u, v) = fwd + (2u - 1) tx right + (2v - 1) ty up (DESIGN §2.2).
fn direction(view: View, u: f32, v: f32) -> vec3<f32> {
    return view.fwd.xyz + ((2.0 * u - 1.0) * view.tx) * view.right.xyz
        + ((2.0 * v - 1.0) * view.ty) * view.up.xyz;
}
