//! The WGSL sources in `shaders/`, embedded at build time, and the `#import` preprocessor.
//!
//! A line `#import shared/NAME.wgsl` is replaced by that file (itself preprocessed), once per
//! kernel: a second import of the same file is dropped, so shared files may import each
//! other freely.

/// Every WGSL file, by its path under `shaders/`.
const SOURCES: &[(&str, &str)] = &[
    (
        "shared/layout.wgsl",
        include_str!("../../../shaders/shared/layout.wgsl"),
    ),
    (
        "shared/bernstein.wgsl",
        include_str!("../../../shaders/shared/bernstein.wgsl"),
    ),
    (
        "shared/roots.wgsl",
        include_str!("../../../shaders/shared/roots.wgsl"),
    ),
    (
        "shared/monomials.wgsl",
        include_str!("../../../shaders/shared/monomials.wgsl"),
    ),
    (
        "shared/hessian.wgsl",
        include_str!("../../../shaders/shared/hessian.wgsl"),
    ),
    (
        "shared/monomials64.wgsl",
        include_str!("../../../shaders/shared/monomials64.wgsl"),
    ),
    (
        "shared/root_search.wgsl",
        include_str!("../../../shaders/shared/root_search.wgsl"),
    ),
    (
        "shared/knot_insertion.wgsl",
        include_str!("../../../shaders/shared/knot_insertion.wgsl"),
    ),
    (
        "shared/bezier_subdivision.wgsl",
        include_str!("../../../shaders/shared/bezier_subdivision.wgsl"),
    ),
    (
        "shared/hybrid.wgsl",
        include_str!("../../../shaders/shared/hybrid.wgsl"),
    ),
    (
        "shared/sign_marching.wgsl",
        include_str!("../../../shaders/shared/sign_marching.wgsl"),
    ),
    (
        "shared/color.wgsl",
        include_str!("../../../shaders/shared/color.wgsl"),
    ),
    (
        "shared/lighting.wgsl",
        include_str!("../../../shaders/shared/lighting.wgsl"),
    ),
    (
        "shared/clip_region.wgsl",
        include_str!("../../../shaders/shared/clip_region.wgsl"),
    ),
    (
        "shared/pixel_coefficients.wgsl",
        include_str!("../../../shaders/shared/pixel_coefficients.wgsl"),
    ),
    (
        "shared/pixel_interval.wgsl",
        include_str!("../../../shaders/shared/pixel_interval.wgsl"),
    ),
    (
        "shared/shadows.wgsl",
        include_str!("../../../shaders/shared/shadows.wgsl"),
    ),
    (
        "shared/layers.wgsl",
        include_str!("../../../shaders/shared/layers.wgsl"),
    ),
    (
        "column_coefficients.wgsl",
        include_str!("../../../shaders/column_coefficients.wgsl"),
    ),
    (
        "ray_coefficients.wgsl",
        include_str!("../../../shaders/ray_coefficients.wgsl"),
    ),
    ("clip.wgsl", include_str!("../../../shaders/clip.wgsl")),
    (
        "roots_knot_insertion.wgsl",
        include_str!("../../../shaders/roots_knot_insertion.wgsl"),
    ),
    (
        "roots_bezier_subdivision.wgsl",
        include_str!("../../../shaders/roots_bezier_subdivision.wgsl"),
    ),
    (
        "roots_hybrid.wgsl",
        include_str!("../../../shaders/roots_hybrid.wgsl"),
    ),
    (
        "roots_sign_marching.wgsl",
        include_str!("../../../shaders/roots_sign_marching.wgsl"),
    ),
    (
        "shadows_hybrid.wgsl",
        include_str!("../../../shaders/shadows_hybrid.wgsl"),
    ),
    (
        "shadows_sign_marching.wgsl",
        include_str!("../../../shaders/shadows_sign_marching.wgsl"),
    ),
    (
        "layers_hybrid.wgsl",
        include_str!("../../../shaders/layers_hybrid.wgsl"),
    ),
    (
        "layers_sign_marching.wgsl",
        include_str!("../../../shaders/layers_sign_marching.wgsl"),
    ),
    ("polish.wgsl", include_str!("../../../shaders/polish.wgsl")),
    ("shade.wgsl", include_str!("../../../shaders/shade.wgsl")),
    (
        "shadows_knot_insertion.wgsl",
        include_str!("../../../shaders/shadows_knot_insertion.wgsl"),
    ),
    (
        "shadows_bezier_subdivision.wgsl",
        include_str!("../../../shaders/shadows_bezier_subdivision.wgsl"),
    ),
    (
        "layers_knot_insertion.wgsl",
        include_str!("../../../shaders/layers_knot_insertion.wgsl"),
    ),
    (
        "layers_bezier_subdivision.wgsl",
        include_str!("../../../shaders/layers_bezier_subdivision.wgsl"),
    ),
    (
        "singular.wgsl",
        include_str!("../../../shaders/singular.wgsl"),
    ),
    ("fog.wgsl", include_str!("../../../shaders/fog.wgsl")),
    ("edges.wgsl", include_str!("../../../shaders/edges.wgsl")),
    (
        "edge_args.wgsl",
        include_str!("../../../shaders/edge_args.wgsl"),
    ),
    (
        "antialias.wgsl",
        include_str!("../../../shaders/antialias.wgsl"),
    ),
    (
        "view_mode.wgsl",
        include_str!("../../../shaders/view_mode.wgsl"),
    ),
    (
        "fused_knot_insertion.wgsl",
        include_str!("../../../shaders/fused_knot_insertion.wgsl"),
    ),
    (
        "tile_bounds.wgsl",
        include_str!("../../../shaders/tile_bounds.wgsl"),
    ),
    (
        "roofline/fma.wgsl",
        include_str!("../../../shaders/roofline/fma.wgsl"),
    ),
    (
        "roofline/copy.wgsl",
        include_str!("../../../shaders/roofline/copy.wgsl"),
    ),
    (
        "iteration_stats.wgsl",
        include_str!("../../../shaders/iteration_stats.wgsl"),
    ),
    (
        "antialias_resolve.wgsl",
        include_str!("../../../shaders/antialias_resolve.wgsl"),
    ),
];

/// One compute kernel: a file under `shaders/` with entry point `main`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kernel {
    ColumnCoefficients,
    /// Empty-space skipping: each screen tile's w-range from the frustum form (unless the
    /// renderer's `cull` option is off).
    TileBounds,
    RayCoefficients,
    Clip,
    RootsKnotInsertion,
    RootsBezierSubdivision,
    RootsHybrid,
    RootsSignMarching,
    /// Needs `SHADER_F64`.
    Polish,
    /// Hard shadows, only when a light casts them, with the scene's root finder.
    ShadowsKnotInsertion,
    ShadowsBezierSubdivision,
    ShadowsHybrid,
    ShadowsSignMarching,
    Shade,
    /// Transparency, only when the scene enables it, with the scene's root finder.
    LayersKnotInsertion,
    LayersBezierSubdivision,
    LayersHybrid,
    LayersSignMarching,
    /// Only when the scene enables singularities.
    Singular,
    /// Depth cueing, only when the scene enables fog.
    Fog,
    /// The antialiasing passes, only when the scene enables antialiasing: edge detection and
    /// compaction, the indirect dispatch sizes, the blend, and its write-back.
    EdgeDetect,
    EdgeArgs,
    Antialias,
    AntialiasResolve,
    /// Depth, normals, iterations or flags as the image, only when the scene asks for them.
    ViewMode,
    /// Ray coefficients, clip and knot insertion in one kernel (`fused_roots`), instead of
    /// the three passes.
    FusedKnotInsertion,
    /// The root records' iteration statistics reduced on the GPU, only for frames drawn into
    /// a texture (whose records are not read back).
    IterationStats,
}

impl Kernel {
    pub const ALL: [Kernel; 27] = [
        Kernel::ColumnCoefficients,
        Kernel::TileBounds,
        Kernel::RayCoefficients,
        Kernel::Clip,
        Kernel::RootsKnotInsertion,
        Kernel::RootsBezierSubdivision,
        Kernel::RootsHybrid,
        Kernel::RootsSignMarching,
        Kernel::Polish,
        Kernel::ShadowsKnotInsertion,
        Kernel::ShadowsBezierSubdivision,
        Kernel::ShadowsHybrid,
        Kernel::ShadowsSignMarching,
        Kernel::Shade,
        Kernel::LayersKnotInsertion,
        Kernel::LayersBezierSubdivision,
        Kernel::LayersHybrid,
        Kernel::LayersSignMarching,
        Kernel::Singular,
        Kernel::Fog,
        Kernel::EdgeDetect,
        Kernel::EdgeArgs,
        Kernel::Antialias,
        Kernel::AntialiasResolve,
        Kernel::ViewMode,
        Kernel::FusedKnotInsertion,
        Kernel::IterationStats,
    ];

    /// The roots kernel of a finder.
    pub fn roots(finder: surfcast_core::RootFinder) -> Kernel {
        match finder {
            surfcast_core::RootFinder::KnotInsertion => Kernel::RootsKnotInsertion,
            surfcast_core::RootFinder::BezierSubdivision => Kernel::RootsBezierSubdivision,
            surfcast_core::RootFinder::Hybrid => Kernel::RootsHybrid,
            surfcast_core::RootFinder::SignMarching => Kernel::RootsSignMarching,
        }
    }

    /// The shadows kernel of a finder.
    pub fn shadows(finder: surfcast_core::RootFinder) -> Kernel {
        match finder {
            surfcast_core::RootFinder::KnotInsertion => Kernel::ShadowsKnotInsertion,
            surfcast_core::RootFinder::BezierSubdivision => Kernel::ShadowsBezierSubdivision,
            surfcast_core::RootFinder::Hybrid => Kernel::ShadowsHybrid,
            surfcast_core::RootFinder::SignMarching => Kernel::ShadowsSignMarching,
        }
    }

    /// The transparency kernel of a finder.
    pub fn layers(finder: surfcast_core::RootFinder) -> Kernel {
        match finder {
            surfcast_core::RootFinder::KnotInsertion => Kernel::LayersKnotInsertion,
            surfcast_core::RootFinder::BezierSubdivision => Kernel::LayersBezierSubdivision,
            surfcast_core::RootFinder::Hybrid => Kernel::LayersHybrid,
            surfcast_core::RootFinder::SignMarching => Kernel::LayersSignMarching,
        }
    }

    /// Whether this is a roots kernel (its workgroup shape is the renderer's
    /// `roots_workgroup`).
    pub fn is_roots(self) -> bool {
        matches!(
            self,
            Kernel::RootsKnotInsertion
                | Kernel::RootsBezierSubdivision
                | Kernel::RootsHybrid
                | Kernel::RootsSignMarching
        )
    }

    /// Whether the kernel uses f64 (WGSL `f64`, device feature `SHADER_F64`).
    pub fn needs_f64(self) -> bool {
        self == Kernel::Polish
    }

    /// The kernel's file under `shaders/`.
    pub fn file(self) -> &'static str {
        match self {
            Kernel::ColumnCoefficients => "column_coefficients.wgsl",
            Kernel::TileBounds => "tile_bounds.wgsl",
            Kernel::RayCoefficients => "ray_coefficients.wgsl",
            Kernel::Clip => "clip.wgsl",
            Kernel::RootsKnotInsertion => "roots_knot_insertion.wgsl",
            Kernel::RootsBezierSubdivision => "roots_bezier_subdivision.wgsl",
            Kernel::RootsHybrid => "roots_hybrid.wgsl",
            Kernel::RootsSignMarching => "roots_sign_marching.wgsl",
            Kernel::Polish => "polish.wgsl",
            Kernel::ShadowsKnotInsertion => "shadows_knot_insertion.wgsl",
            Kernel::ShadowsBezierSubdivision => "shadows_bezier_subdivision.wgsl",
            Kernel::ShadowsHybrid => "shadows_hybrid.wgsl",
            Kernel::ShadowsSignMarching => "shadows_sign_marching.wgsl",
            Kernel::Shade => "shade.wgsl",
            Kernel::LayersKnotInsertion => "layers_knot_insertion.wgsl",
            Kernel::LayersBezierSubdivision => "layers_bezier_subdivision.wgsl",
            Kernel::LayersHybrid => "layers_hybrid.wgsl",
            Kernel::LayersSignMarching => "layers_sign_marching.wgsl",
            Kernel::Singular => "singular.wgsl",
            Kernel::Fog => "fog.wgsl",
            Kernel::EdgeDetect => "edges.wgsl",
            Kernel::EdgeArgs => "edge_args.wgsl",
            Kernel::Antialias => "antialias.wgsl",
            Kernel::AntialiasResolve => "antialias_resolve.wgsl",
            Kernel::ViewMode => "view_mode.wgsl",
            Kernel::IterationStats => "iteration_stats.wgsl",
            Kernel::FusedKnotInsertion => "fused_knot_insertion.wgsl",
        }
    }

    /// The pass name used in timings.
    pub fn pass(self) -> &'static str {
        match self {
            Kernel::ColumnCoefficients => "column_coefficients",
            Kernel::TileBounds => "tile_bounds",
            Kernel::RayCoefficients => "ray_coefficients",
            Kernel::Clip => "clip",
            Kernel::RootsKnotInsertion
            | Kernel::RootsBezierSubdivision
            | Kernel::RootsHybrid
            | Kernel::RootsSignMarching => "roots",
            Kernel::Polish => "polish",
            Kernel::ShadowsKnotInsertion
            | Kernel::ShadowsBezierSubdivision
            | Kernel::ShadowsHybrid
            | Kernel::ShadowsSignMarching => "shadows",
            Kernel::Shade => "shade",
            Kernel::LayersKnotInsertion
            | Kernel::LayersBezierSubdivision
            | Kernel::LayersHybrid
            | Kernel::LayersSignMarching => "transparency",
            Kernel::Singular => "singularities",
            Kernel::Fog => "fog",
            Kernel::EdgeDetect | Kernel::EdgeArgs => "edges",
            Kernel::Antialias | Kernel::AntialiasResolve => "antialias",
            Kernel::ViewMode => "view_mode",
            Kernel::IterationStats => "iteration_stats",
            Kernel::FusedKnotInsertion => "coefficients_clip_roots",
        }
    }

    /// How many buffers the kernel binds (uniform and storage).
    pub fn binding_count(self) -> u32 {
        self.source()
            .lines()
            .filter(|l| l.trim_start().starts_with("@group(0) @binding("))
            .count() as u32
    }

    /// The kernel's WGSL with its imports resolved, for any degree up to MAX_DEGREE (read
    /// from the `View` uniform at run time).
    pub fn source(self) -> String {
        let mut imported = Vec::new();
        let mut out = String::new();
        expand(self.file(), &mut imported, &mut out);
        out
    }

    /// The kernel's WGSL for one degree d: the fixed arrays are sized for d instead of
    /// MAX_DEGREE (d + 1 coefficients, a 3 (d + 1) window, 4 (d + 1) knots). Array sizes
    /// cannot be override constants in WGSL, hence the text substitution; the renderer
    /// also sets the `DEGREE` override, so loop bounds are constants too. On lavapipe the
    /// smaller private arrays make the roots pass about 30% faster (measured on the Barth
    /// sextic, see ARCHITECTURE.md).
    ///
    /// The clip pass and the roots, shadows and transparency kernels of knot insertion and
    /// Bézier subdivision are generated per degree instead, with the ray in registers
    /// ([`crate::generated`]).
    pub fn source_for_degree(self, degree: u32) -> String {
        self.source_sized_for(degree, self.generated_source(degree))
    }

    /// [`Kernel::source_for_degree`] compiled for one polynomial's term exponents too: where
    /// the kernel evaluates f from its terms, it does so by the straight-line code of
    /// [`crate::generated::monomials`] instead of a loop over the terms buffer (the same
    /// arithmetic). Up to [`crate::generated::MAX_GENERATED_TERMS`] terms; beyond, or where
    /// the kernel reads no terms, this is `source_for_degree`.
    pub fn source_for_polynomial(self, degree: u32, exponents: &[[u32; 3]]) -> String {
        let Some(files) = self.term_files() else {
            return self.source_for_degree(degree);
        };
        let mut text = String::new();
        let mut replaced = Vec::new();
        for (file, double) in files {
            text.push_str(&crate::generated::monomials(exponents, double));
            replaced.push(file);
        }
        let (rest, more) = match self.generated_source(degree) {
            Some((generated, more)) => (generated, more),
            None => (format!("#import {}\n", self.file()), Vec::new()),
        };
        text.push_str(&rest);
        replaced.extend(more);
        self.source_sized_for(degree, Some((text, replaced)))
    }

    /// The term-evaluation files this kernel imports (f32 and f64), or `None` where it imports
    /// neither.
    fn term_files(self) -> Option<Vec<(&'static str, bool)>> {
        let mut imported = Vec::new();
        expand(self.file(), &mut imported, &mut String::new());
        let files: Vec<(&'static str, bool)> = [
            ("shared/monomials.wgsl", false),
            ("shared/monomials64.wgsl", true),
        ]
        .into_iter()
        .filter(|(file, _)| imported.iter().any(|p| p == file))
        .collect();
        (!files.is_empty()).then_some(files)
    }

    /// The hand-written kernel for one degree: [`Kernel::source_for_degree`] without the
    /// generated kernels (their arrays sized for d, their searches indexing them by data),
    /// for comparison (`RendererOptions::generated_kernels`).
    pub fn hand_written_source_for_degree(self, degree: u32) -> String {
        self.source_sized_for(degree, None)
    }

    fn source_sized_for(
        self,
        degree: u32,
        generated: Option<(String, Vec<&'static str>)>,
    ) -> String {
        let n = degree + 1;
        let source = match generated {
            Some((text, replaced)) => {
                let mut imported: Vec<String> = replaced.into_iter().map(str::to_owned).collect();
                let mut out = String::new();
                expand_text(&text, &mut imported, &mut out);
                out
            }
            None => self.source(),
        };
        let sizes = [
            ("MAX_COEFFS", n),
            ("WINDOW", 3 * n),
            ("WINDOW_KNOTS", 4 * n),
            ("TILE_SLICE", n * n),
        ];
        source
            .lines()
            .map(|line| {
                for (name, value) in sizes {
                    if line.starts_with(&format!("const {name}: u32 = ")) {
                        return format!("const {name}: u32 = {value}u;");
                    }
                }
                line.to_owned()
            })
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// The generated text of this kernel at `degree` and the hand-written file it stands in
    /// for (kept out of the expansion), where there is one.
    fn generated_source(self, degree: u32) -> Option<(String, Vec<&'static str>)> {
        use surfcast_core::RootFinder::{BezierSubdivision, KnotInsertion};
        if !(1..=crate::layout::MAX_DEGREE).contains(&degree) {
            return None;
        }
        let (finder, roots) = match self {
            Kernel::Clip => return Some((crate::generated::clip(degree), Vec::new())),
            Kernel::FusedKnotInsertion => {
                return crate::generated::fused(KnotInsertion, degree)
                    .map(|text| (text, Vec::new()));
            }
            Kernel::RootsKnotInsertion => (KnotInsertion, true),
            Kernel::RootsBezierSubdivision => (BezierSubdivision, true),
            Kernel::ShadowsKnotInsertion | Kernel::LayersKnotInsertion => (KnotInsertion, false),
            Kernel::ShadowsBezierSubdivision | Kernel::LayersBezierSubdivision => {
                (BezierSubdivision, false)
            }
            _ => return None,
        };
        if roots {
            return crate::generated::roots(finder, degree).map(|text| (text, Vec::new()));
        }
        let library = crate::generated::search_library(finder, degree)?;
        let text = format!("{library}\n#import {}\n", self.file());
        Some((
            text,
            crate::generated::replaced_file(finder)
                .into_iter()
                .collect(),
        ))
    }
}

/// Where the kernels read their per-frame constants (the `view` and `shading` structs) from.
///
/// The files declare them `var<uniform>`, which every device binds. Where the device binds
/// enough storage buffers per stage (every desktop Vulkan, Metal and D3D12 driver; not the
/// WebGPU default of 8), the renderer reads them as `var<storage, read>` instead: the
/// offsets are the same (WGSL lays out both address spaces alike; uniform only adds
/// checks), and on Mesa's lavapipe (22.3) uniform constants leak about 300 KiB per frame
/// (measured; the growth is NIR allocations on its queue thread, which points to its
/// inlining of uniform values; see ARCHITECTURE.md). Storage constants leak nothing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ConstantSpace {
    Uniform,
    Storage,
}

impl ConstantSpace {
    /// Storage where `limits` bind every kernel's buffers as storage buffers, else uniform.
    pub fn for_limits(limits: &wgpu::Limits) -> ConstantSpace {
        let needed = Kernel::ALL
            .iter()
            .map(|k| k.binding_count())
            .max()
            .unwrap_or(0);
        if limits.max_storage_buffers_per_shader_stage >= needed {
            ConstantSpace::Storage
        } else {
            ConstantSpace::Uniform
        }
    }

    /// `source` with its constant structs declared in this address space.
    pub fn apply(self, source: String) -> String {
        match self {
            ConstantSpace::Uniform => source,
            ConstantSpace::Storage => source.replace("var<uniform> ", "var<storage, read> "),
        }
    }
}

fn file(path: &str) -> &'static str {
    SOURCES
        .iter()
        .find(|(p, _)| *p == path)
        .map(|(_, s)| *s)
        // Every path is a literal of this crate, checked by the tests.
        .unwrap_or_else(|| panic!("shader file {path} is not in the source table"))
}

fn expand(path: &str, imported: &mut Vec<String>, out: &mut String) {
    imported.push(path.to_owned());
    expand_text(file(path), imported, out);
}

/// `text` with its `#import` lines replaced (each file once, as [`expand`]).
fn expand_text(text: &str, imported: &mut Vec<String>, out: &mut String) {
    for line in text.lines() {
        match line.trim().strip_prefix("#import ") {
            Some(dep) => {
                let dep = dep.trim();
                if !imported.iter().any(|p| p == dep) {
                    expand(dep, imported, out);
                }
            }
            None => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
}

/// The embedded WGSL of `path` (under `shaders/`), for kernels outside the frame graph (the
/// roofline micro-benchmarks).
pub(crate) fn wgsl(path: &str) -> &'static str {
    file(path)
}

/// The paths of all embedded files (for tests).
pub fn files() -> impl Iterator<Item = &'static str> {
    SOURCES.iter().map(|(p, _)| *p)
}
