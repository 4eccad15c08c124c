//! ssao: screen-space ambient occlusion of the sky light. Low and Medium are the seed's
//! hemisphere kernel (8 / 16 samples, 4×4 rotation noise, 4×4 depth-aware blur); High is
//! GTAO (Jimenez et al. 2016: horizon search per slice, cosine-weighted arc in closed form;
//! 3 slices × 6 steps per side, jittered, then blurred); Reference is GTAO with 32 slices ×
//! 32 steps, no jitter and no blur — the ground truth the others are measured against.
//! Reads: gbuffer.depth, gbuffer.normal. Writes: ssao.raw, ssao.blurred (read by lighting,
//! multiplying the environment light). Taps: ssao.raw, ssao.blurred.
//! Shaders: shaders/passes/ssao.wgsl, ssao_blur.wgsl

use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId};
use crate::render::targets::{Target, Targets};
use crate::scene::Quality;
use crate::settings;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

settings! {
    /// Tunables under `passes.ssao`.
    pub struct SsaoParams {
        /// Ambient occlusion (default false). Off: the pass records nothing and the sky light is unoccluded.
        enabled: bool = false,
        /// Low / Medium: hemisphere kernel with 8 / 16 samples; High: GTAO 3 slices × 6 steps (default); Reference: GTAO 32 × 32, no noise or blur.
        quality: Quality = Quality::High,
        /// World-space radius of the occlusion search, metres (default 1, range 0.05-10).
        radius_m: f32 = 1.0 => 0.05..=10.0,
        /// Exponent on the visibility (default 1, range 0-4): 0 removes the effect, above 1 darkens creases more.
        intensity: f32 = 1.0 => 0.0..=4.0,
        /// Hemisphere method: depth bias against self-occlusion, metres (default 0.025, range 0-0.5).
        bias_m: f32 = 0.025 => 0.0..=0.5,
        /// Overrides the sample count (hemisphere) or slice count (GTAO) when non-zero (default 0, range 0-64).
        samples: u32 = 0 => 0..=64,
        /// Blur radius in pixels, a (2r)² depth-aware box (default 2 = the seed's 4×4, range 0-4; Reference never blurs).
        blur_radius_px: u32 = 2 => 0..=4,
    }
}

/// (method, samples or slices, steps per side, jitter, blur) of a level.
pub fn level(p: &SsaoParams) -> (u32, u32, u32, bool, u32) {
    let (method, n, steps, jitter, blur) = match p.quality {
        Quality::Low => (0, 8, 0, true, p.blur_radius_px),
        Quality::Medium => (0, 16, 0, true, p.blur_radius_px),
        Quality::High => (1, 3, 6, true, p.blur_radius_px),
        Quality::Reference => (1, 32, 32, false, 0),
    };
    (method, if p.samples > 0 { p.samples } else { n }, steps, jitter, blur)
}

pub const AO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;
const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "ssao::main",
    shader: "passes/ssao.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[BindingDecl::new(0, BindingKind::Uniform, F), BindingDecl::new(1, BindingKind::Uniform, F)],
        &[BindingDecl::new(0, BindingKind::DepthTexture { dim: TexDim::D2 }, F), BindingDecl::new(1, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F)],
    ],
};

pub const BLUR_PIPELINE: PipelineDecl = PipelineDecl {
    label: "ssao::blur",
    shader: "passes/ssao_blur.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[BindingDecl::new(0, BindingKind::Uniform, F), BindingDecl::new(1, BindingKind::Uniform, F)],
        &[BindingDecl::new(0, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F), BindingDecl::new(1, BindingKind::DepthTexture { dim: TexDim::D2 }, F)],
    ],
};

pub struct SsaoPass {
    pipeline: PipelineId,
    blur_pipeline: PipelineId,
    uniform: wgpu::Buffer,
    blur_uniform: wgpu::Buffer,
    /// (raw, blurred) at the frame's size.
    pub targets: Option<(Target, Target)>,
    /// What lighting reads when the pass is off: fully open.
    white: Target,
    written_white: bool,
    pub ran: bool,
}

impl SsaoPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        SsaoPass {
            pipeline: cache.register(&PIPELINE, super::fullscreen(AO_FORMAT)),
            blur_pipeline: cache.register(&BLUR_PIPELINE, super::fullscreen(AO_FORMAT)),
            uniform: super::params_uniform_sized(device, "ssao::params", 32),
            blur_uniform: super::params_uniform(device, "ssao::blur"),
            targets: None,
            white: Target::new(device, "ssao::none", 1, 1, 1, AO_FORMAT),
            written_white: false,
            ran: false,
        }
    }

    /// The occlusion lighting should read: the blurred result when the pass ran, else white.
    pub fn output(&self) -> &wgpu::TextureView {
        match (&self.targets, self.ran) {
            (Some((_, blurred)), true) => &blurred.view,
            _ => &self.white.view,
        }
    }

    /// Clears the placeholder to 1 once (render targets start undefined).
    pub fn disable(&mut self, f: &mut Frame) {
        self.ran = false;
        if !self.written_white {
            let _ = super::fullscreen_pass(&mut f.enc, "ssao::none", &self.white.view, wgpu::LoadOp::Clear(wgpu::Color::WHITE), None);
            self.written_white = true;
        }
    }

    pub fn record(&mut self, f: &mut Frame, targets: &Targets, fov_deg: f32, p: &SsaoParams) -> bool {
        self.disable(f);
        if self.targets.as_ref().is_none_or(|(t, _)| t.texture.width() != targets.width || t.texture.height() != targets.height) {
            self.targets = Some((
                Target::new(f.device, "ssao::raw", targets.width, targets.height, 1, AO_FORMAT),
                Target::new(f.device, "ssao::blurred", targets.width, targets.height, 1, AO_FORMAT),
            ));
        }
        let (Some(pipeline), Some(blur_pipeline), Some((raw, blurred))) =
            (f.cache.get_render(self.pipeline), f.cache.get_render(self.blur_pipeline), self.targets.as_ref())
        else {
            return false;
        };
        let (method, n, steps, jitter, blur) = level(p);
        // Pixels per metre at 1 m distance: half the image height over tan(fov / 2).
        let proj_scale = 0.5 * targets.height as f32 / (0.5 * fov_deg.to_radians()).tan();
        let params = [method as f32, n as f32, steps as f32, if jitter { 1.0 } else { 0.0 }, p.radius_m, p.intensity, p.bias_m, proj_scale];
        f.queue.write_buffer(&self.uniform, 0, bytemuck::cast_slice(&params));
        f.queue.write_buffer(&self.blur_uniform, 0, bytemuck::cast_slice(&[blur as f32, 0.05, 0.0, 0.0]));
        let tex = wgpu::BindingResource::TextureView;
        let g0 = super::bind_group(f.device, "ssao::frame", f.cache.layout(self.pipeline, 0), &[f.view.as_entire_binding(), self.uniform.as_entire_binding()]);
        let g1 = super::bind_group(f.device, "ssao::gbuffer", f.cache.layout(self.pipeline, 1), &[tex(&targets.depth.view), tex(&targets.normal.view)]);
        let b0 = super::bind_group(f.device, "ssao::blur_frame", f.cache.layout(self.blur_pipeline, 0), &[f.view.as_entire_binding(), self.blur_uniform.as_entire_binding()]);
        let b1 = super::bind_group(f.device, "ssao::blur_in", f.cache.layout(self.blur_pipeline, 1), &[tex(&raw.view), tex(&targets.depth.view)]);
        {
            let mut pass = f.fullscreen_pass("ssao", &raw.view, wgpu::LoadOp::Clear(wgpu::Color::WHITE));
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &g0, &[]);
            pass.set_bind_group(1, &g1, &[]);
            pass.draw(0..3, 0..1);
        }
        let mut pass = f.fullscreen_pass("ssao", &blurred.view, wgpu::LoadOp::Clear(wgpu::Color::WHITE));
        pass.set_pipeline(blur_pipeline);
        pass.set_bind_group(0, &b0, &[]);
        pass.set_bind_group(1, &b1, &[]);
        pass.draw(0..3, 0..1);
        drop(pass);
        self.ran = true;
        true
    }
}
