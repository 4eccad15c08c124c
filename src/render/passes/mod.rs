//! The passes, in frame order. Each pass is one module here, one shader under
//! `shaders/passes/`, one preset key `passes.<name>`, one timer label and the prefix of its taps.

pub mod bloom;
pub mod clouds;
pub mod dof;
pub mod environment;
pub mod flare;
pub mod fxaa;
pub mod gbuffer;
pub mod lanterns;
pub mod lighting;
pub mod ocean;
pub mod particles;
pub mod shadows;
pub mod sky;
pub mod ssao;
pub mod tonemap;
pub mod volumetrics;
pub mod water;

pub use bloom::BloomParams;
pub use clouds::CloudParams;
pub use dof::DofParams;
pub use environment::EnvironmentParams;
pub use flare::FlareParams;
pub use fxaa::FxaaParams;
pub use gbuffer::GBufferParams;
pub use lanterns::LanternParams;
pub use lighting::LightingParams;
pub use ocean::OceanParams;
pub use particles::ParticleParams;
pub use shadows::{ShadowFilter, ShadowParams};
pub use sky::SkyParams;
pub use ssao::SsaoParams;
pub use volumetrics::VolumetricsParams;
pub use water::WaterParams;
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
    PassInfo {
        name: "sky",
        doc: "atmosphere LUTs (Hillaire 2020); later the sky, sun, moon, stars and aerial perspective",
        taps: &["sky.transmittance", "sky.multiscatter", "sky.view", "sky.aerial"],
    },
    PassInfo { name: "environment", doc: "sky and clouds captured into a cube map, filtered for image-based light", taps: &[] },
    PassInfo {
        name: "ocean",
        doc: "FFT ocean: spectrum evolved and inverse-transformed per cascade on the GPU",
        taps: &[
            "ocean.spectrum",
            "ocean.cascade0.displacement",
            "ocean.cascade0.slope",
            "ocean.cascade0.jacobian",
            "ocean.cascade0.foam",
            "ocean.cascade1.displacement",
            "ocean.cascade1.slope",
            "ocean.cascade1.jacobian",
            "ocean.cascade1.foam",
            "ocean.cascade2.displacement",
            "ocean.cascade2.slope",
            "ocean.cascade2.jacobian",
            "ocean.cascade2.foam",
        ],
    },
    PassInfo {
        name: "shadows",
        doc: "cascaded shadow maps of the sun (or the moon at night)",
        taps: &["shadows.cascade0", "shadows.cascade1", "shadows.cascade2", "shadows.cascade3"],
    },
    PassInfo {
        name: "lanterns",
        doc: "point lights lit at dusk and night, with cube-map shadows (re-rendered only when they change), added after lighting",
        taps: &["lanterns.face0", "lanterns.face1", "lanterns.face2", "lanterns.face3", "lanterns.face4", "lanterns.face5"],
    },
    PassInfo {
        name: "gbuffer",
        doc: "materials into the G-buffer",
        taps: &["gbuffer.albedo", "gbuffer.normal", "gbuffer.roughness", "gbuffer.metalness", "gbuffer.ao", "gbuffer.emissive", "gbuffer.depth"],
    },
    PassInfo { name: "ssao", doc: "ambient occlusion of the sky light: hemisphere kernel (fast) or GTAO", taps: &["ssao.raw", "ssao.blurred"] },
    PassInfo { name: "lighting", doc: "directional light (PBR, shadowed) and image-based sky light", taps: &["lighting.hdr", "lighting.brdf_lut"] },
    PassInfo { name: "water", doc: "the ocean surface: reflection, refraction, glint, foam, subsurface glow", taps: &[] },
    PassInfo { name: "clouds", doc: "ray-marched volumetric clouds and the 2D layer", taps: &["clouds.transmittance", "clouds.density", "clouds.weather"] },
    PassInfo { name: "volumetrics", doc: "light shafts in height fog through the shadow map", taps: &["volumetrics.inscatter", "volumetrics.transmittance"] },
    PassInfo { name: "dof", doc: "depth of field of a thin-lens camera: depth-band box blur or gather bokeh", taps: &["dof.coc"] },
    PassInfo { name: "particles", doc: "GPU-simulated snow and lantern flames, lit, soft, fogged and blurred by the lens", taps: &[] },
    PassInfo { name: "bloom", doc: "light spilling around bright things (mip chain or Gaussian)", taps: &["bloom.mip0", "bloom.mip1", "bloom.mip2", "bloom.mip3"] },
    PassInfo { name: "flare", doc: "lens ghosts and halo from the sun, moon and lanterns, occluded by geometry and clouds", taps: &[] },
    PassInfo { name: "tonemap", doc: "HDR (with bloom) to display sRGB, dithered", taps: &["tonemap.ldr"] },
    PassInfo { name: "fxaa", doc: "FXAA 3.11 on the display image", taps: &["fxaa.ldr"] },
];

/// Every pipeline the renderer creates, for `pavilion check`.
pub const PIPELINES: &[&PipelineDecl] = &[
    &shadows::PIPELINE,
    &shadows::MOMENTS_PIPELINE,
    &shadows::BLUR_PIPELINE,
    &lanterns::LIGHT_PIPELINE,
    &gbuffer::PIPELINE,
    &ssao::PIPELINE,
    &ssao::BLUR_PIPELINE,
    &lighting::PIPELINE,
    &lighting::BRDF_LUT_PIPELINE,
    &sky::TRANSMITTANCE_PIPELINE,
    &sky::MULTISCATTER_PIPELINE,
    &sky::VIEW_PIPELINE,
    &sky::AERIAL_PIPELINE,
    &sky::PIPELINE,
    &environment::CAPTURE_PIPELINE,
    &environment::FILTER_PIPELINE,
    &clouds::NOISE_SHAPE_PIPELINE,
    &clouds::NOISE_DETAIL_PIPELINE,
    &clouds::NOISE_WEATHER_PIPELINE,
    &clouds::PIPELINE,
    &clouds::COMPOSITE_PIPELINE,
    &ocean::EVOLVE_PIPELINE,
    &ocean::FFT_PIPELINE,
    &ocean::RESOLVE_PIPELINE,
    &water::PIPELINE,
    &volumetrics::PIPELINE,
    &volumetrics::COMPOSITE_PIPELINE,
    &particles::SIM_PIPELINE,
    &particles::PIPELINE,
    &dof::COC_PIPELINE,
    &dof::TILES_PIPELINE,
    &dof::PIPELINE,
    &bloom::PIPELINE,
    &flare::PIPELINE,
    &tonemap::PIPELINE,
    &fxaa::PIPELINE,
    &crate::render::taps::COLOR_PIPELINE,
    &crate::render::taps::DEPTH_PIPELINE,
    &crate::render::brdf::PROBE_PIPELINE,
    &crate::render::brdf::PHASE_PROBE_PIPELINE,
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

/// Blending a pass's (luminance, transmittance) over what the target has:
/// dst = src.rgb + dst.rgb * src.a — how the sky, clouds and fog composite.
pub fn over_blend() -> wgpu::BlendState {
    wgpu::BlendState {
        color: wgpu::BlendComponent { src_factor: wgpu::BlendFactor::One, dst_factor: wgpu::BlendFactor::SrcAlpha, operation: wgpu::BlendOperation::Add },
        alpha: wgpu::BlendComponent::REPLACE,
    }
}

/// Adding a pass's light to what the target has: dst = src.rgb + dst.rgb (flare, lanterns).
pub fn add_blend() -> wgpu::BlendState {
    wgpu::BlendState {
        color: wgpu::BlendComponent { src_factor: wgpu::BlendFactor::One, dst_factor: wgpu::BlendFactor::One, operation: wgpu::BlendOperation::Add },
        alpha: wgpu::BlendComponent::REPLACE,
    }
}

/// A pass without scene vertices (full-screen, or pulling its own) that blends its colour into
/// one target with `blend`, leaving the target's alpha as it was.
pub fn blended(format: wgpu::TextureFormat, blend: wgpu::BlendState) -> PipelineKind {
    PipelineKind::Render(RenderState {
        scene_vertices: false,
        position_only: false,
        targets: vec![Some(wgpu::ColorTargetState { format, blend: Some(blend), write_mask: wgpu::ColorWrites::COLOR })],
        depth: None,
        cull: None,
    })
}

/// A full-screen pass that composites over an HDR target with [`over_blend`].
pub fn fullscreen_over(format: wgpu::TextureFormat) -> PipelineKind {
    blended(format, over_blend())
}

/// A bilinear sampler with `address` on every axis.
pub fn linear_sampler(device: &wgpu::Device, label: &'static str, address: wgpu::AddressMode) -> wgpu::Sampler {
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some(label),
        address_mode_u: address,
        address_mode_v: address,
        address_mode_w: address,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    })
}

/// A uniform buffer of `size` bytes for a pass's parameters.
pub fn params_uniform_sized(device: &wgpu::Device, label: &'static str, size: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false })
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
