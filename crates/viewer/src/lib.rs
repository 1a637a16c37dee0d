//! The surfcast viewer: an eframe app that ray casts on egui's own wgpu device.
//!
//! The image is rendered by `surfcast_gpu::Renderer::render_to_texture` into a texture that
//! egui shows directly (no CPU readback). The app renders only when the scene changed, so an
//! idle window costs nothing. `surfcast view` (the binary) calls [`run`]; tests drive
//! [`ViewerApp`] through egui_kittest.

mod orbit;

use eframe::egui;
use eframe::egui_wgpu;
use surfcast_core::scene::{Scene, SceneDescription};
use surfcast_gpu::{Context, Renderer, RendererOptions, TEXTURE_WIDTH_ALIGNMENT};

pub use orbit::Orbit;

/// Opens the viewer window on `description`; the scene is autosaved to [`autosave_path`] on
/// every valid change.
pub fn run(description: SceneDescription, origin: &str) -> Result<(), eframe::Error> {
    let origin = origin.to_string();
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("surfcast")
            .with_inner_size([1100.0, 720.0]),
        ..Default::default()
    };
    eframe::run_native(
        "surfcast",
        options,
        Box::new(move |cc| {
            let app = ViewerApp::new(cc, description, &origin);
            Ok(Box::new(match autosave_path() {
                Some(path) => app.with_autosave(path),
                None => app,
            }))
        }),
    )
}

/// The GPU side: the renderer on egui's device and the texture it draws into.
struct Gpu {
    render_state: egui_wgpu::RenderState,
    renderer: Renderer,
    adapter: String,
    target: Option<Target>,
}

struct Target {
    texture: wgpu::Texture,
    id: egui::TextureId,
    size: [u32; 2],
}

/// The viewer's state: the scene as edited, the last scene that validated (what is shown),
/// the camera orbit, and the GPU.
pub struct ViewerApp {
    description: SceneDescription,
    origin: String,
    /// The equation as typed.
    equation: String,
    /// Why the typed equation (or another edit) does not make a scene; the last good image
    /// stays.
    error: Option<String>,
    scene: Option<Scene>,
    orbit: Orbit,
    /// The camera the orbit turns (the scene's when the orbit was last reset).
    base_camera: Option<surfcast_core::Camera>,
    gpu: Result<Gpu, String>,
    /// The scene changed since the last render.
    dirty: bool,
    /// Stage timings of the last render (ms).
    timings: Vec<(&'static str, f64)>,
    /// Passes of the last render, in order.
    passes: Vec<&'static str>,
    renders: u64,
    /// Share of the window's pixels rendered (1 = full resolution).
    resolution_scale: f32,
    /// The image is being dragged: render at reduced resolution until it stops.
    interacting: bool,
    /// The wheel changes the clip sphere's radius (as in SURFER) instead of the distance.
    wheel_zooms_clip: bool,
    /// Where the scene is saved on every valid change, so that a crash loses nothing.
    autosave: Option<std::path::PathBuf>,
    /// The path of the file panel (open, save, export).
    path: String,
    export_size: [u32; 2],
    /// The last file action's outcome.
    status: Option<String>,
    show_help: bool,
}

impl ViewerApp {
    pub fn new(
        cc: &eframe::CreationContext<'_>,
        description: SceneDescription,
        origin: &str,
    ) -> Self {
        let gpu = match &cc.wgpu_render_state {
            Some(rs) => {
                let context = Context::from_device(
                    rs.device.clone(),
                    rs.queue.clone(),
                    rs.adapter.get_info(),
                );
                let adapter = context.adapter_description();
                Renderer::new(&context, RendererOptions::gpu_only())
                    .map(|renderer| Gpu {
                        render_state: rs.clone(),
                        renderer,
                        adapter,
                        target: None,
                    })
                    .map_err(|e| format!("cannot start the GPU renderer: {e}"))
            }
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
            dirty: true,
            timings: Vec::new(),
            passes: Vec::new(),
            renders: 0,
            resolution_scale: 1.0,
            interacting: false,
            wheel_zooms_clip: false,
            autosave: None,
            path: "scene.toml".into(),
            export_size: [1024, 1024],
            status: None,
            show_help: false,
        };
        app.rebuild();
        app.frame_orbit();
        app
    }

    /// Saves the scene to `path` on every valid change from now on.
    pub fn with_autosave(mut self, path: std::path::PathBuf) -> Self {
        self.set_autosave(path);
        self
    }

    /// As [`ViewerApp::with_autosave`], on an app already running.
    pub fn set_autosave(&mut self, path: std::path::PathBuf) {
        self.autosave = Some(path);
        self.save_autosave();
    }

    fn save_autosave(&self) {
        if let Some(path) = &self.autosave {
            if let Some(dir) = path.parent() {
                let _ = std::fs::create_dir_all(dir);
            }
            // Best effort: the session goes on if the state directory is not writable.
            let _ = surfcast_core::frame::write_bytes_atomically(
                path,
                self.description.to_toml().as_bytes(),
            );
        }
    }

    /// Writes the scene as TOML to `path` (a temporary file renamed over it).
    pub fn save_scene(&mut self, path: &std::path::Path) -> Result<(), String> {
        surfcast_core::frame::write_bytes_atomically(path, self.description.to_toml().as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))
    }

    /// Replaces the scene with the one in `path`.
    pub fn open_scene(&mut self, path: &std::path::Path) -> Result<(), String> {
        let d = SceneDescription::from_file(path).map_err(|e| e.to_string())?;
        Scene::new(d.clone(), &path.display().to_string()).map_err(|e| e.to_string())?;
        self.origin = path.display().to_string();
        self.equation = d.surface.equation.clone();
        self.description = d;
        self.rebuild();
        self.frame_orbit();
        Ok(())
    }

    /// Renders the current view at `size` and writes it as PNG (and EXR if the path ends in
    /// .exr), complete or not at all.
    pub fn export(&mut self, path: &std::path::Path, size: [u32; 2]) -> Result<(), String> {
        let Ok(gpu) = &self.gpu else {
            return Err("no GPU renderer".into());
        };
        let Some(scene) = &self.scene else {
            return Err("no valid scene".into());
        };
        let mut d = scene.description.clone();
        d.image.width = Some(size[0]);
        d.image.height = Some(size[1]);
        let sized = Scene::new(d, &self.origin).map_err(|e| e.to_string())?;
        let frame = gpu
            .renderer
            .render(&sized)
            .map_err(|e| format!("export: {e}"))?;
        let is_exr = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
        if is_exr {
            frame.write_exr(path)
        } else {
            frame.write_png(path)
        }
        .map_err(|e| e.to_string())
    }

    /// The error shown for the current edit, if any.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// The scene being shown (the last one that validated).
    pub fn scene(&self) -> Option<&Scene> {
        self.scene.as_ref()
    }

    /// The passes of the last render.
    pub fn passes(&self) -> &[&'static str] {
        &self.passes
    }

    /// How many frames have been rendered.
    pub fn renders(&self) -> u64 {
        self.renders
    }

    /// Validates the edited description; on success it becomes the shown scene. Names the
    /// equation uses that are not variables become parameters (starting at 1) with sliders.
    fn rebuild(&mut self) {
        self.description.surface.equation = self.equation.clone();
        for _ in 0..8 {
            match Scene::new(self.description.clone(), &self.origin) {
                Ok(scene) => {
                    self.scene = Some(scene);
                    self.error = None;
                    self.dirty = true;
                    self.save_autosave();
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

    /// Renders the shown scene at `size` into the texture, if anything changed.
    fn render(&mut self, size: [u32; 2]) {
        let Ok(gpu) = &mut self.gpu else { return };
        let Some(scene) = &self.scene else { return };
        let size_changed = gpu.target.as_ref().is_none_or(|t| t.size != size);
        if !(self.dirty || size_changed) {
            return;
        }
        let mut d = scene.description.clone();
        d.image.width = Some(size[0]);
        d.image.height = Some(size[1]);
        let Ok(sized) = Scene::new(d, &self.origin) else {
            return;
        };
        if size_changed {
            let texture = gpu
                .render_state
                .device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some("surfcast view"),
                    size: wgpu::Extent3d {
                        width: size[0],
                        height: size[1],
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    // The bytes are sRGB-encoded already, which is what egui expects of its textures
                    // (an sRGB format would decode them a second time).
                    format: wgpu::TextureFormat::Rgba8Unorm,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                    view_formats: &[],
                });
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            let mut egui_renderer = gpu.render_state.renderer.write();
            let id = match gpu.target.take() {
                Some(old) => {
                    egui_renderer.update_egui_texture_from_wgpu_texture(
                        &gpu.render_state.device,
                        &view,
                        wgpu::FilterMode::Linear,
                        old.id,
                    );
                    old.id
                }
                None => egui_renderer.register_native_texture(
                    &gpu.render_state.device,
                    &view,
                    wgpu::FilterMode::Linear,
                ),
            };
            gpu.target = Some(Target { texture, id, size });
        }
        let Some(target) = &gpu.target else { return };
        match gpu.renderer.render_to_texture(&sized, &target.texture) {
            Ok(timings) => {
                self.passes = timings.iter().map(|t| t.stage).collect();
                self.timings = timings.iter().map(|t| (t.stage, t.seconds * 1e3)).collect();
                self.renders += 1;
                self.dirty = false;
            }
            Err(e) => self.error = Some(format!("GPU: {e}")),
        }
    }

    /// Replaces the scene with a gallery scene and frames it.
    pub fn open_gallery(&mut self, name: &str) {
        let Ok(d) = surfcast_core::gallery::description(name) else {
            self.error = Some(format!("no gallery scene {name}"));
            return;
        };
        self.origin = format!("gallery:{name}");
        self.equation = d.surface.equation.clone();
        self.description = d;
        self.rebuild();
        self.frame_orbit();
    }

    fn gallery(&mut self, ui: &mut egui::Ui) {
        let current = self
            .description
            .surface
            .name
            .clone()
            .unwrap_or_else(|| "(own scene)".into());
        let mut chosen = None;
        egui::ComboBox::from_label("Gallery")
            .selected_text(current.as_str())
            .show_ui(ui, |ui| {
                for name in
                    surfcast_core::gallery::names().chain(surfcast_core::gallery::effect_names())
                {
                    let note = surfcast_core::gallery::description(name)
                        .ok()
                        .and_then(|d| d.surface.note)
                        .unwrap_or_default();
                    if ui
                        .selectable_label(current == name, name)
                        .on_hover_text(note)
                        .clicked()
                    {
                        chosen = Some(name);
                    }
                }
            });
        if let Some(name) = chosen {
            self.open_gallery(name);
        }
        if let Some(note) = &self.description.surface.note {
            ui.small(note.as_str());
        }
    }

    fn settings(&mut self, ui: &mut egui::Ui) -> bool {
        use surfcast_core::RootFinder;
        let r = &mut self.description.render;
        let mut finder = r.root_finder.unwrap_or_default();
        let mut changed = false;
        egui::ComboBox::from_label("Root finder")
            .selected_text(finder.name())
            .show_ui(ui, |ui| {
                for f in RootFinder::ALL {
                    changed |= ui.selectable_value(&mut finder, f, f.name()).changed();
                }
            });
        r.root_finder = Some(finder);
        let mut exponent = -(r.tolerance.unwrap_or(1e-9).log10()) as f32;
        if ui
            .add(egui::Slider::new(&mut exponent, 2.0..=12.0).text("tolerance 10^-x"))
            .changed()
        {
            r.tolerance = Some(10f64.powf(-f64::from(exponent)));
            changed = true;
        }
        let mut cap = r.max_iterations.unwrap_or(200);
        if ui
            .add(egui::Slider::new(&mut cap, 1..=1000).text("iteration cap"))
            .changed()
        {
            r.max_iterations = Some(cap);
            changed = true;
        }
        let mut mode = self.description.image.mode.unwrap_or_default();
        egui::ComboBox::from_label("View")
            .selected_text(mode.name())
            .show_ui(ui, |ui| {
                for m in surfcast_core::frame::ViewMode::ALL {
                    changed |= ui.selectable_value(&mut mode, m, m.name()).changed();
                }
            });
        self.description.image.mode = Some(mode);
        ui.checkbox(&mut self.wheel_zooms_clip, "Wheel zooms the clip radius");
        if ui
            .add(egui::Slider::new(&mut self.resolution_scale, 0.25..=1.0).text("resolution"))
            .changed()
        {
            self.dirty = true;
        }
        changed
    }

    fn controls(&mut self, ui: &mut egui::Ui) {
        ui.heading("surfcast");
        self.gallery(ui);
        ui.separator();
        let label = ui.label("Equation");
        let edit = ui.add(
            egui::TextEdit::multiline(&mut self.equation)
                .desired_rows(2)
                .desired_width(f32::INFINITY),
        );
        let edit = edit.labelled_by(label.id);
        if edit.changed() {
            self.rebuild();
        }
        if let Some(e) = &self.error {
            ui.colored_label(egui::Color32::from_rgb(220, 60, 60), e);
        }
        let names: Vec<String> = self
            .description
            .surface
            .parameters
            .keys()
            .cloned()
            .collect();
        let mut changed = false;
        for name in names {
            if let Some(value) = self.description.surface.parameters.get_mut(&name) {
                changed |= ui
                    .add(egui::Slider::new(value, -5.0..=5.0).text(name.as_str()))
                    .changed();
            }
        }
        ui.separator();
        ui.label("Render");
        changed |= self.settings(ui);
        ui.separator();
        ui.label("Effects");
        let e = &mut self.description.effects;
        for (label, slot) in [
            ("Singular points", &mut e.singularities),
            ("Antialiasing", &mut e.antialias),
            ("Fog", &mut e.fog),
            ("Transparency", &mut e.transparency),
        ] {
            let mut on = slot.unwrap_or(false);
            if ui.checkbox(&mut on, label).changed() {
                *slot = Some(on);
                changed = true;
            }
        }
        changed |= self.scene_settings(ui);
        ui.separator();
        self.files(ui);
        ui.separator();
        if ui.button("Reset view (R)").clicked() {
            self.reset_view();
        }
        if changed {
            self.rebuild();
        }
    }

    fn files(&mut self, ui: &mut egui::Ui) {
        let label = ui.label("File path");
        ui.text_edit_singleline(&mut self.path)
            .labelled_by(label.id);
        ui.horizontal(|ui| {
            let path = std::path::PathBuf::from(&self.path);
            if ui.button("Open").clicked() {
                self.status = Some(match self.open_scene(&path) {
                    Ok(()) => format!("opened {}", path.display()),
                    Err(e) => e,
                });
            }
            if ui.button("Save (Ctrl+S)").clicked() {
                self.status = Some(match self.save_scene(&path) {
                    Ok(()) => format!("saved {}", path.display()),
                    Err(e) => e,
                });
            }
        });
        ui.horizontal_wrapped(|ui| {
            let w = ui.label("Export width");
            ui.add(egui::DragValue::new(&mut self.export_size[0]).range(2..=8192))
                .labelled_by(w.id);
            let h = ui.label("height");
            ui.add(egui::DragValue::new(&mut self.export_size[1]).range(2..=8192))
                .labelled_by(h.id);
            if ui.button("Export (Ctrl+E)").clicked() {
                self.export_to_path();
            }
        });
        ui.small("Export writes PNG, or EXR for a path ending in .exr.");
        if let Some(s) = &self.status {
            ui.small(s.as_str());
        }
    }

    /// Shadows, clip shape and materials.
    fn scene_settings(&mut self, ui: &mut egui::Ui) -> bool {
        use surfcast_core::scene::ClipKind;
        let mut changed = false;
        let d = &mut self.description;
        let mut shadows = !d.lights.is_empty() && d.lights.iter().all(|l| l.shadows);
        if ui.checkbox(&mut shadows, "Shadows").changed() {
            if d.lights.is_empty() {
                d.lights = surfcast_core::shade::Light::defaults();
            }
            for l in &mut d.lights {
                l.shadows = shadows;
            }
            changed = true;
        }
        let kind = d.clip.kind.unwrap_or_default();
        let mut clip_none = kind == ClipKind::None;
        if kind != ClipKind::Box && ui.checkbox(&mut clip_none, "No clipping").changed() {
            d.clip.kind = Some(if clip_none {
                ClipKind::None
            } else {
                ClipKind::Sphere
            });
            changed = true;
        }
        if kind != ClipKind::Box {
            let mut radius = d.clip.radius.unwrap_or(2.0);
            if ui
                .add(
                    egui::Slider::new(&mut radius, 0.1..=20.0)
                        .logarithmic(true)
                        .text("clip radius"),
                )
                .changed()
            {
                d.clip.radius = Some(radius);
                changed = true;
            }
        }
        for (label, side, default) in [
            (
                "Front",
                &mut d.materials.front,
                surfcast_core::shade::Material::DEFAULT_FRONT,
            ),
            (
                "Back",
                &mut d.materials.back,
                surfcast_core::shade::Material::DEFAULT_BACK,
            ),
        ] {
            ui.horizontal(|ui| {
                let patch = side.get_or_insert_default();
                // Scene colours are sRGB in [0, 1], as egui's sRGB picker shows them.
                let c = patch.color.unwrap_or(default.color);
                let mut srgb = c.map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8);
                ui.label(label);
                if ui.color_edit_button_srgb(&mut srgb).changed() {
                    patch.color = Some(srgb.map(|x| f64::from(x) / 255.0));
                    changed = true;
                }
                let mut alpha = patch.alpha.unwrap_or(default.alpha) as f32;
                if ui
                    .add(egui::Slider::new(&mut alpha, 0.0..=1.0).text("alpha"))
                    .changed()
                {
                    patch.alpha = Some(f64::from(alpha));
                    changed = true;
                }
            });
        }
        changed
    }

    /// Starts the orbit from the shown scene's camera.
    fn frame_orbit(&mut self) {
        if let Some(s) = &self.scene {
            self.orbit = Orbit::from_camera(&s.camera);
            self.base_camera = Some(s.camera);
        }
    }

    /// Back to the scene's default camera (the clip sphere framed from +z).
    fn reset_view(&mut self) {
        self.description.camera = Default::default();
        self.rebuild();
        self.frame_orbit();
    }

    fn export_to_path(&mut self) {
        let mut path = std::path::PathBuf::from(&self.path);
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

    /// Shortcuts that act whenever no text field has the keyboard.
    fn shortcuts(&mut self, ctx: &egui::Context) {
        let typing = ctx.memory(|m| m.focused().is_some());
        let (save, export, reset, help) = ctx.input(|i| {
            (
                i.modifiers.command && i.key_pressed(egui::Key::S),
                i.modifiers.command && i.key_pressed(egui::Key::E),
                !typing && i.key_pressed(egui::Key::R),
                i.key_pressed(egui::Key::F1),
            )
        });
        if save {
            let path = std::path::PathBuf::from(&self.path);
            self.status = Some(match self.save_scene(&path) {
                Ok(()) => format!("saved {}", path.display()),
                Err(e) => e,
            });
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
    }

    fn stats(&self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            match &self.gpu {
                Ok(gpu) => ui.label(format!("GPU: {}", gpu.adapter)),
                Err(e) => ui.colored_label(egui::Color32::from_rgb(220, 60, 60), e),
            };
            if let Some(s) = &self.scene {
                ui.label(format!("degree {}", s.degree()));
            }
            let passes: Vec<String> = self
                .timings
                .iter()
                .map(|(stage, ms)| format!("{stage} {ms:.1}"))
                .collect();
            ui.label(format!("ms: {}", passes.join(", ")));
        });
    }
}

/// Where the viewer keeps the last session's scene: `$XDG_STATE_HOME/surfcast/last-scene.toml`
/// or `~/.local/state/surfcast/last-scene.toml`.
pub fn autosave_path() -> Option<std::path::PathBuf> {
    let base = std::env::var_os("XDG_STATE_HOME")
        .map(std::path::PathBuf::from)
        .or_else(|| {
            std::env::var_os("HOME").map(|h| std::path::PathBuf::from(h).join(".local/state"))
        })?;
    Some(base.join("surfcast").join("last-scene.toml"))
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
        self.shortcuts(ui.ctx());
        let mut show_help = self.show_help;
        egui::Window::new("Shortcuts")
            .open(&mut show_help)
            .show(ui.ctx(), |ui| {
                for (keys, what) in [
                    ("drag", "orbit"),
                    ("wheel", "zoom (camera distance)"),
                    ("R", "reset the view"),
                    ("Ctrl+S", "save the scene to the file path"),
                    ("Ctrl+E", "export PNG (or EXR) at the export size"),
                    ("F1", "this help"),
                ] {
                    ui.label(format!("{keys}: {what}"));
                }
            });
        self.show_help = show_help;
        egui::Panel::left("controls")
            .default_size(300.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls(ui));
            });
        egui::Panel::bottom("stats").show(ui, |ui| self.stats(ui));
        egui::CentralPanel::default().show(ui, |ui| {
            let available = ui.available_size();
            let ppp = ui.pixels_per_point();
            // Half resolution while dragging, refined when the mouse stops.
            let scale = self.resolution_scale * if self.interacting { 0.5 } else { 1.0 };
            let pixels = available * ppp * scale;
            // Texture copies need widths in multiples of 64 pixels.
            let width =
                (pixels.x as u32 / TEXTURE_WIDTH_ALIGNMENT).max(1) * TEXTURE_WIDTH_ALIGNMENT;
            let height = (pixels.y as u32).max(2);
            self.render([width, height]);
            let Ok(gpu) = &self.gpu else {
                ui.label("The GPU renderer is not available.");
                return;
            };
            let Some(target) = &gpu.target else { return };
            let shown = ppp * scale;
            let size = egui::vec2(target.size[0] as f32 / shown, target.size[1] as f32 / shown);
            let response = ui.add(
                egui::Image::new(egui::load::SizedTexture::new(target.id, size))
                    .sense(egui::Sense::drag()),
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
        });
        if self.dirty {
            ui.ctx().request_repaint();
        }
    }
}
