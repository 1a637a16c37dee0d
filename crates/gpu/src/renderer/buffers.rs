//! The GPU buffers of one frame and the per-pass times summed over its tiles.

use super::*;

/// Bytes per pixel of the largest per-pixel buffer: the ray coefficients (4 (d + 1)) or the
/// root records (16).
pub(super) fn bytes_per_pixel(degree: usize) -> u64 {
    (4 * (degree as u64 + 1)).max(16)
}

/// What the sizes of a frame's buffers depend on: frames that agree here can share buffers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct BufferSizes {
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) tile_rows: u32,
    pub(super) degree: usize,
    /// Padded bytes of the terms, their f64 coefficients, the shadow basis and the tile ranges.
    pub(super) inputs: [usize; 4],
}

/// GPU buffers of one frame: per-frame inputs and per-tile work and output buffers.
pub(crate) struct Buffers {
    pub(super) sizes: BufferSizes,
    /// f's term exponents, in the order of `terms` (kernels that evaluate f are compiled for
    /// them); empty for frames below `RendererOptions::polynomial_kernel_min_pixels`.
    pub(super) exponents: Vec<[u32; 3]>,
    /// Each kernel's bind group over these buffers, made on first use and kept while the
    /// buffers are (across frames when they are recycled).
    pub(super) bind_groups: Mutex<HashMap<Kernel, wgpu::BindGroup>>,
    pub(super) view: wgpu::Buffer,
    pub(super) view64: wgpu::Buffer,
    pub(super) coefficients64: wgpu::Buffer,
    pub(super) shading: wgpu::Buffer,
    pub(super) terms: wgpu::Buffer,
    pub(super) form: wgpu::Buffer,
    pub(super) column_basis: wgpu::Buffer,
    pub(super) row_basis: wgpu::Buffer,
    pub(super) columns: wgpu::Buffer,
    pub(super) coefficients: wgpu::Buffer,
    pub(super) intervals: wgpu::Buffer,
    pub(super) roots: wgpu::Buffer,
    pub(super) rgba: wgpu::Buffer,
    pub(super) depth: wgpu::Buffer,
    pub(super) normals: wgpu::Buffer,
    pub(super) flags: wgpu::Buffer,
    pub(super) edge_count: wgpu::Buffer,
    pub(super) edge_list: wgpu::Buffer,
    pub(super) blended: wgpu::Buffer,
    pub(super) edge_args: wgpu::Buffer,
    pub(super) shadow_basis: wgpu::Buffer,
    pub(super) shadow_mask: wgpu::Buffer,
    pub(super) background: wgpu::Buffer,
    pub(super) iteration_stats: wgpu::Buffer,
    pub(super) tile_ranges: wgpu::Buffer,
}

impl std::fmt::Debug for Buffers {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Buffers")
            .field("sizes", &self.sizes)
            .finish_non_exhaustive()
    }
}

impl Buffers {
    pub(crate) fn get(&self, resource: Resource) -> &wgpu::Buffer {
        match resource {
            Resource::View => &self.view,
            Resource::Shading => &self.shading,
            Resource::FrustumForm => &self.form,
            Resource::ColumnBasis => &self.column_basis,
            Resource::RowBasis => &self.row_basis,
            Resource::Columns => &self.columns,
            Resource::RayCoefficients => &self.coefficients,
            Resource::ClipIntervals => &self.intervals,
            Resource::Roots => &self.roots,
            Resource::Terms => &self.terms,
            Resource::View64 => &self.view64,
            Resource::Terms64 => &self.coefficients64,
            Resource::Image => &self.rgba,
            Resource::Depth => &self.depth,
            Resource::Normals => &self.normals,
            Resource::Flags => &self.flags,
            Resource::EdgeCount => &self.edge_count,
            Resource::EdgeList => &self.edge_list,
            Resource::EdgeDispatch => &self.edge_args,
            Resource::BlendedEdges => &self.blended,
            Resource::ShadowBasis => &self.shadow_basis,
            Resource::ShadowMask => &self.shadow_mask,
            Resource::Background => &self.background,
            Resource::IterationStats => &self.iteration_stats,
            Resource::TileRanges => &self.tile_ranges,
        }
    }
}

/// Per-pass seconds, summed over tiles.
#[derive(Default)]
pub(crate) struct PassTimes(pub(super) Vec<(&'static str, f64)>);

impl PassTimes {
    pub(super) fn add(&mut self, pass: &'static str, seconds: f64) {
        match self.0.iter_mut().find(|(p, _)| *p == pass) {
            Some((_, s)) => *s += seconds,
            None => self.0.push((pass, seconds)),
        }
    }

    /// Appends the passes' times to the frame's timings, in the order they first ran.
    pub(crate) fn record(self, frame: &mut Frame) {
        frame.timings.extend(self.into_timings());
    }

    /// Appends upload, the passes' times and readback to the frame's timings.
    pub(crate) fn record_frame(self, frame: &mut Frame, upload: f64, readback: f64) {
        frame.timings.push(StageTiming {
            stage: "upload",
            seconds: upload,
        });
        self.record(frame);
        frame.timings.push(StageTiming {
            stage: "readback",
            seconds: readback,
        });
    }

    /// The passes' times, in the order they first ran.
    pub(crate) fn into_timings(self) -> Vec<StageTiming> {
        self.0
            .into_iter()
            .map(|(stage, seconds)| StageTiming { stage, seconds })
            .collect()
    }
}

pub(super) const STORAGE: wgpu::BufferUsages = wgpu::BufferUsages::STORAGE
    .union(wgpu::BufferUsages::COPY_DST)
    .union(wgpu::BufferUsages::COPY_SRC);
