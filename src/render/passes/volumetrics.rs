//! volumetrics: sun (or moon) light scattered by a height fog through the shadow map — light
//! shafts — with the Henyey–Greenstein phase and the sky as ambient, marched per pixel at the
//! level's resolution and blended over the scene.
//! Reads: gbuffer.depth, shadows.map. Writes: lighting.hdr.
//! Taps: volumetrics.inscatter, volumetrics.transmittance.
//! Shaders: shaders/passes/volumetrics.wgsl, volumetrics_composite.wgsl

use super::shadows::ShadowMaps;
use super::{ran, LastFrame, Outcome, Pass, PassInit, PassKnobs, Skip, TapSpec};
use crate::render::frame::FrameSetup;
use crate::render::taps::{TapKind};
use crate::settings::preset::Preset;
use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId};
use crate::render::targets::{Target, Targets, HDR_FORMAT};
use crate::settings::Quality;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::volumetrics::*;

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
        &[BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, F), BindingDecl::uniform(1, &crate::render::passes::shadows::CascadesGpu::LAYOUT, F), BindingDecl::uniform(2, &crate::render::passes::volumetrics::VolumetricsGpu::LAYOUT, F)],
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
        BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, F),
        BindingDecl::new(1, BindingKind::Texture { dim: TexDim::D2 }, F),
        BindingDecl::new(2, BindingKind::Sampler, F),
    ]],
};

/// The fog of this frame: rgb in-scattered light, a transmittance, at the march's resolution.
#[derive(Clone)]
pub struct Fog {
    pub inscatter: wgpu::TextureView,
}

crate::uniform! {
    /// Mirrors `VolumetricsParams` in shaders/passes/volumetrics.wgsl.
    pub struct VolumetricsGpu {
        /// Density (1/m), height scale (m), HG g, max distance (m).
        pub medium: [f32; 4],
        /// Steps, resolution scale, jitter (1/0), shadows (1/0).
        pub march: [f32; 4],
        /// rgb pre-exposed ambient, intensity.
        pub ambient: [f32; 4],
    }
}

pub struct VolumetricsPass {
    pipeline: PipelineId,
    composite: PipelineId,
    uniform: wgpu::Buffer,
    target: Option<Target>,
    linear: wgpu::Sampler,
    blue_noise: wgpu::TextureView,
}

impl VolumetricsPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache, blue_noise: &wgpu::TextureView) -> Self {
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
            blue_noise: blue_noise.clone(),
        }
    }

    /// `ambient` is the sky radiance the fog scatters (cd/m^2, linear RGB).
    #[allow(clippy::too_many_arguments)]
    /// Marches the fog towards each pixel, lit by the directional light through `shadows` and
    /// by the sky's luminance, and composites it over the HDR target.
    pub fn record(&mut self, f: &mut Frame, targets: &Targets, shadows: &ShadowMaps, frame: &FrameSetup, p: &VolumetricsParams) -> Outcome<Fog> {
        let (shadows_on, blue_noise) = (shadows.on, &self.blue_noise);
        let (ambient, pre_exposure) = (glam::Vec3::splat(frame.sky_luminance), frame.pre_exposure);
        let (steps, scale, jitter) = level(p);
        let (w, h) = (((targets.width as f32 * scale).round() as u32).max(1), ((targets.height as f32 * scale).round() as u32).max(1));
        if self.target.as_ref().is_none_or(|t| t.texture.width() != w || t.texture.height() != h) {
            self.target = Some(Target::new(f.device, "volumetrics::march", w, h, 1, HDR_FORMAT));
        }
        let (Some(march), Some(composite), Some(target)) = (f.cache.get_render(self.pipeline), f.cache.get_render(self.composite), self.target.as_ref()) else {
            return Err(Skip::NOT_COMPILED);
        };
        let a = ambient * pre_exposure * p.ambient;
        let b = |x: bool| if x { 1.0f32 } else { 0.0 };
        let params = VolumetricsGpu {
            medium: [p.density, p.height_scale_m, p.g, p.max_distance_m],
            march: [steps as f32, scale, b(jitter), b(shadows_on && p.shadows)],
            ambient: [a.x, a.y, a.z, p.intensity],
        };
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&params));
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
            &[tex(&targets.depth.view), tex(&shadows.map), wgpu::BindingResource::Sampler(&shadows.sampler), tex(blue_noise)],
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
        ran(Fog { inscatter: target.view.clone() }, "volumetrics enabled")
    }

    pub fn march_target(&self) -> Option<&Target> {
        self.target.as_ref()
    }
}

impl Pass for VolumetricsPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&PIPELINE, &COMPOSITE_PIPELINE];
    const TAPS: &'static [&'static str] = &["volumetrics.inscatter", "volumetrics.transmittance"];

    fn new(init: &mut PassInit) -> Self {
        VolumetricsPass::new(init.device, init.cache, init.blue_noise)
    }

    fn tap(&self, name: &str, last: &LastFrame) -> Result<TapSpec, String> {
        last.ran("volumetrics")?;
        let t = self.march_target().ok_or("the volumetrics pass has no targets yet")?;
        Ok(if name == "volumetrics.transmittance" { TapSpec::of(t, 4, TapKind::Data) } else { TapSpec::of(t, 0, TapKind::Hdr) })
    }

    fn knobs(base: &Preset) -> Option<PassKnobs> {
        let knobs = PassKnobs::new("volumetrics", &["volumetrics"], base, |p| p.passes.volumetrics.enabled = true, |p| p.passes.volumetrics.quality = Quality::Reference)
            .knob("quality", &Quality::ALL, |p, q| p.passes.volumetrics.quality = q)
            .knob("steps (High)", &[8u32, 16, 32, 64, 128], |p, s| (p.passes.volumetrics.quality, p.passes.volumetrics.steps) = (Quality::High, s));
        Some(knobs)
    }
}
