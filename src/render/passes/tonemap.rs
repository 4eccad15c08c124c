//! tonemap: pre-exposed HDR (with the bloom blended in) to display sRGB, dithered.
//! Reads: lighting.hdr, bloom.mip0. Writes: tonemap.ldr (Rgba8UnormSrgb). Taps: tonemap.ldr.
//! Shader: shaders/passes/tonemap.wgsl

use serde::{Deserialize, Serialize};

use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId};
use crate::render::targets::{Targets, LDR_FORMAT};
use crate::settings;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

/// Tone-mapping curve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ToneMapper {
    /// x / (1 + x) per channel, as the seed program did: desaturates and dulls highlights.
    Reinhard,
    /// Stephen Hill's fit of the ACES RRT + sRGB ODT: filmic contrast, saturated highlights.
    Aces,
    /// Troy Sobotka's AgX (polynomial fit): highlights desaturate towards white gracefully.
    #[default]
    Agx,
    /// Clamp to [0, 1]: for inspecting exposure, not for looks.
    Clamp,
}

impl ToneMapper {
    pub fn index(self) -> u32 {
        match self {
            ToneMapper::Reinhard => 0,
            ToneMapper::Aces => 1,
            ToneMapper::Agx => 2,
            ToneMapper::Clamp => 3,
        }
    }
}

settings! {
    /// Tunables under `passes.tonemap`.
    pub struct TonemapParams {
        /// The curve (default Agx): Reinhard, Aces, Agx or Clamp.
        operator: ToneMapper = ToneMapper::Agx,
        /// Linear gain before the curve (default 1, range 0-16); exposure proper lives in `exposure`.
        gain: f32 = 1.0 => 0.0..=16.0,
        /// Add triangular noise of one 8-bit step after the curve (default true), so smooth skies do not band.
        dither: bool = true,
    }
}

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "tonemap::main",
    shader: "passes/tonemap.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[&[
        BindingDecl::new(0, BindingKind::Uniform, wgpu::ShaderStages::FRAGMENT),
        BindingDecl::new(1, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, wgpu::ShaderStages::FRAGMENT),
        BindingDecl::new(2, BindingKind::Texture { dim: TexDim::D2 }, wgpu::ShaderStages::FRAGMENT),
        BindingDecl::new(3, BindingKind::Sampler, wgpu::ShaderStages::FRAGMENT),
    ]],
};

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
        let uniform = super::params_uniform_sized(device, "tonemap::params", 32);
        let sampler = super::linear_sampler(device, "tonemap::bloom", wgpu::AddressMode::ClampToEdge);
        TonemapPass { pipeline, uniform, sampler }
    }

    /// `bloom`: the bloom texture, and (intensity, 1 / levels, additive) when bloom ran.
    pub fn record(&self, f: &mut Frame, targets: &Targets, p: &TonemapParams, bloom: (&wgpu::TextureView, Option<(f32, f32, bool)>)) -> bool {
        let (b_int, b_norm, b_add) = bloom.1.unwrap_or((0.0, 0.0, false));
        let params = [p.operator.index() as f32, p.gain, if p.dither { 1.0 } else { 0.0 }, 0.0, b_int, b_norm, if b_add { 1.0 } else { 0.0 }, 0.0];
        f.queue.write_buffer(&self.uniform, 0, bytemuck::cast_slice(&params));
        let resources = [
            self.uniform.as_entire_binding(),
            wgpu::BindingResource::TextureView(&targets.hdr.view),
            wgpu::BindingResource::TextureView(bloom.0),
            wgpu::BindingResource::Sampler(&self.sampler),
        ];
        let g0 = super::bind_group(f.device, "tonemap::frame", f.cache.layout(self.pipeline, 0), &resources);
        let Some(pipeline) = f.cache.get_render(self.pipeline) else { return false };
        let clear = wgpu::LoadOp::Clear(wgpu::Color::BLACK);
        let mut pass = f.fullscreen_pass("tonemap", &targets.ldr.view, clear);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &g0, &[]);
        pass.draw(0..3, 0..1);
        true
    }
}
