//! The workbench viewport's image on the GPU: a tap copied to its own texture, shown through
//! a small view pass (channel, range, false colour, NaN/Inf highlight; shaders/debug/viewport.wgsl)
//! into a display-encoded texture the window draws as it is. The range and the count of non-finite values
//! come from a GPU reduction (viewport_range.wgsl); what comes back to the CPU is 16 bytes of
//! those and the one texel under the cursor. These calls wait for the GPU: the workbench makes
//! them from a thread of its own, never from the one that draws the window.

use super::pipelines::{PipelineCache, PipelineId, PipelineKind};
use super::targets::Target;
use super::taps::TapKind;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;
const C: wgpu::ShaderStages = wgpu::ShaderStages::COMPUTE;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "viewport",
    shader: "debug/viewport.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[&[
        BindingDecl::uniform(0, &ViewportGpu::LAYOUT, F),
        BindingDecl::new(1, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F),
        BindingDecl::new(2, BindingKind::Storage { read_only: true }, F),
    ]],
};

pub const RANGE_PIPELINE: PipelineDecl = PipelineDecl {
    label: "viewport::range",
    shader: "debug/viewport_range.wgsl",
    entries: &[EntryDecl { name: "cs_main", stage: Stage::Compute }],
    groups: &[&[
        BindingDecl::uniform(0, &ViewportGpu::LAYOUT, C),
        BindingDecl::new(1, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, C),
        BindingDecl::new(2, BindingKind::Storage { read_only: false }, C),
    ]],
};

/// The format the viewport's image is written in, display-encoded: egui samples its images as
/// they are stored and registers only this format.
pub const DISPLAY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

crate::uniform! {
    /// Mirrors `ViewportParams` in shaders/debug/viewport.wgsl and viewport_range.wgsl.
    pub struct ViewportGpu {
        /// Channel, mode (0 natural, 1 remap, 2 false colour), tap kind, flags (1 auto, 2 highlight).
        pub mode: [u32; 4],
        /// Manual range lo, hi; near, far of a depth tap.
        pub range: [f32; 4],
    }
}

/// How a tap is displayed.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct ViewSettings {
    /// 0 = RGB, 1..4 = R, G, B, A alone.
    pub channel: usize,
    /// Map [lo, hi] to black..white instead of the tap's natural display encoding.
    pub remap: bool,
    /// Take [lo, hi] from the image's finite minimum and maximum.
    pub auto_range: bool,
    pub lo: f32,
    pub hi: f32,
    pub false_colour: bool,
    /// Paint NaN magenta and ±Inf cyan.
    pub highlight_non_finite: bool,
}

impl Default for ViewSettings {
    fn default() -> Self {
        ViewSettings { channel: 0, remap: false, auto_range: true, lo: 0.0, hi: 1.0, false_colour: false, highlight_non_finite: true }
    }
}

impl ViewSettings {
    fn gpu(&self, kind: TapKind) -> ViewportGpu {
        let (k, near, far) = match kind {
            TapKind::Color => (0, 0.0, 1.0),
            TapKind::Data => (1, 0.0, 1.0),
            TapKind::Normal => (2, 0.0, 1.0),
            TapKind::Depth { near, far } => (3, near, far),
            TapKind::ShadowDepth => (4, 0.0, 1.0),
            TapKind::Hdr => (5, 0.0, 1.0),
        };
        let mode = if self.false_colour { 2 } else { self.remap as u32 };
        let flags = self.auto_range as u32 | (self.highlight_non_finite as u32) << 1;
        ViewportGpu { mode: [self.channel.min(4) as u32, mode, k, flags], range: [self.lo, self.hi, near, far] }
    }
}

/// A tap of a finished frame, copied to a texture of its own (the next frame does not touch it).
#[derive(Clone, Debug)]
pub struct TapTexture {
    pub name: String,
    pub kind: TapKind,
    /// Rgba32Float, the tap's size.
    pub texture: wgpu::Texture,
}

/// What the range reduction found: finite minimum and maximum, and non-finite values.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RangeStats {
    pub range: (f32, f32),
    pub non_finite: u32,
}

/// The view pass and the range reduction, with their own pipelines (on the window's thread).
pub struct ViewportPass {
    pub cache: PipelineCache,
    view: PipelineId,
    range: PipelineId,
    uniform: wgpu::Buffer,
}

impl ViewportPass {
    pub fn new(device: &wgpu::Device, library: crate::shader::ShaderLibrary) -> ViewportPass {
        let mut cache = PipelineCache::new(device.clone(), library);
        let view = cache.register(&PIPELINE, super::passes::fullscreen(DISPLAY_FORMAT));
        let range = cache.register(&RANGE_PIPELINE, PipelineKind::Compute);
        let uniform = super::passes::uniform_buffer::<ViewportGpu>(device, "viewport::params");
        ViewportPass { cache, view, range, uniform }
    }

    /// Draws `tap` with `settings` into a new display texture and finds its range; waits.
    pub fn draw(&self, device: &wgpu::Device, queue: &wgpu::Queue, tap: &TapTexture, settings: &ViewSettings) -> Result<(Target, RangeStats), String> {
        let (w, h) = (tap.texture.width(), tap.texture.height());
        let (Some(view), Some(range)) = (self.cache.get_render(self.view), self.cache.get_compute(self.range)) else {
            return Err(format!("the viewport's pipelines did not build: {}", self.cache.error_lines().join("; ")));
        };
        let display = Target::new(device, "viewport::display", w, h, 1, DISPLAY_FORMAT);
        let stats = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("viewport::stats"),
            size: 16,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&settings.gpu(tap.kind)));
        queue.write_buffer(&stats, 0, bytemuck::cast_slice(&[u32::MAX, 0, 0, 0]));
        let tap_view = tap.texture.create_view(&Default::default());
        let resources = [self.uniform.as_entire_binding(), wgpu::BindingResource::TextureView(&tap_view), stats.as_entire_binding()];
        let range_bind = super::passes::bind_group(device, "viewport::range", self.cache.layout(self.range, 0), &resources);
        let view_bind = super::passes::bind_group(device, "viewport", self.cache.layout(self.view, 0), &resources);
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("viewport") });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("viewport::range"), timestamp_writes: None });
            pass.set_pipeline(range);
            pass.set_bind_group(0, &range_bind, &[]);
            pass.dispatch_workgroups(w.div_ceil(8), h.div_ceil(8), 1);
        }
        {
            let mut pass = super::passes::fullscreen_pass(&mut enc, "viewport", &display.view, wgpu::LoadOp::Clear(wgpu::Color::BLACK), None);
            pass.set_pipeline(view);
            pass.set_bind_group(0, &view_bind, &[]);
            pass.draw(0..3, 0..1);
        }
        queue.submit([enc.finish()]);
        let bits = crate::gpu::read_buffer(device, queue, &stats).map_err(|e| e.to_string())?;
        let bits: [u32; 4] = bytemuck::pod_read_unaligned(&bits[..16]);
        let from_ordered = |u: u32| f32::from_bits(if u & 0x8000_0000 != 0 { u & 0x7fff_ffff } else { !u });
        let range = if bits[0] <= bits[1] { (from_ordered(bits[0]), from_ordered(bits[1])) } else { (0.0, 0.0) };
        Ok((display, RangeStats { range, non_finite: bits[2] }))
    }
}

/// The raw value of `tap` at texel `at` (clamped to the image); waits.
pub fn read_texel(device: &wgpu::Device, queue: &wgpu::Queue, tap: &TapTexture, at: (u32, u32)) -> Result<[f32; 4], String> {
    let (x, y) = (at.0.min(tap.texture.width() - 1), at.1.min(tap.texture.height() - 1));
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("viewport::texel"),
        size: 16,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("viewport::texel") });
    enc.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo { texture: &tap.texture, mip_level: 0, origin: wgpu::Origin3d { x, y, z: 0 }, aspect: wgpu::TextureAspect::All },
        wgpu::TexelCopyBufferInfo { buffer: &buffer, layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: None, rows_per_image: None } },
        wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: 1 },
    );
    queue.submit([enc.finish()]);
    let bytes = crate::gpu::read_buffer(device, queue, &buffer).map_err(|e| e.to_string())?;
    Ok(bytemuck::pod_read_unaligned(&bytes[..16]))
}
