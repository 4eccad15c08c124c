//! bloom: light spilling around bright things, by the Call of Duty: Advanced Warfare mip chain
//! (13-tap downsample with a Karis average on the first level, 3×3 tent upsample, blended
//! energy-conservingly by the tone mapper), or the seed's bright pass and separable Gaussian.
//! Reads: lighting.hdr. Writes: bloom.mip0..N (read by tonemap). Taps: bloom.mip0..3.
//! Shader: shaders/passes/bloom.wgsl


use super::{ran, LastFrame, Outcome, Pass, PassInit, PassKnobs, Skip, TapSpec};
use crate::render::taps::{TapKind};
use crate::settings::preset::Preset;
use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind, RenderState};
use crate::render::targets::{Target, Targets, HDR_FORMAT};
use crate::settings::Quality;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::bloom::*;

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
        BindingDecl::uniform(0, &crate::render::passes::bloom::BloomGpu::LAYOUT, F),
        BindingDecl::new(1, BindingKind::Texture { dim: TexDim::D2 }, F),
        BindingDecl::new(2, BindingKind::Sampler, F),
    ]],
};

/// The bloom of this frame as the tone mapper mixes it in.
#[derive(Clone)]
pub struct Bloom {
    /// Mip 0 of the chain (black when off).
    pub view: wgpu::TextureView,
    /// (intensity, 1 / levels, additive) when bloom ran.
    pub mix: Option<(f32, f32, bool)>,
}

crate::uniform! {
    /// Mirrors `BloomParams` in shaders/passes/bloom.wgsl.
    pub struct BloomGpu {
        /// Mode, radius (texels), threshold, unused.
        pub params: [f32; 4],
        /// Source texel size (xy), destination texel size (zw).
        pub texel: [f32; 4],
    }
}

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
        }
    }

    /// No bloom this frame: black, mixed in with weight 0.
    pub fn off(&self) -> Bloom {
        Bloom { view: self.black.view.clone(), mix: None }
    }

    pub fn record(&mut self, f: &mut Frame, targets: &Targets, p: &BloomParams) -> Outcome<Bloom> {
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
            return Err(Skip::NOT_COMPILED);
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
            self.uniforms.push(super::uniform_buffer::<BloomGpu>(f.device, "bloom::params"));
        }
        let texel = |t: &Target| [1.0 / t.texture.width() as f32, 1.0 / t.texture.height() as f32];
        let mut binds = Vec::new();
        for (i, (mode, src, dst, _)) in jobs.iter().enumerate() {
            let (s, d) = (texel(src), texel(dst));
            let data = BloomGpu { params: [*mode, p.radius, p.threshold, 0.0], texel: [s[0], s[1], d[0], d[1]] };
            f.queue.write_buffer(&self.uniforms[i], 0, bytemuck::bytes_of(&data));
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
        let Some(mip0) = self.mips.first() else { return Err(Skip::NOT_COMPILED) };
        ran(Bloom { view: mip0.view.clone(), mix: Some((p.intensity, 1.0 / n as f32, p.method == BloomMethod::Gaussian)) }, "passes.bloom.enabled")
    }
}

impl Pass for BloomPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&PIPELINE];
    const TAPS: &'static [&'static str] = &["bloom.mip0", "bloom.mip1", "bloom.mip2", "bloom.mip3"];

    fn new(init: &mut PassInit) -> Self {
        BloomPass::new(init.device, init.cache)
    }

    fn tap(&self, name: &str, last: &LastFrame) -> Result<TapSpec, String> {
        let i: usize = name["bloom.mip".len()..].parse().map_err(|_| super::unknown_tap(name))?;
        let m = self
            .mips
            .get(i)
            .filter(|_| last.ran("bloom").is_ok())
            .ok_or_else(|| format!("tap '{name}' does not exist in this frame (bloom off or fewer levels)"))?;
        Ok(TapSpec::of(m, 0, TapKind::Hdr))
    }

    fn knobs(base: &Preset) -> Option<PassKnobs> {
        let knobs = PassKnobs::new("bloom", &["bloom"], base, |p| p.passes.bloom.enabled = true, |p| p.passes.bloom.quality = Quality::Reference);
        Some(knobs.knob("quality (levels)", &Quality::ALL, |p, q| p.passes.bloom.quality = q))
    }
}
