//! flare: lens ghosts and a halo from the sun (or the moon) and the lanterns, each scaled by
//! the source's illuminance at the lens and by how much of it is visible — a disc of depth
//! samples around it, and for the sun the clouds' transmittance — so the flare fades when the
//! sun goes behind the roof or a cloud.
//! Reads: gbuffer.depth, clouds' march, lanterns. Writes: lighting.hdr (added). Taps: none.
//! Shader: shaders/passes/flare.wgsl

use super::clouds::CloudLayer;
use super::lanterns::LanternLights;
use super::{ran, Outcome, Pass, PassInit, PassKnobs, Skip};
use crate::settings::preset::Preset;
use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId};
use crate::render::targets::{Target, Targets, HDR_FORMAT};
use crate::settings::Quality;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::flare::*;

pub fn occlusion_samples(q: Quality) -> u32 {
    match q {
        Quality::Low => 4,
        Quality::Medium => 8,
        Quality::High => 16,
        Quality::Reference => 64,
    }
}

// The vertex stage measures the sources' visibility, the fragment stage draws the ghosts.
const VF: wgpu::ShaderStages = wgpu::ShaderStages::VERTEX_FRAGMENT;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "flare::main",
    shader: "passes/flare.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, VF), BindingDecl::uniform(1, &crate::render::passes::flare::FlareGpu::LAYOUT, VF), BindingDecl::uniform(2, &crate::render::passes::lanterns::LanternsGpu::LAYOUT, VF)],
        &[
            BindingDecl::new(0, BindingKind::DepthTexture { dim: TexDim::D2 }, VF),
            BindingDecl::new(1, BindingKind::Texture { dim: TexDim::D2 }, VF),
            BindingDecl::new(2, BindingKind::Sampler, VF),
        ],
    ],
};

crate::uniform! {
    /// Mirrors `FlareParams` in shaders/passes/flare.wgsl.
    pub struct FlareGpu {
        /// Intensity, ghosts, halo, occlusion samples.
        pub params: [f32; 4],
    }
}

pub struct FlarePass {
    pipeline: PipelineId,
    uniform: wgpu::Buffer,
    sampler: wgpu::Sampler,
    clear_sky: Target,
    cleared: bool,
}

impl FlarePass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        let kind = super::blended(HDR_FORMAT, super::add_blend());
        FlarePass {
            pipeline: cache.register(&PIPELINE, kind),
            uniform: super::uniform_buffer::<FlareGpu>(device, "flare::params"),
            sampler: super::linear_sampler(device, "flare::clouds", wgpu::AddressMode::ClampToEdge),
            clear_sky: Target::new(device, "flare::no_clouds", 1, 1, 1, HDR_FORMAT),
            cleared: false,
        }
    }

    pub fn record(&mut self, f: &mut Frame, targets: &Targets, clouds: Option<&CloudLayer>, lanterns: &LanternLights, p: &FlareParams) -> Outcome<()> {
        let Some(pipeline) = f.cache.get_render(self.pipeline) else { return Err(Skip::NOT_COMPILED) };
        if !self.cleared {
            let _ = super::fullscreen_pass(&mut f.enc, "flare::no_clouds", &self.clear_sky.view, wgpu::LoadOp::Clear(wgpu::Color::WHITE), None);
            self.cleared = true;
        }
        let params = FlareGpu { params: [p.intensity, p.ghosts.min(8) as f32, p.halo, occlusion_samples(p.quality) as f32] };
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&params));
        let tex = wgpu::BindingResource::TextureView;
        let g0 = super::bind_group(f.device, "flare::frame", f.cache.layout(self.pipeline, 0), &[f.view.as_entire_binding(), self.uniform.as_entire_binding(), lanterns.uniform.as_entire_binding()]);
        let clouds_view = clouds.map_or(&self.clear_sky.view, |c| &c.march);
        let g1 = super::bind_group(f.device, "flare::scene", f.cache.layout(self.pipeline, 1), &[tex(&targets.depth.view), tex(clouds_view), wgpu::BindingResource::Sampler(&self.sampler)]);
        let mut pass = f.fullscreen_pass("flare", &targets.hdr.view, wgpu::LoadOp::Load);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &g0, &[]);
        pass.set_bind_group(1, &g1, &[]);
        pass.draw(0..3, 0..1);
        ran((), "passes.flare.enabled")
    }
}

impl Pass for FlarePass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&PIPELINE];

    fn new(init: &mut PassInit) -> Self {
        FlarePass::new(init.device, init.cache)
    }

    fn knobs(base: &Preset) -> Option<PassKnobs> {
        let knobs = PassKnobs::new("flare", &["flare"], base, |p| p.passes.flare.enabled = true, |p| p.passes.flare.quality = Quality::Reference);
        Some(knobs.knob("quality", &Quality::ALL, |p, q| p.passes.flare.quality = q))
    }
}
