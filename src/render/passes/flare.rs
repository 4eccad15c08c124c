//! flare: lens ghosts and a halo from the sun (or the moon) and the lanterns, each scaled by
//! the source's illuminance at the lens and by how much of it is visible — a disc of depth
//! samples around it, and for the sun the clouds' transmittance — so the flare fades when the
//! sun goes behind the roof or a cloud.
//! Reads: gbuffer.depth, clouds' march, lanterns. Writes: lighting.hdr (added). Taps: none.
//! Shader: shaders/passes/flare.wgsl

use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId};
use crate::render::targets::{Target, Targets, HDR_FORMAT};
use crate::scene::Quality;
use crate::settings;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

settings! {
    /// Tunables under `passes.flare`.
    pub struct FlareParams {
        /// Lens flare (default false). Off: the pass records nothing.
        enabled: bool = false,
        /// Occlusion samples around each source: Low 4, Medium 8, High 16 (default), Reference 64.
        quality: Quality = Quality::High,
        /// Brightness of the ghosts relative to the source's illuminance at the lens (default 1, range 0-20).
        intensity: f32 = 1.0 => 0.0..=20.0,
        /// Number of ghosts (default 6, range 0-8).
        ghosts: u32 = 6 => 0..=8,
        /// Strength of the halo ring (default 1, range 0-10).
        halo: f32 = 1.0 => 0.0..=10.0,
    }
}

pub fn occlusion_samples(q: Quality) -> u32 {
    match q {
        Quality::Low => 4,
        Quality::Medium => 8,
        Quality::High => 16,
        Quality::Reference => 64,
    }
}

// The vertex stage measures the sources' visibility, the fragment stage draws the ghosts.
const VF: wgpu::ShaderStages = wgpu::ShaderStages::VERTEX_FRAGMENT;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "flare::main",
    shader: "passes/flare.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[BindingDecl::new(0, BindingKind::Uniform, VF), BindingDecl::new(1, BindingKind::Uniform, VF), BindingDecl::new(2, BindingKind::Uniform, VF)],
        &[
            BindingDecl::new(0, BindingKind::DepthTexture { dim: TexDim::D2 }, VF),
            BindingDecl::new(1, BindingKind::Texture { dim: TexDim::D2 }, VF),
            BindingDecl::new(2, BindingKind::Sampler, VF),
        ],
    ],
};

pub struct FlarePass {
    pipeline: PipelineId,
    uniform: wgpu::Buffer,
    sampler: wgpu::Sampler,
    clear_sky: Target,
    cleared: bool,
}

impl FlarePass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        let kind = super::blended(HDR_FORMAT, super::add_blend());
        FlarePass {
            pipeline: cache.register(&PIPELINE, kind),
            uniform: super::params_uniform(device, "flare::params"),
            sampler: super::linear_sampler(device, "flare::clouds", wgpu::AddressMode::ClampToEdge),
            clear_sky: Target::new(device, "flare::no_clouds", 1, 1, 1, HDR_FORMAT),
            cleared: false,
        }
    }

    pub fn record(&mut self, f: &mut Frame, targets: &Targets, clouds: Option<&Target>, lanterns: &wgpu::Buffer, p: &FlareParams) -> bool {
        let Some(pipeline) = f.cache.get_render(self.pipeline) else { return false };
        if !self.cleared {
            let _ = super::fullscreen_pass(&mut f.enc, "flare::no_clouds", &self.clear_sky.view, wgpu::LoadOp::Clear(wgpu::Color::WHITE), None);
            self.cleared = true;
        }
        let params = [p.intensity, p.ghosts.min(8) as f32, p.halo, occlusion_samples(p.quality) as f32];
        f.queue.write_buffer(&self.uniform, 0, bytemuck::cast_slice(&params));
        let tex = wgpu::BindingResource::TextureView;
        let g0 = super::bind_group(f.device, "flare::frame", f.cache.layout(self.pipeline, 0), &[f.view.as_entire_binding(), self.uniform.as_entire_binding(), lanterns.as_entire_binding()]);
        let clouds_view = clouds.map_or(&self.clear_sky.view, |t| &t.view);
        let g1 = super::bind_group(f.device, "flare::scene", f.cache.layout(self.pipeline, 1), &[tex(&targets.depth.view), tex(clouds_view), wgpu::BindingResource::Sampler(&self.sampler)]);
        let mut pass = f.fullscreen_pass("flare", &targets.hdr.view, wgpu::LoadOp::Load);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &g0, &[]);
        pass.set_bind_group(1, &g1, &[]);
        pass.draw(0..3, 0..1);
        true
    }
}
