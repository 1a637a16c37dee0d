//! A rendered frame: the RGBA8 image and the per-pixel AOV buffers (DESIGN §2.5), with the
//! per-stage timings and root-finder statistics. Its file formats (PNG, APNG, EXR) are in
//! [`crate::output`].

pub use crate::scene::{SCENE_KEYWORD, ViewMode};

/// Which of a frame's optional per-pixel buffers a renderer fills: the depth, the normals and
/// the iteration counts, 20 of the 25 bytes a pixel takes. The image and flags are always
/// filled. A buffer left out is empty (`Vec::new()`), so a caller that only writes the image
/// does not pay for memory it never reads: at 512² the three are 5 MB, 1,280 pages to fault in
/// and write; leaving out the normals and iterations took 4–7% off a whole `surfcast render`
/// of the Barth sextic on the CPU fast path, the depth about 1–5% more (README, "The CPU fast
/// path"). Renderers add what the scene's own passes read ([`FrameBuffers::needed_by`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameBuffers {
    pub depth: bool,
    pub normal: bool,
    pub iterations: bool,
}

impl FrameBuffers {
    /// Every buffer (the default).
    pub const ALL: FrameBuffers = FrameBuffers {
        depth: true,
        normal: true,
        iterations: true,
    };
    /// The image and flags only: what a PNG needs.
    pub const IMAGE: FrameBuffers = FrameBuffers {
        depth: false,
        normal: false,
        iterations: false,
    };

    /// These buffers and those the scene's post-processing reads: fog weighs colours by
    /// depth, antialiasing compares neighbours' depths and normals, and the depth, normals
    /// and iterations view modes show them.
    pub fn needed_by(self, scene: &crate::scene::Scene) -> FrameBuffers {
        let effects = &scene.effects;
        FrameBuffers {
            depth: self.depth
                || effects.fog
                || effects.antialias
                || scene.view_mode == ViewMode::Depth,
            normal: self.normal || effects.antialias || scene.view_mode == ViewMode::Normals,
            iterations: self.iterations || scene.view_mode == ViewMode::Iterations,
        }
    }
}

impl Default for FrameBuffers {
    fn default() -> FrameBuffers {
        FrameBuffers::ALL
    }
}

/// Per-pixel flag bits.

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct PixelFlags(pub u8);

impl PixelFlags {
    pub const HIT: u8 = 1;
    /// The hit is on the back side (the normal was turned to face the eye).
    pub const BACK: u8 = 2;
    pub const SINGULAR: u8 = 4;
    pub const EDGE: u8 = 8;
    /// At least one shadow-casting light is blocked at the hit.
    pub const SHADOWED: u8 = 16;

    pub fn hit(self) -> bool {
        self.0 & Self::HIT != 0
    }

    pub fn back(self) -> bool {
        self.0 & Self::BACK != 0
    }

    pub fn has(self, bit: u8) -> bool {
        self.0 & bit != 0
    }
}

/// The view-mode pass's twin: the colour of pixel `i` of `frame` in `mode` (not for
/// [`ViewMode::Shaded`], which keeps the image). Misses are black.
pub fn view_mode_color(
    frame: &Frame,
    i: usize,
    mode: ViewMode,
    (z_near, z_far): (f64, f64),
    cap: u32,
) -> [u8; 4] {
    let f = frame.flags[i];
    let q = |x: f64| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    let shown = f.hit()
        || f.has(PixelFlags::SINGULAR)
        || (mode == ViewMode::Iterations && frame.iterations[i] > 0);
    if !shown {
        return [0, 0, 0, 255];
    }
    match mode {
        ViewMode::Shaded => [
            frame.rgba[4 * i],
            frame.rgba[4 * i + 1],
            frame.rgba[4 * i + 2],
            255,
        ],
        ViewMode::Depth => {
            let t = 1.0 - (f64::from(frame.depth[i]) - z_near) / (z_far - z_near);
            [q(t), q(t), q(t), 255]
        }
        ViewMode::Normals => {
            let n = frame.normal[i].map(|x| 0.5 * (f64::from(x) + 1.0));
            [q(n[0]), q(n[1]), q(n[2]), 255]
        }
        ViewMode::Iterations => {
            let t = f64::from(frame.iterations[i] + 1).log2() / f64::from(cap + 1).log2();
            let c = heat_color(t);
            [c[0], c[1], c[2], 255]
        }
        ViewMode::Flags => {
            let mut c = if f.has(PixelFlags::SINGULAR) {
                [230.0, 40.0, 160.0]
            } else if f.has(PixelFlags::EDGE) {
                [240.0, 210.0, 40.0]
            } else if f.back() {
                [70.0, 110.0, 220.0]
            } else {
                [200.0, 200.0, 200.0]
            };
            if f.has(PixelFlags::SHADOWED) {
                c = c.map(|x| x * 0.5);
            }
            [c[0] as u8, c[1] as u8, c[2] as u8, 255]
        }
    }
}

/// Replaces the image of `frame` by its `mode` view (the CPU twin of `view_mode.wgsl`).
pub fn apply_view_mode(frame: &mut Frame, mode: ViewMode, depth_range: (f64, f64), cap: u32) {
    if mode == ViewMode::Shaded {
        return;
    }
    for i in 0..frame.pixel_count() {
        let c = view_mode_color(frame, i, mode, depth_range, cap);
        frame.rgba[4 * i..4 * i + 4].copy_from_slice(&c);
    }
}

/// How long one stage took.
#[derive(Clone, Debug, PartialEq)]
pub struct StageTiming {
    pub stage: &'static str,
    pub seconds: f64,
}

/// Root-finder statistics over the rays that were searched (those inside the clip sphere).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct IterationStats {
    pub rays_searched: u64,
    pub hits: u64,
    /// Searches stopped by the iteration cap.
    pub not_converged: u64,
    pub total_iterations: u64,
    pub max_iterations: u32,
}

impl IterationStats {
    /// Counts one searched ray (the twin of `iteration_stats.wgsl`).
    pub fn add(&mut self, iterations: u32, hit: bool, converged: bool) {
        self.rays_searched += 1;
        self.hits += u64::from(hit);
        self.not_converged += u64::from(!converged);
        self.total_iterations += u64::from(iterations);
        self.max_iterations = self.max_iterations.max(iterations);
    }

    pub fn mean(&self) -> f64 {
        if self.rays_searched == 0 {
            0.0
        } else {
            self.total_iterations as f64 / self.rays_searched as f64
        }
    }

    pub fn merge(&mut self, o: &IterationStats) {
        self.rays_searched += o.rays_searched;
        self.hits += o.hits;
        self.not_converged += o.not_converged;
        self.total_iterations += o.total_iterations;
        self.max_iterations = self.max_iterations.max(o.max_iterations);
    }
}

/// A rendered image with its AOVs, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    /// sRGB, 4 bytes per pixel.
    pub rgba: Vec<u8>,
    /// Forward depth z of the first hit (DESIGN §2.2), +inf where nothing is hit. Empty when
    /// the frame was rendered without it ([`FrameBuffers`]).
    pub depth: Vec<f32>,
    /// Unit world-space normal ∇f/‖∇f‖ turned to face the eye; zero where nothing is hit.
    /// Empty when the frame was rendered without it ([`FrameBuffers`]).
    pub normal: Vec<[f32; 3]>,
    /// Root-finder steps per pixel (0 for rays outside the clip sphere). Empty when the frame
    /// was rendered without it ([`FrameBuffers`]).
    pub iterations: Vec<u32>,
    pub flags: Vec<PixelFlags>,
    pub timings: Vec<StageTiming>,
    pub stats: IterationStats,
    /// Pixels the antialiasing pass worked on (0 when it did not run).
    pub edge_pixels: u64,
    /// Set when the renderer found f32 insufficient for this view and rendered it another
    /// way (see `surfcast_core::accuracy::f32_risk`).
    pub remedy: Option<Remedy>,
}

/// What a renderer did about a view that f32 cannot resolve.
#[derive(Clone, Debug, PartialEq)]
pub struct Remedy {
    /// Sampled rays whose f32 result the estimate calls ambiguous, of those sampled.
    pub ambiguous_rays: usize,
    pub sampled_rays: usize,
    /// What was done instead, e.g. "roots in f64 on the CPU".
    pub action: &'static str,
}

impl Frame {
    /// A frame of `width` × `height` background pixels.
    pub fn new(width: u32, height: u32, background: [u8; 4]) -> Frame {
        let mut frame = Frame::unfilled(width, height);
        for px in frame.rgba.chunks_mut(4) {
            px.copy_from_slice(&background);
        }
        frame.depth.fill(f32::INFINITY);
        frame
    }

    /// A frame whose buffers are allocated zeroed and not touched, for a renderer that writes
    /// every pixel's colour, depth, normal, flags and iterations itself (the CPU fast path,
    /// row by row on its threads; the GPU renderer, from its readback): the pages are then
    /// first touched (faulted in) as they are written rather than here. (At 512² the frame is
    /// 6 MB; filling it in [`Frame::new`] took about a millisecond of one core, 1.5 ms in a
    /// GPU frame on lavapipe.)
    pub fn unfilled(width: u32, height: u32) -> Frame {
        Frame::unfilled_with(width, height, FrameBuffers::ALL)
    }

    /// [`Frame::unfilled`] with only the optional buffers `buffers` names; the others empty.
    pub fn unfilled_with(width: u32, height: u32, buffers: FrameBuffers) -> Frame {
        let n = width as usize * height as usize;
        let len = |wanted: bool| if wanted { n } else { 0 };
        Frame {
            width,
            height,
            rgba: vec![0; 4 * n],
            depth: vec![0.0; len(buffers.depth)],
            normal: vec![[0.0; 3]; len(buffers.normal)],
            iterations: vec![0; len(buffers.iterations)],
            flags: vec![PixelFlags::default(); n],
            timings: Vec::new(),
            stats: IterationStats::default(),
            edge_pixels: 0,
            remedy: None,
        }
    }

    pub fn pixel_count(&self) -> usize {
        self.width as usize * self.height as usize
    }

    pub fn index(&self, column: u32, row: u32) -> usize {
        row as usize * self.width as usize + column as usize
    }

    /// Fraction of pixels that hit the surface.
    pub fn hit_fraction(&self) -> f64 {
        self.flags.iter().filter(|f| f.hit()).count() as f64 / self.pixel_count() as f64
    }
}

/// A colour map for t in [0, 1]: dark blue → cyan → yellow → white, readable on screen.
pub fn heat_color(t: f64) -> [u8; 4] {
    let t = t.clamp(0.0, 1.0);
    let stops = [
        [20.0, 20.0, 80.0],
        [30.0, 150.0, 200.0],
        [250.0, 220.0, 60.0],
        [255.0, 255.0, 255.0],
    ];
    let x = t * 3.0;
    let k = (x.floor() as usize).min(2);
    let f = x - k as f64;
    let c = [0, 1, 2].map(|j| (stops[k][j] * (1.0 - f) + stops[k + 1][j] * f).round() as u8);
    [c[0], c[1], c[2], 255]
}
