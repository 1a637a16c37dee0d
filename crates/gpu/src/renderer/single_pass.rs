//! Single passes on caller-supplied data, for the GPU-vs-CPU twin tests (`tests/twins.rs`):
//! behind the `testing` feature, not part of the public API.

use super::*;
use crate::layout::RootOut;
use surfcast_core::roots::RootSettings;

/// Single passes on caller-supplied data, for the GPU-vs-CPU twin tests. Each runs on a
/// single tile of the whole image. Behind the `testing` feature: not part of the public API.
impl Renderer {
    fn single_tile(&self, frustum: &Frustum, degree: usize) -> Result<(), GpuError> {
        if self.tile_rows(frustum.width, frustum.height, degree) < frustum.height {
            return Err(GpuError::ImageTooLarge(format!(
                "{}x{} needs tiles; single passes take one tile",
                frustum.width, frustum.height
            )));
        }
        Ok(())
    }

    /// Runs `kernels` alone on one tile of the whole image: the frame's buffers, `uploads`
    /// written over them, then `read` on the results.
    fn single_pass<T>(
        &self,
        (scene, frustum, form): (&Scene, &Frustum, &FrustumForm),
        view: View,
        uploads: &[(Resource, &[u8])],
        kernels: &[Kernel],
        read: impl FnOnce(&Buffers) -> Result<T, GpuError>,
    ) -> Result<T, GpuError> {
        let d = form.degree();
        self.single_tile(frustum, d)?;
        let mut out = None;
        self.scoped(|| {
            let lights: Vec<ResolvedLight> =
                scene.lights.iter().map(|l| l.resolve(frustum)).collect();
            let shading = Shading::new(scene, &lights);
            let b = self.buffers(scene, frustum, form, &view, &shading, frustum.height, true);
            for (resource, bytes) in uploads {
                self.context.queue.write_buffer(b.get(*resource), 0, bytes);
            }
            self.run(kernels, &b, &view, d, &mut PassTimes::default())?;
            out = Some(read(&b)?);
            Ok(())
        })?;
        out.ok_or_else(|| GpuError::Map("single pass produced nothing".into()))
    }

    /// The column and pixel passes: every pixel's ray coefficients, (d + 1) per pixel in
    /// row-major pixel order.
    pub fn ray_coefficients(
        &self,
        scene: &Scene,
        frustum: &Frustum,
        form: &FrustumForm,
    ) -> Result<Vec<f32>, GpuError> {
        let d = form.degree();
        let kernels = [Kernel::ColumnCoefficients, Kernel::RayCoefficients];
        self.single_pass(
            (scene, frustum, form),
            frame_view(scene, frustum, d),
            &[],
            &kernels,
            |b| self.read(&b.coefficients, pixels(frustum) * (d + 1)),
        )
    }

    /// The clip pass on given ray coefficients: the restricted coefficients and the
    /// intervals ((1, 0) for rays that miss the clip sphere).
    pub fn clip(
        &self,
        scene: &Scene,
        frustum: &Frustum,
        form: &FrustumForm,
        coefficients: &[f32],
    ) -> Result<(Vec<f32>, Vec<[f32; 2]>), GpuError> {
        let d = form.degree();
        self.single_pass(
            (scene, frustum, form),
            frame_view(scene, frustum, d),
            &[(
                Resource::RayCoefficients,
                bytemuck::cast_slice(coefficients),
            )],
            &[Kernel::Clip],
            |b| {
                Ok((
                    self.read(&b.coefficients, pixels(frustum) * (d + 1))?,
                    self.read(&b.intervals, pixels(frustum))?,
                ))
            },
        )
    }

    /// The column pass and the fused pass (of the renderer's default finder) over intervals
    /// and root records that all start as `stale`: each pixel's interval and record after
    /// it, and the hits it listed, in list order.
    pub fn fused_roots(
        &self,
        scene: &Scene,
        frustum: &Frustum,
        form: &FrustumForm,
        stale: (RootOut, [f32; 2]),
    ) -> Result<FusedOutput, GpuError> {
        let n = pixels(frustum);
        let records = vec![stale.0; n];
        let intervals = vec![stale.1; n];
        self.single_pass(
            (scene, frustum, form),
            frame_view(scene, frustum, form.degree()),
            &[
                (Resource::Roots, bytemuck::cast_slice(&records)),
                (Resource::ClipIntervals, bytemuck::cast_slice(&intervals)),
            ],
            &[
                Kernel::ColumnCoefficients,
                Kernel::fused(self.options.default_finder),
            ],
            |b| {
                Ok(FusedOutput {
                    intervals: self.read(&b.intervals, n)?,
                    records: self.read(&b.roots, n)?,
                    hits: self.listed(&b.hit_list, n)?,
                })
            },
        )
    }

    /// The hit list pass on given root records: the pixels it lists, in list order.
    pub fn hit_list(
        &self,
        scene: &Scene,
        frustum: &Frustum,
        form: &FrustumForm,
        roots: &[RootOut],
    ) -> Result<Vec<u32>, GpuError> {
        self.single_pass(
            (scene, frustum, form),
            frame_view(scene, frustum, form.degree()),
            &[(Resource::Roots, bytemuck::cast_slice(roots))],
            &[Kernel::HitList],
            |b| self.listed(&b.hit_list, pixels(frustum)),
        )
    }

    /// The entries of a pixel list (its count, then the pixels) of a tile of `pixels`.
    fn listed(&self, list: &wgpu::Buffer, pixels: usize) -> Result<Vec<u32>, GpuError> {
        let words: Vec<u32> = self.read(list, 1 + pixels)?;
        let count = (words[0] as usize).min(pixels);
        Ok(words[1..1 + count].to_vec())
    }

    /// The tile bounds pass with bounds widened by `margin`: each screen tile's w-range
    /// (`(1, 0)` where no ray can hit), tile rows top to bottom.
    pub fn tile_bounds(
        &self,
        scene: &Scene,
        frustum: &Frustum,
        form: &FrustumForm,
        margin: f32,
    ) -> Result<Vec<[f32; 2]>, GpuError> {
        let view = View {
            cull_margin: margin,
            ..frame_view(scene, frustum, form.degree())
        };
        let tile = surfcast_core::cull::TILE;
        let count = (frustum.width.div_ceil(tile) * frustum.height.div_ceil(tile)) as usize;
        self.single_pass(
            (scene, frustum, form),
            view,
            &[],
            &[Kernel::TileBounds],
            |b| self.read(&b.tile_ranges, count),
        )
    }

    /// The roots pass of `settings.finder` on given restricted coefficients and intervals.
    pub fn roots(
        &self,
        scene: &Scene,
        frustum: &Frustum,
        form: &FrustumForm,
        settings: &RootSettings,
        coefficients: &[f32],
        intervals: &[[f32; 2]],
    ) -> Result<Vec<RootOut>, GpuError> {
        let view = View {
            max_iterations: settings.max_iterations,
            tolerance: settings.tolerance.max(F32_TOLERANCE_FLOOR) as f32,
            marching_steps: settings.marching_steps,
            ..frame_view(scene, frustum, form.degree())
        };
        self.single_pass(
            (scene, frustum, form),
            view,
            &[
                (
                    Resource::RayCoefficients,
                    bytemuck::cast_slice(coefficients),
                ),
                (Resource::ClipIntervals, bytemuck::cast_slice(intervals)),
            ],
            &[Kernel::roots(settings.finder)],
            |b| self.read(&b.roots, pixels(frustum)),
        )
    }

    /// The f64 polishing pass on given root records and intervals (needs `SHADER_F64`).
    pub fn polish(
        &self,
        scene: &Scene,
        frustum: &Frustum,
        form: &FrustumForm,
        roots: &[RootOut],
        intervals: &[[f32; 2]],
    ) -> Result<Vec<RootOut>, GpuError> {
        if !self.context.has_f64() {
            return Err(GpuError::Device("the device has no SHADER_F64".into()));
        }
        self.single_pass(
            (scene, frustum, form),
            frame_view(scene, frustum, form.degree()),
            &[
                (Resource::Roots, bytemuck::cast_slice(roots)),
                (Resource::ClipIntervals, bytemuck::cast_slice(intervals)),
            ],
            &[Kernel::HitList, Kernel::HitArgs, Kernel::Polish],
            |b| self.read(&b.roots, pixels(frustum)),
        )
    }

    /// The shading pass on given root records.
    pub fn shade(
        &self,
        scene: &Scene,
        frustum: &Frustum,
        form: &FrustumForm,
        roots: &[RootOut],
    ) -> Result<ShadeOutput, GpuError> {
        let n = pixels(frustum);
        self.single_pass(
            (scene, frustum, form),
            frame_view(scene, frustum, form.degree()),
            &[(Resource::Roots, bytemuck::cast_slice(roots))],
            &[
                Kernel::HitList,
                Kernel::HitArgs,
                Kernel::ShadeMisses,
                Kernel::Shade,
            ],
            |b| {
                let rgba: Vec<u32> = self.read(&b.rgba, n)?;
                let normals: Vec<[f32; 3]> = self.read(&b.normals, n)?;
                Ok(ShadeOutput {
                    rgba: rgba.iter().flat_map(|c| c.to_le_bytes()).collect(),
                    depth: self.read(&b.depth, n)?,
                    normal: normals,
                    // The PixelFlags byte (the word above it carries the root record).
                    flags: self
                        .read::<u32>(&b.flags, n)?
                        .into_iter()
                        .map(|f| f & 0xff)
                        .collect(),
                })
            },
        )
    }
}

/// What [`Renderer::fused_roots`] returns.
#[derive(Debug)]
pub struct FusedOutput {
    /// Each pixel's search interval.
    pub intervals: Vec<[f32; 2]>,
    /// The root records after the pass.
    pub records: Vec<RootOut>,
    /// The hits listed, in list order.
    pub hits: Vec<u32>,
}

fn pixels(frustum: &Frustum) -> usize {
    frustum.width as usize * frustum.height as usize
}
