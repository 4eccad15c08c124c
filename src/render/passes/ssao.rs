//! ssao: screen-space ambient occlusion of the sky light. Low and Medium are the seed's
//! hemisphere kernel (8 / 16 samples, 4×4 rotation noise, 4×4 depth-aware blur); High is
//! GTAO (Jimenez et al. 2016: horizon search per slice, cosine-weighted arc in closed form;
//! 3 slices × 6 steps per side, jittered, then blurred); Reference is GTAO with 32 slices ×
//! 32 steps at every pixel, no jitter and no blur — the ground truth the others are measured
//! against. Below Reference the occlusion is traced at half resolution by default
//! (`half_resolution`) and the blur is also the depth-aware upsample.
//! Reads: gbuffer.depth, gbuffer.normal. Writes: ssao.raw, ssao.blurred (read by lighting,
//! multiplying the environment light). Taps: ssao.raw, ssao.blurred.
//! Shaders: shaders/passes/ssao.wgsl, ssao_blur.wgsl

use super::gbuffer::GBuffer;
use super::{ran, LastFrame, Outcome, Pass, PassInit, PassKnobs, Skip, TapSpec};
use crate::render::taps::{TapKind};
use crate::settings::preset::Preset;
use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind, RenderState};
use crate::render::targets::{Target, DEPTH_FORMAT};
use crate::settings::Quality;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::ssao::*;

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

/// The frame's pixels per texel of the traced occlusion along each axis: 2 at half resolution.
pub fn texel_px(p: &SsaoParams) -> u32 {
    if p.half_resolution && p.quality != Quality::Reference { 2 } else { 1 }
}

/// The occlusion lighting reads.
pub const AO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;
/// The traced occlusion and each texel's view distance, which the upsample weighs by.
pub const RAW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rg32Float;
const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "ssao::main",
    shader: "passes/ssao.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, F), BindingDecl::uniform(1, &crate::render::passes::ssao::SsaoGpu::LAYOUT, F)],
        &[BindingDecl::new(0, BindingKind::DepthTexture { dim: TexDim::D2 }, F), BindingDecl::new(1, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F)],
    ],
};

/// Where the traced texels see a surface, as a depth the trace's pass tests against.
pub const SURFACES_PIPELINE: PipelineDecl = PipelineDecl {
    label: "ssao::surfaces",
    shader: "passes/ssao.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_surfaces", stage: Stage::Fragment }],
    groups: PIPELINE.groups,
};

pub const BLUR_PIPELINE: PipelineDecl = PipelineDecl {
    label: "ssao::blur",
    shader: "passes/ssao_blur.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, F), BindingDecl::uniform(1, &crate::render::passes::ssao::SsaoBlurGpu::LAYOUT, F)],
        &[BindingDecl::new(0, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F), BindingDecl::new(1, BindingKind::DepthTexture { dim: TexDim::D2 }, F)],
    ],
};

/// The occlusion of the sky light, as lighting reads it (white: none).
#[derive(Clone)]
pub struct Occlusion {
    /// r: visibility 0-1.
    pub ao: wgpu::TextureView,
}

crate::uniform! {
    /// Mirrors `SsaoParams` in shaders/passes/ssao.wgsl.
    pub struct SsaoGpu {
        /// Method (0 hemisphere, 1 GTAO), samples or slices, steps per side, jitter (1/0).
        pub method: [f32; 4],
        /// Radius (m), intensity, depth bias (m), pixels per metre at 1 m.
        pub shape: [f32; 4],
        /// tan of the half field of view across and up, the frame's pixels per traced texel, unused.
        pub frame: [f32; 4],
    }
}
crate::uniform! {
    /// Mirrors `BlurParams` in shaders/passes/ssao_blur.wgsl.
    pub struct SsaoBlurGpu {
        /// Blur radius (texels), depth tolerance (relative), the frame's pixels per texel, unused.
        pub params: [f32; 4],
    }
}

pub struct SsaoPass {
    pipeline: PipelineId,
    surfaces_pipeline: PipelineId,
    blur_pipeline: PipelineId,
    uniform: wgpu::Buffer,
    blur_uniform: wgpu::Buffer,
    /// (raw at the traced size, blurred at the frame's size, the traced size's surfaces when
    /// that is smaller than the frame's).
    pub targets: Option<(Target, Target, Option<Target>)>,
    /// What lighting reads when the pass is off: fully open.
    white: Target,
    written_white: bool,
}

impl SsaoPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        SsaoPass {
            // Both shade only where a surface is: the sky's texels keep the clear colour, which
            // is what the shaders return for them.
            pipeline: cache.register(&PIPELINE, super::fullscreen_over_surfaces(RAW_FORMAT)),
            surfaces_pipeline: cache.register(
                &SURFACES_PIPELINE,
                PipelineKind::Render(RenderState {
                    scene_vertices: false,
                    position_only: false,
                    targets: Vec::new(),
                    depth: Some(wgpu::DepthStencilState {
                        format: DEPTH_FORMAT,
                        depth_write_enabled: Some(true),
                        depth_compare: Some(wgpu::CompareFunction::Always),
                        stencil: Default::default(),
                        bias: Default::default(),
                    }),
                    cull: None,
                }),
            ),
            blur_pipeline: cache.register(&BLUR_PIPELINE, super::fullscreen_over_surfaces(AO_FORMAT)),
            uniform: super::uniform_buffer::<SsaoGpu>(device, "ssao::params"),
            blur_uniform: super::uniform_buffer::<SsaoBlurGpu>(device, "ssao::blur"),
            targets: None,
            white: Target::new(device, "ssao::none", 1, 1, 1, AO_FORMAT),
            written_white: false,
        }
    }

    /// No occlusion this frame: a white placeholder (cleared to 1 once: targets start undefined).
    pub fn off(&mut self, f: &mut Frame) -> Occlusion {
        if !self.written_white {
            let _ = super::fullscreen_pass(&mut f.enc, "ssao::none", &self.white.view, wgpu::LoadOp::Clear(wgpu::Color::WHITE), None);
            self.written_white = true;
        }
        Occlusion { ao: self.white.view.clone() }
    }

    pub fn record(&mut self, f: &mut Frame, gbuf: &GBuffer, camera: &crate::scene::camera::Camera, p: &SsaoParams) -> Outcome<Occlusion> {
        self.off(f);
        let targets = gbuf;
        let s = texel_px(p);
        let traced = (targets.width.div_ceil(s), targets.height.div_ceil(s));
        let stale = |(raw, blurred, _): &(Target, Target, Option<Target>)| {
            (raw.texture.width(), raw.texture.height()) != traced || (blurred.texture.width(), blurred.texture.height()) != (targets.width, targets.height)
        };
        if self.targets.as_ref().is_none_or(stale) {
            self.targets = Some((
                Target::new(f.device, "ssao::raw", traced.0, traced.1, 1, RAW_FORMAT),
                Target::new(f.device, "ssao::blurred", targets.width, targets.height, 1, AO_FORMAT),
                (traced != (targets.width, targets.height)).then(|| Target::new(f.device, "ssao::surfaces", traced.0, traced.1, 1, DEPTH_FORMAT)),
            ));
        }
        let (Some(pipeline), Some(surfaces_pipeline), Some(blur_pipeline), Some((raw, blurred, surfaces))) =
            (f.cache.get_render(self.pipeline), f.cache.get_render(self.surfaces_pipeline), f.cache.get_render(self.blur_pipeline), self.targets.as_ref())
        else {
            return Err(Skip::NOT_COMPILED);
        };
        let (method, n, steps, jitter, blur) = level(p);
        // The blur's box in traced texels: the pixels asked for, in whole texels.
        let blur = blur.div_ceil(s);
        // Pixels per metre at 1 m distance: half the image height over tan(fov / 2).
        let tan_half = (0.5 * camera.fov_y_rad).tan();
        let proj_scale = 0.5 * targets.height as f32 / tan_half;
        let params = SsaoGpu {
            method: [method as f32, n as f32, steps as f32, if jitter { 1.0 } else { 0.0 }],
            shape: [p.radius_m, p.intensity, p.bias_m, proj_scale],
            frame: [tan_half * camera.aspect, tan_half, s as f32, 0.0],
        };
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&params));
        f.queue.write_buffer(&self.blur_uniform, 0, bytemuck::bytes_of(&SsaoBlurGpu { params: [blur as f32, 0.05, s as f32, 0.0] }));
        let tex = wgpu::BindingResource::TextureView;
        let g0 = super::bind_group(f.device, "ssao::frame", f.cache.layout(self.pipeline, 0), &[f.view.as_entire_binding(), self.uniform.as_entire_binding()]);
        let g1 = super::bind_group(f.device, "ssao::gbuffer", f.cache.layout(self.pipeline, 1), &[tex(&gbuf.depth), tex(&gbuf.normal)]);
        let b0 = super::bind_group(f.device, "ssao::blur_frame", f.cache.layout(self.blur_pipeline, 0), &[f.view.as_entire_binding(), self.blur_uniform.as_entire_binding()]);
        let b1 = super::bind_group(f.device, "ssao::blur_in", f.cache.layout(self.blur_pipeline, 1), &[tex(&raw.view), tex(&gbuf.depth)]);
        // At the frame's size the G-buffer's depth says where the surfaces are; smaller, the
        // depth of the pixel each texel traces.
        let surface_depth = if let Some(surfaces) = surfaces {
            let s0 = super::bind_group(f.device, "ssao::surfaces_frame", f.cache.layout(self.surfaces_pipeline, 0), &[f.view.as_entire_binding(), self.uniform.as_entire_binding()]);
            let s1 = super::bind_group(f.device, "ssao::surfaces_gbuffer", f.cache.layout(self.surfaces_pipeline, 1), &[tex(&gbuf.depth), tex(&gbuf.normal)]);
            let mut pass = super::depth_pass(&mut f.enc, "ssao", &surfaces.view, crate::render::DEPTH_CLEAR, f.timer.render_pass("ssao"));
            pass.set_pipeline(surfaces_pipeline);
            pass.set_bind_group(0, &s0, &[]);
            pass.set_bind_group(1, &s1, &[]);
            pass.draw(0..3, 0..1);
            &surfaces.view
        } else {
            &gbuf.depth
        };
        {
            // What the trace returns for the sky: open, at no distance.
            let sky = wgpu::Color { r: 1.0, g: 0.0, b: 0.0, a: 1.0 };
            let mut pass = f.fullscreen_pass_over("ssao", &raw.view, wgpu::LoadOp::Clear(sky), surface_depth);
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &g0, &[]);
            pass.set_bind_group(1, &g1, &[]);
            pass.draw(0..3, 0..1);
        }
        let mut pass = f.fullscreen_pass_over("ssao", &blurred.view, wgpu::LoadOp::Clear(wgpu::Color::WHITE), &gbuf.depth);
        pass.set_pipeline(blur_pipeline);
        pass.set_bind_group(0, &b0, &[]);
        pass.set_bind_group(1, &b1, &[]);
        pass.draw(0..3, 0..1);
        drop(pass);
        ran(Occlusion { ao: blurred.view.clone() }, "passes.ssao.enabled")
    }
}

impl Pass for SsaoPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&PIPELINE, &SURFACES_PIPELINE, &BLUR_PIPELINE];
    const TAPS: &'static [&'static str] = &["ssao.raw", "ssao.blurred"];

    fn new(init: &mut PassInit) -> Self {
        SsaoPass::new(init.device, init.cache)
    }

    fn tap(&self, name: &str, last: &LastFrame) -> Result<TapSpec, String> {
        last.ran("ssao")?;
        let (raw, blurred, _) = self.targets.as_ref().ok_or("the ssao pass has no targets yet")?;
        Ok(if name == "ssao.raw" { TapSpec::of(raw, 1, TapKind::Data) } else { last.full(&blurred.view, 1, TapKind::Data) })
    }

    fn knobs(base: &Preset) -> Option<PassKnobs> {
        let knobs = PassKnobs::new("ssao", &["ssao", "lighting"], base, |p| p.passes.ssao.enabled = true, |p| p.passes.ssao.quality = Quality::Reference);
        Some(knobs.knob("quality", &Quality::ALL, |p, q| p.passes.ssao.quality = q))
    }
}
