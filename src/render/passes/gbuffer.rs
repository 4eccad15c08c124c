//! gbuffer: rasterises every material into the G-buffer.
//! Reads: scene geometry, material textures. Writes: gbuffer.albedo, gbuffer.normal,
//! gbuffer.material, gbuffer.emissive, gbuffer.depth.
//! Taps: gbuffer.albedo, gbuffer.normal, gbuffer.roughness, gbuffer.metalness, gbuffer.ao,
//! gbuffer.emissive, gbuffer.depth.
//! Shader: shaders/passes/gbuffer.wgsl

use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind, RenderState};
use crate::render::scene_gpu::GpuScene;
use crate::render::targets::{Targets, ALBEDO_FORMAT, DEPTH_FORMAT, EMISSIVE_FORMAT, MATERIAL_FORMAT, NORMAL_FORMAT};
use crate::settings;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

settings! {
    /// Tunables under `passes.gbuffer`: switches that isolate what the material maps contribute.
    pub struct GBufferParams {
        /// Apply normal maps (default true). Off shows the geometric normals.
        normal_maps: bool = true,
        /// Multiply roughness and metalness by their maps (default true). Off leaves the glTF factors only.
        roughness_maps: bool = true,
        /// Apply the materials' occlusion maps (default true).
        occlusion_maps: bool = true,
    }
}

const VF: wgpu::ShaderStages = wgpu::ShaderStages::VERTEX_FRAGMENT;
const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "gbuffer::main",
    shader: "passes/gbuffer.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[
            BindingDecl::new(0, BindingKind::Uniform, VF),
            BindingDecl::new(1, BindingKind::Storage { read_only: true }, VF),
            BindingDecl::new(2, BindingKind::Uniform, VF),
        ],
        &[
            BindingDecl::new(0, BindingKind::Uniform, F),
            BindingDecl::new(1, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(2, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(3, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(4, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(5, BindingKind::Sampler, F),
        ],
    ],
};

pub struct GBufferPass {
    pub pipeline: PipelineId,
    options: wgpu::Buffer,
}

impl GBufferPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        let target = |format| Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL });
        let pipeline = cache.register(
            &PIPELINE,
            PipelineKind::Render(RenderState {
                scene_vertices: true,
                position_only: false,
                targets: vec![target(ALBEDO_FORMAT), target(NORMAL_FORMAT), target(MATERIAL_FORMAT), target(EMISSIVE_FORMAT)],
                depth: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Greater),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                cull: None,
            }),
        );
        let options = super::params_uniform(device, "gbuffer::options");
        GBufferPass { pipeline, options }
    }

    pub fn record(
        &self,
        f: &mut Frame,
        scene: &GpuScene,
        targets: &Targets,
        p: &GBufferParams,
    ) -> bool {
        let flag = |b: bool| if b { 1.0f32 } else { 0.0 };
        let flags = [flag(p.normal_maps), flag(p.roughness_maps), flag(p.occlusion_maps), 0.0];
        f.queue.write_buffer(&self.options, 0, bytemuck::cast_slice(&flags));
        let resources = [f.view.as_entire_binding(), scene.objects.as_entire_binding(), self.options.as_entire_binding()];
        let bind = super::bind_group(f.device, "gbuffer::frame", f.cache.layout(self.pipeline, 0), &resources);
        let clear = |view| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT), store: wgpu::StoreOp::Store },
            })
        };
        let mut pass = f.enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("gbuffer"),
            color_attachments: &[clear(&targets.albedo.view), clear(&targets.normal.view), clear(&targets.material.view), clear(&targets.emissive.view)],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth.view,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(crate::render::DEPTH_CLEAR), store: wgpu::StoreOp::Store }),
                stencil_ops: None,
            }),
            timestamp_writes: f.timer.render_pass("gbuffer"),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let Some(pipeline) = f.cache.get_render(self.pipeline) else { return false };
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bind, &[]);
        scene.draw(&mut pass, false, Some(1));
        true
    }
}
