//! clouds: ray-marched volumetric clouds and the 2D layer above them (model:
//! shaders/lib/clouds.wgsl). The noise textures are generated once on the GPU; each frame the
//! layer is marched at the level's resolution, jittered by blue noise, then upsampled and
//! blended over the scene with optional temporal reprojection.
//! Reads: gbuffer.depth, sky.transmittance, sky.aerial. Writes: lighting.hdr.
//! Taps: clouds.transmittance, clouds.density, clouds.weather.
//! Shaders: shaders/passes/clouds.wgsl, clouds_composite.wgsl, clouds_noise.wgsl

use glam::Vec3;

use crate::render::frame::{Frame, FrameSetup};
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind, RenderState};
use crate::render::targets::{Target, Targets, HDR_FORMAT};
use crate::scene::atmosphere::Atmosphere;
use crate::scene::Quality;
use crate::settings;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

settings! {
    /// Tunables under `passes.clouds`.
    pub struct CloudParams {
        /// Draw clouds (default false). Off: the pass records nothing.
        enabled: bool = false,
        /// Low: half resolution, 24 steps, temporal; Medium: half resolution, 48 steps, temporal; High: full resolution, 64 steps; Reference: full resolution, 256 steps, 8 light steps, no jitter.
        quality: Quality = Quality::Medium,
        /// Overrides the level's step count when non-zero (default 0, range 0-1024).
        steps: u32 = 0 => 0..=1024,
        /// Overrides the level's march resolution (fraction of the frame) when non-zero (default 0, range 0-1).
        resolution_scale: f32 = 0.0 => 0.0..=1.0,
        /// Blend with the previous frame reprojected (default true at Low and Medium): removes jitter noise when the view is still.
        temporal: bool = true,
        /// Weather: fraction of the sky the layer covers, from clear (0) through scattered to overcast (1) (default 0.45, range 0-1). Also thickens the 2D layer.
        coverage: f32 = 0.45 => 0.0..=1.0,
        /// Cloud type from flat stratus (0) to towering cumulus (1) (default 0.6, range 0-1).
        cloud_type: f32 = 0.6 => 0.0..=1.0,
        /// Altitude of the layer's base in metres (default 1500, range 0-20000).
        bottom_m: f32 = 1500.0 => 0.0..=20000.0,
        /// Thickness of the layer in metres (default 2500, range 10-20000).
        thickness_m: f32 = 2500.0 => 10.0..=20000.0,
        /// Extinction per metre at full density (default 0.04, range 0-10). Real cumulus is 0.02-0.1.
        density: f32 = 0.04 => 0.0..=10.0,
        /// Erosion of the shapes' edges by the detail noise (default 0.6, range 0-1).
        detail_erosion: f32 = 0.6 => 0.0..=1.0,
        /// Period of the shape noise in metres (default 9000, range 100-100000).
        shape_scale_m: f32 = 9000.0 => 100.0..=100000.0,
        /// Period of the detail noise in metres (default 1200, range 10-100000).
        detail_scale_m: f32 = 1200.0 => 10.0..=100000.0,
        /// Period of the weather map in metres (default 60000, range 1000-1000000).
        weather_scale_m: f32 = 60000.0 => 1000.0..=1000000.0,
        /// Wind speed in m/s (default 12, range 0-200): the clouds drift with time of day.
        wind_speed: f32 = 12.0 => 0.0..=200.0,
        /// Direction the wind blows towards, degrees clockwise from north (default 60, range -360 to 360).
        wind_direction_deg: f32 = 60.0 => -360.0..=360.0,
        /// Forward lobe g of the dual-lobe Henyey–Greenstein phase (default 0.8, range -0.999 to 0.999).
        g_forward: f32 = 0.8 => -0.999..=0.999,
        /// Backward lobe g (default -0.3, range -0.999 to 0.999).
        g_backward: f32 = -0.3 => -0.999..=0.999,
        /// Weight of the forward lobe (default 0.7, range 0-1).
        forward_weight: f32 = 0.7 => 0.0..=1.0,
        /// Strength of the powder (dark edge) term, 0 = Beer only (default 0.5, range 0-1).
        powder: f32 = 0.5 => 0.0..=1.0,
        /// Multiplier on the sky light the clouds receive (default 1, range 0-10).
        ambient: f32 = 1.0 => 0.0..=10.0,
        /// Opacity of the thin 2D layer at 8 km (default 0.4, range 0-1); the seed's 2D clouds.
        layer_2d: f32 = 0.4 => 0.0..=1.0,
        /// Longest distance marched through the layer in metres (default 60000, range 1000-1000000).
        max_distance_m: f32 = 60000.0 => 1000.0..=1000000.0,
    }
}

/// (steps, light steps, resolution scale, temporal weight) of a level.
pub fn level(p: &CloudParams) -> (u32, u32, f32, f32) {
    let (steps, light, scale, temporal) = match p.quality {
        Quality::Low => (24, 3, 0.5, 0.9),
        Quality::Medium => (48, 4, 0.5, 0.85),
        Quality::High => (64, 6, 1.0, 0.0),
        Quality::Reference => (256, 8, 1.0, 0.0),
    };
    let steps = if p.steps > 0 { p.steps } else { steps };
    let scale = if p.resolution_scale > 0.0 { p.resolution_scale.max(0.1) } else { scale };
    let temporal = if p.temporal && p.quality != Quality::Reference { temporal } else { 0.0 };
    (steps, light, scale, temporal)
}

/// Mirrors `CloudParams` in shaders/lib/clouds.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CloudsGpu {
    pub layer: [f32; 4],
    pub shape: [f32; 4],
    pub wind: [f32; 4],
    pub phase: [f32; 4],
    pub light: [f32; 4],
    pub light_dir: [f32; 4],
    pub light_e: [f32; 4],
    pub ambient_top: [f32; 4],
    pub ambient_bottom: [f32; 4],
}

impl CloudsGpu {
    pub fn new(p: &CloudParams, frame: &FrameSetup, atmosphere: &Atmosphere, enabled: bool) -> CloudsGpu {
        let wind = glam::Quat::from_rotation_y(-p.wind_direction_deg.to_radians()) * -Vec3::Z * p.wind_speed * frame.time_s;
        // The sun lights the clouds until well after it sets; then the moon.
        let (dir, e) = if frame.dir_to_sun.y > -0.12 { (frame.dir_to_sun, frame.sun_top) } else { (frame.moon.dir, frame.moon_top) };
        let pe = frame.pre_exposure;
        let alt_km = (p.bottom_m + p.thickness_m * 0.5) * 1e-3;
        let sky = |d: Vec3| {
            atmosphere.sky_luminance(alt_km, d, frame.dir_to_sun, frame.sun_top, 10)
                + atmosphere.sky_luminance(alt_km, d, frame.moon.dir, frame.moon_top, 10)
        };
        let top = (sky(Vec3::Y) + sky(Vec3::new(0.0, 0.3, 1.0).normalize())) * 0.5;
        let bottom = (frame.sun_lux + frame.moon_lux) * frame.dir_to_sun.y.max(0.0) * 0.1 / std::f32::consts::PI + top * 0.3;
        let v4 = |v: Vec3, w: f32| [v.x, v.y, v.z, w];
        CloudsGpu {
            layer: [p.bottom_m, p.bottom_m + p.thickness_m, p.coverage, p.cloud_type],
            shape: [p.density, p.detail_erosion, p.shape_scale_m, p.detail_scale_m],
            wind: [wind.x, wind.z, p.layer_2d * (0.5 + p.coverage), 8000.0],
            phase: [p.g_forward, p.g_backward, p.forward_weight, p.powder],
            light: [p.ambient, 0.0, if enabled { 1.0 } else { 0.0 }, p.weather_scale_m],
            light_dir: v4(dir, 0.0),
            light_e: v4(e * pe, 0.0),
            ambient_top: v4(top * pe, p.max_distance_m),
            ambient_bottom: v4(bottom * pe, light_through_clouds(p, frame.light_dir)),
        }
    }
}

/// Average fraction of direct light along `dir` that passes the cloud layer: the cover's
/// opacity times the layer's optical depth along the slant path. The directional light is
/// dimmed by it (the clouds cast no resolved shadows on the scene yet).
pub fn light_through_clouds(p: &CloudParams, dir: Vec3) -> f32 {
    if !p.enabled || p.coverage <= 0.0 {
        return 1.0;
    }
    let tau = p.density * p.thickness_m * 0.25 / dir.y.max(0.1);
    1.0 - p.coverage.powf(1.5) * (1.0 - (-tau).exp())
}

/// The layer's average cover for the environment capture: rgb radiance of the cloud base
/// (pre-exposed) and the opacity of the cover, from coverage, density and thickness.
pub fn environment_cover(p: &CloudParams, gpu: &CloudsGpu, atmosphere: &Atmosphere) -> [f32; 4] {
    if !p.enabled || p.coverage <= 0.0 {
        return [0.0; 4];
    }
    let tau = p.density * p.thickness_m * 0.25;
    let opacity = p.coverage.powf(1.5) * (1.0 - (-tau).exp());
    let light_dir = Vec3::from_slice(&gpu.light_dir[..3]);
    let top_km = (p.bottom_m + p.thickness_m) * 1e-3;
    let tl = atmosphere.transmittance(atmosphere.ground_radius + top_km, light_dir.y, 32);
    let e = Vec3::from_slice(&gpu.light_e[..3]);
    // Light through a thick layer falls off with its optical depth (diffusion, ~1/(1 + tau/4)).
    let through = 1.0 / (1.0 + 0.25 * tau * p.coverage);
    let base = e * tl * light_dir.y.max(0.0) / std::f32::consts::PI * through + Vec3::from_slice(&gpu.ambient_top[..3]) * p.ambient * 0.6;
    [base.x, base.y, base.z, opacity.min(1.0)]
}

const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;
const C: wgpu::ShaderStages = wgpu::ShaderStages::COMPUTE;
const U: BindingKind = BindingKind::Uniform;
const T2: BindingKind = BindingKind::Texture { dim: TexDim::D2 };
const T3: BindingKind = BindingKind::Texture { dim: TexDim::D3 };
const S: BindingKind = BindingKind::Sampler;
const R8_3D: BindingKind = BindingKind::StorageTexture { format: wgpu::TextureFormat::Rgba8Unorm, dim: TexDim::D3 };
const R8_2D: BindingKind = BindingKind::StorageTexture { format: wgpu::TextureFormat::Rgba8Unorm, dim: TexDim::D2 };
const NOISE_GROUPS: &[&[BindingDecl]] = &[&[BindingDecl::new(0, R8_3D, C), BindingDecl::new(1, R8_3D, C), BindingDecl::new(2, R8_2D, C)]];

pub const NOISE_SHAPE_PIPELINE: PipelineDecl = PipelineDecl {
    label: "clouds::noise_shape",
    shader: "passes/clouds_noise.wgsl",
    entries: &[EntryDecl { name: "cs_shape", stage: Stage::Compute }],
    groups: NOISE_GROUPS,
};
pub const NOISE_DETAIL_PIPELINE: PipelineDecl = PipelineDecl {
    label: "clouds::noise_detail",
    shader: "passes/clouds_noise.wgsl",
    entries: &[EntryDecl { name: "cs_detail", stage: Stage::Compute }],
    groups: NOISE_GROUPS,
};
pub const NOISE_WEATHER_PIPELINE: PipelineDecl = PipelineDecl {
    label: "clouds::noise_weather",
    shader: "passes/clouds_noise.wgsl",
    entries: &[EntryDecl { name: "cs_weather", stage: Stage::Compute }],
    groups: NOISE_GROUPS,
};

const FULLSCREEN: &[EntryDecl] = &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }];

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "clouds::march",
    shader: "passes/clouds.wgsl",
    entries: FULLSCREEN,
    groups: &[
        &[BindingDecl::new(0, U, F), BindingDecl::new(1, U, F), BindingDecl::new(2, U, F), BindingDecl::new(3, U, F)],
        &[
            BindingDecl::new(0, BindingKind::DepthTexture { dim: TexDim::D2 }, F),
            BindingDecl::new(1, T2, F),
            BindingDecl::new(2, BindingKind::Texture { dim: TexDim::D2Array }, F),
            BindingDecl::new(3, S, F),
            BindingDecl::new(4, T3, F),
            BindingDecl::new(5, T3, F),
            BindingDecl::new(6, T2, F),
            BindingDecl::new(7, S, F),
            BindingDecl::new(8, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F),
        ],
    ],
};

pub const COMPOSITE_PIPELINE: PipelineDecl = PipelineDecl {
    label: "clouds::composite",
    shader: "passes/clouds_composite.wgsl",
    entries: FULLSCREEN,
    groups: &[&[
        BindingDecl::new(0, U, F),
        BindingDecl::new(1, U, F),
        BindingDecl::new(2, T2, F),
        BindingDecl::new(3, T2, F),
        BindingDecl::new(4, T2, F),
        BindingDecl::new(5, S, F),
    ]],
};

/// The cloud noise textures (shared with the environment capture).
pub struct CloudNoise {
    pub shape: wgpu::TextureView,
    pub detail: wgpu::TextureView,
    pub weather: wgpu::TextureView,
    pub weather_texture: wgpu::Texture,
    pub sampler: wgpu::Sampler,
}

/// Screen-sized cloud targets for one frame size and resolution scale.
struct CloudTargets {
    key: (u32, u32, u32),
    march: Target,
    data: Target,
    history: [Target; 2],
}

pub struct CloudsPass {
    noise_pipelines: [PipelineId; 3],
    pipeline: PipelineId,
    composite: PipelineId,
    pub uniform: wgpu::Buffer,
    march_uniform: wgpu::Buffer,
    composite_uniform: wgpu::Buffer,
    noise: Option<CloudNoise>,
    blue_noise: wgpu::TextureView,
    targets: Option<CloudTargets>,
    /// Which history target the next frame reads, and whether it holds a frame.
    history_index: usize,
    history_valid: bool,
    linear: wgpu::Sampler,
    dummy_weather: wgpu::TextureView,
}

impl CloudsPass {
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, cache: &mut PipelineCache) -> Self {
        let march_state = PipelineKind::Render(RenderState {
            scene_vertices: false,
            position_only: false,
            targets: vec![
                Some(wgpu::ColorTargetState { format: HDR_FORMAT, blend: None, write_mask: wgpu::ColorWrites::ALL }),
                Some(wgpu::ColorTargetState { format: HDR_FORMAT, blend: None, write_mask: wgpu::ColorWrites::ALL }),
            ],
            depth: None,
            cull: None,
        });
        let composite_state = PipelineKind::Render(RenderState {
            scene_vertices: false,
            position_only: false,
            targets: vec![
                Some(wgpu::ColorTargetState { format: HDR_FORMAT, blend: Some(super::over_blend()), write_mask: wgpu::ColorWrites::COLOR }),
                Some(wgpu::ColorTargetState { format: HDR_FORMAT, blend: None, write_mask: wgpu::ColorWrites::ALL }),
            ],
            depth: None,
            cull: None,
        });
        let uniform = |label, size: u64| {
            device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false })
        };
        let bn = crate::render::blue_noise::map();
        let size = crate::render::blue_noise::SIZE as u32;
        let bn_tex = wgpu::util::DeviceExt::create_texture_with_data(
            device,
            queue,
            &wgpu::TextureDescriptor {
                label: Some("clouds::blue_noise"),
                size: wgpu::Extent3d { width: size, height: size, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::R32Float,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            bytemuck::cast_slice(bn),
        );
        CloudsPass {
            noise_pipelines: [
                cache.register(&NOISE_SHAPE_PIPELINE, PipelineKind::Compute),
                cache.register(&NOISE_DETAIL_PIPELINE, PipelineKind::Compute),
                cache.register(&NOISE_WEATHER_PIPELINE, PipelineKind::Compute),
            ],
            pipeline: cache.register(&PIPELINE, march_state),
            composite: cache.register(&COMPOSITE_PIPELINE, composite_state),
            uniform: uniform("clouds::params", std::mem::size_of::<CloudsGpu>() as u64),
            march_uniform: uniform("clouds::march_params", 16),
            composite_uniform: uniform("clouds::composite_params", 16),
            noise: None,
            blue_noise: bn_tex.create_view(&Default::default()),
            targets: None,
            history_index: 0,
            history_valid: false,
            dummy_weather: device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some("clouds::no_weather"),
                    size: wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: 1 },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: wgpu::TextureFormat::Rgba8Unorm,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                })
                .create_view(&Default::default()),
            linear: super::linear_sampler(device, "clouds::linear", wgpu::AddressMode::ClampToEdge),
        }
    }

    /// The noise textures, generated on first use (by the clouds or the environment capture).
    pub fn noise(&mut self, f: &mut Frame) -> Option<&CloudNoise> {
        if self.noise.is_none() {
            let pipes: Option<Vec<_>> = self.noise_pipelines.iter().map(|&id| f.cache.get_compute(id)).collect();
            let pipes = pipes?;
            let make = |label, w, h, d, dim| {
                f.device.create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: d },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: dim,
                    format: wgpu::TextureFormat::Rgba8Unorm,
                    usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                })
            };
            let shape = make("clouds::shape", 64, 64, 64, wgpu::TextureDimension::D3);
            let detail = make("clouds::detail", 32, 32, 32, wgpu::TextureDimension::D3);
            let weather = make("clouds::weather", 256, 256, 1, wgpu::TextureDimension::D2);
            let views = [shape.create_view(&Default::default()), detail.create_view(&Default::default()), weather.create_view(&Default::default())];
            let res: Vec<_> = views.iter().map(wgpu::BindingResource::TextureView).collect();
            let bind = super::bind_group(f.device, "clouds::noise", f.cache.layout(self.noise_pipelines[0], 0), &res);
            {
                let mut pass = f.enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("clouds::noise"), timestamp_writes: None });
                pass.set_bind_group(0, &bind, &[]);
                pass.set_pipeline(pipes[0]);
                pass.dispatch_workgroups(16, 16, 16);
                pass.set_pipeline(pipes[1]);
                pass.dispatch_workgroups(8, 8, 8);
                pass.set_pipeline(pipes[2]);
                pass.dispatch_workgroups(32, 32, 1);
            }
            let [shape, detail, weather_view] = views;
            let sampler = super::linear_sampler(f.device, "clouds::noise_sampler", wgpu::AddressMode::Repeat);
            self.noise = Some(CloudNoise { shape, detail, weather: weather_view, weather_texture: weather, sampler });
        }
        self.noise.as_ref()
    }

    /// The blue-noise jitter texture (also used by volumetrics).
    pub fn blue_noise(&self) -> &wgpu::TextureView {
        &self.blue_noise
    }

    /// The weather map and its sampler, or a blank stand-in before the clouds first ran.
    pub fn weather_or_dummy(&self) -> (&wgpu::TextureView, &wgpu::Sampler) {
        match &self.noise {
            Some(n) => (&n.weather, &n.sampler),
            None => (&self.dummy_weather, &self.linear),
        }
    }

    /// The noise textures if they have been generated.
    pub fn noise_ref(&self) -> Option<&CloudNoise> {
        self.noise.as_ref()
    }

    /// Forget the history (the next frame starts fresh), e.g. after a preset change.
    pub fn reset_history(&mut self) {
        self.history_valid = false;
    }

    pub fn record(&mut self, f: &mut Frame, targets: &Targets, sky: &super::sky::SkyPass, p: &CloudParams, gpu: &CloudsGpu) -> bool {
        if self.noise(f).is_none() {
            return false;
        }
        let (steps, light_steps, scale, temporal) = level(p);
        let (w, h) = (((targets.width as f32 * scale).round() as u32).max(1), ((targets.height as f32 * scale).round() as u32).max(1));
        let key = (targets.width, targets.height, w * 65536 + h);
        if self.targets.as_ref().is_none_or(|t| t.key != key) {
            self.targets = Some(CloudTargets {
                key,
                march: Target::new(f.device, "clouds::march", w, h, 1, HDR_FORMAT),
                data: Target::new(f.device, "clouds::data", w, h, 1, HDR_FORMAT),
                history: [
                    Target::new(f.device, "clouds::history0", targets.width, targets.height, 1, HDR_FORMAT),
                    Target::new(f.device, "clouds::history1", targets.width, targets.height, 1, HDR_FORMAT),
                ],
            });
            self.history_valid = false;
        }
        let (Some(march), Some(composite)) = (f.cache.get_render(self.pipeline), f.cache.get_render(self.composite)) else { return false };
        let (Some(noise), Some(ct)) = (self.noise.as_ref(), self.targets.as_ref()) else { return false };
        let jitter = if p.quality == Quality::Reference { 0.0 } else { 1.0 };
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(gpu));
        f.queue.write_buffer(&self.march_uniform, 0, bytemuck::cast_slice(&[steps as f32, light_steps as f32, scale, jitter]));
        let valid = if self.history_valid { 1.0f32 } else { 0.0 };
        f.queue.write_buffer(&self.composite_uniform, 0, bytemuck::cast_slice(&[temporal, valid, 0.0, 0.0]));
        let tex = wgpu::BindingResource::TextureView;
        let g0 = super::bind_group(
            f.device,
            "clouds::frame",
            f.cache.layout(self.pipeline, 0),
            &[f.view.as_entire_binding(), sky.atmosphere_buffer.as_entire_binding(), self.uniform.as_entire_binding(), self.march_uniform.as_entire_binding()],
        );
        let inputs = [
            tex(&targets.depth.view),
            tex(&sky.transmittance.view),
            tex(&sky.aerial.view),
            wgpu::BindingResource::Sampler(&sky.clamp_sampler),
            tex(&noise.shape),
            tex(&noise.detail),
            tex(&noise.weather),
            wgpu::BindingResource::Sampler(&noise.sampler),
            tex(&self.blue_noise),
        ];
        let g1 = super::bind_group(f.device, "clouds::inputs", f.cache.layout(self.pipeline, 1), &inputs);
        let (read, write) = (&ct.history[self.history_index], &ct.history[1 - self.history_index]);
        let c0 = super::bind_group(
            f.device,
            "clouds::composite",
            f.cache.layout(self.composite, 0),
            &[
                f.view.as_entire_binding(),
                self.composite_uniform.as_entire_binding(),
                tex(&ct.march.view),
                tex(&ct.data.view),
                tex(&read.view),
                wgpu::BindingResource::Sampler(&self.linear),
            ],
        );
        let attach = |view| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::BLACK), store: wgpu::StoreOp::Store },
            })
        };
        {
            let mut pass = f.enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("clouds::march"),
                color_attachments: &[attach(&ct.march.view), attach(&ct.data.view)],
                depth_stencil_attachment: None,
                timestamp_writes: f.timer.render_pass("clouds"),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(march);
            pass.set_bind_group(0, &g0, &[]);
            pass.set_bind_group(1, &g1, &[]);
            pass.draw(0..3, 0..1);
        }
        {
            let mut hdr = attach(&targets.hdr.view);
            if let Some(a) = hdr.as_mut() {
                a.ops.load = wgpu::LoadOp::Load;
            }
            let mut pass = f.enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("clouds::composite"),
                color_attachments: &[hdr, attach(&write.view)],
                depth_stencil_attachment: None,
                timestamp_writes: f.timer.render_pass("clouds"),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(composite);
            pass.set_bind_group(0, &c0, &[]);
            pass.draw(0..3, 0..1);
        }
        self.history_index = 1 - self.history_index;
        self.history_valid = temporal > 0.0;
        true
    }

    /// The march targets of the last frame (for taps): colour (a = transmittance) and data (r = optical depth).
    pub fn march_targets(&self) -> Option<(&Target, &Target)> {
        self.targets.as_ref().map(|t| (&t.march, &t.data))
    }
}
