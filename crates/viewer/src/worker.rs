//! The render worker: a thread that owns the GPU work, so that rendering never blocks the
//! UI thread's input handling.
//!
//! The UI sends jobs (the view, gallery thumbnails, a reference for the error view); the
//! worker runs them in priority order — the view first, so a drag is never queued behind
//! thumbnails — and sends each result back, waking the UI with `request_repaint`. Textures
//! travel with their jobs: the UI keeps showing the last finished texture while the worker
//! draws the next one into another, so egui never samples a texture being written.

use std::sync::Arc;
use std::sync::mpsc;
use std::time::Instant;

use eframe::egui;
use surfcast_core::Frame;
use surfcast_core::accuracy::{self, ErrorStats};
use surfcast_core::scene::Scene;
use surfcast_gpu::{Renderer, TextureFrame};

/// What a job is for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum JobKind {
    /// The main view, into the job's texture.
    View,
    /// A gallery thumbnail, into the job's texture.
    Thumbnail(&'static str),
    /// The error view: the GPU frame against the f64 reference, as a heat map in the texture.
    Reference,
}

pub struct Job {
    pub kind: JobKind,
    pub scene: Scene,
    pub texture: wgpu::Texture,
}

pub struct Done {
    pub kind: JobKind,
    pub texture: wgpu::Texture,
    pub result: Result<Rendered, String>,
    /// Wall time of the job on the worker (s).
    pub seconds: f64,
}

pub enum Rendered {
    Texture(TextureFrame),
    Reference(ErrorStats),
}

pub struct Worker {
    jobs: Option<mpsc::Sender<Job>>,
    results: mpsc::Receiver<Done>,
    thread: Option<std::thread::JoinHandle<()>>,
    in_flight: Vec<JobKind>,
}

impl Worker {
    /// Starts the worker thread on `renderer`; `ctx` is woken when a job is done.
    pub fn start(renderer: Arc<Renderer>, ctx: egui::Context) -> Worker {
        let (jobs, inbox) = mpsc::channel::<Job>();
        let (outbox, results) = mpsc::channel::<Done>();
        let thread = std::thread::Builder::new()
            .name("surfcast render".into())
            .spawn(move || serve(&renderer, &inbox, &outbox, &ctx))
            .ok();
        Worker {
            jobs: Some(jobs),
            results,
            thread,
            in_flight: Vec::new(),
        }
    }

    pub fn send(&mut self, job: Job) {
        let kind = job.kind.clone();
        if let Some(jobs) = &self.jobs
            && jobs.send(job).is_ok()
        {
            self.in_flight.push(kind);
        }
    }

    /// Whether a job of `kind` is queued or running.
    pub fn is_busy_with(&self, kind: &JobKind) -> bool {
        self.in_flight.contains(kind)
    }

    pub fn is_busy(&self) -> bool {
        !self.in_flight.is_empty()
    }

    /// Finished jobs, in the order they finished.
    pub fn finished(&mut self) -> Vec<Done> {
        let done: Vec<Done> = self.results.try_iter().collect();
        for d in &done {
            self.forget(&d.kind);
        }
        done
    }

    /// Waits until no job of `kind` is in flight; returns every job finished meanwhile.
    pub fn wait_for(&mut self, kind: &JobKind) -> Vec<Done> {
        let mut done = self.finished();
        while self.is_busy_with(kind) {
            match self.results.recv() {
                Ok(d) => {
                    self.forget(&d.kind);
                    done.push(d);
                }
                // The thread ended (it panicked): nothing more will finish.
                Err(_) => self.in_flight.clear(),
            }
        }
        done
    }

    fn forget(&mut self, kind: &JobKind) {
        if let Some(i) = self.in_flight.iter().position(|k| k == kind) {
            self.in_flight.remove(i);
        }
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        // Closing the channel ends the thread after its current job.
        self.jobs = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The worker's loop: the view first, then references, then thumbnails.
fn serve(
    renderer: &Renderer,
    inbox: &mpsc::Receiver<Job>,
    outbox: &mpsc::Sender<Done>,
    ctx: &egui::Context,
) {
    let mut queue: Vec<Job> = Vec::new();
    loop {
        if queue.is_empty() {
            match inbox.recv() {
                Ok(job) => queue.push(job),
                Err(_) => return,
            }
        }
        loop {
            match inbox.try_recv() {
                Ok(job) => queue.push(job),
                Err(mpsc::TryRecvError::Empty) => break,
                // The app is closing: drop the queued jobs.
                Err(mpsc::TryRecvError::Disconnected) => return,
            }
        }
        let rank = |k: &JobKind| match k {
            JobKind::View => 0,
            JobKind::Reference => 1,
            JobKind::Thumbnail(_) => 2,
        };
        let next = (0..queue.len())
            .min_by_key(|&i| rank(&queue[i].kind))
            .unwrap_or(0);
        let job = queue.remove(next);
        let t = Instant::now();
        let result = match job.kind {
            JobKind::View | JobKind::Thumbnail(_) => renderer
                .render_to_texture(&job.scene, &job.texture)
                .map(Rendered::Texture)
                .map_err(|e| e.to_string()),
            JobKind::Reference => reference(renderer, &job.scene, &job.texture),
        };
        let done = Done {
            kind: job.kind,
            texture: job.texture,
            result,
            seconds: t.elapsed().as_secs_f64(),
        };
        if outbox.send(done).is_err() {
            return;
        }
        ctx.request_repaint();
    }
}

/// Renders `scene` on the GPU (read back) and with the f64 CPU reference, and writes the
/// per-pixel error heat map (`accuracy::error_image`) into `texture`.
fn reference(
    renderer: &Renderer,
    scene: &Scene,
    texture: &wgpu::Texture,
) -> Result<Rendered, String> {
    let frame: Frame = renderer.render(scene).map_err(|e| e.to_string())?;
    let reference =
        surfcast_core::render_cpu(&accuracy::reference_scene(scene)).map_err(|e| e.to_string())?;
    let frustum = scene.frustum().map_err(|e| e.to_string())?;
    let image = accuracy::error_image(&frame, &reference, &frustum);
    renderer.context().queue.write_texture(
        texture.as_image_copy(),
        &image,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(4 * scene.width),
            rows_per_image: Some(scene.height),
        },
        texture.size(),
    );
    renderer.context().queue.submit([]);
    Ok(Rendered::Reference(accuracy::compare(
        &frame, &reference, &frustum,
    )))
}
