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
pub fn fullscreen_pass<'a>(
    enc: &'a mut wgpu::CommandEncoder,
    label: &'static str,
    target: &'a wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
    timestamps: Option<wgpu::RenderPassTimestampWrites<'a>>,
) -> wgpu::RenderPass<'a> {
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
