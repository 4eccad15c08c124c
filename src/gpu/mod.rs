//! The GPU context: one wgpu instance, adapter, device and queue, shared by the renderer and
//! (later) the workbench. Headless by default; the adapter is chosen by `PAVILION_ADAPTER`.

mod readback;
mod timing;

pub use readback::{read_buffer, read_texture_rgba32f, read_texture_rgba8, wait_for_queue, poll_until, ReadbackError};
pub use timing::{GpuTimer, PassTiming};

use thiserror::Error;

/// Environment variable that selects the adapter: a backend (`vulkan`, `gl`) or a substring of
/// the adapter name (`llvmpipe`, `nvidia`), case-insensitive. Unset: the first hardware adapter,
/// else the first software one.
pub const ADAPTER_ENV: &str = "PAVILION_ADAPTER";

#[derive(Debug, Error)]
pub enum GpuError {
    #[error(
        "no GPU adapter found{which}.\n  On a machine without a GPU install Mesa's software Vulkan driver:\n    sudo apt-get install mesa-vulkan-drivers libvulkan1\n  Adapters seen: {seen}"
    )]
    NoAdapter { which: String, seen: String },
    #[error("could not open a device on adapter '{adapter}': {source}")]
    Device {
        adapter: String,
        #[source]
        source: wgpu::RequestDeviceError,
    },
}

/// The wgpu objects every part of Pavilion shares.
pub struct Gpu {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    /// Whether timestamp queries are available (per-pass GPU timings).
    pub timestamps: bool,
    /// Device errors no error scope caught, kept instead of aborting the process.
    pub uncaptured: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
    /// Set when the device is lost (a driver reset, `Device::destroy`): why, as wgpu says it.
    pub lost: std::sync::Arc<std::sync::Mutex<Option<String>>>,
}

impl Gpu {
    /// A device without a window, on the adapter chosen by `selector` (see [`ADAPTER_ENV`]);
    /// `None` reads the environment variable.
    pub fn headless(selector: Option<&str>) -> Result<Gpu, GpuError> {
        // wgpu's own variables are honoured too: WGPU_ADAPTER_NAME (part of the adapter's name)
        // after ours, WGPU_BACKEND (a comma list: vulkan, gl, metal, dx12) for the backends.
        let env_sel = std::env::var(ADAPTER_ENV).ok().or_else(|| std::env::var("WGPU_ADAPTER_NAME").ok());
        let selector = selector.map(str::to_owned).or(env_sel).filter(|s| !s.trim().is_empty());
        let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::VULKAN | wgpu::Backends::GL | wgpu::Backends::METAL | wgpu::Backends::DX12);
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor { backends, ..wgpu::InstanceDescriptor::new_without_display_handle() });
        let adapters = pollster::block_on(instance.enumerate_adapters(backends));
        let seen = if adapters.is_empty() {
            "none".to_owned()
        } else {
            adapters.iter().map(describe).collect::<Vec<_>>().join(", ")
        };
        let adapter = pick_adapter(adapters, selector.as_deref()).ok_or_else(|| {
            GpuError::NoAdapter {
                which: selector.as_ref().map(|s| format!(" matching {ADAPTER_ENV}='{s}'")).unwrap_or_default(),
                seen: seen.clone(),
            }
        })?;
        Self::from_adapter(instance, adapter)
    }

    fn from_adapter(instance: wgpu::Instance, adapter: wgpu::Adapter) -> Result<Gpu, GpuError> {
        let features = adapter.features();
        let timestamps = features.contains(wgpu::Features::TIMESTAMP_QUERY);
        let mut required = wgpu::Features::empty();
        if timestamps {
            required |= wgpu::Features::TIMESTAMP_QUERY;
        }
        if features.contains(wgpu::Features::FLOAT32_FILTERABLE) {
            required |= wgpu::Features::FLOAT32_FILTERABLE;
        }
        let limits = wgpu::Limits::default().using_resolution(adapter.limits());
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("pavilion"),
            required_features: required,
            required_limits: limits,
            ..Default::default()
        }))
        .map_err(|source| GpuError::Device { adapter: describe(&adapter), source })?;
        let uncaptured = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
        let sink = uncaptured.clone();
        device.on_uncaptured_error(std::sync::Arc::new(move |e: wgpu::Error| {
            eprintln!("wgpu error: {e}");
            if let Ok(mut v) = sink.lock() {
                v.push(e.to_string());
            }
        }));
        let lost = std::sync::Arc::new(std::sync::Mutex::new(None));
        let flag = lost.clone();
        device.set_device_lost_callback(move |reason, message| {
            if let Ok(mut l) = flag.lock() {
                *l = Some(if message.is_empty() { format!("{reason:?}") } else { format!("{reason:?}: {message}") });
            }
        });
        Ok(Gpu { instance, adapter, device, queue, timestamps, uncaptured, lost })
    }

    /// Why the device was lost, once it has been (then nothing on it works: make a new one).
    pub fn lost(&self) -> Option<String> {
        self.lost.lock().ok().and_then(|l| l.clone())
    }

    /// Device errors seen so far that no error scope caught.
    pub fn uncaptured_errors(&self) -> Vec<String> {
        self.uncaptured.lock().map(|v| v.clone()).unwrap_or_default()
    }

    /// "name (backend, type)" of the adapter in use.
    pub fn describe(&self) -> String {
        describe(&self.adapter)
    }
}

fn describe(a: &wgpu::Adapter) -> String {
    let i = a.get_info();
    format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type)
}

fn pick_adapter(adapters: Vec<wgpu::Adapter>, selector: Option<&str>) -> Option<wgpu::Adapter> {
    if let Some(sel) = selector {
        let sel = sel.to_lowercase();
        return adapters.into_iter().find(|a| {
            let i = a.get_info();
            format!("{:?}", i.backend).to_lowercase() == sel || i.name.to_lowercase().contains(&sel)
        });
    }
    // Prefer a real GPU, then Vulkan over GL, so lavapipe wins over llvmpipe-GL on CPU machines.
    let rank = |a: &wgpu::Adapter| {
        let i = a.get_info();
        let ty = match i.device_type {
            wgpu::DeviceType::DiscreteGpu => 0,
            wgpu::DeviceType::IntegratedGpu => 1,
            wgpu::DeviceType::VirtualGpu => 2,
            wgpu::DeviceType::Other => 3,
            wgpu::DeviceType::Cpu => 4,
        };
        let be = if i.backend == wgpu::Backend::Vulkan { 0 } else { 1 };
        (ty, be)
    };
    adapters.into_iter().min_by_key(rank)
}
