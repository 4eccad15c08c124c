//! What one frame is rendered from: the camera, the sun, the sky colours and the exposure, all
//! derived from the preset on the CPU, and the `View` uniform that carries them to the GPU.

use glam::{Mat4, Vec3};

use super::passes::sky::{sky_colors, SkyColors};
use super::pipelines::PipelineCache;
use crate::gpu::GpuTimer;
use crate::scene::camera::Camera;
use crate::scene::preset::{ExposureMode, Preset};
use crate::scene::sun;

/// Mirrors `View` in shaders/lib/view.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ViewGpu {
    pub clip_from_world: [[f32; 4]; 4],
    pub world_from_clip: [[f32; 4]; 4],
    pub view_from_world: [[f32; 4]; 4],
    pub camera_pos: [f32; 4],
    pub viewport: [f32; 4],
    pub dir_to_sun: [f32; 4],
    pub sun_illuminance: [f32; 4],
    pub sky_zenith: [f32; 4],
    pub sky_horizon: [f32; 4],
    pub ground_radiance: [f32; 4],
    pub near_far: [f32; 4],
}

/// Everything the passes need to know about the frame, in physical units.
#[derive(Clone, Debug)]
pub struct FrameSetup {
    pub width: u32,
    pub height: u32,
    pub camera: Camera,
    pub dir_to_sun: Vec3,
    /// Sunlight at the ground, lux (linear RGB), on a surface facing the sun.
    pub sun_lux: Vec3,
    pub sun_visible: f32,
    pub sky: SkyColors,
    /// Exposure value at ISO 100 actually used.
    pub ev100: f32,
    /// Multiplier from physical radiance (cd/m^2) to the HDR target's pre-exposed values.
    pub pre_exposure: f32,
    pub time_s: f32,
    pub frame_index: u32,
}

impl FrameSetup {
    pub fn new(p: &Preset, width: u32, height: u32) -> FrameSetup {
        let camera = Camera::from_params(&p.camera, width, height);
        let dir = sun::dir_to_sun(&p.time);
        let (sun_lux, visible) = sun::sun_at_ground(&p.sun, dir);
        let sky = sky_colors(dir, sun_lux, &p.passes.sky);
        let ev100 = match p.exposure.mode {
            ExposureMode::Manual => p.exposure.ev100,
            ExposureMode::Auto => auto_ev100(dir, sun_lux, &sky),
        } - p.exposure.compensation_ev;
        FrameSetup {
            width: width.max(1),
            height: height.max(1),
            camera,
            dir_to_sun: dir,
            sun_lux,
            sun_visible: visible,
            sky,
            ev100,
            pre_exposure: pre_exposure(ev100),
            time_s: p.time.hour * 3600.0,
            frame_index: 0,
        }
    }

    pub fn view_gpu(&self, sun_disc_scale: f32) -> ViewGpu {
        let clip_from_world = self.camera.clip_from_world();
        let v4 = |v: Vec3, w: f32| [v.x, v.y, v.z, w];
        ViewGpu {
            clip_from_world: clip_from_world.to_cols_array_2d(),
            world_from_clip: clip_from_world.inverse().to_cols_array_2d(),
            view_from_world: self.camera.view_from_world.to_cols_array_2d(),
            camera_pos: v4(self.camera.position, self.pre_exposure),
            viewport: [self.width as f32, self.height as f32, 1.0 / self.width as f32, 1.0 / self.height as f32],
            dir_to_sun: v4(self.dir_to_sun, sun::SUN_ANGULAR_RADIUS * sun_disc_scale),
            sun_illuminance: v4(self.sun_lux, self.sun_visible),
            sky_zenith: v4(self.sky.zenith, 0.0),
            sky_horizon: v4(self.sky.horizon, 0.0),
            ground_radiance: v4(self.sky.ground, 0.0),
            near_far: [self.camera.near_m, self.camera.far_m, self.time_s, self.frame_index as f32],
        }
    }

    pub fn clip_from_world(&self) -> Mat4 {
        self.camera.clip_from_world()
    }
}

/// Exposure scale for an EV100 (Lagarde & de Rousiers 2014: saturation-based, q = 0.65).
pub fn pre_exposure(ev100: f32) -> f32 {
    1.0 / (1.2 * 2f32.powf(ev100))
}

/// EV100 from an estimate of the frame's average luminance (reflected-light meter, K = 12.5),
/// with dim scenes exposed darker than mid-grey so night still reads as night.
pub fn auto_ev100(dir_to_sun: Vec3, sun_lux: Vec3, sky: &SkyColors) -> f32 {
    let lum = |c: Vec3| c.dot(Vec3::new(0.2126, 0.7152, 0.0722));
    let sky_l = lum(sky.zenith * 0.4 + sky.horizon * 0.6);
    let e_sun = lum(sun_lux) * dir_to_sun.y.max(0.0).sqrt() * 0.6;
    let e_total = e_sun + std::f32::consts::PI * sky_l;
    let l_avg = 0.18 * e_total / std::f32::consts::PI + 0.3 * sky_l;
    let ev = (l_avg.max(1e-6) * 100.0 / 12.5).log2();
    let dim = (10.0 - ev).max(0.0);
    // -0.5 EV: photographers meter sunlit scenes slightly under mid-grey to keep the sky.
    (ev - 0.5 + 0.45 * dim).clamp(-8.0, 18.0)
}

/// What every pass records with: the device, the pipelines, this frame's `View` uniform, the
/// command encoder and the GPU timer.
pub struct Frame<'a> {
    pub device: &'a wgpu::Device,
    pub queue: &'a wgpu::Queue,
    pub cache: &'a PipelineCache,
    /// The `View` uniform (shaders/lib/view.wgsl) of this frame.
    pub view: &'a wgpu::Buffer,
    pub enc: wgpu::CommandEncoder,
    pub timer: &'a mut GpuTimer,
}

impl Frame<'_> {
    /// A timed render pass that draws one full-screen triangle into `target`.
    pub fn fullscreen_pass(&mut self, name: &'static str, target: &wgpu::TextureView, load: wgpu::LoadOp<wgpu::Color>) -> wgpu::RenderPass<'_> {
        super::passes::fullscreen_pass(&mut self.enc, name, target, load, self.timer.render_pass(name))
    }
}
