//! tonemap: pre-exposed HDR (with the bloom blended in) to display sRGB, dithered.
//! Reads: lighting.hdr, bloom.mip0. Writes: tonemap.ldr (Rgba8UnormSrgb). Taps: tonemap.ldr.
//! Shader: shaders/passes/tonemap.wgsl


use super::bloom::Bloom;
use super::{ran, LastFrame, Outcome, Pass, PassInit, Skip, TapSpec};
use crate::render::taps::{TapKind};
use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId};
use crate::render::targets::{Targets, LDR_FORMAT};
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::tonemap::*;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "tonemap::main",
    shader: "passes/tonemap.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[&[
        BindingDecl::uniform(0, &crate::render::passes::tonemap::TonemapGpu::LAYOUT, wgpu::ShaderStages::FRAGMENT),
        BindingDecl::new(1, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, wgpu::ShaderStages::FRAGMENT),
        BindingDecl::new(2, BindingKind::Texture { dim: TexDim::D2 }, wgpu::ShaderStages::FRAGMENT),
        BindingDecl::new(3, BindingKind::Sampler, wgpu::ShaderStages::FRAGMENT),
    ]],
};

crate::uniform! {
    /// Mirrors `TonemapParams` in shaders/passes/tonemap.wgsl.
    pub struct TonemapGpu {
        /// Operator index, gain, dither (1/0), unused.
        pub params: [f32; 4],
        /// Bloom intensity (0 off), 1 / levels, additive (1/0), unused.
        pub bloom: [f32; 4],
    }
}

pub struct TonemapPass {
    pipeline: PipelineId,
    uniform: wgpu::Buffer,
    sampler: wgpu::Sampler,
}

impl TonemapPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        let pipeline = cache.register(
            &PIPELINE,
            super::fullscreen(LDR_FORMAT),
        );
        let uniform = super::uniform_buffer::<TonemapGpu>(device, "tonemap::params");
        let sampler = super::linear_sampler(device, "tonemap::bloom", wgpu::AddressMode::ClampToEdge);
        TonemapPass { pipeline, uniform, sampler }
    }

    pub fn record(&self, f: &mut Frame, targets: &Targets, p: &TonemapParams, bloom: &Bloom) -> Outcome<()> {
        let (b_int, b_norm, b_add) = bloom.mix.unwrap_or((0.0, 0.0, false));
        let params = TonemapGpu {
            params: [p.operator.index() as f32, p.gain, if p.dither { 1.0 } else { 0.0 }, 0.0],
            bloom: [b_int, b_norm, if b_add { 1.0 } else { 0.0 }, 0.0],
        };
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&params));
        let resources = [
            self.uniform.as_entire_binding(),
            wgpu::BindingResource::TextureView(&targets.hdr.view),
            wgpu::BindingResource::TextureView(&bloom.view),
            wgpu::BindingResource::Sampler(&self.sampler),
        ];
        let g0 = super::bind_group(f.device, "tonemap::frame", f.cache.layout(self.pipeline, 0), &resources);
        let Some(pipeline) = f.cache.get_render(self.pipeline) else { return Err(Skip::NOT_COMPILED) };
        let clear = wgpu::LoadOp::Clear(wgpu::Color::BLACK);
        let mut pass = f.fullscreen_pass("tonemap", &targets.ldr.view, clear);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &g0, &[]);
        pass.draw(0..3, 0..1);
        ran((), "always")
    }
}

impl Pass for TonemapPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&PIPELINE];
    const TAPS: &'static [&'static str] = &["tonemap.ldr"];

    fn new(init: &mut PassInit) -> Self {
        TonemapPass::new(init.device, init.cache)
    }

    fn tap(&self, _name: &str, last: &LastFrame) -> Result<TapSpec, String> {
        Ok(last.full(&last.targets.ldr.view, 0, TapKind::Color))
    }
}
