//! sky: the sky behind the scene — a placeholder analytic gradient whose zenith and horizon
//! colours follow the sun's elevation, a glow around the sun, and the sun disc with limb
//! darkening at its real angular size.
//! Reads: gbuffer.depth. Writes: lighting.hdr where there is no geometry. Taps: lighting.hdr.
//! Shader: shaders/passes/sky.wgsl (model: shaders/lib/sky_model.wgsl)

use glam::Vec3;
use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId};
use crate::render::targets::{Targets, HDR_FORMAT};
use crate::settings;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

settings! {
    /// Tunables under `passes.sky`.
    pub struct SkyParams {
        /// Draw the sky (default true). Off leaves the background black (and the ambient light still uses the sky colours).
        enabled: bool = true,
        /// Draw the sun disc (default true).
        sun_disc: bool = true,
        /// Multiplier on the sky's luminance (default 1, range 0-10), for looks.
        intensity: f32 = 1.0 => 0.0..=10.0,
        /// Albedo of the ground and water seen below the horizon and lighting surfaces from below (default 0.1, range 0-1).
        ground_albedo: f32 = 0.1 => 0.0..=1.0,
    }
}

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "sky::main",
    shader: "passes/sky.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[
            BindingDecl::new(0, BindingKind::Uniform, wgpu::ShaderStages::FRAGMENT),
            BindingDecl::new(1, BindingKind::Uniform, wgpu::ShaderStages::FRAGMENT),
        ],
        &[BindingDecl::new(0, BindingKind::DepthTexture { dim: TexDim::D2 }, wgpu::ShaderStages::FRAGMENT)],
    ],
};

/// The gradient sky's colours (cd/m², linear RGB).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkyColors {
    pub zenith: Vec3,
    pub horizon: Vec3,
    pub ground: Vec3,
}

fn smoothstep(a: f32, b: f32, x: f32) -> f32 {
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

fn unit_luminance(c: Vec3) -> Vec3 {
    c / c.dot(Vec3::new(0.2126, 0.7152, 0.0722)).max(1e-6)
}

/// Zenith, horizon and ground luminance for a sun direction: clear-sky zenith luminance of a
/// few thousand cd/m² by day, warm horizons when the sun is low, twilight fading to a dark
/// night sky.
pub fn sky_colors(dir_to_sun: Vec3, sun_lux: Vec3, p: &SkyParams) -> SkyColors {
    let s = dir_to_sun.y.clamp(-1.0, 1.0);
    let up = s.max(0.0);
    let twilight = smoothstep(-0.2, 0.05, s);
    let zenith_l = 6000.0 * up.powf(0.65) + 220.0 * twilight * twilight + 0.005;
    let low_sun = 1.0 - smoothstep(0.0, 0.4, s);
    let blue = unit_luminance(Vec3::new(0.16, 0.36, 1.0));
    let pale = unit_luminance(Vec3::new(0.6, 0.76, 1.0));
    let sun_colour = unit_luminance(crate::scene::sun::transmittance(Vec3::new(0.0, s.max(0.02), 1.0).normalize()) + Vec3::splat(0.02));
    let dusk_zenith = unit_luminance(Vec3::new(0.25, 0.3, 0.6));
    let night = unit_luminance(Vec3::new(0.35, 0.45, 1.0));
    let zenith_c = blue.lerp(dusk_zenith, low_sun * 0.6).lerp(night, 1.0 - twilight);
    let horizon_c = pale.lerp(sun_colour, low_sun * 0.8).lerp(night, 1.0 - twilight);
    let zenith = zenith_c * zenith_l * p.intensity;
    let horizon = horizon_c * zenith_l * (1.3 + 0.9 * low_sun * twilight) * p.intensity;
    let e_sky = std::f32::consts::PI * (zenith * 0.4 + horizon * 0.6);
    let ground = (sun_lux * up + e_sky) * p.ground_albedo / std::f32::consts::PI;
    SkyColors { zenith, horizon, ground }
}

pub struct SkyPass {
    pipeline: PipelineId,
    uniform: wgpu::Buffer,
}

impl SkyPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        let pipeline = cache.register(
            &PIPELINE,
            super::fullscreen(HDR_FORMAT),
        );
        let uniform = super::params_uniform(device, "sky::params");
        SkyPass { pipeline, uniform }
    }

    pub fn record(
        &self,
        f: &mut Frame,
        targets: &Targets,
        p: &SkyParams,
    ) -> bool {
        let params = [if p.sun_disc { 1.0f32 } else { 0.0 }, 1.0, 0.0, 0.0];
        f.queue.write_buffer(&self.uniform, 0, bytemuck::cast_slice(&params));
        let g0 = super::bind_group(f.device, "sky::frame", f.cache.layout(self.pipeline, 0), &[f.view.as_entire_binding(), self.uniform.as_entire_binding()]);
        let depth = [wgpu::BindingResource::TextureView(&targets.depth.view)];
        let g1 = super::bind_group(f.device, "sky::depth", f.cache.layout(self.pipeline, 1), &depth);
        let Some(pipeline) = f.cache.get_render(self.pipeline) else { return false };
        let mut pass = f.fullscreen_pass("sky", &targets.hdr.view, wgpu::LoadOp::Load);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &g0, &[]);
        pass.set_bind_group(1, &g1, &[]);
        pass.draw(0..3, 0..1);
        true
    }
}
