//! Image health of every frame: cheap GPU reductions over the finished frame count NaN and
//! Inf pixels of the HDR image and the pixels clipped to white or crushed to black after tone
//! mapping, and build a histogram of the HDR luminance in EV. Shader: shaders/debug/health.wgsl.

use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind};
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

/// Bins of the luminance histogram and the EV range they cover (log2 of the pre-exposed
/// luminance: 0 is the display's white before the tone curve, -2.47 is 18 % grey).
pub const BINS: usize = 64;
pub const EV_MIN: f32 = -16.0;
pub const EV_MAX: f32 = 8.0;
const WORDS: usize = 8 + BINS;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "health::main",
    shader: "debug/health.wgsl",
    entries: &[EntryDecl { name: "cs_main", stage: Stage::Compute }],
    groups: &[&[
        BindingDecl::new(0, BindingKind::Texture { dim: TexDim::D2 }, wgpu::ShaderStages::COMPUTE),
        BindingDecl::new(1, BindingKind::Texture { dim: TexDim::D2 }, wgpu::ShaderStages::COMPUTE),
        BindingDecl::new(2, BindingKind::Storage { read_only: false }, wgpu::ShaderStages::COMPUTE),
    ]],
};

/// What the reductions found in one frame.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ImageHealth {
    pub pixels: u32,
    /// HDR pixels with a NaN component, and (of the rest) with an infinite one.
    pub nan: u32,
    pub inf: u32,
    /// Displayed pixels whose brightest channel is full white, or all channels black.
    pub clipped: u32,
    pub crushed: u32,
    /// Finite HDR pixels per EV bin, [`EV_MIN`] to [`EV_MAX`] (the ends hold what is beyond).
    pub histogram: Vec<u32>,
}

impl ImageHealth {
    /// EV at the centre of bin `i`.
    pub fn bin_ev(i: usize) -> f32 {
        EV_MIN + (i as f32 + 0.5) * (EV_MAX - EV_MIN) / BINS as f32
    }

    /// The EV below which `q` of the finite pixels lie (bin resolution).
    pub fn quantile_ev(&self, q: f64) -> Option<f32> {
        let total: u64 = self.histogram.iter().map(|&c| c as u64).sum();
        if total == 0 {
            return None;
        }
        let mut acc = 0u64;
        for (i, &c) in self.histogram.iter().enumerate() {
            acc += c as u64;
            if acc as f64 >= q * total as f64 {
                return Some(Self::bin_ev(i));
            }
        }
        Some(Self::bin_ev(BINS - 1))
    }

    /// The frame's mean luminance in cd/m² from the histogram (bin resolution), given the
    /// EV100 it was exposed at: the pre-exposed values times 1.2 · 2^EV100.
    pub fn mean_luminance(&self, ev100: f32) -> Option<f64> {
        let total: u64 = self.histogram.iter().map(|&c| c as u64).sum();
        (total > 0).then(|| {
            let sum: f64 = self.histogram.iter().enumerate().map(|(i, &c)| c as f64 * 2f64.powf(Self::bin_ev(i) as f64)).sum();
            sum / total as f64 * 1.2 * 2f64.powf(ev100 as f64)
        })
    }

    /// The EV100 a reflected-light meter (K = 12.5) reading this histogram would choose, with
    /// the same bias for dim scenes as the automatic exposure (see `frame::auto_ev100`).
    pub fn metered_ev100(&self, ev100: f32) -> Option<f32> {
        let l = self.mean_luminance(ev100)?;
        Some(crate::render::frame::dim_scene_bias((l.max(1e-7) * 100.0 / 12.5).log2() as f32))
    }

    fn percent(&self, n: u32) -> f64 {
        100.0 * n as f64 / self.pixels.max(1) as f64
    }

    /// One line: NaN/Inf, clipped and crushed, the median and 95th percentile EV.
    pub fn summary(&self) -> String {
        let ev = |q| self.quantile_ev(q).map_or("-".to_owned(), |e| format!("{e:+.1}"));
        format!(
            "{} NaN, {} Inf; clipped {:.2}%, crushed {:.2}%; luminance EV median {}, 95% {}",
            self.nan,
            self.inf,
            self.percent(self.clipped),
            self.percent(self.crushed),
            ev(0.5),
            ev(0.95)
        )
    }
}

pub struct HealthPass {
    id: PipelineId,
    counts: wgpu::Buffer,
}

impl HealthPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> HealthPass {
        let id = cache.register(&PIPELINE, PipelineKind::Compute);
        let counts = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("health::counts"),
            size: (WORDS * 4) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        HealthPass { id, counts }
    }

    /// Reduces `hdr` (the pre-exposed HDR image) and `ldr` (the displayed one) and reads the
    /// counts back (a few hundred bytes).
    pub fn measure(&self, device: &wgpu::Device, queue: &wgpu::Queue, cache: &PipelineCache, hdr: &wgpu::TextureView, ldr: &wgpu::TextureView, size: (u32, u32)) -> Result<ImageHealth, String> {
        let pipeline = cache.get_compute(self.id).ok_or("the image-health shader has not compiled")?;
        queue.write_buffer(&self.counts, 0, &[0u8; WORDS * 4]);
        let bind = super::passes::bind_group(
            device,
            "health::main",
            cache.layout(self.id, 0),
            &[wgpu::BindingResource::TextureView(hdr), wgpu::BindingResource::TextureView(ldr), self.counts.as_entire_binding()],
        );
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("health") });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("health"), timestamp_writes: None });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(size.0.div_ceil(8), size.1.div_ceil(8), 1);
        }
        queue.submit([enc.finish()]);
        let bytes = crate::gpu::read_buffer(device, queue, &self.counts).map_err(|e| e.to_string())?;
        let w: &[u32] = bytemuck::cast_slice(&bytes);
        Ok(ImageHealth { pixels: size.0 * size.1, nan: w[0], inf: w[1], clipped: w[2], crushed: w[3], histogram: w[8..8 + BINS].to_vec() })
    }
}
