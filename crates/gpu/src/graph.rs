//! The frame graph: which passes a scene needs, in order, and what each reads and writes.
//!
//! [`plan`] builds the pass list from the scene — the core passes, then only the effects the
//! scene enables — and the renderer dispatches exactly that list. [`bindings`] is the one
//! table of each kernel's bindings: the renderer builds its bind groups from it, `surfcast
//! render --explain` prints it, and a test checks it against naga's reflection of the WGSL
//! (binding order, uniform / read-only / read-write).

use std::fmt;

use surfcast_core::frame::ViewMode;
use surfcast_core::scene::Scene;
use surfcast_core::{ClipShape, RootFinder};

use crate::shaders::{Kernel, SearchRole};

/// A buffer that passes share.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Resource {
    /// The `View` uniform (camera, tile, dials).
    View,
    /// The `Shading` uniform (materials, lights).
    Shading,
    /// The view frustum form G (f32).
    FrustumForm,
    ColumnBasis,
    RowBasis,
    /// H_p for every column.
    Columns,
    /// Ray polynomials, then (after clip) restricted to the clip interval.
    RayCoefficients,
    ClipIntervals,
    /// Root records: w, iterations, status.
    Roots,
    /// f's monomials (f32).
    Terms,
    /// The view and f's coefficients in f64 (polish).
    View64,
    Terms64,
    Image,
    Depth,
    Normals,
    Flags,
    EdgeCount,
    EdgeList,
    EdgeDispatch,
    BlendedEdges,
    /// The tile's rays that can meet the clip region, by group of `layout::RAY_ROWS` rows
    /// (written by the renderer from `Frustum::row_columns`; `shared/ray_spans.wgsl` has the
    /// layout): the fused pass runs on them only.
    RaySpans,
    /// The tile's hits, as a `PixelList`.
    HitList,
    /// The workgroup counts of the passes over the hit list.
    HitDispatch,
    /// Ω⁻¹ and the Chebyshev nodes of the shadow rays' interpolation.
    ShadowBasis,
    /// Per pixel, bit i: light i is blocked (zero unless the shadows pass ran).
    ShadowMask,
    /// Packed sRGB background of each image row (solid or gradient).
    Background,
    /// Searched rays, hits, capped searches, iteration total (lo, hi) and maximum.
    IterationStats,
    /// Each screen tile's w-range, (1, 0) for a tile no ray of which can hit; (0, 1)
    /// everywhere unless the tile bounds pass ran.
    TileRanges,
}

impl fmt::Display for Resource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self {
            Resource::View => "view",
            Resource::Shading => "shading",
            Resource::FrustumForm => "frustum_form",
            Resource::ColumnBasis => "column_basis",
            Resource::RowBasis => "row_basis",
            Resource::Columns => "columns",
            Resource::RayCoefficients => "ray_coefficients",
            Resource::ClipIntervals => "clip_intervals",
            Resource::Roots => "roots",
            Resource::Terms => "terms",
            Resource::View64 => "view_f64",
            Resource::Terms64 => "terms_f64",
            Resource::Image => "image",
            Resource::Depth => "depth",
            Resource::Normals => "normals",
            Resource::Flags => "flags",
            Resource::EdgeCount => "edge_count",
            Resource::EdgeList => "edge_list",
            Resource::EdgeDispatch => "edge_dispatch",
            Resource::BlendedEdges => "blended_edges",
            Resource::RaySpans => "ray_spans",
            Resource::HitList => "hit_list",
            Resource::HitDispatch => "hit_dispatch",
            Resource::ShadowBasis => "shadow_basis",
            Resource::ShadowMask => "shadow_mask",
            Resource::Background => "background",
            Resource::IterationStats => "iteration_stats",
            Resource::TileRanges => "tile_ranges",
        };
        f.write_str(name)
    }
}

/// How a pass uses a binding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    Uniform,
    Read,
    ReadWrite,
}

use Access::ReadWrite;
use Resource as R;

/// The bindings of `kernel`'s group 0, in binding order (its entry in the kernel table,
/// [`crate::shaders::KERNELS`]); must match the WGSL (a test checks it against naga's
/// reflection).
pub fn bindings(kernel: Kernel) -> &'static [(Resource, Access)] {
    kernel.info().bindings
}

/// One pass of a frame and why it runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Pass {
    pub kernel: Kernel,
    /// Once per frame (else once per tile).
    pub per_frame: bool,
    /// Dispatched indirectly, sized on the GPU.
    pub indirect: bool,
    pub reason: &'static str,
    /// The scene's settings the pass reads beyond what earlier passes wrote, as text. Two
    /// frames whose plans agree in kernel and inputs up to pass i share everything those
    /// passes wrote; [`crate::FrameCache`] re-runs from the first pass where they differ.
    pub inputs: String,
}

impl Pass {
    fn new(kernel: Kernel, reason: &'static str, inputs: String) -> Pass {
        Pass {
            kernel,
            per_frame: false,
            indirect: matches!(
                kernel.info().dispatch,
                crate::shaders::Dispatch::Indirect(_)
            ),
            reason,
            inputs,
        }
    }

    /// What the pass reads: its uniform and read-only bindings, and what it updates.
    pub fn reads(&self) -> impl Iterator<Item = Resource> + '_ {
        bindings(self.kernel)
            .iter()
            .filter(|(r, a)| *a != ReadWrite || updates(self.kernel, *r))
            .map(|(r, _)| *r)
    }

    /// What the pass writes.
    pub fn writes(&self) -> impl Iterator<Item = Resource> + '_ {
        bindings(self.kernel)
            .iter()
            .filter(|(_, a)| *a == ReadWrite)
            .map(|(r, _)| *r)
    }
}

/// Whether `kernel` appends to the list `list` (edges, rays, hits) by its atomic count.
pub(crate) fn appends_to(kernel: Kernel, list: Resource) -> bool {
    matches!(list, R::EdgeCount | R::HitList) && updates(kernel, list)
}

/// Read-write bindings that a kernel also reads (updates in place) rather than only writes.
fn updates(kernel: Kernel, r: Resource) -> bool {
    matches!(
        (kernel, r),
        (Kernel::Clip, R::RayCoefficients)
            | (Kernel::Polish, R::Roots)
            | (Kernel::Singular, R::Image | R::Flags)
            | (Kernel::Fog, R::Image)
            | (Kernel::EdgeDetect, R::EdgeCount)
            | (Kernel::HitList, R::HitList)
            | (Kernel::Search(SearchRole::Fused, _), R::HitList)
            | (Kernel::IterationStats, R::IterationStats)
            | (Kernel::AntialiasResolve, R::Image)
    )
}

/// The passes of a frame of `scene`, in order: the core passes, the hit list, the f64 polish
/// where the device has f64 (`polish`), shadows before shading when a light casts them,
/// shading (misses, then hits), transparency after it, then exactly the post effects the scene enables (singularities, fog,
/// antialiasing: antialiasing last, so that it blends the final colours). With `cull`, the
/// tile bounds pass (empty-space skipping) runs before the ray coefficients. The searches
/// are the scene's finder's as it stands (`Renderer::plan` gives a scene that names none the
/// renderer's default search).
pub fn plan(scene: &Scene, polish: bool, cull: bool) -> Vec<Pass> {
    plan_shaped(scene, scene.render.finder, polish, cull, false)
}

/// [`plan`], with the searches of `finder` (in place of the scene's: see
/// `RendererOptions::default_finder`) and `fused`: the ray coefficients, clip and roots
/// passes as one kernel over the rows' spans, which appends the hits itself
/// (`RendererOptions::fused_roots`).
pub fn plan_shaped(
    scene: &Scene,
    finder: RootFinder,
    polish: bool,
    cull: bool,
    fused: bool,
) -> Vec<Pass> {
    // Everything the frustum form, the ray polynomials and their roots depend on.
    let geometry = format!(
        "{:?}",
        (
            &scene.polynomial,
            &scene.camera,
            &scene.clip,
            &scene.clip_shape,
            (scene.width, scene.height),
            &scene.render,
            finder,
            polish,
            cull,
        )
    );
    let lit = format!(
        "{:?}",
        (
            &scene.lights,
            &scene.front,
            &scene.back,
            &scene.background,
            &scene.background_top,
        )
    );
    let e = &scene.effects;
    let mut passes = vec![
        Pass {
            per_frame: true,
            ..Pass::new(
                Kernel::ColumnCoefficients,
                "ray coefficients: per-column pass",
                geometry.clone(),
            )
        },
        Pass::new(
            Kernel::RayCoefficients,
            "ray coefficients: per-pixel pass",
            geometry.clone(),
        ),
        Pass::new(
            Kernel::Clip,
            match scene.clip_shape {
                ClipShape::Sphere => "clip sphere: interval and restriction",
                ClipShape::Box { .. } => "clip box: interval and restriction",
                ClipShape::None => "no clipping: the frustum between near and far",
            },
            geometry.clone(),
        ),
        Pass::new(Kernel::roots(finder), finder.name(), geometry.clone()),
    ];
    if fused {
        passes.truncate(1);
        passes.push(Pass::new(
            Kernel::fused(finder),
            "ray coefficients, clip and the roots in one kernel, on the columns of each row \
             group whose rays can meet the clip region, one column of a group an invocation",
            geometry.clone(),
        ));
    }
    if cull {
        passes.insert(
            1,
            Pass::new(
                Kernel::TileBounds,
                "empty-space skipping: tile w-ranges from the frustum form",
                geometry.clone(),
            ),
        );
    }
    // The passes that work on hits only (polish, shadows, the shading of hits, transparency)
    // run over a list of them (`hit_list.wgsl`; the fused pass makes the list as it finds
    // them).
    let lists: &[Kernel] = if fused {
        &[Kernel::HitArgs]
    } else {
        &[Kernel::HitList, Kernel::HitArgs]
    };
    for &kernel in lists {
        passes.push(Pass::new(
            kernel,
            "the polish, shadows, shading and transparency run on the hits only",
            geometry.clone(),
        ));
    }
    if polish {
        passes.push(Pass::new(
            Kernel::Polish,
            "the device has SHADER_F64: f64 root polish",
            geometry,
        ));
    }
    if scene.lights.iter().any(|l| l.shadows) {
        passes.push(Pass::new(
            Kernel::shadows(finder),
            "a light has shadows = true",
            format!("{:?}", scene.lights),
        ));
    }
    passes.push(Pass::new(Kernel::ShadeMisses, "shading", lit.clone()));
    passes.push(Pass::new(Kernel::Shade, "shading", lit.clone()));
    if e.transparency {
        passes.push(Pass::new(
            Kernel::layers(finder),
            "effects.transparency = true",
            format!("{lit} {}", e.layers),
        ));
    }
    if e.singularities {
        passes.push(Pass::new(
            Kernel::Singular,
            "effects.singularities = true",
            format!("{:?}", (e.singular_epsilon, e.singular_color)),
        ));
    }
    if e.fog {
        passes.push(Pass::new(
            Kernel::Fog,
            "effects.fog = true",
            format!("{:?}", (e.fog_density, e.fog_color, scene.background)),
        ));
    }
    if e.antialias {
        for kernel in [
            Kernel::EdgeDetect,
            Kernel::EdgeArgs,
            Kernel::Antialias,
            Kernel::AntialiasResolve,
        ] {
            passes.push(Pass::new(
                kernel,
                "effects.antialias = true",
                format!("{:?}", e.crease_cos),
            ));
        }
    }
    if scene.view_mode != ViewMode::Shaded {
        passes.push(Pass::new(
            Kernel::ViewMode,
            "image.mode shows a number behind the picture",
            format!("{:?}", scene.view_mode),
        ));
    }
    // The fused pass stores the ray coefficients only where a later pass reads them
    // (`View::keep_coefficients`), so whether one does is an input of the fused pass too.
    if ray_coefficients_read(&passes)
        && let Some(fused) = passes
            .iter_mut()
            .find(|p| matches!(p.kernel.search(), Some((_, SearchRole::Fused))))
    {
        fused.inputs.push_str(" (coefficients kept)");
    }
    passes
}

/// Whether a pass other than the fused coefficients-clip-roots pass reads the ray
/// coefficients: the separate clip and roots passes, transparency, singular points. Only
/// then does the fused pass store them (`View::keep_coefficients`) and does a frame
/// allocate their buffer, 4 (d + 1) bytes a pixel, the largest per-pixel buffer from d = 3.
pub fn ray_coefficients_read(passes: &[Pass]) -> bool {
    passes
        .iter()
        .filter(|p| !matches!(p.kernel.search(), Some((_, SearchRole::Fused))))
        .any(|p| p.reads().any(|r| r == Resource::RayCoefficients))
}

/// One line per pass: name, file, reads → writes, and the reason.
pub fn explain(passes: &[Pass]) -> Vec<String> {
    let list = |it: &mut dyn Iterator<Item = Resource>| {
        it.map(|r| r.to_string()).collect::<Vec<_>>().join(", ")
    };
    passes
        .iter()
        .map(|p| {
            format!(
                "{:<20} {:<31} reads {} -> writes {}{}{}; {}",
                p.kernel.pass(),
                p.kernel.file(),
                list(&mut p.reads()),
                list(&mut p.writes()),
                if p.per_frame { " (once per frame)" } else { "" },
                if p.indirect {
                    " (indirect dispatch)"
                } else {
                    ""
                },
                p.reason
            )
        })
        .collect()
}
