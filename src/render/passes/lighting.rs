//! lighting: deferred shading — the sun through the cascaded shadow map with the Cook–Torrance
//! BRDF (GGX, height-correlated Smith, Schlick), plus ambient light from the sky.
//! Reads: gbuffer.*, shadows.map. Writes: lighting.hdr (pre-exposed radiance). Taps: lighting.hdr.
//! Shader: shaders/passes/lighting.wgsl (BRDF: shaders/lib/brdf.wgsl)

use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId};
use crate::render::targets::{Targets, HDR_FORMAT};
use crate::settings;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

settings! {
    /// Tunables under `passes.lighting`.
    pub struct LightingParams {
        /// Multiplier on the sky's diffuse ambient light (default 1, range 0-4).
        ambient_intensity: f32 = 1.0 => 0.0..=4.0,
        /// Multiplier on the sky seen in reflections (default 1, range 0-4).
        specular_ambient_intensity: f32 = 1.0 => 0.0..=4.0,
    }
}

const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "lighting::main",
    shader: "passes/lighting.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[
            BindingDecl::new(0, BindingKind::Uniform, F),
            BindingDecl::new(1, BindingKind::Uniform, F),
            BindingDecl::new(2, BindingKind::Uniform, F),
        ],
        &[
            BindingDecl::new(0, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(1, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F),
            BindingDecl::new(2, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(3, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F),
            BindingDecl::new(4, BindingKind::DepthTexture { dim: TexDim::D2 }, F),
            BindingDecl::new(5, BindingKind::DepthTexture { dim: TexDim::D2Array }, F),
            BindingDecl::new(6, BindingKind::ComparisonSampler, F),
        ],
    ],
};

pub struct LightingPass {
    pipeline: PipelineId,
    uniform: wgpu::Buffer,
}

impl LightingPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        let pipeline = cache.register(
            &PIPELINE,
            super::fullscreen(HDR_FORMAT),
        );
        let uniform = super::params_uniform(device, "lighting::params");
        LightingPass { pipeline, uniform }
    }

    pub fn record(
        &self,
        f: &mut Frame,
        shadows: &super::shadows::ShadowsPass,
        shadows_on: bool,
        targets: &Targets,
        p: &LightingParams,
    ) -> bool {
        let params = [p.ambient_intensity, p.specular_ambient_intensity, if shadows_on { 1.0 } else { 0.0 }, 0.0];
        f.queue.write_buffer(&self.uniform, 0, bytemuck::cast_slice(&params));
        let frame = [f.view.as_entire_binding(), shadows.uniform.as_entire_binding(), self.uniform.as_entire_binding()];
        let g0 = super::bind_group(f.device, "lighting::frame", f.cache.layout(self.pipeline, 0), &frame);
        let tex = wgpu::BindingResource::TextureView;
        let inputs = [
            tex(&targets.albedo.view),
            tex(&targets.normal.view),
            tex(&targets.material.view),
            tex(&targets.emissive.view),
            tex(&targets.depth.view),
            tex(shadows.map_view()),
            wgpu::BindingResource::Sampler(&shadows.sampler),
        ];
        let g1 = super::bind_group(f.device, "lighting::gbuffer", f.cache.layout(self.pipeline, 1), &inputs);
        let Some(pipeline) = f.cache.get_render(self.pipeline) else { return false };
        let clear = wgpu::LoadOp::Clear(wgpu::Color::BLACK);
        let mut pass = f.fullscreen_pass("lighting", &targets.hdr.view, clear);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &g0, &[]);
        pass.set_bind_group(1, &g1, &[]);
        pass.draw(0..3, 0..1);
        true
    }
}
