//! bloom: light spilling around bright things, by the Call of Duty: Advanced Warfare mip chain
//! (13-tap downsample with a Karis average on the first level, 3×3 tent upsample, blended
//! energy-conservingly by the tone mapper), or the seed's bright pass and separable Gaussian.
//! Reads: lighting.hdr. Writes: bloom.mip0..N (read by tonemap). Taps: bloom.mip0..3.
//! Shader: shaders/passes/bloom.wgsl

use serde::{Deserialize, Serialize};

use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind, RenderState};
use crate::render::targets::{Target, Targets, HDR_FORMAT};
use crate::scene::Quality;
use crate::settings;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

/// How the bloom is made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum BloomMethod {
    /// Jimenez 2014's mip chain, blended as lerp(hdr, bloom, intensity): energy-conserving.
    #[default]
    MipChain,
    /// The seed's: pixels above `threshold`, blurred by ping-pong Gaussian passes, added on top.
    Gaussian,
}

settings! {
    /// Tunables under `passes.bloom`.
    pub struct BloomParams {
        /// Bloom (default false). Off: the pass records nothing.
        enabled: bool = false,
        /// MipChain or Gaussian (default MipChain).
        method: BloomMethod = BloomMethod::MipChain,
        /// Mip-chain levels: Low 4, Medium 5, High 6, Reference 8 (default High).
        quality: Quality = Quality::High,
        /// Overrides the level count when non-zero (default 0, range 0-10).
        levels: u32 = 0 => 0..=10,
        /// Strength: the lerp weight of the bloom (MipChain) or its added weight (Gaussian) (default 0.05, range 0-1).
        intensity: f32 = 0.05 => 0.0..=1.0,
        /// Karis average on the first downsample (default true): stops single very bright pixels from flickering, at the cost of darkening the brightest highlights' bloom.
        firefly_filter: bool = true,
        /// Upsample tent radius in source texels (default 1, range 0.25-4); larger spreads wider.
        radius: f32 = 1.0 => 0.25..=4.0,
        /// Gaussian method: luminance above which pixels bloom, in exposed units (default 1, range 0-100).
        threshold: f32 = 1.0 => 0.0..=100.0,
        /// Gaussian method: horizontal + vertical blur pairs (default 5, the seed's 10 passes; range 1-20).
        gaussian_passes: u32 = 5 => 1..=20,
    }
}

pub fn levels(p: &BloomParams) -> u32 {
    if p.levels > 0 {
        return p.levels;
    }
    match p.quality {
        Quality::Low => 4,
        Quality::Medium => 5,
        Quality::High => 6,
        Quality::Reference => 8,
    }
}

const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "bloom::main",
    shader: "passes/bloom.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[&[
        BindingDecl::new(0, BindingKind::Uniform, F),
        BindingDecl::new(1, BindingKind::Texture { dim: TexDim::D2 }, F),
        BindingDecl::new(2, BindingKind::Sampler, F),
    ]],
};

pub struct BloomPass {
    replace: PipelineId,
    add: PipelineId,
    uniforms: Vec<wgpu::Buffer>,
    pub mips: Vec<Target>,
    /// Ping-pong partner of mip 0 for the Gaussian method.
    scratch: Option<Target>,
    sampler: wgpu::Sampler,
    /// A black texture the tone mapper reads when bloom is off.
    pub black: Target,
    /// What the tone mapper should read this frame: (mip 0 ran, 1 / levels, additive).
    pub result: Option<(f32, bool)>,
}

impl BloomPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        let additive = wgpu::BlendState {
            color: wgpu::BlendComponent { src_factor: wgpu::BlendFactor::One, dst_factor: wgpu::BlendFactor::One, operation: wgpu::BlendOperation::Add },
            alpha: wgpu::BlendComponent::REPLACE,
        };
        let add_state = PipelineKind::Render(RenderState {
            scene_vertices: false,
            position_only: false,
            targets: vec![Some(wgpu::ColorTargetState { format: HDR_FORMAT, blend: Some(additive), write_mask: wgpu::ColorWrites::ALL })],
            depth: None,
            cull: None,
        });
        BloomPass {
            replace: cache.register(&PIPELINE, super::fullscreen(HDR_FORMAT)),
            add: cache.register(&PIPELINE, add_state),
            uniforms: Vec::new(),
            mips: Vec::new(),
            scratch: None,
            sampler: super::linear_sampler(device, "bloom::linear", wgpu::AddressMode::ClampToEdge),
            black: Target::new(device, "bloom::black", 1, 1, 1, HDR_FORMAT),
            result: None,
        }
    }

    /// The bloom the tone mapper reads (mip 0, or black when off).
    pub fn output(&self) -> &wgpu::TextureView {
        match (self.result, self.mips.first()) {
            (Some(_), Some(m)) => &m.view,
            _ => &self.black.view,
        }
    }

    pub fn record(&mut self, f: &mut Frame, targets: &Targets, p: &BloomParams) -> bool {
        self.result = None;
        let n = match p.method {
            BloomMethod::MipChain => levels(p).max(1),
            BloomMethod::Gaussian => 1,
        } as usize;
        let size = |i: usize| ((targets.width >> (i + 1)).max(1), (targets.height >> (i + 1)).max(1));
        if self.mips.len() != n || self.mips.first().is_none_or(|m| (m.texture.width(), m.texture.height()) != size(0)) {
            self.mips = (0..n).map(|i| Target::new(f.device, "bloom::mip", size(i).0, size(i).1, 1, HDR_FORMAT)).collect();
            self.scratch = Some(Target::new(f.device, "bloom::scratch", size(0).0, size(0).1, 1, HDR_FORMAT));
        }
        let (Some(replace), Some(add), Some(scratch)) = (f.cache.get_render(self.replace), f.cache.get_render(self.add), self.scratch.as_ref()) else {
            return false;
        };
        // One draw per job: (mode, source, target, additive).
        let mut jobs: Vec<(f32, &Target, &Target, bool)> = Vec::new();
        match p.method {
            BloomMethod::MipChain => {
                jobs.push((if p.firefly_filter { 1.0 } else { 0.0 }, &targets.hdr, &self.mips[0], false));
                for i in 1..n {
                    jobs.push((0.0, &self.mips[i - 1], &self.mips[i], false));
                }
                for i in (0..n.saturating_sub(1)).rev() {
                    jobs.push((2.0, &self.mips[i + 1], &self.mips[i], true));
                }
            }
            BloomMethod::Gaussian => {
                jobs.push((3.0, &targets.hdr, &self.mips[0], false));
                for _ in 0..p.gaussian_passes {
                    jobs.push((4.0, &self.mips[0], scratch, false));
                    jobs.push((5.0, scratch, &self.mips[0], false));
                }
            }
        }
        while self.uniforms.len() < jobs.len() {
            self.uniforms.push(super::params_uniform_sized(f.device, "bloom::params", 32));
        }
        let texel = |t: &Target| [1.0 / t.texture.width() as f32, 1.0 / t.texture.height() as f32];
        let mut binds = Vec::new();
        for (i, (mode, src, dst, _)) in jobs.iter().enumerate() {
            let (s, d) = (texel(src), texel(dst));
            let data = [*mode, p.radius, p.threshold, 0.0, s[0], s[1], d[0], d[1]];
            f.queue.write_buffer(&self.uniforms[i], 0, bytemuck::cast_slice(&data));
            binds.push(super::bind_group(
                f.device,
                "bloom::source",
                f.cache.layout(self.replace, 0),
                &[self.uniforms[i].as_entire_binding(), wgpu::BindingResource::TextureView(&src.view), wgpu::BindingResource::Sampler(&self.sampler)],
            ));
        }
        for ((_, _, dst, additive), bind) in jobs.iter().zip(&binds) {
            let load = if *additive { wgpu::LoadOp::Load } else { wgpu::LoadOp::Clear(wgpu::Color::BLACK) };
            let mut pass = f.fullscreen_pass("bloom", &dst.view, load);
            pass.set_pipeline(if *additive { add } else { replace });
            pass.set_bind_group(0, bind, &[]);
            pass.draw(0..3, 0..1);
        }
        self.result = Some((1.0 / n as f32, p.method == BloomMethod::Gaussian));
        true
    }
}
