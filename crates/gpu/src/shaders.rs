//! The kernel table ([`KERNELS`] and [`SEARCHES`]: each kernel's file, pass, bindings and
//! dispatch), the WGSL sources in `shaders/` (embedded by `build.rs`, which also validates
//! every kernel with naga and reflects its workgroup size), and their assembly by the
//! `#import` preprocessor (`preprocess.rs`).

use surfcast_core::RootFinder;

use crate::graph::Access::{Read, ReadWrite, Uniform};
use crate::graph::{Access, Resource, Resource as R};

include!(concat!(env!("OUT_DIR"), "/sources.rs"));
include!(concat!(env!("OUT_DIR"), "/reflected.rs"));

/// How a kernel's invocations cover a tile (the workgroup sizes are in its WGSL, reflected by
/// naga in `build.rs`: [`Kernel::workgroup_size`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dispatch {
    /// One invocation per pixel.
    Pixels,
    /// One invocation per 4 consecutive tile pixels, in workgroups of 64
    /// (`layout::list_dispatch`).
    PixelQuads,
    /// One invocation per pixel, workgroups of `RendererOptions::roots_workgroup` (an override).
    Roots,
    /// (d + 1)² invocations per image column (the column pass).
    Columns,
    /// One invocation per 8 × 8 screen tile (the tile bounds).
    ScreenTiles,
    /// One invocation (the antialiasing dispatch sizes).
    Single,
    /// One invocation per ray of the tile's [`Resource::RaySpans`], in workgroups of 64
    /// (sized on the host, which wrote the spans: `layout::list_dispatch`).
    RaySpans,
    /// Sized on the GPU from a count: the workgroups of 64 that `edge_args.wgsl` (the edges),
    /// or `hit_args.wgsl` (the hits) writes into the named buffer.
    Indirect(Resource),
}

/// The part of a frame a kernel's root search serves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SearchRole {
    /// The first root of each pixel's ray.
    Roots,
    /// Shadow rays towards the lights.
    Shadows,
    /// The further roots behind a transparent surface.
    Layers,
    /// The first root, in one pass with the ray coefficients and the clip restriction.
    Fused,
}

impl SearchRole {
    pub const ALL: [SearchRole; 4] = [
        SearchRole::Roots,
        SearchRole::Shadows,
        SearchRole::Layers,
        SearchRole::Fused,
    ];
}

/// What a kernel is: its WGSL, pass, bindings and dispatch ([`KERNELS`], [`SEARCHES`]).
#[derive(Clone, Copy, Debug)]
pub struct KernelInfo {
    /// The file under `shaders/` with its entry point `main`: the kernel's own, or for a
    /// search the role's file under `shared/`, compiled with the finder's ([`finder_file`]).
    pub file: &'static str,
    /// The pass name in timings.
    pub pass: &'static str,
    /// Group 0's bindings in binding order.
    pub bindings: &'static [(Resource, Access)],
    pub dispatch: Dispatch,
}

/// The file of `finder`'s `search(ray, d)`, which each search role's file calls.
pub fn finder_file(finder: RootFinder) -> &'static str {
    match finder {
        RootFinder::KnotInsertion => "shared/knot_insertion.wgsl",
        RootFinder::BezierSubdivision => "shared/bezier_subdivision.wgsl",
        RootFinder::Hybrid => "shared/hybrid.wgsl",
        RootFinder::SignMarching => "shared/sign_marching.wgsl",
    }
}

const ROOTS_BINDINGS: &[(Resource, Access)] = &[
    (R::View, Uniform),
    (R::RayCoefficients, Read),
    (R::ClipIntervals, Read),
    (R::Roots, ReadWrite),
];

const SHADOWS_BINDINGS: &[(Resource, Access)] = &[
    (R::View, Uniform),
    (R::Shading, Uniform),
    (R::Terms, Read),
    (R::Roots, Read),
    (R::ShadowBasis, Read),
    (R::ShadowMask, ReadWrite),
    (R::HitList, Read),
];

const LAYERS_BINDINGS: &[(Resource, Access)] = &[
    (R::View, Uniform),
    (R::Shading, Uniform),
    (R::Terms, Read),
    (R::RayCoefficients, Read),
    (R::ClipIntervals, Read),
    (R::Roots, Read),
    (R::ShadowMask, Read),
    (R::Background, Read),
    (R::Image, ReadWrite),
    (R::HitList, Read),
];

const FUSED_BINDINGS: &[(Resource, Access)] = &[
    (R::View, Uniform),
    (R::Columns, Read),
    (R::RowBasis, Read),
    (R::RaySpans, Read),
    (R::RayCoefficients, ReadWrite),
    (R::ClipIntervals, ReadWrite),
    (R::Roots, ReadWrite),
    (R::HitList, ReadWrite),
    (R::TileRanges, Read),
];

/// Every kernel with a file of its own, in the order of [`Kernel::ALL`]: with [`SEARCHES`] the
/// one table of what a kernel is (file, pass, bindings, dispatch). The renderer's pipelines,
/// layouts, bind groups and dispatch sizes and the frame graph's reads and writes all come
/// from it.
pub const KERNELS: [(Kernel, KernelInfo); 17] = [
    (
        Kernel::ColumnCoefficients,
        KernelInfo {
            file: "column_coefficients.wgsl",
            pass: "column_coefficients",
            bindings: &[
                (R::View, Uniform),
                (R::FrustumForm, Read),
                (R::ColumnBasis, Read),
                (R::Columns, ReadWrite),
            ],
            dispatch: Dispatch::Columns,
        },
    ),
    (
        Kernel::TileBounds,
        KernelInfo {
            file: "tile_bounds.wgsl",
            pass: "tile_bounds",
            bindings: &[
                (R::View, Uniform),
                (R::FrustumForm, Read),
                (R::TileRanges, ReadWrite),
            ],
            dispatch: Dispatch::ScreenTiles,
        },
    ),
    (
        Kernel::RayCoefficients,
        KernelInfo {
            file: "ray_coefficients.wgsl",
            pass: "ray_coefficients",
            bindings: &[
                (R::View, Uniform),
                (R::Columns, Read),
                (R::RowBasis, Read),
                (R::RayCoefficients, ReadWrite),
                (R::TileRanges, Read),
            ],
            dispatch: Dispatch::Pixels,
        },
    ),
    (
        Kernel::Clip,
        KernelInfo {
            file: "clip.wgsl",
            pass: "clip",
            bindings: &[
                (R::View, Uniform),
                (R::RayCoefficients, ReadWrite),
                (R::ClipIntervals, ReadWrite),
                (R::TileRanges, Read),
            ],
            dispatch: Dispatch::Pixels,
        },
    ),
    (
        Kernel::Polish,
        KernelInfo {
            file: "polish.wgsl",
            pass: "polish",
            bindings: &[
                (R::View, Uniform),
                (R::View64, Read),
                (R::Terms, Read),
                (R::Terms64, Read),
                (R::ClipIntervals, Read),
                (R::Roots, ReadWrite),
                (R::HitList, Read),
            ],
            dispatch: Dispatch::Indirect(R::HitDispatch),
        },
    ),
    (
        Kernel::HitList,
        KernelInfo {
            file: "hit_list.wgsl",
            pass: "hits",
            bindings: &[
                (R::View, Uniform),
                (R::Roots, Read),
                (R::HitList, ReadWrite),
            ],
            dispatch: Dispatch::Pixels,
        },
    ),
    (
        Kernel::HitArgs,
        KernelInfo {
            file: "hit_args.wgsl",
            pass: "hits",
            bindings: &[(R::HitList, Read), (R::HitDispatch, ReadWrite)],
            dispatch: Dispatch::Single,
        },
    ),
    (
        Kernel::ShadeMisses,
        KernelInfo {
            file: "shade_misses.wgsl",
            pass: "shade",
            bindings: &[
                (R::View, Uniform),
                (R::Roots, Read),
                (R::Background, Read),
                (R::Image, ReadWrite),
                (R::Depth, ReadWrite),
                (R::Normals, ReadWrite),
                (R::Flags, ReadWrite),
            ],
            dispatch: Dispatch::PixelQuads,
        },
    ),
    (
        Kernel::Shade,
        KernelInfo {
            file: "shade.wgsl",
            pass: "shade",
            bindings: &[
                (R::View, Uniform),
                (R::Shading, Uniform),
                (R::Terms, Read),
                (R::Roots, Read),
                (R::ShadowMask, Read),
                (R::HitList, Read),
                (R::Image, ReadWrite),
                (R::Depth, ReadWrite),
                (R::Normals, ReadWrite),
                (R::Flags, ReadWrite),
            ],
            dispatch: Dispatch::Indirect(R::HitDispatch),
        },
    ),
    (
        Kernel::Singular,
        KernelInfo {
            file: "singular.wgsl",
            pass: "singularities",
            bindings: &[
                (R::View, Uniform),
                (R::Terms, Read),
                (R::RayCoefficients, Read),
                (R::ClipIntervals, Read),
                (R::Roots, Read),
                (R::Image, ReadWrite),
                (R::Flags, ReadWrite),
            ],
            dispatch: Dispatch::Pixels,
        },
    ),
    (
        Kernel::Fog,
        KernelInfo {
            file: "fog.wgsl",
            pass: "fog",
            bindings: &[
                (R::View, Uniform),
                (R::Depth, Read),
                (R::Flags, Read),
                (R::Image, ReadWrite),
            ],
            dispatch: Dispatch::Pixels,
        },
    ),
    (
        Kernel::EdgeDetect,
        KernelInfo {
            file: "edges.wgsl",
            pass: "edges",
            bindings: &[
                (R::View, Uniform),
                (R::Flags, Read),
                (R::Normals, Read),
                (R::EdgeCount, ReadWrite),
                (R::EdgeList, ReadWrite),
            ],
            dispatch: Dispatch::Pixels,
        },
    ),
    (
        Kernel::EdgeArgs,
        KernelInfo {
            file: "edge_args.wgsl",
            pass: "edges",
            bindings: &[(R::EdgeCount, Read), (R::EdgeDispatch, ReadWrite)],
            dispatch: Dispatch::Single,
        },
    ),
    (
        Kernel::Antialias,
        KernelInfo {
            file: "antialias.wgsl",
            pass: "antialias",
            bindings: &[
                (R::View, Uniform),
                (R::Terms, Read),
                (R::Depth, Read),
                (R::Flags, Read),
                (R::Image, Read),
                (R::EdgeCount, Read),
                (R::EdgeList, Read),
                (R::BlendedEdges, ReadWrite),
            ],
            dispatch: Dispatch::Indirect(R::EdgeDispatch),
        },
    ),
    (
        Kernel::AntialiasResolve,
        KernelInfo {
            file: "antialias_resolve.wgsl",
            pass: "antialias",
            bindings: &[
                (R::EdgeCount, Read),
                (R::EdgeList, Read),
                (R::BlendedEdges, Read),
                (R::Image, ReadWrite),
            ],
            dispatch: Dispatch::Indirect(R::EdgeDispatch),
        },
    ),
    (
        Kernel::ViewMode,
        KernelInfo {
            file: "view_mode.wgsl",
            pass: "view_mode",
            bindings: &[
                (R::View, Uniform),
                (R::Roots, Read),
                (R::Depth, Read),
                (R::Normals, Read),
                (R::Flags, Read),
                (R::Image, ReadWrite),
            ],
            dispatch: Dispatch::Pixels,
        },
    ),
    (
        Kernel::IterationStats,
        KernelInfo {
            file: "iteration_stats.wgsl",
            pass: "iteration_stats",
            bindings: &[
                (R::View, Uniform),
                (R::Roots, Read),
                (R::IterationStats, ReadWrite),
            ],
            dispatch: Dispatch::Pixels,
        },
    ),
];

/// The root-search kernels, one entry per role in the order of [`SearchRole::ALL`]: the role's
/// file with every finder's search ([`Kernel::Search`]).
pub const SEARCHES: [(SearchRole, KernelInfo); 4] = [
    (
        SearchRole::Roots,
        KernelInfo {
            file: "shared/roots.wgsl",
            pass: "roots",
            bindings: ROOTS_BINDINGS,
            dispatch: Dispatch::Roots,
        },
    ),
    (
        SearchRole::Shadows,
        KernelInfo {
            file: "shared/shadows.wgsl",
            pass: "shadows",
            bindings: SHADOWS_BINDINGS,
            dispatch: Dispatch::Indirect(R::HitDispatch),
        },
    ),
    (
        SearchRole::Layers,
        KernelInfo {
            file: "shared/layers.wgsl",
            pass: "transparency",
            bindings: LAYERS_BINDINGS,
            dispatch: Dispatch::Indirect(R::HitDispatch),
        },
    ),
    (
        SearchRole::Fused,
        KernelInfo {
            file: "shared/fused.wgsl",
            pass: "coefficients_clip_roots",
            bindings: FUSED_BINDINGS,
            dispatch: Dispatch::RaySpans,
        },
    ),
];

/// One compute kernel: a file under `shaders/` with entry point `main`, or a root search.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kernel {
    ColumnCoefficients,
    /// Empty-space skipping: each screen tile's w-range from the frustum form (unless the
    /// renderer's `cull` option is off).
    TileBounds,
    RayCoefficients,
    Clip,
    /// Needs `SHADER_F64`; over the hit list.
    Polish,
    /// Hit compaction: the list of the tile's hits, and its indirect dispatch sizes, for the
    /// passes that work on hits only (polish, shading).
    HitList,
    HitArgs,
    /// Shading: the misses' background, then the hits (over the hit list).
    ShadeMisses,
    Shade,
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
    /// The root records' iteration statistics reduced on the GPU, only for frames drawn into
    /// a texture (whose records are not read back).
    IterationStats,
    /// A root search with the scene's finder: each pixel's first root (the roots pass, or
    /// fused with the ray coefficients and the clip as `fused_roots` has it), shadow rays
    /// when a light casts shadows, further layers when the scene enables transparency.
    Search(SearchRole, RootFinder),
}

impl Kernel {
    /// Every kernel: those of [`KERNELS`], then every role's search with every finder.
    pub const ALL: [Kernel; 33] = {
        let mut all = [Kernel::ColumnCoefficients; 33];
        let mut i = 0;
        while i < KERNELS.len() {
            all[i] = KERNELS[i].0;
            i += 1;
        }
        let mut role = 0;
        while role < SearchRole::ALL.len() {
            let mut finder = 0;
            while finder < RootFinder::ALL.len() {
                all[i] = Kernel::Search(SearchRole::ALL[role], RootFinder::ALL[finder]);
                i += 1;
                finder += 1;
            }
            role += 1;
        }
        all
    };

    /// This kernel's entry in [`KERNELS`] or, for a search, its role's in [`SEARCHES`].
    pub fn info(self) -> &'static KernelInfo {
        let entry = match self {
            Kernel::Search(role, _) => SEARCHES.iter().find(|(r, _)| *r == role).map(|(_, i)| i),
            kernel => KERNELS.iter().find(|(k, _)| *k == kernel).map(|(_, i)| i),
        };
        // Every kernel has an entry (tested).
        entry.unwrap_or_else(|| panic!("{self:?} is not in the kernel table"))
    }

    /// The finder and role of the search this kernel runs, if it runs one.
    pub fn search(self) -> Option<(RootFinder, SearchRole)> {
        match self {
            Kernel::Search(role, finder) => Some((finder, role)),
            _ => None,
        }
    }

    /// The roots kernel of a finder.
    pub fn roots(finder: RootFinder) -> Kernel {
        Kernel::Search(SearchRole::Roots, finder)
    }

    /// The shadows kernel of a finder.
    pub fn shadows(finder: RootFinder) -> Kernel {
        Kernel::Search(SearchRole::Shadows, finder)
    }

    /// The transparency kernel of a finder.
    pub fn layers(finder: RootFinder) -> Kernel {
        Kernel::Search(SearchRole::Layers, finder)
    }

    /// The fused coefficients-clip-roots kernel of a finder.
    pub fn fused(finder: RootFinder) -> Kernel {
        Kernel::Search(SearchRole::Fused, finder)
    }

    /// The kernel's name in messages: its file's stem, or `ROLE_FINDER` for a search
    /// (`roots_knot_insertion`).
    pub fn name(self) -> String {
        match self {
            Kernel::Search(role, finder) => {
                format!("{}_{}", format!("{role:?}").to_lowercase(), finder.name())
            }
            kernel => kernel.file().trim_end_matches(".wgsl").to_string(),
        }
    }

    /// The workgroup size of the kernel's entry point, as naga reflected it when `build.rs`
    /// validated the kernel; `None` where overrides set it (the roots kernels:
    /// `RendererOptions::roots_workgroup`). The generated kernels declare the same sizes
    /// (tested).
    pub fn workgroup_size(self) -> Option<[u32; 3]> {
        let imports = self.imports();
        REFLECTED_WORKGROUPS
            .iter()
            .find(|(key, _)| *key == imports)
            .map(|(_, size)| *size)
            // build.rs validates every kernel of `ALL` (tested).
            .unwrap_or_else(|| panic!("{self:?} was not validated by build.rs"))
    }

    /// What the kernel's WGSL is before its imports are resolved: the import of its file
    /// and, for a search, of the finder's.
    pub(crate) fn imports(self) -> String {
        match self {
            Kernel::Search(_, finder) => {
                format!("#import {}\n#import {}\n", self.file(), finder_file(finder))
            }
            kernel => format!("#import {}\n", kernel.file()),
        }
    }

    /// Whether this is a roots kernel (its workgroup shape is the renderer's
    /// `roots_workgroup`).
    pub fn is_roots(self) -> bool {
        self.info().dispatch == Dispatch::Roots
    }

    /// Whether the kernel uses f64 (WGSL `f64`, device feature `SHADER_F64`).
    pub fn needs_f64(self) -> bool {
        self == Kernel::Polish
    }

    /// The kernel's file under `shaders/`.
    pub fn file(self) -> &'static str {
        self.info().file
    }

    /// The pass name used in timings.
    pub fn pass(self) -> &'static str {
        self.info().pass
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
        let mut out = String::new();
        expand_text(&self.imports(), &mut Vec::new(), &mut out);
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
        for file in files {
            text.push_str(&match file {
                "shared/monomials64.wgsl" => crate::generated::monomials(exponents, true),
                "shared/hessian.wgsl" => crate::generated::hessian(exponents),
                _ => crate::generated::monomials(exponents, false),
            });
            replaced.push(file);
        }
        let (rest, more) = match self.generated_source(degree) {
            Some((generated, more)) => (generated, more),
            None => (self.imports(), Vec::new()),
        };
        text.push_str(&rest);
        replaced.extend(more);
        self.source_sized_for(degree, Some((text, replaced)))
    }

    /// The term-evaluation files this kernel imports (f and ∇f in f32 and f64, the Hessian in
    /// f32), or `None` where it imports none.
    fn term_files(self) -> Option<Vec<&'static str>> {
        let mut imported = Vec::new();
        expand_text(&self.imports(), &mut imported, &mut String::new());
        let files: Vec<&'static str> = [
            "shared/monomials.wgsl",
            "shared/monomials64.wgsl",
            "shared/hessian.wgsl",
        ]
        .into_iter()
        .filter(|file| imported.iter().any(|p| p == file))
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
        if !(1..=crate::layout::MAX_DEGREE).contains(&degree) {
            return None;
        }
        match (self, self.search()) {
            (Kernel::Clip, _) => Some((crate::generated::clip(degree), Vec::new())),
            (Kernel::Singular, _) => {
                let library = crate::generated::singular_ray(degree)?;
                let text = format!("{library}\n#import {}\n", self.file());
                Some((text, vec!["shared/singular_ray.wgsl"]))
            }
            (_, Some((finder, SearchRole::Fused))) => {
                crate::generated::fused(finder, degree).map(|text| (text, Vec::new()))
            }
            (_, Some((finder, SearchRole::Roots))) => {
                crate::generated::roots(finder, degree).map(|text| (text, Vec::new()))
            }
            (_, Some((finder, SearchRole::Shadows | SearchRole::Layers))) => {
                let library = crate::generated::search_library(finder, degree)?;
                let text = format!("{library}\n#import {}\n", self.file());
                Some((text, vec![finder_file(finder)]))
            }
            (_, None) => None,
        }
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

/// `text` with its `#import` lines replaced (each file once), from the embedded files.
fn expand_text(text: &str, imported: &mut Vec<String>, out: &mut String) {
    crate::preprocess::expand_text(text, &file, imported, out);
}

/// The embedded WGSL of `path` (under `shaders/`), for kernels outside the frame graph (the
/// roofline micro-benchmarks).
pub(crate) fn wgsl(path: &str) -> &'static str {
    file(path)
}

/// The kernels `build.rs` validated, by their imports (for tests).
#[cfg(test)]
pub(crate) fn reflected_kernels() -> impl Iterator<Item = &'static str> {
    REFLECTED_WORKGROUPS.iter().map(|(imports, _)| *imports)
}

/// The paths of all embedded files (for tests).
pub fn files() -> impl Iterator<Item = &'static str> {
    SOURCES.iter().map(|(p, _)| *p)
}
