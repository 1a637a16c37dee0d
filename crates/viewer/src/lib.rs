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

/// Opens the viewer window on `description`.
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
        Box::new(move |cc| Ok(Box::new(ViewerApp::new(cc, description, &origin)))),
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
    gpu: Result<Gpu, String>,
    /// The scene changed since the last render.
    dirty: bool,
    /// Stage timings of the last render (ms).
    timings: Vec<(&'static str, f64)>,
    /// Passes of the last render, in order.
    passes: Vec<&'static str>,
    renders: u64,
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
            gpu,
            dirty: true,
            timings: Vec::new(),
            passes: Vec::new(),
            renders: 0,
        };
        app.rebuild();
        if let Some(s) = &app.scene {
            app.orbit = Orbit::from_camera(&s.camera);
        }
        app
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
        let Some(scene) = &self.scene else { return };
        let eye = self.orbit.eye(&scene.camera);
        self.description.camera.eye = Some(eye.to_array());
        self.description.camera.target = Some(scene.camera.target.to_array());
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

    fn controls(&mut self, ui: &mut egui::Ui) {
        ui.heading("surfcast");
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
        if ui.button("Reset view").clicked() {
            self.description.camera = Default::default();
            changed = true;
            self.rebuild();
            if let Some(s) = &self.scene {
                self.orbit = Orbit::from_camera(&s.camera);
            }
        }
        if changed {
            self.rebuild();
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
        egui::Panel::left("controls")
            .default_size(300.0)
            .show(ui, |ui| self.controls(ui));
        egui::Panel::bottom("stats").show(ui, |ui| self.stats(ui));
        egui::CentralPanel::default().show(ui, |ui| {
            let available = ui.available_size();
            let ppp = ui.pixels_per_point();
            // Texture copies need widths in multiples of 64 pixels.
            let width = ((available.x * ppp) as u32 / TEXTURE_WIDTH_ALIGNMENT).max(1)
                * TEXTURE_WIDTH_ALIGNMENT;
            let height = ((available.y * ppp) as u32).max(2);
            self.render([width, height]);
            let Ok(gpu) = &self.gpu else {
                ui.label("The GPU renderer is not available.");
                return;
            };
            let Some(target) = &gpu.target else { return };
            let size = egui::vec2(target.size[0] as f32 / ppp, target.size[1] as f32 / ppp);
            let response = ui.add(
                egui::Image::new(egui::load::SizedTexture::new(target.id, size))
                    .sense(egui::Sense::drag()),
            );
            let drag = response.drag_delta();
            let scroll = if response.hovered() {
                ui.input(|i| i.smooth_scroll_delta.y)
            } else {
                0.0
            };
            if drag != egui::Vec2::ZERO || scroll != 0.0 {
                self.orbit.drag(drag.x, drag.y);
                self.orbit.zoom(scroll);
                self.set_camera_from_orbit();
            }
        });
        if self.dirty {
            ui.ctx().request_repaint();
        }
    }
}
