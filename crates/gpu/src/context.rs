//! The wgpu instance, adapter, device and queue that the renderer runs on.

use std::sync::{Arc, Mutex, Once};

use crate::GpuError;

/// A device and queue with what the renderer needs to know about them.
///
/// [`Context::new`] creates its own from the environment: `WGPU_BACKEND` (e.g. `vulkan`,
/// `gl`), `WGPU_ADAPTER_NAME` (a substring of the adapter's name), `WGPU_POWER_PREF`
/// (`low`/`high`) and the instance flags wgpu reads (`WGPU_VALIDATION`, `WGPU_DEBUG`).
/// [`Context::from_device`] wraps a device that the caller already has (the viewer shares
/// egui's).
#[derive(Clone, Debug)]
pub struct Context {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// Errors that escaped every error scope, recorded instead of panicking (only for devices
    /// this type created).
    uncaptured: Arc<Mutex<Vec<String>>>,
    /// Why the device was lost, once wgpu's device-lost callback has said so (only for
    /// devices this type created: a wrapped device keeps its owner's callback).
    lost: Arc<Mutex<Option<String>>>,
}

/// Features the renderer uses when the adapter has them.
fn wanted_features() -> wgpu::Features {
    wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::SHADER_F64
}

impl Context {
    /// An instance from the environment, its adapter (as chosen by the `WGPU_*` variables,
    /// else the default one) and a device with the adapter's own limits for storage buffers,
    /// so that large images need fewer tiles.
    pub fn new() -> Result<Context, GpuError> {
        pollster::block_on(Self::new_async())
    }

    async fn new_async() -> Result<Context, GpuError> {
        Self::from_adapter(adapter_from_env().await?).await
    }

    async fn from_adapter(adapter: wgpu::Adapter) -> Result<Context, GpuError> {
        let info = adapter.get_info();
        if info.backend == wgpu::Backend::Gl {
            // Seen on llvmpipe's GL: the clip and roots kernels return wrong values there
            // (their twin tests fail) while the same WGSL is right on Vulkan.
            return Err(GpuError::Device(format!(
                "adapter {} uses the GL backend, which surfcast does not support yet (its \
                 clip and root kernels compute wrong values there); choose another with \
                 WGPU_BACKEND=vulkan (or metal, dx12)",
                describe(&info)
            )));
        }
        let (device, queue) = adapter
            .request_device(&Context::device_descriptor(&adapter))
            .await
            .map_err(|e| GpuError::Device(e.to_string()))?;
        let uncaptured = Arc::new(Mutex::new(Vec::new()));
        let sink = uncaptured.clone();
        device.on_uncaptured_error(Arc::new(move |e| {
            if let Ok(mut v) = sink.lock() {
                v.push(one_line(&e));
            }
        }));
        let lost = Arc::new(Mutex::new(None));
        let sink = lost.clone();
        device.set_device_lost_callback(move |reason, message| {
            if let Ok(mut l) = sink.lock() {
                *l = Some(if message.is_empty() {
                    format!("{reason:?}")
                } else {
                    format!("{reason:?}: {message}")
                });
            }
        });
        static LOGGED: Once = Once::new();
        LOGGED.call_once(|| log_adapter(&info));
        Ok(Context {
            device,
            queue,
            info,
            uncaptured,
            lost,
        })
    }

    /// What the renderer asks of `adapter`: the features it uses where the adapter has them
    /// (f64 polish, pass timestamps) and the adapter's own storage-buffer limits, so that large
    /// images need fewer tiles and the kernels can read their constants from storage
    /// buffers (see [`crate::ConstantSpace`]). Apps that create the device themselves pass this (the viewer
    /// gives it to egui's `WgpuSetupCreateNew::device_descriptor`).
    pub fn device_descriptor(adapter: &wgpu::Adapter) -> wgpu::DeviceDescriptor<'static> {
        let supported = adapter.limits();
        wgpu::DeviceDescriptor {
            label: Some("surfcast device"),
            required_features: adapter.features() & wanted_features(),
            required_limits: wgpu::Limits {
                max_storage_buffer_binding_size: supported.max_storage_buffer_binding_size,
                max_buffer_size: supported.max_buffer_size,
                max_storage_buffers_per_shader_stage: supported
                    .max_storage_buffers_per_shader_stage,
                ..wgpu::Limits::default()
            },
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }
    }

    /// Wraps a device created elsewhere, with the device's own adapter information (as
    /// [`Context::from_device`]).
    pub fn wrap(device: wgpu::Device, queue: wgpu::Queue) -> Self {
        let info = device.adapter_info();
        Context::from_device(device, queue, info)
    }

    /// Wraps a device created elsewhere. Timestamps are used only if the device was created
    /// with `TIMESTAMP_QUERY`; the buffer limits are the device's.
    pub fn from_device(device: wgpu::Device, queue: wgpu::Queue, info: wgpu::AdapterInfo) -> Self {
        Context {
            device,
            queue,
            info,
            uncaptured: Arc::default(),
            lost: Arc::default(),
        }
    }

    /// "name (backend, device type)", e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, Cpu)".
    pub fn adapter_description(&self) -> String {
        describe(&self.info)
    }

    /// Whether the device runs f64 shaders (then the renderer polishes roots in f64).
    pub fn has_f64(&self) -> bool {
        self.device.features().contains(wgpu::Features::SHADER_F64)
    }

    pub fn has_timestamps(&self) -> bool {
        self.device
            .features()
            .contains(wgpu::Features::TIMESTAMP_QUERY)
    }

    /// Why the device was lost, if wgpu has reported it lost (a destroyed device, a driver
    /// reset). Nothing more can run on it: create a new [`Context`] and renderer.
    pub fn lost(&self) -> Option<String> {
        self.lost.lock().ok()?.clone()
    }

    /// The first error that escaped the error scopes since the last call, if any.
    pub(crate) fn take_uncaptured(&self) -> Option<String> {
        let mut v = self.uncaptured.lock().ok()?;
        let first = v.first().cloned();
        v.clear();
        first
    }
}

/// A wgpu error on one line: wgpu writes the error and each of its causes on lines of their
/// own ("Validation Error", blank, "Caused by:", indented causes), and surfcast's errors are
/// one line each, so the causes follow the error after colons.
pub(crate) fn one_line(error: &wgpu::Error) -> String {
    error
        .to_string()
        .lines()
        .map(str::trim)
        .filter(|line| !line.is_empty() && *line != "Caused by:")
        .collect::<Vec<_>>()
        .join(": ")
}

/// The adapter the environment chooses (`WGPU_BACKEND`, `WGPU_ADAPTER_NAME`,
/// `WGPU_POWER_PREF`), without a device.
///
/// Unless `WGPU_BACKEND` names backends, only the primary ones (Vulkan, Metal, DX12) are
/// asked: GL adapters are refused anyway, and initialising EGL costs tens of milliseconds.
///
/// Headless, with `XDG_RUNTIME_DIR` unset, Mesa's implicit Vulkan layer `device_select`
/// would make libwayland print "error: XDG_RUNTIME_DIR is invalid or not set in the
/// environment." twice per instance: [`crate::quiet_wayland`] drops that one message.
async fn adapter_from_env() -> Result<wgpu::Adapter, GpuError> {
    let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    if std::env::var_os("WGPU_BACKEND").is_none() {
        descriptor.backends = wgpu::Backends::PRIMARY;
    }
    adapter_on(descriptor).await
}

async fn adapter_on(descriptor: wgpu::InstanceDescriptor) -> Result<wgpu::Adapter, GpuError> {
    check_backend_env().map_err(GpuError::NoAdapter)?;
    let instance = wgpu::Instance::new(descriptor);
    crate::quiet_wayland::quiet_headless_wayland();
    match std::env::var("WGPU_ADAPTER_NAME") {
        Ok(name) => {
            let wanted = name.to_lowercase();
            instance
                .enumerate_adapters(wgpu::Backends::all())
                .await
                .into_iter()
                .find(|a| a.get_info().name.to_lowercase().contains(&wanted))
                .ok_or(GpuError::NoAdapter(format!(
                    "no adapter's name contains WGPU_ADAPTER_NAME={name}"
                )))
        }
        Err(_) => instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::from_env().unwrap_or_default(),
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError::NoAdapter(e.to_string())),
    }
}

/// Checks `WGPU_BACKEND`, where set: every comma-separated name must be one wgpu knows
/// (`vulkan`/`vk`, `dx12`/`d3d12`, `metal`/`mtl`, `gl`/`gles`/`opengl`, `webgpu`, `noop`).
/// wgpu itself only logs a warning for an unknown name and then finds no adapter, which
/// reads as "no GPU" rather than as the typo it is.
pub fn check_backend_env() -> Result<(), String> {
    let Some(value) = std::env::var_os("WGPU_BACKEND") else {
        return Ok(());
    };
    let value = value.to_string_lossy();
    const KNOWN: &[&str] = &[
        "vulkan", "vk", "dx12", "d3d12", "metal", "mtl", "opengl", "gles", "gl", "webgpu", "noop",
    ];
    let unknown: Vec<&str> = value
        .split(',')
        .map(str::trim)
        .filter(|name| !KNOWN.contains(&name.to_lowercase().as_str()))
        .collect();
    if unknown.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "WGPU_BACKEND={}: unknown backend {}; expected vulkan, metal, dx12 or gl",
            surfcast_core::quote::quoted(&value),
            unknown
                .iter()
                .map(|u| format!("'{}'", surfcast_core::quote::quoted(u)))
                .collect::<Vec<_>>()
                .join(", ")
        ))
    }
}

/// What `--backend auto` (and `surfcast::Renderer::auto`) chose, and why.
#[derive(Debug)]
pub enum AutoBackend {
    /// A hardware adapter (discrete, integrated or virtual GPU) with a working device.
    Gpu(Box<Context>),
    /// The CPU fast path: no adapter, a GL-only one, a software one (lavapipe, llvmpipe,
    /// SwiftShader: `DeviceType::Cpu`), or one that failed to create a device.
    Cpu { reason: String },
}

/// Whether an adapter is real hardware, on which the GPU kernels are the fast path.
pub fn is_hardware(info: &wgpu::AdapterInfo) -> bool {
    matches!(
        info.device_type,
        wgpu::DeviceType::DiscreteGpu
            | wgpu::DeviceType::IntegratedGpu
            | wgpu::DeviceType::VirtualGpu
    ) && info.backend != wgpu::Backend::Gl
}

/// The automatic choice: the GPU kernels on a hardware adapter, the CPU fast path otherwise.
/// Never fails: every GPU problem becomes the CPU with its reason. On Linux without a GPU
/// device node no instance is created at all (unless `WGPU_BACKEND` is set): see
/// `no_gpu_device_node`.
pub fn auto_backend() -> AutoBackend {
    if std::env::var_os("WGPU_BACKEND").is_none()
        && let Some(reason) = no_gpu_device_node()
    {
        return AutoBackend::Cpu { reason };
    }
    pollster::block_on(async {
        let adapter = match adapter_from_env().await {
            Ok(a) => a,
            Err(e) => {
                return AutoBackend::Cpu {
                    reason: format!("{e}"),
                };
            }
        };
        let info = adapter.get_info();
        if info.backend == wgpu::Backend::Gl {
            return AutoBackend::Cpu {
                reason: format!(
                    "the adapter, {}, is GL-only, which surfcast does not support",
                    describe(&info)
                ),
            };
        }
        if !is_hardware(&info) {
            return AutoBackend::Cpu {
                reason: format!(
                    "the adapter, {}, is a software renderer, slower than the CPU path",
                    describe(&info)
                ),
            };
        }
        match Context::from_adapter(adapter).await {
            Ok(c) => AutoBackend::Gpu(Box::new(c)),
            Err(e) => AutoBackend::Cpu {
                reason: format!("{e}"),
            },
        }
    })
}

/// Where a Linux machine has no GPU device node, the reason why no hardware adapter can exist.
///
/// Every hardware Vulkan driver on Linux opens a device node: a DRM render node
/// (`/dev/dri/renderD*`: Mesa's radv, anv, nvk, turnip, panvk, v3dv and the rest),
/// `/dev/nvidia*` (NVIDIA's own driver) or `/dev/dxg` (WSL's GPU paravirtualisation). Where
/// none exists, the only adapters left are software ones (lavapipe, SwiftShader), which auto
/// would refuse anyway, so the instance (about 25 ms and 50 MB to create with lavapipe
/// installed) is never made. Other systems, and Linux machines with a node, are probed.
fn no_gpu_device_node() -> Option<String> {
    if !cfg!(target_os = "linux") {
        return None;
    }
    if has_gpu_device_node(std::path::Path::new("/dev")) {
        return None;
    }
    Some(
        "this machine has no GPU device node (/dev/dri/renderD*, /dev/nvidia*, /dev/dxg), \
         so any adapter would be a software renderer"
            .to_owned(),
    )
}

/// Whether the device directory `dev` holds a GPU node ([`no_gpu_device_node`]).
fn has_gpu_device_node(dev: &std::path::Path) -> bool {
    let has = |dir: &std::path::Path, prefixes: &[&str]| {
        std::fs::read_dir(dir).is_ok_and(|entries| {
            entries.flatten().any(|e| {
                let name = e.file_name();
                let name = name.to_string_lossy();
                prefixes.iter().any(|p| name.starts_with(p))
            })
        })
    };
    has(&dev.join("dri"), &["renderD", "card"]) || has(dev, &["nvidia", "dxg"])
}

fn describe(info: &wgpu::AdapterInfo) -> String {
    format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
}

/// Logs the adapter once per process through the `log` facade (the CLI prints it itself).
fn log_adapter(info: &wgpu::AdapterInfo) {
    log::info!("surfcast-gpu: adapter {}", describe(info));
}

#[cfg(test)]
mod tests {
    use super::has_gpu_device_node;

    #[test]
    fn device_nodes_that_mean_a_hardware_gpu_may_exist() {
        let dev = std::env::temp_dir().join(format!("surfcast-dev-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dev);
        std::fs::create_dir_all(dev.join("dri/by-path")).expect("temporary dev folder");
        std::fs::write(dev.join("null"), b"").expect("temporary dev folder");
        // A `dri` folder with no render or card node (a container's leftover) is no GPU.
        assert!(!has_gpu_device_node(&dev));
        for node in ["dri/renderD128", "dri/card0", "nvidia0", "nvidiactl", "dxg"] {
            std::fs::write(dev.join(node), b"").expect("temporary dev folder");
            assert!(has_gpu_device_node(&dev), "{node}");
            std::fs::remove_file(dev.join(node)).expect("temporary dev folder");
        }
        assert!(!has_gpu_device_node(&dev.join("missing")));
        std::fs::remove_dir_all(&dev).expect("temporary dev folder");
    }
}
