//! The GPU buffers of one frame and the per-pass times summed over its tiles.

use super::*;

/// Bytes per pixel of the largest per-pixel buffer: the ray coefficients (4 (d + 1)), where
/// the frame has them, or the root records (16).
pub(super) fn bytes_per_pixel(degree: usize, coefficients: bool) -> u64 {
    if coefficients {
        (4 * (degree as u64 + 1)).max(16)
    } else {
        16
    }
}

/// What the sizes of a frame's buffers depend on: frames that agree here can share buffers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct BufferSizes {
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) tile_rows: u32,
    pub(super) degree: usize,
    /// Whether the ray coefficients have a buffer of their own size ([`graph::ray_coefficients_read`]);
    /// else it is a placeholder no pass touches.
    pub(super) coefficients: bool,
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
    /// `shaders/shared/ray_spans.wgsl`'s table, written for each tile the fused pass runs on.
    pub(super) ray_spans: wgpu::Buffer,
    /// Each image row's columns whose rays can meet the clip region (`Frustum::row_columns`),
    /// which the tiles' span tables hold.
    pub(super) row_columns: Vec<Option<std::ops::Range<u32>>>,
    pub(super) hit_list: wgpu::Buffer,
    pub(super) hit_args: wgpu::Buffer,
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
            Resource::RaySpans => &self.ray_spans,
            Resource::HitList => &self.hit_list,
            Resource::HitDispatch => &self.hit_args,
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

impl Renderer {
    pub(crate) fn storage(&self, label: &str, bytes: u64) -> wgpu::Buffer {
        self.context.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            // Bindings must not be empty. Sizes are kept multiples of 16: kernels that bind a
            // per-pixel buffer as vec4s (`shade_misses.wgsl`) reach its last pixels in a
            // whole vec4, which a shorter buffer would clamp to an earlier one.
            size: bytes.max(16).next_multiple_of(16),
            usage: STORAGE,
            mapped_at_creation: false,
        })
    }

    /// The workgroup counts of an indirect dispatch, written by a kernel.
    fn indirect_args(&self, label: &str) -> wgpu::Buffer {
        self.context.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: 16,
            usage: STORAGE | wgpu::BufferUsages::INDIRECT,
            mapped_at_creation: false,
        })
    }

    pub(super) fn init<T: Pod>(
        &self,
        label: &str,
        data: &[T],
        usage: wgpu::BufferUsages,
    ) -> wgpu::Buffer {
        let padded = padded(data);
        // Not `create_buffer_init`: it panics when the device is lost (its mapped range is
        // missing); a write on a lost device is an error the scope reports.
        let buffer = self.context.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: padded.len() as u64,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        self.context.queue.write_buffer(&buffer, 0, &padded);
        buffer
    }

    /// Keeps `buffers` for the next frame's [`Renderer::buffers`] (the GPU work written into
    /// them is queued before anything the next frame writes, so it may still be running).
    pub(crate) fn recycle(&self, buffers: Buffers) {
        *self.spare_buffers.lock().unwrap_or_else(|e| e.into_inner()) = Some(buffers);
    }

    /// The buffers of a frame of `scene`, its inputs written: the spare ones of an earlier
    /// frame where their sizes match ([`BufferSizes`]), else new ones.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn buffers(
        &self,
        scene: &Scene,
        frustum: &Frustum,
        form: &FrustumForm,
        view: &View,
        shading: &Shading,
        tile_rows: u32,
        coefficients: bool,
    ) -> Buffers {
        let f = &scene.polynomial;
        let n = form.degree() + 1;
        // B_i^d at each of `count` parameters, `stride` floats apart.
        let basis = |count: u32, stride: usize, t: &dyn Fn(u32) -> f64| {
            let mut out = vec![0.0f32; count as usize * stride];
            let mut b = [0.0f64; MAX_DEGREE as usize + 1];
            for (p, row) in out.chunks_mut(stride).enumerate() {
                bernstein::basis_into(t(p as u32), &mut b[..n]);
                for (o, x) in row.iter_mut().zip(&b) {
                    *o = *x as f32;
                }
            }
            out
        };
        let row_stride = layout::row_basis_stride(n as u32) as usize;
        let form32: Vec<f32> = form.coefficients().iter().map(|&g| g as f32).collect();
        let pixels = u64::from(frustum.width) * u64::from(tile_rows);
        // Bound as uniform or storage buffers (see `ConstantSpace`).
        let uniform = wgpu::BufferUsages::UNIFORM
            | wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST;
        let fr = frustum;
        let view64: Vec<f64> = [fr.eye, fr.fwd, fr.right, fr.up]
            .iter()
            .flat_map(|v| v.to_array())
            .chain([fr.tx, fr.ty, fr.z_near, fr.z_far])
            .collect();
        let terms = layout::terms(f);
        let mut coefficients64: Vec<f64> = f.terms().iter().map(|t| t.coefficient).collect();
        coefficients64.resize(terms.len(), 0.0);
        let degree = form.degree();
        let shadow_basis: Vec<f32> = if degree > 0 {
            surfcast_core::vff::collocation_inverse(degree)
                .iter()
                .chain(&surfcast_core::vff::chebyshev_nodes(degree))
                .map(|&x| x as f32)
                .collect()
        } else {
            vec![0.0]
        };
        let background: Vec<u32> = (0..frustum.height)
            .map(|r| layout::pack_rgba8(scene.background_rgba8(r)))
            .collect();
        let tile_ranges = vec![[0.0f32, 1.0]; tile_count(frustum.width, tile_rows)];
        let sizes = BufferSizes {
            width: frustum.width,
            height: frustum.height,
            tile_rows,
            degree,
            coefficients,
            inputs: [
                padded_len(&terms),
                padded_len(&coefficients64),
                padded_len(&shadow_basis),
                padded_len(&tile_ranges),
            ],
        };
        let spare = self
            .spare_buffers
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take();
        // Empty: this frame is too small for kernels compiled for its polynomial.
        let image = u64::from(frustum.width) * u64::from(frustum.height);
        let exponents: Vec<[u32; 3]> = if image >= self.options.polynomial_kernel_min_pixels {
            terms.iter().map(|t| [t.x, t.y, t.z]).collect()
        } else {
            Vec::new()
        };
        let row_columns: Vec<Option<std::ops::Range<u32>>> = (0..frustum.height)
            .map(|r| frustum.row_columns(r))
            .collect();
        if let Some(mut old) = spare.filter(|old| old.sizes == sizes) {
            old.exponents = exponents;
            old.row_columns = row_columns;
            let queue = &self.context.queue;
            let write =
                |buffer: &wgpu::Buffer, bytes: Vec<u8>| queue.write_buffer(buffer, 0, &bytes);
            write(&old.view, padded(std::slice::from_ref(view)));
            write(&old.view64, padded(&view64));
            write(&old.coefficients64, padded(&coefficients64));
            write(&old.shading, padded(std::slice::from_ref(shading)));
            write(&old.terms, padded(&terms));
            write(&old.form, padded(&form32));
            write(
                &old.column_basis,
                padded(&basis(frustum.width, n, &|p| frustum.u_of_column(p))),
            );
            write(
                &old.row_basis,
                padded(&basis(frustum.height, row_stride, &|r| frustum.v_of_row(r))),
            );
            write(&old.shadow_basis, padded(&shadow_basis));
            write(&old.background, padded(&background));
            write(&old.tile_ranges, padded(&tile_ranges));
            // Zero (no light blocked) unless this frame's shadows pass writes it.
            let mut encoder =
                self.context
                    .device
                    .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                        label: Some("recycled buffers"),
                    });
            encoder.clear_buffer(&old.shadow_mask, 0, None);
            queue.submit([encoder.finish()]);
            return old;
        }
        Buffers {
            sizes,
            exponents,
            bind_groups: Mutex::new(HashMap::new()),
            view: self.init("view", std::slice::from_ref(view), uniform),
            view64: self.init("view f64", &view64, STORAGE),
            coefficients64: self.init("term coefficients f64", &coefficients64, STORAGE),
            shading: self.init("shading", std::slice::from_ref(shading), uniform),
            terms: self.init("terms", &terms, STORAGE),
            form: self.init("frustum form", &form32, STORAGE),
            column_basis: self.init(
                "column basis",
                &basis(frustum.width, n, &|p| frustum.u_of_column(p)),
                STORAGE,
            ),
            row_basis: self.init(
                "row basis",
                &basis(frustum.height, row_stride, &|r| frustum.v_of_row(r)),
                STORAGE,
            ),
            columns: self.storage(
                "columns",
                4 * u64::from(frustum.width) * u64::from(layout::column_stride(n as u32)),
            ),
            coefficients: self.storage(
                "ray coefficients",
                if coefficients {
                    4 * pixels * n as u64
                } else {
                    16
                },
            ),
            intervals: self.storage("clip intervals", 8 * pixels),
            roots: self.storage("roots", 16 * pixels),
            rgba: self.storage("rgba", 4 * pixels),
            depth: self.storage("depth", 4 * pixels),
            normals: self.storage("normals", 12 * pixels),
            flags: self.storage("flags", 4 * pixels),
            edge_count: self.storage("edge count", 4),
            edge_list: self.storage("edge list", 4 * pixels),
            blended: self.storage("blended edge colours", 4 * pixels),
            shadow_basis: self.init("shadow basis", &shadow_basis, STORAGE),
            // Zero (no light blocked) unless the shadows pass writes it.
            shadow_mask: self.storage("shadow mask", 4 * pixels),
            background: self.init("background rows", &background, STORAGE),
            iteration_stats: self.storage("iteration statistics", 24),
            // The full range for every tile, unless the tile bounds pass overwrites it.
            tile_ranges: self.init("tile w-ranges", &tile_ranges, STORAGE),
            edge_args: self.indirect_args("edge dispatch"),
            ray_spans: self.storage(
                "ray spans",
                4 * (2 * u64::from(tile_rows) + 1 + pixels.div_ceil(64)),
            ),
            row_columns,
            hit_list: self.storage("hit list", 4 + 4 * pixels),
            hit_args: self.indirect_args("hit dispatch"),
        }
    }
}

/// Screen tiles (of `surfcast_core::cull::TILE` pixels) that a row tile of `rows` image rows
/// touches: a screen-tile row more than `rows` alone would need, as row tiles need not start
/// on a screen-tile row.
/// `data`'s bytes padded as buffers are: at least 16 (bindings must not be empty), a
/// multiple of 4.
fn padded<T: Pod>(data: &[T]) -> Vec<u8> {
    let bytes: &[u8] = bytemuck::cast_slice(data);
    let mut padded = bytes.to_vec();
    padded.resize(padded_len(data), 0);
    padded
}

/// The length of [`padded`]`(data)`, without the copy.
fn padded_len<T: Pod>(data: &[T]) -> usize {
    std::mem::size_of_val(data).max(16).next_multiple_of(4)
}

fn tile_count(width: u32, rows: u32) -> usize {
    let tile = surfcast_core::cull::TILE;
    (width.div_ceil(tile) * (rows.div_ceil(tile) + 1)) as usize
}
