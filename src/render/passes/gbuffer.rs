//! gbuffer: rasterises every material into the G-buffer.
//! Reads: scene geometry, material textures. Writes: gbuffer.albedo, gbuffer.normal,
//! gbuffer.material, gbuffer.emissive, gbuffer.depth.
//! Taps: gbuffer.albedo, gbuffer.normal, gbuffer.roughness, gbuffer.metalness, gbuffer.ao,
//! gbuffer.emissive, gbuffer.depth.
//! Shader: shaders/passes/gbuffer.wgsl

use super::{ran, LastFrame, Outcome, Pass, PassInit, PassKnobs, Skip, TapSpec};
use crate::settings::preset::Preset;
use crate::render::taps::{TapKind, TapSource};
use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind, RenderState};
use crate::render::scene_gpu::GpuScene;
use crate::render::targets::{Targets, ALBEDO_FORMAT, EMISSIVE_FORMAT, MATERIAL_FORMAT, NORMAL_FORMAT};
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::gbuffer::*;

const VF: wgpu::ShaderStages = wgpu::ShaderStages::VERTEX_FRAGMENT;
const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "gbuffer::main",
    shader: "passes/gbuffer.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[
            BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, VF),
            BindingDecl::uniform(1, &crate::render::passes::gbuffer::GBufferOptionsGpu::LAYOUT, VF),
        ],
        MATERIAL_GROUP,
    ],
};

/// A material's bind group (shaders/lib/material.wgsl): its factors, its five textures and a
/// sampler for each. The shadow maps' masked casters and the transparent pass bind the same.
pub const MATERIAL_GROUP: &[BindingDecl] = &[
    BindingDecl::uniform(0, &crate::render::scene_gpu::MaterialGpu::LAYOUT, F),
    BindingDecl::new(1, BindingKind::Texture { dim: TexDim::D2 }, F),
    BindingDecl::new(2, BindingKind::Texture { dim: TexDim::D2 }, F),
    BindingDecl::new(3, BindingKind::Texture { dim: TexDim::D2 }, F),
    BindingDecl::new(4, BindingKind::Texture { dim: TexDim::D2 }, F),
    BindingDecl::new(5, BindingKind::Texture { dim: TexDim::D2 }, F),
    BindingDecl::new(6, BindingKind::Sampler, F),
    BindingDecl::new(7, BindingKind::Sampler, F),
    BindingDecl::new(8, BindingKind::Sampler, F),
    BindingDecl::new(9, BindingKind::Sampler, F),
    BindingDecl::new(10, BindingKind::Sampler, F),
];

crate::uniform! {
    /// Mirrors `GBufferOptions` in shaders/passes/gbuffer.wgsl.
    pub struct GBufferOptionsGpu {
        /// Normal maps, roughness maps, occlusion maps (1/0 each), unused.
        pub flags: [f32; 4],
    }
}

/// The G-buffer as the passes that read materials see it (the textures are the frame's
/// targets: see `render/targets.rs`).
#[derive(Clone)]
pub struct GBuffer {
    /// rgb albedo, a ambient occlusion.
    pub albedo: wgpu::TextureView,
    pub normal: wgpu::TextureView,
    /// g roughness, b metalness.
    pub material: wgpu::TextureView,
    pub emissive: wgpu::TextureView,
    /// Reverse-Z depth.
    pub depth: wgpu::TextureView,
    pub width: u32,
    pub height: u32,
}

/// The materials with a packed occlusion-roughness-metalness texture and no emissive texture
/// (`GpuMaterial::packed`): the same pass at another entry point, sampling three textures.
pub const PACKED_PIPELINE: PipelineDecl = PipelineDecl {
    label: "gbuffer::packed",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_packed", stage: Stage::Fragment }],
    ..PIPELINE
};

/// The meshes with vertex colours: the same pass with the colour interpolated. The others'
/// pipelines leave it out, since each attribute interpolated costs every triangle and pixel.
pub const COLORED_PIPELINE: PipelineDecl = PipelineDecl {
    label: "gbuffer::colored",
    entries: &[EntryDecl { name: "vs_colored", stage: Stage::Vertex }, EntryDecl { name: "fs_colored", stage: Stage::Fragment }],
    ..PIPELINE
};

pub const PACKED_COLORED_PIPELINE: PipelineDecl = PipelineDecl {
    label: "gbuffer::packed_colored",
    entries: &[EntryDecl { name: "vs_colored", stage: Stage::Vertex }, EntryDecl { name: "fs_packed_colored", stage: Stage::Fragment }],
    ..PIPELINE
};

/// Which of the pass's pipelines draws a mesh.
#[derive(Clone, Copy, PartialEq)]
struct Variant {
    /// Back faces culled (else both faces drawn, the back with its normal flipped).
    single_sided: bool,
    /// The material's occlusion in its metallic-roughness texture and no emissive texture.
    packed: bool,
    /// The mesh has vertex colours.
    colored: bool,
}

pub struct GBufferPass {
    /// The double-sided, unpacked, uncoloured pipeline: its layout is the material group's.
    pub pipeline: PipelineId,
    /// Every pipeline with what it draws.
    variants: Vec<(Variant, PipelineId)>,
    /// The material switches (normal, roughness and occlusion maps), read by the transparent pass too.
    pub options: wgpu::Buffer,
    /// Leave out what the camera cannot see (default true; off draws every mesh whole at
    /// `lod_error_px` 0, which gives the same image).
    pub cull: bool,
}

impl GBufferPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        let target = |format| Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL });
        let state = |cull| {
            PipelineKind::Render(RenderState {
                scene_vertices: true,
                position_only: false,
                targets: vec![target(ALBEDO_FORMAT), target(NORMAL_FORMAT), target(MATERIAL_FORMAT), target(EMISSIVE_FORMAT)],
                depth: Some(super::scene_depth_test(true)),
                cull,
            })
        };
        // In the order the groups are drawn: a surface that ties in depth with another keeps
        // the group order it always had.
        let mut variants = Vec::new();
        for colored in [false, true] {
            for single_sided in [false, true] {
                for packed in [false, true] {
                    let decl = match (packed, colored) {
                        (false, false) => &PIPELINE,
                        (true, false) => &PACKED_PIPELINE,
                        (false, true) => &COLORED_PIPELINE,
                        (true, true) => &PACKED_COLORED_PIPELINE,
                    };
                    let id = cache.register(decl, state(single_sided.then_some(wgpu::Face::Back)));
                    variants.push((Variant { single_sided, packed, colored }, id));
                }
            }
        }
        let pipeline = variants[0].1;
        let options = super::uniform_buffer::<GBufferOptionsGpu>(device, "gbuffer::options");
        GBufferPass { pipeline, variants, options, cull: true }
    }

    pub fn record(&self, f: &mut Frame, scene: &GpuScene, targets: &Targets, camera: &crate::scene::camera::Camera, p: &GBufferParams) -> Outcome<GBuffer> {
        let flag = |b: bool| if b { 1.0f32 } else { 0.0 };
        let options = GBufferOptionsGpu { flags: [flag(p.normal_maps), flag(p.roughness_maps), flag(p.occlusion_maps), 0.0] };
        f.queue.write_buffer(&self.options, 0, bytemuck::bytes_of(&options));
        let resources = [f.view.as_entire_binding(), self.options.as_entire_binding()];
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
        pass.set_bind_group(0, &bind, &[]);
        let pick = (self.cull || p.lod_error_px > 0.0).then(|| lod_pick(camera, targets.height, p.lod_error_px)).flatten();
        let pick = pick.as_ref().map(|p| p as crate::render::scene_gpu::Pick);
        // Blended materials are drawn forward by the transparent pass, not here; the others by
        // the pipeline of their faces, their textures and their vertices.
        let variant_of = |d: &crate::render::scene_gpu::Draw| Variant { single_sided: !d.double_sided, packed: scene.materials[d.material].packed, colored: d.colored };
        for &(variant, id) in &self.variants {
            let group = |d: &crate::render::scene_gpu::Draw| d.alpha != crate::scene::mesh::AlphaMode::Blend && variant_of(d) == variant;
            if !scene.draws.iter().any(group) {
                continue;
            }
            let Some(pipeline) = f.cache.get_render(id) else { return Err(Skip::NOT_COMPILED) };
            pass.set_pipeline(pipeline);
            match pick {
                Some(pick) => scene.draw_picked(&mut pass, Some(1), group, pick),
                None => scene.draw(&mut pass, Some(1), group),
            }
        }
        let t = targets;
        let out = GBuffer { albedo: t.albedo.view.clone(), normal: t.normal.view.clone(), material: t.material.view.clone(), emissive: t.emissive.view.clone(), depth: t.depth.view.clone(), width: t.width, height: t.height };
        ran(out, "always")
    }
}

/// How the camera picks the meshes' levels: the coarsest whose error, at the nearest point
/// of a cluster's bounds, is at most `error_px` pixels of a frame `height` pixels high; what
/// is outside the frustum is not drawn. At 0 every cluster in view is drawn at full detail
/// (culling alone changes no pixel); `None` (every mesh whole) only for a bound below 0.
pub fn lod_pick(camera: &crate::scene::camera::Camera, height: u32, error_px: f32) -> Option<impl Fn(glam::Vec3, f32, &[f32]) -> Option<usize> + use<>> {
    // Not `error_px < 0.0`: a NaN bound keeps every mesh whole too.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    let whole = !(error_px >= 0.0);
    if whole {
        return None;
    }
    let frustum = crate::render::scene_gpu::Frustum::new(camera.clip_from_world(), false);
    let pixels_per_radian = height.max(1) as f32 / (2.0 * (camera.fov_y_rad * 0.5).tan());
    let (eye, near) = (camera.position, camera.near_m);
    Some(move |center: glam::Vec3, radius: f32, errors: &[f32]| {
        if !frustum.sees_jittered(center, radius) {
            return None;
        }
        let distance = (center.distance(eye) - radius).max(near);
        Some(crate::scene::lod::pick(errors.iter().copied(), error_px * distance / pixels_per_radian))
    })
}

impl Pass for GBufferPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&PIPELINE, &PACKED_PIPELINE, &COLORED_PIPELINE, &PACKED_COLORED_PIPELINE];
    const TAPS: &'static [&'static str] =
        &["gbuffer.albedo", "gbuffer.normal", "gbuffer.roughness", "gbuffer.metalness", "gbuffer.ao", "gbuffer.emissive", "gbuffer.depth"];

    fn new(init: &mut PassInit) -> Self {
        GBufferPass::new(init.device, init.cache)
    }

    /// The meshes' level of detail: what the interactive budget may coarsen.
    fn knobs(base: &Preset) -> Option<PassKnobs> {
        let knobs = PassKnobs::new("gbuffer", &["gbuffer"], base, |_| {}, |p| p.passes.gbuffer.lod_error_px = 0.0);
        Some(knobs.knob("lod_error_px", &[0.0f32, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0], |p, e| p.passes.gbuffer.lod_error_px = e))
    }

    fn tap(&self, name: &str, last: &LastFrame) -> Result<TapSpec, String> {
        let t = last.targets;
        Ok(match name {
            "gbuffer.albedo" => last.full(&t.albedo.view, 0, TapKind::Color),
            "gbuffer.normal" => last.full(&t.normal.view, 0, TapKind::Normal),
            "gbuffer.roughness" => last.full(&t.material.view, 1, TapKind::Data),
            "gbuffer.metalness" => last.full(&t.material.view, 2, TapKind::Data),
            "gbuffer.ao" => last.full(&t.albedo.view, 4, TapKind::Data),
            "gbuffer.emissive" => last.full(&t.emissive.view, 0, TapKind::Hdr),
            _ => {
                let kind = TapKind::Depth { near: last.frame.camera.near_m, far: last.frame.camera.far_m };
                TapSpec { source: TapSource::Depth(t.depth.array_view(), 0), kind, size: (t.width, t.height) }
            }
        })
    }
}
