//! Debug taps: any intermediate image of the frame by name (`gbuffer.normal`,
//! `shadows.cascade0`, ...), copied into an Rgba32Float image for readback and display.

use super::pipelines::{PipelineCache, PipelineId};
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;
const ENTRIES: &[EntryDecl] = &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }];

pub const COLOR_PIPELINE: PipelineDecl = PipelineDecl {
    label: "tap::color",
    shader: "debug/tap.wgsl",
    entries: ENTRIES,
    groups: &[&[BindingDecl::uniform(0, &crate::render::taps::TapGpu::LAYOUT, F), BindingDecl::new(1, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F)]],
};

pub const DEPTH_PIPELINE: PipelineDecl = PipelineDecl {
    label: "tap::depth",
    shader: "debug/tap_depth.wgsl",
    entries: ENTRIES,
    groups: &[&[BindingDecl::uniform(0, &crate::render::taps::TapGpu::LAYOUT, F), BindingDecl::new(1, BindingKind::DepthTexture { dim: TexDim::D2Array }, F)]],
};

/// How a tap's values are meant to be read (and turned into a PNG).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TapKind {
    /// Linear colour in [0, 1] (albedo, tone-mapped output): sRGB-encoded for display.
    Color,
    /// A scalar or vector of data in [0, 1] (roughness, metalness, AO): shown as is.
    Data,
    /// Unit vectors in [-1, 1]: shown as n * 0.5 + 0.5.
    Normal,
    /// Reverse-Z device depth of the camera: shown as log distance between near and far.
    Depth { near: f32, far: f32 },
    /// Shadow-map depth in [0, 1] (0 nearest the sun).
    ShadowDepth,
    /// Pre-exposed HDR radiance: shown through Reinhard and sRGB.
    Hdr,
}

/// A tap read back to the CPU.
#[derive(Clone, Debug)]
pub struct TapImage {
    pub name: String,
    pub kind: TapKind,
    pub width: u32,
    pub height: u32,
    /// RGBA floats, row-major, top row first.
    pub rgba: Vec<f32>,
}

impl TapImage {
    /// Index and value of the first NaN or infinite component, if any.
    pub fn first_non_finite(&self) -> Option<(usize, f32)> {
        self.rgba.iter().enumerate().find(|(_, v)| !v.is_finite()).map(|(i, &v)| (i, v))
    }

    /// Display encoding of the tap as RGBA8 sRGB.
    pub fn to_rgba8(&self) -> Vec<u8> {
        use crate::util::linear_to_srgb as srgb;
        let to8 = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
        self.rgba
            .chunks_exact(4)
            .flat_map(|c| {
                let rgb: [f32; 3] = match self.kind {
                    TapKind::Color => [srgb(c[0]), srgb(c[1]), srgb(c[2])],
                    TapKind::Data | TapKind::ShadowDepth => [c[0], c[1], c[2]],
                    TapKind::Normal => [c[0] * 0.5 + 0.5, c[1] * 0.5 + 0.5, c[2] * 0.5 + 0.5],
                    TapKind::Depth { near, far } => {
                        let t = if c[0] <= 0.0 { 1.0 } else { ((near / c[0]).max(near) / near).ln() / (far / near).ln() };
                        [t, t, t]
                    }
                    TapKind::Hdr => [srgb(c[0] / (1.0 + c[0])), srgb(c[1] / (1.0 + c[1])), srgb(c[2] / (1.0 + c[2]))],
                };
                [to8(rgb[0]), to8(rgb[1]), to8(rgb[2]), 255]
            })
            .collect()
    }
}

/// Where a tap's pixels come from.
pub enum TapSource {
    /// A colour view and the channel to broadcast (0 = all, 1..4 = r, g, b, a).
    Color(wgpu::TextureView, u32),
    /// A depth texture as a 2D array view, and the layer.
    Depth(wgpu::TextureView, u32),
}

crate::uniform! {
    /// Mirrors `TapParams` in shaders/debug/tap.wgsl and tap_depth.wgsl.
    pub struct TapGpu {
        /// Channel (0 all, 1-4 one), depth layer, unused ×2.
        pub params: [u32; 4],
    }
}

pub struct TapPass {
    color: PipelineId,
    depth: PipelineId,
    uniform: wgpu::Buffer,
}

impl TapPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        let color = cache.register(&COLOR_PIPELINE, super::passes::fullscreen(wgpu::TextureFormat::Rgba32Float));
        let depth = cache.register(&DEPTH_PIPELINE, super::passes::fullscreen(wgpu::TextureFormat::Rgba32Float));
        let uniform = super::passes::uniform_buffer::<TapGpu>(device, "tap::params");
        TapPass { color, depth, uniform }
    }

    /// Copies `source` (w×h) into a new Rgba32Float texture, on the GPU only.
    pub fn copy(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        cache: &PipelineCache,
        source: TapSource,
        w: u32,
        h: u32,
    ) -> Result<super::targets::Target, String> {
        let (id, view, params) = match source {
            TapSource::Color(v, ch) => (self.color, v, [ch, 0, 0, 0]),
            TapSource::Depth(v, layer) => (self.depth, v, [0, layer, 0, 0]),
        };
        let pipeline = cache.get_render(id).ok_or_else(|| {
            let why = cache.errors(id).and_then(|e| e.first()).map(|e| e.to_string()).unwrap_or_default();
            format!("the tap pipeline did not compile: {why}")
        })?;
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&TapGpu { params }));
        let resources = [self.uniform.as_entire_binding(), wgpu::BindingResource::TextureView(&view)];
        let bind = super::passes::bind_group(device, "tap::source", cache.layout(id, 0), &resources);
        let out = super::targets::Target::new(device, "tap::out", w, h, 1, wgpu::TextureFormat::Rgba32Float);
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("tap") });
        {
            let mut pass = super::passes::fullscreen_pass(&mut enc, "tap", &out.view, wgpu::LoadOp::Clear(wgpu::Color::BLACK), None);
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.draw(0..3, 0..1);
        }
        queue.submit([enc.finish()]);
        Ok(out)
    }
}
