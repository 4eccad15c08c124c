//! volumetrics: sun (or moon) light scattered by a height fog through the shadow map — light
//! shafts — with the Henyey–Greenstein phase and the sky as ambient, marched per pixel at the
//! level's resolution and blended over the scene.
//! Reads: gbuffer.depth, shadows.map. Writes: lighting.hdr.
//! Taps: volumetrics.inscatter, volumetrics.transmittance.
//! Shaders: shaders/passes/volumetrics.wgsl, volumetrics_composite.wgsl

use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId};
use crate::render::targets::{Target, Targets, HDR_FORMAT};
use crate::scene::Quality;
use crate::settings;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

settings! {
    /// Tunables under `passes.volumetrics`.
    pub struct VolumetricsParams {
        /// Scatter light in a height fog (default false). Off: the pass records nothing.
        enabled: bool = false,
        /// Low: half resolution, 16 steps; Medium: half resolution, 32 steps; High: full resolution, 48 steps; Reference: full resolution, 256 steps, no jitter.
        quality: Quality = Quality::Medium,
        /// Overrides the level's step count when non-zero (default 0, range 0-1024).
        steps: u32 = 0 => 0..=1024,
        /// Extinction of the fog at sea level, 1/m (default 0.002, range 0-1). 0.002 is a light haze; 0.05 a thick mist.
        density: f32 = 0.002 => 0.0..=1.0,
        /// Height over which the density falls by e, metres (default 40, range 0.1-10000).
        height_scale_m: f32 = 40.0 => 0.1..=10000.0,
        /// Henyey–Greenstein asymmetry g (default 0.6, range -0.999 to 0.999); the seed used 0.9. Positive scatters forward (bright towards the sun).
        g: f32 = 0.6 => -0.999..=0.999,
        /// Multiplier on the directional light in the fog (default 1, range 0-100), for looks.
        intensity: f32 = 1.0 => 0.0..=100.0,
        /// Multiplier on the sky light the fog scatters (default 1, range 0-10).
        ambient: f32 = 1.0 => 0.0..=10.0,
        /// Longest distance marched, metres (default 400, range 1-100000); the sky beyond is left clear.
        max_distance_m: f32 = 400.0 => 1.0..=100000.0,
        /// Sample the shadow map at each step (default true). Off gives fog without shafts.
        shadows: bool = true,
    }
}

/// (steps, resolution scale, jitter) of a level.
pub fn level(p: &VolumetricsParams) -> (u32, f32, bool) {
    let (steps, scale, jitter) = match p.quality {
        Quality::Low => (16, 0.5, true),
        Quality::Medium => (32, 0.5, true),
        Quality::High => (48, 1.0, true),
        Quality::Reference => (256, 1.0, false),
    };
    (if p.steps > 0 { p.steps } else { steps }, scale, jitter)
}

const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;
const FULLSCREEN: &[EntryDecl] = &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }];

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "volumetrics::march",
    shader: "passes/volumetrics.wgsl",
    entries: FULLSCREEN,
    groups: &[
        &[BindingDecl::new(0, BindingKind::Uniform, F), BindingDecl::new(1, BindingKind::Uniform, F), BindingDecl::new(2, BindingKind::Uniform, F)],
        &[
            BindingDecl::new(0, BindingKind::DepthTexture { dim: TexDim::D2 }, F),
            BindingDecl::new(1, BindingKind::DepthTexture { dim: TexDim::D2Array }, F),
            BindingDecl::new(2, BindingKind::ComparisonSampler, F),
            BindingDecl::new(3, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F),
        ],
    ],
};

pub const COMPOSITE_PIPELINE: PipelineDecl = PipelineDecl {
    label: "volumetrics::composite",
    shader: "passes/volumetrics_composite.wgsl",
    entries: FULLSCREEN,
    groups: &[&[
        BindingDecl::new(0, BindingKind::Uniform, F),
        BindingDecl::new(1, BindingKind::Texture { dim: TexDim::D2 }, F),
        BindingDecl::new(2, BindingKind::Sampler, F),
    ]],
};

pub struct VolumetricsPass {
    pipeline: PipelineId,
    composite: PipelineId,
    uniform: wgpu::Buffer,
    target: Option<Target>,
    linear: wgpu::Sampler,
}

impl VolumetricsPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        VolumetricsPass {
            pipeline: cache.register(&PIPELINE, super::fullscreen(HDR_FORMAT)),
            composite: cache.register(&COMPOSITE_PIPELINE, super::fullscreen_over(HDR_FORMAT)),
            uniform: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("volumetrics::params"),
                size: 48,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            target: None,
            linear: super::linear_sampler(device, "volumetrics::linear", wgpu::AddressMode::ClampToEdge),
        }
    }

    /// `ambient` is the sky radiance the fog scatters (cd/m^2, linear RGB).
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &mut self,
        f: &mut Frame,
        targets: &Targets,
        shadows: &super::shadows::ShadowsPass,
        shadows_on: bool,
        blue_noise: &wgpu::TextureView,
        ambient: glam::Vec3,
        pre_exposure: f32,
        p: &VolumetricsParams,
    ) -> bool {
        let (steps, scale, jitter) = level(p);
        let (w, h) = (((targets.width as f32 * scale).round() as u32).max(1), ((targets.height as f32 * scale).round() as u32).max(1));
        if self.target.as_ref().is_none_or(|t| t.texture.width() != w || t.texture.height() != h) {
            self.target = Some(Target::new(f.device, "volumetrics::march", w, h, 1, HDR_FORMAT));
        }
        let (Some(march), Some(composite), Some(target)) = (f.cache.get_render(self.pipeline), f.cache.get_render(self.composite), self.target.as_ref()) else {
            return false;
        };
        let a = ambient * pre_exposure * p.ambient;
        let b = |x: bool| if x { 1.0f32 } else { 0.0 };
        let params = [
            p.density, p.height_scale_m, p.g, p.max_distance_m,
            steps as f32, scale, b(jitter), b(shadows_on && p.shadows),
            a.x, a.y, a.z, p.intensity,
        ];
        f.queue.write_buffer(&self.uniform, 0, bytemuck::cast_slice(&params));
        let tex = wgpu::BindingResource::TextureView;
        let g0 = super::bind_group(
            f.device,
            "volumetrics::frame",
            f.cache.layout(self.pipeline, 0),
            &[f.view.as_entire_binding(), shadows.uniform.as_entire_binding(), self.uniform.as_entire_binding()],
        );
        let g1 = super::bind_group(
            f.device,
            "volumetrics::inputs",
            f.cache.layout(self.pipeline, 1),
            &[tex(&targets.depth.view), tex(shadows.map_view()), wgpu::BindingResource::Sampler(&shadows.sampler), tex(blue_noise)],
        );
        let c0 = super::bind_group(
            f.device,
            "volumetrics::composite",
            f.cache.layout(self.composite, 0),
            &[f.view.as_entire_binding(), tex(&target.view), wgpu::BindingResource::Sampler(&self.linear)],
        );
        {
            let mut pass = f.fullscreen_pass("volumetrics", &target.view, wgpu::LoadOp::Clear(wgpu::Color::BLACK));
            pass.set_pipeline(march);
            pass.set_bind_group(0, &g0, &[]);
            pass.set_bind_group(1, &g1, &[]);
            pass.draw(0..3, 0..1);
        }
        let mut pass = f.fullscreen_pass("volumetrics", &targets.hdr.view, wgpu::LoadOp::Load);
        pass.set_pipeline(composite);
        pass.set_bind_group(0, &c0, &[]);
        pass.draw(0..3, 0..1);
        true
    }

    pub fn march_target(&self) -> Option<&Target> {
        self.target.as_ref()
    }
}
