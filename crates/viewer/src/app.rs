//! The viewer's state and what it does with it: edits become scenes, scenes become jobs for
//! the render worker, finished jobs become textures egui shows. The panels are in
//! `panels.rs`.

use std::collections::{BTreeMap, VecDeque};
use std::path::{Path, PathBuf};
use std::time::Instant;

use eframe::egui;
use surfcast_core::accuracy::ErrorStats;
use surfcast_core::frame::IterationStats;
use surfcast_core::scene::{MAX_IMAGE_PIXELS, MAX_IMAGE_SIDE, Scene, SceneDescription};
use surfcast_gpu::TEXTURE_WIDTH_ALIGNMENT;

use crate::gpu::Gpu;
use crate::orbit::Orbit;
use crate::thumbnails::Thumbnails;
use crate::worker::{Done, Job, JobKind, Rendered};

/// The longest side of the error view: its f64 CPU reference costs seconds above that.
pub const REFERENCE_SIDE: u32 = 256;

/// Seconds for an animated parameter to sweep its range once.
pub const SWEEP_SECONDS: f64 = 4.0;

/// A free parameter's slider: its range and whether it is playing.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterSlider {
    pub min: f64,
    pub max: f64,
    pub playing: bool,
    /// Sweeping towards `max` (else towards `min`).
    pub rising: bool,
}

impl ParameterSlider {
    /// The range −5..5, widened to hold `value`.
    fn around(value: f64) -> ParameterSlider {
        ParameterSlider {
            min: value.min(-5.0),
            max: value.max(5.0),
            playing: false,
            rising: true,
        }
    }

    /// Moves `value` by `dt` seconds of the sweep, turning at the ends.
    pub fn advance(&mut self, value: f64, dt: f64) -> f64 {
        let step = (self.max - self.min) * dt / SWEEP_SECONDS;
        let mut v = if self.rising {
            value + step
        } else {
            value - step
        };
        if v >= self.max {
            v = self.max;
            self.rising = false;
        } else if v <= self.min {
            v = self.min;
            self.rising = true;
        }
        v
    }
}

/// What the stats strip shows of the last frame on screen.
#[derive(Clone, Debug, Default)]
pub struct ShownFrame {
    /// Stage timings (ms).
    pub timings: Vec<(&'static str, f64)>,
    pub stats: IterationStats,
    /// The job's wall time on the worker (s).
    pub seconds: f64,
    pub remedy: Option<String>,
    pub size: [u32; 2],
}

/// The error view: the GPU frame against the f64 CPU reference.
#[derive(Default)]
pub struct ErrorView {
    /// Shown instead of the view.
    pub on: bool,
    /// The scene the reference was computed for (without size and view mode).
    pub key: Option<String>,
    pub image: Option<(wgpu::Texture, egui::TextureId)>,
    pub stats: Option<ErrorStats>,
    pub message: Option<String>,
}

/// The viewer's state: the scene as edited, the last scene that validated (what is shown),
/// the camera orbit, and the GPU.
pub struct ViewerApp {
    pub(crate) description: SceneDescription,
    pub(crate) origin: String,
    /// The equation as typed.
    pub(crate) equation: String,
    /// Why the typed equation (or another edit) does not make a scene; the last good image
    /// stays.
    pub(crate) error: Option<String>,
    pub(crate) scene: Option<Scene>,
    pub(crate) orbit: Orbit,
    /// The camera the orbit turns (the scene's when the orbit was last reset).
    base_camera: Option<surfcast_core::Camera>,
    pub(crate) gpu: Result<Gpu, String>,
    /// The last GPU failure and what to do about it.
    pub(crate) gpu_error: Option<String>,
    /// The shown scene changed since the last view job was sent.
    dirty: bool,
    /// The size of the last view job sent.
    sent_size: Option<[u32; 2]>,
    pub(crate) shown: Option<ShownFrame>,
    renders: u64,
    /// When the last frames reached the screen (for frames per second).
    frame_clock: VecDeque<Instant>,
    /// Share of the window's pixels rendered (1 = full resolution).
    pub(crate) resolution_scale: f32,
    /// The image is being dragged: render at reduced resolution until it stops.
    interacting: bool,
    /// The wheel changes the clip sphere's radius (as in SURFER) instead of the distance.
    pub(crate) wheel_zooms_clip: bool,
    /// Where the scene is saved on every valid change, so that a crash loses nothing.
    autosave: Option<PathBuf>,
    /// A valid change not autosaved yet: saved once no drag or animation is under way, so
    /// that those do not write the file every frame.
    unsaved: bool,
    /// The path of the file panel (open, save, export).
    pub(crate) path: String,
    pub(crate) export_size: [u32; 2],
    /// The last file action's outcome.
    pub(crate) status: Option<String>,
    pub(crate) show_help: bool,
    /// The side and bottom panels are shown (Tab hides them, leaving the image).
    pub(crate) panels: bool,
    pub(crate) sliders: BTreeMap<String, ParameterSlider>,
    pub(crate) thumbnails: Thumbnails,
    pub(crate) error_view: ErrorView,
}

impl ViewerApp {
    pub fn new(
        cc: &eframe::CreationContext<'_>,
        description: SceneDescription,
        origin: &str,
    ) -> Self {
        let gpu = match &cc.wgpu_render_state {
            Some(rs) => Gpu::new(rs, &cc.egui_ctx),
            None => Err("no wgpu device: start the viewer with the wgpu renderer".into()),
        };
        let mut app = ViewerApp {
            equation: description.surface.equation.clone(),
            description,
            origin: origin.to_string(),
            error: None,
            scene: None,
            orbit: Orbit::default(),
            base_camera: None,
            gpu,
            gpu_error: None,
            dirty: true,
            sent_size: None,
            shown: None,
            renders: 0,
            frame_clock: VecDeque::new(),
            resolution_scale: 1.0,
            interacting: false,
            wheel_zooms_clip: false,
            autosave: None,
            unsaved: false,
            path: "scene.toml".into(),
            export_size: [1024, 1024],
            status: None,
            show_help: false,
            panels: true,
            sliders: BTreeMap::new(),
            thumbnails: Thumbnails::default(),
            error_view: ErrorView::default(),
        };
        app.rebuild();
        app.frame_orbit();
        app
    }

    /// Draws the view with the GPU kernels (`false`) or the CPU fast path (`true`), whatever
    /// the adapter; by default the CPU on a software adapter (lavapipe), as `surfcast render
    /// --backend auto` does. The next frame is drawn the new way.
    pub fn set_cpu_frames(&mut self, cpu_frames: bool) -> Result<(), String> {
        let gpu = self.gpu.as_mut().map_err(|e| e.clone())?;
        gpu.set_cpu_frames(cpu_frames)?;
        self.dirty = true;
        Ok(())
    }

    /// Turns the camera as a mouse drag of (dx, dy) points would (for measurements and
    /// scripted views).
    pub fn orbit_by(&mut self, dx: f32, dy: f32) {
        self.orbit.drag(dx, dy);
        self.set_camera_from_orbit();
    }

    /// Whether the view is drawn by the CPU fast path.
    pub fn cpu_frames(&self) -> bool {
        self.gpu.as_ref().is_ok_and(|g| g.cpu_frames())
    }

    /// Saves the scene to `path` on every valid change from now on.
    pub fn with_autosave(mut self, path: PathBuf) -> Self {
        self.set_autosave(path);
        self
    }

    /// As [`ViewerApp::with_autosave`], on an app already running.
    pub fn set_autosave(&mut self, path: PathBuf) {
        self.autosave = Some(path);
        self.save_autosave();
    }

    fn save_autosave(&self) {
        if let Some(path) = &self.autosave {
            if let Some(dir) = path.parent() {
                let _ = std::fs::create_dir_all(dir);
            }
            // Best effort: the session goes on if the state directory is not writable.
            let _ = surfcast_core::output::write_bytes_atomically(
                path,
                self.description.to_toml().as_bytes(),
            );
        }
    }

    /// Writes the scene as TOML to `path` (a temporary file renamed over it).
    pub fn save_scene(&mut self, path: &Path) -> Result<(), String> {
        surfcast_core::output::write_bytes_atomically(path, self.description.to_toml().as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))
    }

    /// Replaces the scene with the one in `path`.
    pub fn open_scene(&mut self, path: &Path) -> Result<(), String> {
        let d = SceneDescription::from_file(path).map_err(|e| e.to_string())?;
        Scene::new(d.clone(), &path.display().to_string()).map_err(|e| e.to_string())?;
        self.origin = path.display().to_string();
        self.replace_description(d);
        Ok(())
    }

    /// Replaces the scene with a gallery scene and frames it.
    pub fn open_gallery(&mut self, name: &str) {
        let Ok(d) = surfcast_core::gallery::description(name) else {
            self.error = Some(format!("no gallery scene {name}"));
            return;
        };
        self.origin = format!("gallery:{name}");
        self.replace_description(d);
    }

    fn replace_description(&mut self, d: SceneDescription) {
        self.equation = d.surface.equation.clone();
        self.description = d;
        self.sliders.clear();
        self.rebuild();
        self.frame_orbit();
    }

    /// Renders the current view at `size` and writes it as PNG (and EXR if the path ends in
    /// .exr), complete or not at all. A GPU failure restarts the renderer.
    pub fn export(&mut self, path: &Path, size: [u32; 2]) -> Result<(), String> {
        let Some(scene) = &self.scene else {
            return Err("no valid scene".into());
        };
        let sized = scene
            .with_size(size[0], size[1])
            .map_err(|e| format!("export: {e}"))?;
        let Ok(gpu) = &mut self.gpu else {
            return Err("no GPU renderer".into());
        };
        let frame = match gpu.renderer.render(&sized) {
            Ok(frame) => frame,
            Err(e) => {
                let message = format!(
                    "export at {}x{} failed on the GPU ({e}); try a smaller size — the renderer was restarted",
                    size[0], size[1]
                );
                self.restart_gpu(&message);
                return Err(message);
            }
        };
        let is_exr = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
        if is_exr {
            frame.write_exr(path)
        } else {
            frame.write_png_with_scene(path, &sized.description)
        }
        .map_err(|e| e.to_string())
    }

    /// The error shown for the current edit, if any.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// The last GPU failure shown, if any.
    pub fn gpu_error(&self) -> Option<&str> {
        self.gpu_error.as_deref()
    }

    /// The scene being shown (the last one that validated).
    pub fn scene(&self) -> Option<&Scene> {
        self.scene.as_ref()
    }

    /// The passes of the frame on screen.
    pub fn passes(&self) -> Vec<&'static str> {
        self.shown
            .as_ref()
            .map(|s| s.timings.iter().map(|(p, _)| *p).collect())
            .unwrap_or_default()
    }

    /// What the stats strip shows of the frame on screen.
    pub fn shown_frame(&self) -> Option<&ShownFrame> {
        self.shown.as_ref()
    }

    /// The size of the view's texture on screen, if one is shown.
    pub fn shown_texture_size(&self) -> Option<[u32; 2]> {
        let gpu = self.gpu.as_ref().ok()?;
        gpu.shown.as_ref().map(|(t, _)| [t.width(), t.height()])
    }

    /// How many view frames have reached the screen.
    pub fn renders(&self) -> u64 {
        self.renders
    }

    /// The gallery thumbnails rendered so far.
    pub fn thumbnails_ready(&self) -> usize {
        self.thumbnails.ready()
    }

    /// The error view's statistics, once its reference is computed.
    pub fn error_stats(&self) -> Option<ErrorStats> {
        self.error_view.stats
    }

    /// Whether the worker has jobs in flight.
    pub fn rendering(&self) -> bool {
        self.gpu.as_ref().is_ok_and(|g| g.worker.is_busy())
    }

    /// Whether a view (or the error view's reference) is in flight, or the scene changed
    /// since the last view was sent.
    pub fn rendering_view(&self) -> bool {
        self.dirty
            || self.gpu.as_ref().is_ok_and(|g| {
                g.worker.is_busy_with(&JobKind::View) || g.worker.is_busy_with(&JobKind::Reference)
            })
    }

    /// Shows `mode` (as the View menu does).
    pub fn set_view_mode(&mut self, mode: surfcast_core::frame::ViewMode) {
        self.description.image.mode = Some(mode);
        self.error_view.on = false;
        self.rebuild();
    }

    /// Blocks until the view (and the error view's reference) in flight are done and takes
    /// their results, as the next frame would (for tests, which step frames faster than the
    /// worker renders).
    pub fn finish_rendering(&mut self) {
        let Ok(gpu) = &mut self.gpu else { return };
        let mut done = gpu.worker.wait_for(&JobKind::View);
        done.extend(gpu.worker.wait_for(&JobKind::Reference));
        self.take_results(done);
    }

    /// Blocks until every gallery thumbnail is done (tests).
    pub fn finish_thumbnails(&mut self) {
        let Ok(gpu) = &mut self.gpu else { return };
        let mut done = Vec::new();
        for name in self.thumbnails.pending() {
            done.extend(gpu.worker.wait_for(&JobKind::Thumbnail(name)));
        }
        self.take_results(done);
    }

    /// Replaces the renderer and its worker, as after a GPU failure (pipelines and buffers
    /// are rebuilt on the same device; the view is rendered again).
    pub fn restart_gpu(&mut self, why: &str) {
        if let Ok(gpu) = &mut self.gpu {
            match gpu.restart() {
                Ok(()) => {
                    self.gpu_error = Some(format!(
                        "{why}. If it happens again, lower the resolution or restart the viewer (the scene is autosaved)."
                    ));
                }
                Err(e) => self.gpu = Err(format!("{why}; {e}")),
            }
        }
        self.thumbnails.forget_pending();
        self.error_view.key = None;
        self.dirty = true;
        self.sent_size = None;
    }

    /// Validates the edited description; on success it becomes the shown scene. Names the
    /// equation uses that are not variables become parameters (starting at 1) with sliders.
    pub(crate) fn rebuild(&mut self) {
        self.description.surface.equation = self.equation.clone();
        for _ in 0..8 {
            match Scene::new(self.description.clone(), &self.origin) {
                Ok(scene) => {
                    self.scene = Some(scene);
                    self.error = None;
                    self.dirty = true;
                    for (name, value) in &self.description.surface.parameters {
                        self.sliders
                            .entry(name.clone())
                            .or_insert_with(|| ParameterSlider::around(*value));
                    }
                    self.unsaved = true;
                    return;
                }
                Err(e) => {
                    let message = e.to_string();
                    if let Some(name) = unknown_name(&message) {
                        self.description.surface.parameters.insert(name, 1.0);
                        continue;
                    }
                    self.error = Some(message);
                    return;
                }
            }
        }
    }

    fn set_camera_from_orbit(&mut self) {
        let Some(base) = &self.base_camera else {
            return;
        };
        let (eye, target) = self.orbit.eye_and_target(base);
        self.description.camera.eye = Some(eye.to_array());
        self.description.camera.target = Some(target.to_array());
        let Some(scene) = &self.scene else { return };
        self.description.camera.up = Some(scene.camera.up.to_array());
        self.description.camera.fov_y_deg = Some(scene.camera.fov_y_deg);
        self.rebuild();
    }

    /// The shown scene at `size` pixels.
    fn sized_scene(&self, size: [u32; 2]) -> Option<Scene> {
        self.scene.as_ref()?.with_size(size[0], size[1]).ok()
    }

    /// Sends the view at `size` to the worker if it changed and the worker is free of views.
    fn request_view(&mut self, size: [u32; 2]) {
        let changed = self.dirty || self.sent_size != Some(size);
        let Ok(gpu) = &self.gpu else { return };
        if !changed || gpu.worker.is_busy_with(&JobKind::View) {
            return;
        }
        let Some(scene) = self.sized_scene(size) else {
            return;
        };
        let Ok(gpu) = &mut self.gpu else { return };
        let texture = gpu.view_texture(size);
        gpu.worker.send(Job {
            kind: JobKind::View,
            scene,
            texture,
        });
        self.dirty = false;
        self.sent_size = Some(size);
    }

    /// The scene as the error view's reference sees it: everything but size and view mode.
    fn reference_key(&self) -> Option<String> {
        let mut d = self.scene.as_ref()?.description.clone();
        d.image.width = None;
        d.image.height = None;
        d.image.mode = None;
        Some(d.to_toml())
    }

    /// Whether the error view's reference is of the shown scene.
    pub fn reference_is_current(&self) -> bool {
        self.error_view.key.is_some() && self.error_view.key == self.reference_key()
    }

    /// Starts computing the error view of the shown scene: the GPU frame against the f64
    /// reference at `REFERENCE_SIDE` pixels on the longer side, with the view's aspect.
    pub(crate) fn compute_reference(&mut self, aspect: f32) {
        let key = self.reference_key();
        let side = REFERENCE_SIDE as f32;
        let size = if aspect >= 1.0 {
            [REFERENCE_SIDE, (side / aspect).round().max(2.0) as u32]
        } else {
            [(side * aspect).round().max(2.0) as u32, REFERENCE_SIDE]
        };
        let Some(mut scene) = self.sized_scene(size) else {
            return;
        };
        scene.view_mode = surfcast_core::frame::ViewMode::Shaded;
        let Ok(gpu) = &mut self.gpu else { return };
        if gpu.worker.is_busy_with(&JobKind::Reference) {
            return;
        }
        let texture = gpu.texture(size, "surfcast error view");
        gpu.worker.send(Job {
            kind: JobKind::Reference,
            scene,
            texture,
        });
        self.error_view.key = key;
        self.error_view.message = Some("computing the f64 reference…".into());
    }

    /// Takes the worker's finished jobs.
    fn take_results(&mut self, done: Vec<Done>) {
        for d in done {
            match (d.kind, d.result) {
                (JobKind::View, Ok(Rendered::Texture(frame))) => {
                    let size = [d.texture.width(), d.texture.height()];
                    log::debug!(
                        "view {size:?}: {:.1} ms on the worker, passes {:?}",
                        d.seconds * 1e3,
                        frame.timings
                    );
                    if let Ok(gpu) = &mut self.gpu {
                        gpu.show(d.texture);
                    }
                    self.shown = Some(ShownFrame {
                        timings: frame
                            .timings
                            .iter()
                            .map(|t| (t.stage, t.seconds * 1e3))
                            .collect(),
                        stats: frame.stats,
                        seconds: d.seconds,
                        remedy: frame.remedy.map(|r| r.action.to_string()),
                        size,
                    });
                    self.renders += 1;
                    let now = Instant::now();
                    self.frame_clock.push_back(now);
                    while self
                        .frame_clock
                        .front()
                        .is_some_and(|t| now.duration_since(*t).as_secs_f64() > 1.0)
                    {
                        self.frame_clock.pop_front();
                    }
                }
                (JobKind::Thumbnail(name), result) => {
                    if let Ok(gpu) = &self.gpu {
                        self.thumbnails.finish(gpu, name, d.texture, result);
                    }
                }
                (JobKind::Reference, Ok(Rendered::Reference(stats))) => {
                    if let Ok(gpu) = &self.gpu {
                        let id = gpu.point(self.error_view.image.as_ref().map(|i| i.1), &d.texture);
                        self.error_view.image = Some((d.texture, id));
                    }
                    self.error_view.stats = Some(stats);
                    self.error_view.message = None;
                }
                (kind, Err(e)) => {
                    if kind == JobKind::Reference {
                        self.error_view.message = Some(format!("reference failed: {e}"));
                    } else {
                        self.restart_gpu(&format!("GPU error: {e}"));
                    }
                }
                (_, Ok(_)) => {}
            }
        }
    }

    /// Frames that reached the screen in the last second.
    pub fn frames_per_second(&self) -> usize {
        self.frame_clock
            .iter()
            .filter(|t| t.elapsed().as_secs_f64() <= 1.0)
            .count()
    }

    /// Starts the orbit from the shown scene's camera.
    fn frame_orbit(&mut self) {
        if let Some(s) = &self.scene {
            self.orbit = Orbit::from_camera(&s.camera);
            self.base_camera = Some(s.camera);
        }
    }

    /// Back to the scene's default camera (the clip sphere framed from +z).
    pub(crate) fn reset_view(&mut self) {
        self.description.camera = Default::default();
        self.rebuild();
        self.frame_orbit();
    }

    pub(crate) fn export_to_path(&mut self) {
        let mut path = PathBuf::from(&self.path);
        let is_image = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("png") || e.eq_ignore_ascii_case("exr"));
        if !is_image {
            path.set_extension("png");
        }
        self.status = Some(match self.export(&path, self.export_size) {
            Ok(()) => format!("exported {}", path.display()),
            Err(e) => e,
        });
    }

    pub(crate) fn save_to_path(&mut self) {
        let path = PathBuf::from(&self.path);
        self.status = Some(match self.save_scene(&path) {
            Ok(()) => format!("saved {}", path.display()),
            Err(e) => e,
        });
    }

    /// Advances the playing parameters by `dt` seconds; whether any is playing.
    fn animate(&mut self, dt: f64) -> bool {
        let mut any = false;
        for (name, slider) in &mut self.sliders {
            if !slider.playing {
                continue;
            }
            if let Some(value) = self.description.surface.parameters.get_mut(name) {
                *value = slider.advance(*value, dt);
                any = true;
            }
        }
        if any {
            self.rebuild();
        }
        any
    }

    /// Shortcuts that act whenever no text field has the keyboard.
    fn shortcuts(&mut self, ctx: &egui::Context) {
        let typing = ctx.memory(|m| m.focused().is_some());
        let (save, export, reset, help, panels) = ctx.input(|i| {
            (
                i.modifiers.command && i.key_pressed(egui::Key::S),
                i.modifiers.command && i.key_pressed(egui::Key::E),
                !typing && i.key_pressed(egui::Key::R),
                i.key_pressed(egui::Key::F1),
                !typing && i.key_pressed(egui::Key::Tab),
            )
        });
        if save {
            self.save_to_path();
        }
        if export {
            self.export_to_path();
        }
        if reset {
            self.reset_view();
        }
        if help {
            self.show_help = !self.show_help;
        }
        if panels {
            self.panels = !self.panels;
        }
    }

    /// Shows or hides the side and bottom panels.
    pub fn set_panels(&mut self, shown: bool) {
        self.panels = shown;
    }

    /// The central image: the view (or the error view), orbit, pan and zoom.
    fn image(&mut self, ui: &mut egui::Ui) {
        let available = ui.available_size();
        let ppp = ui.pixels_per_point();
        // Half resolution while dragging, refined when the mouse stops.
        let scale = self.resolution_scale * if self.interacting { 0.5 } else { 1.0 };
        let pixels = available * ppp * scale;
        if let Ok(gpu) = &self.gpu {
            let size = view_texture_size([pixels.x, pixels.y], gpu.max_texture_side());
            self.request_view(size);
        }
        if self.error_view.on && !self.reference_is_current() {
            let aspect = available.x / available.y.max(1.0);
            self.compute_reference(aspect);
        }
        let Ok(gpu) = &self.gpu else {
            ui.label("The GPU renderer is not available.");
            return;
        };
        let shown = match (&self.error_view.image, self.error_view.on) {
            (Some((texture, id)), true) => Some((texture, *id)),
            _ => gpu.shown.as_ref().map(|(t, id)| (t, *id)),
        };
        let Some((texture, id)) = shown else {
            ui.label("rendering…");
            return;
        };
        // The image fills the panel, keeping its aspect (the view's texture has the panel's
        // aspect; the error view's may not, after a resize).
        let aspect = texture.height() as f32 / texture.width() as f32;
        let size = egui::vec2(available.x, (available.x * aspect).min(available.y));
        let size = egui::vec2(size.y / aspect, size.y);
        let response = ui.add(
            egui::Image::new(egui::load::SizedTexture::new(id, size)).sense(egui::Sense::drag()),
        );
        let was_interacting = self.interacting;
        self.interacting = response.dragged();
        if was_interacting && !self.interacting {
            self.dirty = true;
        }
        let drag = response.drag_delta();
        let scroll = if response.hovered() {
            ui.input(|i| i.smooth_scroll_delta.y)
        } else {
            0.0
        };
        if drag != egui::Vec2::ZERO || scroll != 0.0 {
            if response.dragged_by(egui::PointerButton::Primary) || drag == egui::Vec2::ZERO {
                self.orbit.drag(drag.x, drag.y);
            } else {
                // Secondary or middle drag pans: the target moves in the view plane.
                self.orbit.pan(drag.x, drag.y, size.y);
            }
            let boxed = self.description.clip.kind == Some(surfcast_core::scene::ClipKind::Box);
            if self.wheel_zooms_clip && scroll != 0.0 && !boxed {
                let r = self.description.clip.radius.unwrap_or(2.0);
                self.description.clip.radius = Some(r * (-f64::from(scroll) * 0.002).exp());
            } else {
                self.orbit.zoom(scroll);
            }
            self.set_camera_from_orbit();
        }
    }
}

impl std::fmt::Debug for ViewerApp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ViewerApp")
            .field("equation", &self.equation)
            .field("error", &self.error)
            .field("renders", &self.renders)
            .finish()
    }
}

/// The name in a scene error "… unknown name 'a' at …", if that is the error.
fn unknown_name(message: &str) -> Option<String> {
    let rest = message.split("unknown name '").nth(1)?;
    let name = rest.split('\'').next()?;
    (!name.is_empty() && name.chars().all(|c| c.is_alphanumeric() || c == '_'))
        .then(|| name.to_string())
}

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        if let Ok(gpu) = &mut self.gpu {
            let done = gpu.worker.finished();
            self.take_results(done);
        }
        self.shortcuts(ui.ctx());
        let dt = f64::from(ui.input(|i| i.stable_dt)).min(0.1);
        let playing = self.animate(dt);
        self.help_window(ui.ctx());
        if self.panels {
            // At most half the window, so a small window still shows the image.
            let half = (ui.available_width() * 0.5).max(120.0);
            egui::Panel::left("controls")
                .default_size(320.0_f32.min(half))
                .max_size(half)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| self.controls(ui));
                });
            // The stats strip takes at most a third of the height, scrolling beyond.
            let third = (ui.available_height() / 3.0).max(40.0);
            egui::Panel::bottom("stats").max_size(third).show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.stats(ui));
            });
        }
        egui::CentralPanel::default().show(ui, |ui| self.image(ui));
        if self.unsaved && !self.interacting && !playing {
            self.save_autosave();
            self.unsaved = false;
        }
        if playing {
            ui.ctx().request_repaint();
        } else if self.frames_per_second() > 0 {
            // Once more after the rate's window, so an idle strip does not keep a stale rate.
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_secs_f64(1.05));
        }
    }
}

/// The view's texture size for a panel of `pixels` (physical pixels, any values, even zero,
/// negative or NaN while a window is being made or shrunk), at most `max_side` a side.
///
/// Texture copies need widths in multiples of [`TEXTURE_WIDTH_ALIGNMENT`]: the width is
/// rounded up and the height scaled with it, so the texture fills the panel with square
/// pixels. A panel narrower than that alignment would scale its height by up to 64×, so the
/// height is clamped too (the image is then shown letterboxed), as is the pixel count
/// ([`MAX_IMAGE_PIXELS`]).
pub fn view_texture_size(pixels: [f32; 2], max_side: u32) -> [u32; 2] {
    let clean = |x: f32| if x.is_finite() { x.max(1.0) } else { 1.0 };
    let (px, py) = (clean(pixels[0]), clean(pixels[1]));
    let max_side = max_side.clamp(TEXTURE_WIDTH_ALIGNMENT, MAX_IMAGE_SIDE);
    let max_width = max_side / TEXTURE_WIDTH_ALIGNMENT * TEXTURE_WIDTH_ALIGNMENT;
    let width = ((px.ceil() as u32).div_ceil(TEXTURE_WIDTH_ALIGNMENT) * TEXTURE_WIDTH_ALIGNMENT)
        .min(max_width);
    let max_height = max_side.min((MAX_IMAGE_PIXELS / u64::from(width)) as u32);
    let height = (f64::from(py) * f64::from(width) / f64::from(px)).round();
    let height = (height.min(f64::from(max_height)) as u32).max(2);
    [width, height]
}

#[cfg(test)]
mod tests {
    use super::{TEXTURE_WIDTH_ALIGNMENT, view_texture_size};
    use surfcast_core::scene::MAX_IMAGE_PIXELS;

    #[test]
    fn view_textures_fit_the_device_for_any_panel() {
        let sides = [
            f32::NAN,
            f32::NEG_INFINITY,
            -40.0,
            0.0,
            0.4,
            1.0,
            2.5,
            13.0,
            63.0,
            64.0,
            65.0,
            200.0,
            300.0,
            767.3,
            4000.0,
            9000.0,
            20000.0,
            1e9,
            f32::INFINITY,
        ];
        for max_side in [2048, 8192, 16384, 32768] {
            for &x in &sides {
                for &y in &sides {
                    let [w, h] = view_texture_size([x, y], max_side);
                    let at = format!("panel {x}×{y}, limit {max_side}: {w}×{h}");
                    assert_eq!(w % TEXTURE_WIDTH_ALIGNMENT, 0, "{at}");
                    assert!(w >= TEXTURE_WIDTH_ALIGNMENT && h >= 2, "{at}");
                    assert!(w <= max_side && h <= max_side, "{at}");
                    assert!(u64::from(w) * u64::from(h) <= MAX_IMAGE_PIXELS, "{at}");
                }
            }
        }
        // Ordinary panels keep their aspect with square pixels.
        assert_eq!(view_texture_size([768.0, 654.0], 8192), [768, 654]);
        assert_eq!(view_texture_size([700.0, 350.0], 8192), [704, 352]);
    }
}
