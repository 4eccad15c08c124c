//! fxaa: FXAA 3.11 (Lottes 2011), PC quality path, on the tone-mapped image, with the
//! documented knobs (subpix, edge threshold, edge threshold min) and quality presets
//! 10 / 12 / 29 / 39 as Low / Medium / High / Reference.
//! Reads: tonemap.ldr. Writes: fxaa.ldr (the final image when enabled). Taps: fxaa.ldr.
//! Shader: shaders/passes/fxaa.wgsl

use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId};
use crate::render::targets::{Target, Targets, LDR_FORMAT};
use crate::scene::Quality;
use crate::settings;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

settings! {
    /// Tunables under `passes.fxaa` (defaults are FXAA 3.11's).
    pub struct FxaaParams {
        /// Anti-alias the final image (default false). Off: the pass records nothing.
        enabled: bool = false,
        /// Quality preset: Low 10, Medium 12 (FXAA's default), High 29, Reference 39 — more and finer edge-search steps.
        quality: Quality = Quality::Medium,
        /// Amount of sub-pixel aliasing removal (default 0.75, range 0-1).
        subpix: f32 = 0.75 => 0.0..=1.0,
        /// Minimum local contrast, relative to the local maximum, to process (default 0.166, range 0.05-0.35; FXAA suggests 0.063 overkill … 0.333 too little).
        edge_threshold: f32 = 0.166 => 0.05..=0.35,
        /// Darkness below which edges are skipped (default 0.0833, range 0-0.1; FXAA suggests 0.0312 … 0.0833).
        edge_threshold_min: f32 = 0.0833 => 0.0..=0.1,
    }
}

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
        BindingDecl::new(0, BindingKind::Uniform, F),
        BindingDecl::new(1, BindingKind::Texture { dim: TexDim::D2 }, F),
        BindingDecl::new(2, BindingKind::Sampler, F),
    ]],
};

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
            uniform: super::params_uniform_sized(device, "fxaa::params", 64),
            sampler: super::linear_sampler(device, "fxaa::linear", wgpu::AddressMode::ClampToEdge),
            target: None,
        }
    }

    pub fn record(&mut self, f: &mut Frame, targets: &Targets, p: &FxaaParams) -> bool {
        if self.target.as_ref().is_none_or(|t| t.texture.width() != targets.width || t.texture.height() != targets.height) {
            self.target = Some(Target::new(f.device, "fxaa::ldr", targets.width, targets.height, 1, LDR_FORMAT));
        }
        let (Some(pipeline), Some(target)) = (f.cache.get_render(self.pipeline), self.target.as_ref()) else { return false };
        let steps = preset_steps(p.quality);
        let mut data = [0.0f32; 16];
        data[..4].copy_from_slice(&[p.subpix, p.edge_threshold, p.edge_threshold_min, steps.len() as f32]);
        data[4..4 + steps.len()].copy_from_slice(steps);
        f.queue.write_buffer(&self.uniform, 0, bytemuck::cast_slice(&data));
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
        true
    }
}
