//! The passes, in frame order. Each pass is one module here, one shader under
//! `shaders/passes/`, one preset key `passes.<name>`, one timer label and the prefix of its taps.

pub mod gbuffer;
pub mod lighting;
pub mod shadows;
pub mod sky;
pub mod tonemap;

pub use gbuffer::GBufferParams;
pub use lighting::LightingParams;
pub use shadows::ShadowParams;
pub use sky::SkyParams;
pub use tonemap::{TonemapParams, ToneMapper};

use wgpu::util::DeviceExt;

use crate::render::pipelines::{PipelineKind, RenderState};
use crate::shader::PipelineDecl;

/// A pass as the UI and reports list it.
#[derive(Clone, Copy, Debug)]
pub struct PassInfo {
    pub name: &'static str,
    pub doc: &'static str,
    pub taps: &'static [&'static str],
}

/// Every pass in frame order.
pub const PASSES: &[PassInfo] = &[
    PassInfo { name: "shadows", doc: "cascaded sun shadow maps", taps: &["shadows.cascade0", "shadows.cascade1", "shadows.cascade2", "shadows.cascade3"] },
    PassInfo {
        name: "gbuffer",
        doc: "materials into the G-buffer",
        taps: &["gbuffer.albedo", "gbuffer.normal", "gbuffer.roughness", "gbuffer.metalness", "gbuffer.ao", "gbuffer.emissive", "gbuffer.depth"],
    },
    PassInfo { name: "lighting", doc: "sun (PBR, shadowed) and sky ambient light", taps: &["lighting.hdr"] },
    PassInfo { name: "sky", doc: "sky gradient and sun disc behind the scene", taps: &[] },
    PassInfo { name: "tonemap", doc: "HDR to display sRGB", taps: &["tonemap.ldr"] },
];

/// Every pipeline the renderer creates, for `pavilion check`.
pub const PIPELINES: &[&PipelineDecl] = &[
    &shadows::PIPELINE,
    &gbuffer::PIPELINE,
    &lighting::PIPELINE,
    &sky::PIPELINE,
    &tonemap::PIPELINE,
    &crate::render::taps::COLOR_PIPELINE,
    &crate::render::taps::DEPTH_PIPELINE,
    &crate::render::brdf::PROBE_PIPELINE,
];

/// A render pass that draws one full-screen triangle into `target`.
pub fn fullscreen_pass<'e>(
    enc: &'e mut wgpu::CommandEncoder,
    label: &'static str,
    target: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> wgpu::RenderPass<'e> {
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations { load, store: wgpu::StoreOp::Store },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: timestamps,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// Pipeline state of a full-screen pass that writes one colour target.
pub fn fullscreen(format: wgpu::TextureFormat) -> PipelineKind {
    PipelineKind::Render(RenderState {
        scene_vertices: false,
        position_only: false,
        targets: vec![Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL })],
        depth: None,
        cull: None,
    })
}

/// A one-`vec4` uniform buffer for a pass's parameters.
pub fn params_uniform(device: &wgpu::Device, label: &'static str) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: &[0u8; 16],
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    })
}

/// A bind group with `resources` at bindings 0, 1, 2, ... in order.
pub fn bind_group(device: &wgpu::Device, label: &'static str, layout: &wgpu::BindGroupLayout, resources: &[wgpu::BindingResource]) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> =
        resources.iter().enumerate().map(|(i, r)| wgpu::BindGroupEntry { binding: i as u32, resource: r.clone() }).collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(label), layout, entries: &entries })
}
