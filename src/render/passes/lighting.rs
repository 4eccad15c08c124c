//! lighting: deferred shading — the sun through the cascaded shadow map with the Cook–Torrance
//! BRDF (GGX, height-correlated Smith, Schlick), plus ambient light from the sky.
//! Reads: gbuffer.*, shadows.map. Writes: lighting.hdr (pre-exposed radiance). Taps: lighting.hdr.
//! Shader: shaders/passes/lighting.wgsl (BRDF: shaders/lib/brdf.wgsl)

use wgpu::util::DeviceExt;

use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind, RenderState};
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
            PipelineKind::Render(RenderState {
                scene_vertices: false,
                position_only: false,
                targets: vec![Some(wgpu::ColorTargetState { format: HDR_FORMAT, blend: None, write_mask: wgpu::ColorWrites::ALL })],
                depth: None,
                cull: None,
            }),
        );
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("lighting::params"),
            contents: &[0u8; 16],
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        LightingPass { pipeline, uniform }
    }

    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        enc: &mut wgpu::CommandEncoder,
        timer: &mut crate::gpu::GpuTimer,
        cache: &PipelineCache,
        view: &wgpu::Buffer,
        shadows: &super::shadows::ShadowsPass,
        shadows_on: bool,
        targets: &Targets,
        p: &LightingParams,
    ) -> bool {
        let params = [p.ambient_intensity, p.specular_ambient_intensity, if shadows_on { 1.0 } else { 0.0 }, 0.0];
        queue.write_buffer(&self.uniform, 0, bytemuck::cast_slice(&params));
        let g0 = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lighting::frame"),
            layout: cache.layout(self.pipeline, 0),
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: view.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: shadows.uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: self.uniform.as_entire_binding() },
            ],
        });
        fn tex(b: u32, v: &wgpu::TextureView) -> wgpu::BindGroupEntry<'_> {
            wgpu::BindGroupEntry { binding: b, resource: wgpu::BindingResource::TextureView(v) }
        }
        let g1 = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lighting::gbuffer"),
            layout: cache.layout(self.pipeline, 1),
            entries: &[
                tex(0, &targets.albedo.view),
                tex(1, &targets.normal.view),
                tex(2, &targets.material.view),
                tex(3, &targets.emissive.view),
                tex(4, &targets.depth.view),
                tex(5, shadows.map_view()),
                wgpu::BindGroupEntry { binding: 6, resource: wgpu::BindingResource::Sampler(&shadows.sampler) },
            ],
        });
        let Some(pipeline) = cache.get_render(self.pipeline) else { return false };
        let clear = wgpu::LoadOp::Clear(wgpu::Color::BLACK);
        let mut pass = super::fullscreen_pass(enc, "lighting", &targets.hdr.view, clear, timer.render_pass("lighting"));
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &g0, &[]);
        pass.set_bind_group(1, &g1, &[]);
        pass.draw(0..3, 0..1);
        true
    }
}
