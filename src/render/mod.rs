//! The renderer. `Renderer::render_frame` is THE RECIPE: every pass of the frame, in order,
//! with its inputs and outputs; a pass the preset does not need records nothing.

pub mod brdf;
pub mod frame;
pub mod passes;
pub mod pipelines;
pub mod scene_gpu;
pub mod taps;
pub mod targets;

use std::path::Path;

use wgpu::util::DeviceExt;

use crate::gpu::{Gpu, GpuTimer};
use crate::scene::{Preset, SceneAssets};
use crate::shader::{ShaderError, ShaderLibrary};
use frame::{Frame, FrameSetup};
use pipelines::{PipelineCache, PipelineId, PipelineKind};
use scene_gpu::GpuScene;
use targets::Targets;
use taps::{TapImage, TapKind, TapPass, TapSource};

/// Depth convention: reverse-Z (1 near, 0 far), see shaders/lib/view.wgsl.
pub const REVERSE_Z: bool = true;
/// What the depth buffer clears to: the far plane under reverse-Z.
pub const DEPTH_CLEAR: f32 = 0.0;

/// What happened to one pass in one frame.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PassRun {
    pub name: &'static str,
    pub ran: bool,
    /// Why it ran or was skipped.
    pub reason: String,
    pub gpu_ms: Option<f64>,
}

/// The result of one frame.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FrameReport {
    pub width: u32,
    pub height: u32,
    pub passes: Vec<PassRun>,
    pub ev100: f32,
    pub sun_elevation_deg: f32,
    pub cpu_ms: f64,
}

impl FrameReport {
    pub fn ran(&self) -> Vec<&'static str> {
        self.passes.iter().filter(|p| p.ran).map(|p| p.name).collect()
    }
}

pub struct Renderer {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub cache: PipelineCache,
    timer: GpuTimer,
    view_buffer: wgpu::Buffer,
    shadows: passes::shadows::ShadowsPass,
    gbuffer: passes::gbuffer::GBufferPass,
    lighting: passes::lighting::LightingPass,
    sky: passes::sky::SkyPass,
    tonemap: passes::tonemap::TonemapPass,
    taps: TapPass,
    probe: Option<PipelineId>,
    targets: Option<Targets>,
    last: Option<FrameSetup>,
}

impl Renderer {
    /// Loads the shader library from `shader_root` and builds every pipeline. Pipelines that
    /// fail to build are reported by [`Renderer::pipeline_errors`] and their passes skip.
    pub fn new(gpu: &Gpu, shader_root: &Path) -> Result<Renderer, ShaderError> {
        let device = gpu.device.clone();
        let queue = gpu.queue.clone();
        let mut cache = PipelineCache::new(device.clone(), ShaderLibrary::load(shader_root)?);
        let view_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("frame::view"),
            contents: bytemuck::bytes_of(&<frame::ViewGpu as bytemuck::Zeroable>::zeroed()),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        Ok(Renderer {
            shadows: passes::shadows::ShadowsPass::new(&device, &mut cache),
            gbuffer: passes::gbuffer::GBufferPass::new(&device, &mut cache),
            lighting: passes::lighting::LightingPass::new(&device, &mut cache),
            sky: passes::sky::SkyPass::new(&device, &mut cache),
            tonemap: passes::tonemap::TonemapPass::new(&device, &mut cache),
            taps: TapPass::new(&device, &mut cache),
            timer: GpuTimer::new(&device, gpu.timestamps),
            probe: None,
            targets: None,
            last: None,
            view_buffer,
            cache,
            device,
            queue,
        })
    }

    pub fn pipeline_errors(&self) -> Vec<(&'static str, &[ShaderError])> {
        self.cache.all_errors()
    }

    /// Uploads a preset's loaded assets with its material overrides.
    pub fn upload_scene(&self, assets: &SceneAssets, preset: &Preset) -> GpuScene {
        GpuScene::upload(&self.device, &self.queue, assets, self.cache.layout(self.gbuffer.pipeline, 1), &preset.materials)
    }

    /// Renders one frame of `preset` at `width`×`height` and waits for it.
    pub fn render_frame(&mut self, scene: &GpuScene, preset: &Preset, width: u32, height: u32) -> FrameReport {
        let t0 = std::time::Instant::now();
        let p = &preset.passes;
        let frame = FrameSetup::new(preset, width, height);
        let targets: &Targets = match &mut self.targets {
            Some(t) if t.width == frame.width && t.height == frame.height => t,
            slot => slot.insert(Targets::new(&self.device, frame.width, frame.height)),
        };
        self.queue.write_buffer(&self.view_buffer, 0, bytemuck::bytes_of(&frame.view_gpu(preset.sun.disc_scale)));
        self.timer.begin_frame();
        let enc = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        let mut f = Frame { device: &self.device, queue: &self.queue, cache: &self.cache, view: &self.view_buffer, enc, timer: &mut self.timer };
        let mut runs = Vec::new();
        let mut run = |name: &'static str, ran: bool, why: &str| {
            let reason = if !ran && why.is_empty() { "its pipeline has not compiled".to_owned() } else { why.to_owned() };
            runs.push(PassRun { name, ran, reason, gpu_ms: None });
        };

        // 1. shadows: sun depth per cascade (only with the sun up and shadows on).
        let sun_up = frame.sun_visible > 0.0 && frame.sun_lux.max_element() > 0.0;
        let shadows_on = p.shadows.enabled && sun_up;
        if shadows_on {
            let ok = self.shadows.record(&mut f, scene, &frame, &p.shadows);
            run("shadows", ok, if ok { "sun shadows enabled" } else { "" });
        } else {
            self.shadows.disable(f.queue);
            run("shadows", false, if p.shadows.enabled { "the sun is below the horizon" } else { "passes.shadows.enabled is false" });
        }
        // 2. gbuffer: materials into the G-buffer.
        let ok = self.gbuffer.record(&mut f, scene, targets, &p.gbuffer);
        run("gbuffer", ok, if ok { "always" } else { "" });
        // 3. lighting: sun + sky ambient into the HDR target.
        let ok = self.lighting.record(&mut f, &self.shadows, shadows_on, targets, &p.lighting);
        run("lighting", ok, if ok { "always" } else { "" });
        // 4. sky: behind the geometry.
        if p.sky.enabled {
            let ok = self.sky.record(&mut f, targets, &p.sky);
            run("sky", ok, if ok { "sky enabled" } else { "" });
        } else {
            run("sky", false, "passes.sky.enabled is false");
        }
        // 5. tonemap: HDR to display.
        let ok = self.tonemap.record(&mut f, targets, &p.tonemap);
        run("tonemap", ok, if ok { "always" } else { "" });

        let Frame { mut enc, timer, device, queue, .. } = f;
        let resolved = timer.resolve(device, &mut enc);
        queue.submit([enc.finish()]);
        let timings = timer.read(device, queue, resolved);
        for r in runs.iter_mut() {
            r.gpu_ms = timings.iter().find(|t| t.name == r.name).and_then(|t| t.gpu_ms);
        }
        let report = FrameReport {
            width: frame.width,
            height: frame.height,
            passes: runs,
            ev100: frame.ev100,
            sun_elevation_deg: frame.dir_to_sun.y.clamp(-1.0, 1.0).asin().to_degrees(),
            cpu_ms: t0.elapsed().as_secs_f64() * 1e3,
        };
        self.last = Some(frame);
        report
    }

    /// GPU memory held by the frame's render targets and the shadow map (bytes).
    pub fn target_bytes(&self) -> u64 {
        let shadows = self.shadows.map_target().map_or(0, |t| {
            let s = t.texture.size();
            s.width as u64 * s.height as u64 * s.depth_or_array_layers as u64 * 4
        });
        self.targets.as_ref().map_or(0, Targets::bytes) + shadows
    }

    /// Whether the last frame has tap `name` (shadow cascades exist only as many as were used).
    pub fn tap_exists(&self, name: &str) -> bool {
        match name.strip_prefix("shadows.cascade") {
            Some(i) => i.parse::<u32>().is_ok_and(|i| i < self.shadows.cascades().params[0] as u32),
            None => Self::tap_names().contains(&name),
        }
    }

    /// Names of every tap.
    pub fn tap_names() -> Vec<&'static str> {
        passes::PASSES.iter().flat_map(|p| p.taps.iter().copied()).collect()
    }

    /// Reads a tap of the last frame.
    pub fn read_tap(&self, name: &str) -> Result<TapImage, String> {
        let (targets, frame) = match (self.targets.as_ref(), self.last.as_ref()) {
            (Some(t), Some(f)) => (t, f),
            _ => return Err("no frame has been rendered yet".into()),
        };
        let (w, h) = (targets.width, targets.height);
        let depth_array;
        let shadow_array;
        let (source, kind, size) = match name {
            "gbuffer.albedo" => (TapSource::Color(&targets.albedo.view, 0), TapKind::Color, (w, h)),
            "gbuffer.normal" => (TapSource::Color(&targets.normal.view, 0), TapKind::Normal, (w, h)),
            "gbuffer.roughness" => (TapSource::Color(&targets.material.view, 1), TapKind::Data, (w, h)),
            "gbuffer.metalness" => (TapSource::Color(&targets.material.view, 2), TapKind::Data, (w, h)),
            "gbuffer.ao" => (TapSource::Color(&targets.albedo.view, 4), TapKind::Data, (w, h)),
            "gbuffer.emissive" => (TapSource::Color(&targets.emissive.view, 0), TapKind::Hdr, (w, h)),
            "gbuffer.depth" => {
                depth_array = targets.depth.array_view();
                let kind = TapKind::Depth { near: frame.camera.near_m, far: frame.camera.far_m };
                (TapSource::Depth(&depth_array, 0), kind, (w, h))
            }
            "lighting.hdr" => (TapSource::Color(&targets.hdr.view, 0), TapKind::Hdr, (w, h)),
            "tonemap.ldr" => (TapSource::Color(&targets.ldr.view, 0), TapKind::Color, (w, h)),
            n if n.starts_with("shadows.cascade") => {
                let i: u32 = n["shadows.cascade".len()..].parse().map_err(|_| format!("unknown tap '{n}'"))?;
                let count = self.shadows.cascades().params[0] as u32;
                let map = self.shadows.map_target().filter(|_| i < count).ok_or_else(|| {
                    format!("tap '{n}' does not exist in this frame (the frame has {count} shadow cascades)")
                })?;
                shadow_array = map.array_view();
                let s = map.texture.width();
                (TapSource::Depth(&shadow_array, i), TapKind::ShadowDepth, (s, s))
            }
            other => {
                return Err(format!("unknown tap '{other}'; taps are: {}", Self::tap_names().join(", ")));
            }
        };
        let rgba = self.taps.read(&self.device, &self.queue, &self.cache, source, size.0, size.1)?;
        Ok(TapImage { name: name.to_owned(), kind, width: size.0, height: size.1, rgba })
    }

    /// The final image of the last frame as RGBA8 sRGB.
    pub fn final_image(&self) -> Result<TapImage, String> {
        self.read_tap("tonemap.ldr")
    }

    /// Evaluates the shader BRDF for each probe on the GPU (returns rgb per probe).
    pub fn brdf_probe(&mut self, probes: &[brdf::ProbeGpu]) -> Result<Vec<[f32; 3]>, String> {
        let id = *self.probe.get_or_insert_with(|| self.cache.register(&brdf::PROBE_PIPELINE, PipelineKind::Compute));
        let pipeline = self.cache.get_compute(id).ok_or_else(|| format!("{:?}", self.cache.errors(id)))?;
        let input = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("brdf_probe::in"),
            contents: bytemuck::cast_slice(probes),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let size = (probes.len() * 16) as u64;
        let output = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("brdf_probe::out"),
            size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let read = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("brdf_probe::read"),
            size,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let bind = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("brdf_probe"),
            layout: self.cache.layout(id, 0),
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: input.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: output.as_entire_binding() },
            ],
        });
        let mut enc = self.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups((probes.len() as u32).div_ceil(64), 1, 1);
        }
        enc.copy_buffer_to_buffer(&output, 0, &read, 0, size);
        self.queue.submit([enc.finish()]);
        let slice = read.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| e.to_string())?;
        rx.recv().map_err(|e| e.to_string())?.map_err(|e| e.to_string())?;
        let data = slice.get_mapped_range().map_err(|e| e.to_string())?;
        let v: &[[f32; 4]] = bytemuck::cast_slice(&data);
        Ok(v.iter().map(|c| [c[0], c[1], c[2]]).collect())
    }
}
