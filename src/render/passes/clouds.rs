//! clouds: ray-marched volumetric clouds and the 2D layer above them (model:
//! shaders/lib/clouds.wgsl). The noise textures are generated once on the GPU; each frame the
//! layer is marched at the level's resolution, jittered by blue noise, then upsampled and
//! blended over the scene with optional temporal reprojection.
//! Reads: gbuffer.depth, sky.transmittance, sky.aerial. Writes: lighting.hdr.
//! Taps: clouds.transmittance, clouds.density, clouds.weather.
//! Shaders: shaders/passes/clouds.wgsl, clouds_composite.wgsl, clouds_noise.wgsl

use glam::Vec3;

use super::sky::SkyLuts;
use super::{ran, LastFrame, Outcome, Pass, PassInit, PassKnobs, Skip, TapSpec};
use crate::render::taps::{TapKind, TapSource};
use crate::settings::preset::Preset;
use crate::render::frame::{Frame, FrameSetup};
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind, RenderState};
use crate::render::targets::{Target, Targets, HDR_FORMAT};
use crate::scene::atmosphere::Atmosphere;
use crate::settings::Quality;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::clouds::*;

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

crate::uniform! {
    /// Mirrors `CloudParams` in shaders/lib/clouds.wgsl.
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
    let tau = layer_optical_depth(p) / dir.y.max(0.1);
    1.0 - p.coverage.powf(1.5) * (1.0 - (-tau).exp())
}

/// The mean sky luminance seen from under the cloud layer (cd/m²), from the clear sky's
/// `clear_cd` and the illuminance on a horizontal surface above the layer `above_lux`: where the
/// layer covers the sky, the light it lets through diffusely (the two-stream transmittance of a
/// conservatively scattering slab, 1 / (1 + ¾ τ (1 − g)), g = 0.85), spread over the sky; where
/// it is clear, the clear sky. The auto exposure meters by it, so a storm deck reads dark.
pub fn sky_under_clouds(p: &CloudParams, clear_cd: f32, above_lux: f32) -> f32 {
    if !p.enabled || p.coverage <= 0.0 {
        return clear_cd;
    }
    let diffuse = 1.0 / (1.0 + 0.75 * layer_optical_depth(p) * (1.0 - 0.85));
    let covered = diffuse * (above_lux / std::f32::consts::PI + clear_cd);
    let c = p.coverage.powf(1.5);
    clear_cd * (1.0 - c) + covered * c
}

/// Mean of the shape noise's remapped base where the layer is covered (what `cloud_density`
/// in shaders/lib/clouds.wgsl multiplies the height profile by), before erosion.
const SHAPE_NOISE_MEAN: f32 = 0.5;

/// Vertical optical depth of the layer where it is covered: `density` times the integral of
/// the march's height profile for the preset's cloud type (smoothstep up to `rise`, down from
/// `fall_start` to `fall_end`, as in `cloud_density`) times the shape noise's mean.
pub fn layer_optical_depth(p: &CloudParams) -> f32 {
    let kind = p.cloud_type.clamp(0.0, 1.0);
    let mix = |a: f32, b: f32| a + (b - a) * kind;
    let (rise, fall_start, fall_end) = (mix(0.1, 0.15), mix(0.2, 0.6), mix(0.35, 1.0));
    let smooth = |e0: f32, e1: f32, x: f32| {
        let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
        t * t * (3.0 - 2.0 * t)
    };
    let n = 64;
    let profile: f32 = (0..n).map(|i| (i as f32 + 0.5) / n as f32).map(|h| smooth(0.0, rise, h) * (1.0 - smooth(fall_start, fall_end, h))).sum::<f32>() / n as f32;
    p.density * p.thickness_m * profile * SHAPE_NOISE_MEAN
}

/// The cloud layer as the environment capture draws it: one average cover over the sky.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CloudCover {
    /// rgb the radiance of the layer's base seen straight up (pre-exposed), a its opacity.
    pub zenith_rgba: [f32; 4],
    /// How much the layer is a plane-parallel layer (1 stratus, 0 towering cumulus): the
    /// weight of its limb darkening, as in the march.
    pub stratiform: f32,
}

/// The layer's average cover for the environment capture, from coverage, density and
/// thickness, lit as the march lights the base of a thick layer: the light diffused through
/// it (the march's diffusion term at the layer's slant optical depth) and the sky light below.
pub fn environment_cover(p: &CloudParams, gpu: &CloudsGpu, atmosphere: &Atmosphere) -> CloudCover {
    if !p.enabled || p.coverage <= 0.0 {
        return CloudCover::default();
    }
    let tau = layer_optical_depth(p);
    let opacity = p.coverage.powf(1.5) * (1.0 - (-tau).exp());
    let light_dir = Vec3::from_slice(&gpu.light_dir[..3]);
    let base_km = p.bottom_m * 1e-3;
    let tl = atmosphere.transmittance(atmosphere.ground_radius + base_km, light_dir.y, 32);
    let e = Vec3::from_slice(&gpu.light_e[..3]);
    // Below the horizon the light reaches the layer's top only at grazing slants.
    let diffuse = if light_dir.y > -0.12 { 0.5 / (4.0 * std::f32::consts::PI) / (1.0 + 0.15 * tau / light_dir.y.max(0.05)) } else { 0.0 };
    let base = e * tl * diffuse + Vec3::from_slice(&gpu.ambient_bottom[..3]) * p.ambient;
    CloudCover { zenith_rgba: [base.x, base.y, base.z, opacity.min(1.0)], stratiform: 1.0 - p.cloud_type }
}

const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;
const C: wgpu::ShaderStages = wgpu::ShaderStages::COMPUTE;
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
        &[BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, F), BindingDecl::uniform(1, &crate::scene::atmosphere::AtmosphereGpu::LAYOUT, F), BindingDecl::uniform(2, &crate::render::passes::clouds::CloudsGpu::LAYOUT, F), BindingDecl::uniform(3, &crate::render::passes::clouds::CloudMarchGpu::LAYOUT, F)],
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
        BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, F),
        BindingDecl::uniform(1, &crate::render::passes::clouds::CloudCompositeGpu::LAYOUT, F),
        BindingDecl::new(2, T2, F),
        BindingDecl::new(3, T2, F),
        BindingDecl::new(4, T2, F),
        BindingDecl::new(5, S, F),
        BindingDecl::new(6, BindingKind::DepthTexture { dim: TexDim::D2 }, F),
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

/// Cloud targets for one frame size and resolution scale.
struct CloudTargets {
    key: (u32, u32, u32),
    march: Target,
    data: Target,
}

/// A view's temporal history of the clouds (see [`crate::render::View`]): two full-size
/// targets, the one the next frame reads, and whether it holds a frame.
#[derive(Default)]
pub struct CloudHistory {
    targets: Option<((u32, u32), [Target; 2])>,
    index: usize,
    valid: bool,
}

impl CloudHistory {
    /// The next frame starts without history.
    pub fn reset(&mut self) {
        self.valid = false;
    }
}

/// What lighting needs of the clouds for their shadow on the ground: their parameters and the
/// weather map (a blank stand-in before the clouds first ran).
#[derive(Clone)]
pub struct CloudShadow {
    pub uniform: wgpu::Buffer,
    pub weather: wgpu::TextureView,
    pub sampler: wgpu::Sampler,
}

/// The marched clouds of this frame: rgb luminance, a transmittance (for the flare's occlusion).
#[derive(Clone)]
pub struct CloudLayer {
    pub march: wgpu::TextureView,
}

crate::uniform! {
    /// Mirrors `MarchParams` in shaders/passes/clouds.wgsl.
    pub struct CloudMarchGpu {
        /// Steps, light steps, resolution scale, jitter (1/0).
        pub params: [f32; 4],
    }
}
crate::uniform! {
    /// Mirrors `CompositeParams` in shaders/passes/clouds_composite.wgsl.
    pub struct CloudCompositeGpu {
        /// Temporal blend weight, history valid (1/0), unused ×2.
        pub params: [f32; 4],
    }
}

pub struct CloudsPass {
    noise_pipelines: [PipelineId; 3],
    pipeline: PipelineId,
    composite: PipelineId,
    uniform: wgpu::Buffer,
    march_uniform: wgpu::Buffer,
    composite_uniform: wgpu::Buffer,
    /// The noise textures and the build of their pipelines they were generated with.
    noise: Option<(CloudNoise, u64)>,
    blue_noise: wgpu::TextureView,
    targets: Option<CloudTargets>,
    linear: wgpu::Sampler,
    dummy_weather: wgpu::TextureView,
}

impl CloudsPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache, blue_noise: &wgpu::TextureView) -> Self {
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
            blue_noise: blue_noise.clone(),
            targets: None,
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

    /// The noise textures, generated on first use (by the clouds or the environment capture),
    /// and again after a reload of their shaders.
    pub fn noise(&mut self, f: &mut Frame) -> Option<&CloudNoise> {
        let built = self.noise_built(f.cache);
        if self.noise.as_ref().is_some_and(|(_, b)| *b != built) {
            self.noise = None;
        }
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
            self.noise = Some((CloudNoise { shape, detail, weather: weather_view, weather_texture: weather, sampler }, built));
        }
        self.noise.as_ref().map(|(n, _)| n)
    }

    /// The latest build of the noise's pipelines (the environment captures anew when it changes).
    pub fn noise_built(&self, cache: &crate::render::pipelines::PipelineCache) -> u64 {
        cache.built(&self.noise_pipelines)
    }

    /// Writes this frame's cloud parameters (lighting reads them for the clouds' shadow before
    /// the clouds are marched) and, with clouds on, makes the weather map on first use.
    pub fn shadow(&mut self, f: &mut Frame, gpu: &CloudsGpu, enabled: bool) -> CloudShadow {
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(gpu));
        if enabled {
            self.noise(f);
        }
        let (weather, sampler) = match &self.noise {
            Some((n, _)) => (&n.weather, &n.sampler),
            None => (&self.dummy_weather, &self.linear),
        };
        CloudShadow { uniform: self.uniform.clone(), weather: weather.clone(), sampler: sampler.clone() }
    }

    /// The noise textures if they have been generated.
    pub fn noise_ref(&self) -> Option<&CloudNoise> {
        self.noise.as_ref().map(|(n, _)| n)
    }

    /// Marches the clouds and blends them over the scene, temporally accumulated in the view's history.
    pub fn record(&mut self, f: &mut Frame, history: &mut CloudHistory, targets: &Targets, sky: &SkyLuts, p: &CloudParams, gpu: &CloudsGpu) -> Outcome<CloudLayer> {
        if self.noise(f).is_none() {
            return Err(Skip::NOT_COMPILED);
        }
        let (steps, light_steps, scale, temporal) = level(p);
        let (w, h) = (((targets.width as f32 * scale).round() as u32).max(1), ((targets.height as f32 * scale).round() as u32).max(1));
        let key = (targets.width, targets.height, w * 65536 + h);
        if self.targets.as_ref().is_none_or(|t| t.key != key) {
            self.targets = Some(CloudTargets {
                key,
                march: Target::new(f.device, "clouds::march", w, h, 1, HDR_FORMAT),
                data: Target::new(f.device, "clouds::data", w, h, 1, HDR_FORMAT),
            });
            history.valid = false;
        }
        let full = (targets.width, targets.height);
        if history.targets.as_ref().is_none_or(|(size, _)| *size != full) {
            let make = |label| Target::new(f.device, label, full.0, full.1, 1, HDR_FORMAT);
            history.targets = Some((full, [make("clouds::history0"), make("clouds::history1")]));
            history.valid = false;
        }
        let (Some(march), Some(composite)) = (f.cache.get_render(self.pipeline), f.cache.get_render(self.composite)) else { return Err(Skip::NOT_COMPILED) };
        let (Some(noise), Some(ct), Some((_, hist))) = (self.noise_ref(), self.targets.as_ref(), history.targets.as_ref()) else { return Err(Skip::NOT_COMPILED) };
        let jitter = if p.quality == Quality::Reference { 0.0 } else { 1.0 };
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(gpu));
        f.queue.write_buffer(&self.march_uniform, 0, bytemuck::bytes_of(&CloudMarchGpu { params: [steps as f32, light_steps as f32, scale, jitter] }));
        let valid = if history.valid { 1.0f32 } else { 0.0 };
        f.queue.write_buffer(&self.composite_uniform, 0, bytemuck::bytes_of(&CloudCompositeGpu { params: [temporal, valid, 0.0, 0.0] }));
        let tex = wgpu::BindingResource::TextureView;
        let g0 = super::bind_group(
            f.device,
            "clouds::frame",
            f.cache.layout(self.pipeline, 0),
            &[f.view.as_entire_binding(), sky.atmosphere.as_entire_binding(), self.uniform.as_entire_binding(), self.march_uniform.as_entire_binding()],
        );
        let inputs = [
            tex(&targets.depth.view),
            tex(&sky.transmittance),
            tex(&sky.aerial),
            wgpu::BindingResource::Sampler(&sky.clamp_sampler),
            tex(&noise.shape),
            tex(&noise.detail),
            tex(&noise.weather),
            wgpu::BindingResource::Sampler(&noise.sampler),
            tex(&self.blue_noise),
        ];
        let g1 = super::bind_group(f.device, "clouds::inputs", f.cache.layout(self.pipeline, 1), &inputs);
        let (read, write) = (&hist[history.index], &hist[1 - history.index]);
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
                tex(&targets.depth.view),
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
        history.index = 1 - history.index;
        history.valid = temporal > 0.0;
        ran(CloudLayer { march: ct.march.view.clone() }, "clouds enabled")
    }

    /// The march targets of the last frame (for taps): colour (a = transmittance) and data (r = optical depth).
    pub fn march_targets(&self) -> Option<(&Target, &Target)> {
        self.targets.as_ref().map(|t| (&t.march, &t.data))
    }
}

impl Pass for CloudsPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&NOISE_SHAPE_PIPELINE, &NOISE_DETAIL_PIPELINE, &NOISE_WEATHER_PIPELINE, &PIPELINE, &COMPOSITE_PIPELINE];
    const TAPS: &'static [&'static str] = &["clouds.transmittance", "clouds.density", "clouds.weather"];

    fn new(init: &mut PassInit) -> Self {
        CloudsPass::new(init.device, init.cache, init.blue_noise)
    }

    fn tap(&self, name: &str, last: &LastFrame) -> Result<TapSpec, String> {
        if name == "clouds.weather" {
            let noise = self.noise_ref().ok_or("the clouds have not been generated yet")?;
            return Ok(TapSpec { source: TapSource::Color(noise.weather.clone(), 0), kind: TapKind::Color, size: (256, 256) });
        }
        last.ran("clouds")?;
        let (color, data) = self.march_targets().ok_or("the clouds pass has no targets yet")?;
        Ok(if name == "clouds.density" { TapSpec::of(data, 1, TapKind::Data) } else { TapSpec::of(color, 4, TapKind::Data) })
    }

    fn knobs(base: &Preset) -> Option<PassKnobs> {
        let on = |p: &mut Preset| {
            p.passes.clouds.enabled = true;
            // Single frames: temporal accumulation is measured in the workbench, not here.
            p.passes.clouds.temporal = false;
        };
        let knobs = PassKnobs::new("clouds", &["clouds"], base, on, |p| p.passes.clouds.quality = Quality::Reference)
            .knob("quality", &Quality::ALL, |p, q| p.passes.clouds.quality = q)
            .knob("steps (High)", &[16u32, 32, 64, 128], |p, s| (p.passes.clouds.quality, p.passes.clouds.steps) = (Quality::High, s))
            .knob("resolution (High)", &[0.25f32, 0.5, 0.75], |p, s| (p.passes.clouds.quality, p.passes.clouds.resolution_scale) = (Quality::High, s));
        Some(knobs)
    }
}
