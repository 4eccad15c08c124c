//! fxaa: FXAA 3.11 (Lottes 2011), PC quality path, on the tone-mapped image, with the
//! documented knobs (subpix, edge threshold, edge threshold min) and quality presets
//! 10 / 12 / 29 / 39 as Low / Medium / High / Reference.
//! Reads: tonemap.ldr. Writes: fxaa.ldr (the final image when enabled). Taps: fxaa.ldr.
//! Shader: shaders/passes/fxaa.wgsl

use super::{ran, LastFrame, Outcome, Pass, PassInit, PassKnobs, Skip, TapSpec};
use crate::render::taps::{TapKind};
use crate::settings::preset::Preset;
use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId};
use crate::render::targets::{Target, Targets, LDR_FORMAT};
use crate::settings::Quality;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::fxaa::*;

/// The edge-search step sizes of FXAA 3.11's quality presets.
pub fn preset_steps(q: Quality) -> &'static [f32] {
    match q {
        Quality::Low => &[1.5, 3.0, 12.0],
        Quality::Medium => &[1.0, 1.5, 2.0, 4.0, 12.0],
        Quality::High => &[1.0, 1.5, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 4.0, 8.0],
        Quality::Reference => &[1.0, 1.0, 1.0, 1.0, 1.0, 1.5, 2.0, 2.0, 2.0, 2.0, 4.0, 8.0],
    }
}

const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "fxaa::main",
    shader: "passes/fxaa.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[&[
        BindingDecl::uniform(0, &crate::render::passes::fxaa::FxaaGpu::LAYOUT, F),
        BindingDecl::new(1, BindingKind::Texture { dim: TexDim::D2 }, F),
        BindingDecl::new(2, BindingKind::Sampler, F),
    ]],
};

crate::uniform! {
    /// Mirrors `FxaaParams` in shaders/passes/fxaa.wgsl.
    pub struct FxaaGpu {
        /// Subpix, edge threshold, edge threshold min, search steps.
        pub params: [f32; 4],
        /// The quality preset's step sizes (px), zero-padded.
        pub steps: [[f32; 4]; 3],
    }
}

pub struct FxaaPass {
    pipeline: PipelineId,
    uniform: wgpu::Buffer,
    sampler: wgpu::Sampler,
    pub target: Option<Target>,
}

impl FxaaPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        FxaaPass {
            pipeline: cache.register(&PIPELINE, super::fullscreen(LDR_FORMAT)),
            uniform: super::uniform_buffer::<FxaaGpu>(device, "fxaa::params"),
            sampler: super::linear_sampler(device, "fxaa::linear", wgpu::AddressMode::ClampToEdge),
            target: None,
        }
    }

    pub fn record(&mut self, f: &mut Frame, targets: &Targets, p: &FxaaParams) -> Outcome<()> {
        if self.target.as_ref().is_none_or(|t| t.texture.width() != targets.width || t.texture.height() != targets.height) {
            self.target = Some(Target::new(f.device, "fxaa::ldr", targets.width, targets.height, 1, LDR_FORMAT));
        }
        let (Some(pipeline), Some(target)) = (f.cache.get_render(self.pipeline), self.target.as_ref()) else { return Err(Skip::NOT_COMPILED) };
        let steps = preset_steps(p.quality);
        let mut data = FxaaGpu { params: [p.subpix, p.edge_threshold, p.edge_threshold_min, steps.len() as f32], steps: [[0.0; 4]; 3] };
        bytemuck::cast_slice_mut::<[f32; 4], f32>(&mut data.steps)[..steps.len()].copy_from_slice(steps);
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&data));
        let bind = super::bind_group(
            f.device,
            "fxaa::source",
            f.cache.layout(self.pipeline, 0),
            &[self.uniform.as_entire_binding(), wgpu::BindingResource::TextureView(&targets.ldr.view), wgpu::BindingResource::Sampler(&self.sampler)],
        );
        let mut pass = f.fullscreen_pass("fxaa", &target.view, wgpu::LoadOp::Clear(wgpu::Color::BLACK));
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.draw(0..3, 0..1);
        ran((), "passes.fxaa.enabled")
    }
}

impl Pass for FxaaPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&PIPELINE];
    const TAPS: &'static [&'static str] = &["fxaa.ldr"];

    fn new(init: &mut PassInit) -> Self {
        FxaaPass::new(init.device, init.cache)
    }

    fn tap(&self, _name: &str, last: &LastFrame) -> Result<TapSpec, String> {
        last.ran("fxaa")?;
        let t = self.target.as_ref().ok_or("the fxaa pass has no target yet")?;
        Ok(last.full(&t.view, 0, TapKind::Color))
    }

    fn knobs(base: &Preset) -> Option<PassKnobs> {
        let knobs = PassKnobs::new("fxaa", &["fxaa"], base, |p| p.passes.fxaa.enabled = true, |p| p.passes.fxaa.quality = Quality::Reference);
        Some(knobs.knob("quality", &Quality::ALL, |p, q| p.passes.fxaa.quality = q))
    }
}
