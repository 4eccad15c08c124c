//! transparent: the glTF files' blended surfaces (alphaMode BLEND), drawn forward after the
//! opaque scene is lit and the water, the sky and the clouds drawn (they fill wherever no
//! geometry wrote depth, so they must come first), farthest first (by the centre of each draw's
//! bounds), depth-tested against the G-buffer's depth without writing it. Each is lit like the
//! G-buffer (sun through the cascades, image-based light, emission) and by the lanterns' and the
//! files' point and spot lights, and blended by its alpha as coverage. A scene without blended
//! surfaces records nothing.
//! Reads: scene geometry, materials, gbuffer.depth, shadows.map, lanterns.shadow,
//! environment.*, lighting.brdf_lut. Writes: lighting.hdr (blended over).
//! Shader: shaders/passes/transparent.wgsl (materials: shaders/lib/material.wgsl)

use super::environment::Environment;
use super::lanterns::LanternLights;
use super::lighting::Lit;
use super::shadows::ShadowMaps;
use super::{ran, Outcome, Pass, PassInit, Skip};
use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind, RenderState};
use crate::render::scene_gpu::GpuScene;
use crate::render::targets::{Targets, HDR_FORMAT};
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::transparent::*;

const VF: wgpu::ShaderStages = wgpu::ShaderStages::VERTEX_FRAGMENT;
const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;

/// The forward pipelines' bindings (shaders/lib/forward.wgsl and the material group).
pub const FORWARD_GROUPS: &[&[BindingDecl]] = PIPELINE.groups;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "transparent::main",
    shader: "passes/transparent.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[
            BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, VF),
            BindingDecl::uniform(1, &crate::render::passes::gbuffer::GBufferOptionsGpu::LAYOUT, F),
            BindingDecl::uniform(2, &crate::render::passes::lighting::LightingGpu::LAYOUT, F),
            BindingDecl::uniform(3, &crate::render::passes::shadows::CascadesGpu::LAYOUT, F),
            BindingDecl::uniform(4, &crate::render::passes::lanterns::LanternsGpu::LAYOUT, F),
        ],
        crate::render::passes::gbuffer::MATERIAL_GROUP,
        &[
            BindingDecl::new(0, BindingKind::DepthTexture { dim: TexDim::D2Array }, F),
            BindingDecl::new(1, BindingKind::ComparisonSampler, F),
            BindingDecl::new(2, BindingKind::TextureUnfilterable { dim: TexDim::D2Array }, F),
            BindingDecl::new(3, BindingKind::DepthTexture { dim: TexDim::D2Array }, F),
            BindingDecl::new(4, BindingKind::Texture { dim: TexDim::Cube }, F),
            BindingDecl::new(5, BindingKind::Texture { dim: TexDim::Cube }, F),
            BindingDecl::new(6, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(7, BindingKind::Sampler, F),
        ],
    ],
};

/// The variance shadow filters' pipeline (`passes.shadows.filter` Vsm or Evsm): the same
/// shader at another entry point, so the PCF pipeline holds none of the moments' code.
pub const VARIANCE_PIPELINE: PipelineDecl = PipelineDecl {
    label: "transparent::variance",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_variance", stage: Stage::Fragment }],
    ..PIPELINE
};

/// What the blended surfaces (and the mirrored scene) are lit by: every light of the frame.
#[derive(Clone, Copy)]
pub struct TransparentInputs<'a> {
    pub lit: &'a Lit,
    pub shadows: &'a ShadowMaps,
    pub lanterns: &'a LanternLights,
    /// The lanterns' cube shadows (a placeholder when there are none).
    pub lantern_map: &'a wgpu::TextureView,
    pub environment: &'a Environment,
    /// The G-buffer pass's material switches.
    pub options: &'a wgpu::Buffer,
}

/// The forward pipelines' frame and light bind groups (groups 0 and 2 of [`PIPELINE`]'s
/// layout, which the reflection's pipeline shares) for the view in `view`.
pub fn forward_groups(f: &Frame, pipeline: PipelineId, view: &wgpu::Buffer, inputs: &TransparentInputs) -> (wgpu::BindGroup, wgpu::BindGroup) {
    let TransparentInputs { lit, shadows, lanterns, lantern_map, environment, options } = *inputs;
    let layout = |g| f.cache.layout(pipeline, g);
    let g0 = super::bind_group(
        f.device,
        "forward::frame",
        layout(0),
        &[
            view.as_entire_binding(),
            options.as_entire_binding(),
            lit.params.as_entire_binding(),
            shadows.uniform.as_entire_binding(),
            lanterns.uniform.as_entire_binding(),
        ],
    );
    let tex = wgpu::BindingResource::TextureView;
    let env = &environment.maps;
    let g2 = super::bind_group(
        f.device,
        "forward::lights",
        layout(2),
        &[
            tex(&shadows.map),
            wgpu::BindingResource::Sampler(&shadows.sampler),
            tex(&shadows.moments),
            tex(lantern_map),
            tex(&env.irradiance.view),
            tex(&env.specular.view),
            tex(&lit.brdf_lut),
            wgpu::BindingResource::Sampler(&environment.sampler),
        ],
    );
    (g0, g2)
}

pub struct TransparentPass {
    /// Double-sided materials, both faces; PCF then variance-filtered shadows.
    both: [PipelineId; 2],
    /// Single-sided materials, back faces culled; PCF then variance-filtered shadows.
    front: [PipelineId; 2],
}

/// Whether the pass has anything to draw: `Ok`, or why not.
pub fn when(p: &TransparentParams, scene: &GpuScene) -> Result<(), Skip> {
    super::enabled(p.enabled, "transparent").and(super::gate(scene.has_blended(), "the scene has no blended (alphaMode BLEND) material"))
}

impl TransparentPass {
    pub fn new(cache: &mut PipelineCache) -> Self {
        let premultiplied_over = wgpu::BlendState {
            color: wgpu::BlendComponent { src_factor: wgpu::BlendFactor::One, dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha, operation: wgpu::BlendOperation::Add },
            alpha: wgpu::BlendComponent::REPLACE,
        };
        let state = |cull| {
            PipelineKind::Render(RenderState {
                scene_vertices: true,
                position_only: false,
                targets: vec![Some(wgpu::ColorTargetState { format: HDR_FORMAT, blend: Some(premultiplied_over), write_mask: wgpu::ColorWrites::COLOR })],
                // Hidden behind opaque geometry; blended surfaces do not hide one another.
                depth: Some(super::scene_depth_test(false)),
                cull,
            })
        };
        let mut pair = |cull| [&PIPELINE, &VARIANCE_PIPELINE].map(|decl| cache.register(decl, state(cull)));
        TransparentPass { both: pair(None), front: pair(Some(wgpu::Face::Back)) }
    }

    /// Draws the blended surfaces over the HDR target, farthest first.
    pub fn record(&mut self, f: &mut Frame, scene: &GpuScene, targets: &Targets, eye: glam::Vec3, inputs: TransparentInputs) -> Outcome<()> {
        let filter = inputs.shadows.variance as usize;
        let (Some(both), Some(front)) = (f.cache.get_render(self.both[filter]), f.cache.get_render(self.front[filter])) else { return Err(Skip::NOT_COMPILED) };
        let (g0, g2) = forward_groups(f, self.both[filter], f.view, &inputs);
        let mut pass = f.enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("transparent"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &targets.hdr.view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth.view,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store }),
                stencil_ops: None,
            }),
            timestamp_writes: f.timer.render_pass("transparent"),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &g0, &[]);
        pass.set_bind_group(2, &g2, &[]);
        pass.set_vertex_buffer(0, scene.vertices.slice(..));
        pass.set_index_buffer(scene.indices.slice(..), wgpu::IndexFormat::Uint32);
        // One draw at a time in order, switching culling as each material asks.
        for d in scene.blended_back_to_front(eye) {
            pass.set_pipeline(if d.double_sided { both } else { front });
            scene.draw_list(&mut pass, Some(1), std::iter::once(d));
        }
        ran((), "the scene has blended surfaces")
    }
}

impl Pass for TransparentPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&PIPELINE, &VARIANCE_PIPELINE];

    fn new(init: &mut PassInit) -> Self {
        TransparentPass::new(init.cache)
    }
}
