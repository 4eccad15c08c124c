//! What one frame is rendered from: the camera, the sun and moon, the light and the exposure, all
//! derived from the preset on the CPU, and the `View` uniform that carries them to the GPU.

use glam::{Mat3, Mat4, Vec3};

use super::passes::{Outcome, Skip};
use super::pipelines::PipelineCache;
use super::PassRun;
use crate::gpu::{GpuTimer, PassTiming};
use crate::scene::camera::Camera;
use crate::settings::preset::{ExposureMode, Preset};
use crate::scene::atmosphere::Atmosphere;
use crate::scene::moon::{self, MoonState};
use crate::scene::sun;

crate::uniform! {
    /// Mirrors `View` in shaders/lib/view.wgsl.
    pub struct ViewGpu {
        pub clip_from_world: [[f32; 4]; 4],
        pub world_from_clip: [[f32; 4]; 4],
        pub view_from_world: [[f32; 4]; 4],
        pub prev_clip_from_world: [[f32; 4]; 4],
        pub celestial_from_world: [[f32; 4]; 4],
        pub camera_pos: [f32; 4],
        pub viewport: [f32; 4],
        pub dir_to_sun: [f32; 4],
        pub sun_top: [f32; 4],
        pub dir_to_moon: [f32; 4],
        pub moon_top: [f32; 4],
        pub light_dir: [f32; 4],
        pub light_illuminance: [f32; 4],
        pub near_far: [f32; 4],
        pub sky: [f32; 4],
    }
}

impl ViewGpu {
    /// This view with the world mirrored about the horizontal plane y = `level`, rendered at
    /// `width`×`height`: what a still surface at that level reflects, pixel for pixel, with the
    /// eye mirrored below it. Lights and the sky stay as they are.
    pub fn mirrored(&self, level: f32, width: u32, height: u32) -> ViewGpu {
        let m = Mat4::from_translation(Vec3::new(0.0, 2.0 * level, 0.0)) * Mat4::from_scale(Vec3::new(1.0, -1.0, 1.0));
        let mirror = |a: &[[f32; 4]; 4]| (Mat4::from_cols_array_2d(a) * m).to_cols_array_2d();
        let mut v = *self;
        v.clip_from_world = mirror(&self.clip_from_world);
        // The mirror is its own inverse.
        v.world_from_clip = (m * Mat4::from_cols_array_2d(&self.world_from_clip)).to_cols_array_2d();
        v.view_from_world = mirror(&self.view_from_world);
        v.prev_clip_from_world = mirror(&self.prev_clip_from_world);
        v.camera_pos[1] = 2.0 * level - self.camera_pos[1];
        v.viewport = [width as f32, height as f32, 1.0 / width.max(1) as f32, 1.0 / height.max(1) as f32];
        v
    }
}

/// Which body lights the scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum LightSource {
    Sun,
    Moon,
    None,
}

/// Everything the passes need to know about the frame, in physical units.
#[derive(Clone, Debug)]
pub struct FrameSetup {
    pub width: u32,
    pub height: u32,
    pub camera: Camera,
    pub dir_to_sun: Vec3,
    /// Sun illuminance above the atmosphere (lux, tint applied).
    pub sun_top: Vec3,
    /// Sunlight at the scene on a surface facing the sun (lux, linear RGB).
    pub sun_lux: Vec3,
    pub sun_visible: f32,
    pub moon: MoonState,
    /// Moonlight above the atmosphere (lux, phase applied).
    pub moon_top: Vec3,
    pub moon_lux: Vec3,
    /// The directional light: the sun by day, the moon by night.
    pub light: LightSource,
    pub light_dir: Vec3,
    pub light_lux: Vec3,
    /// Average sky luminance estimated on the CPU (cd/m^2), for exposure.
    pub sky_luminance: f32,
    pub celestial_from_world: Mat3,
    /// Exposure value at ISO 100 actually used.
    pub ev100: f32,
    /// Multiplier from physical radiance (cd/m^2) to the HDR target's pre-exposed values.
    pub pre_exposure: f32,
    pub time_s: f32,
    pub frame_index: u32,
    pub prev_clip_from_world: Mat4,
}

impl FrameSetup {
    pub fn new(p: &Preset, width: u32, height: u32) -> FrameSetup {
        FrameSetup::lit_by(p, width, height, None)
    }

    /// The frame's setup with `hdri` the map `passes.sky.hdri` names (None: the physical sky,
    /// whatever the preset says). The map's light, extracted or set by hand, becomes the sun:
    /// the directional light, its shadows and what the clouds are lit by; the rest of the map
    /// is the sky the exposure meters.
    pub fn lit_by(p: &Preset, width: u32, height: u32, hdri: Option<&crate::scene::hdri::HdriMap>) -> FrameSetup {
        let mut setup = FrameSetup::physical(p, width, height);
        let (Some(h), Some(map)) = (&p.passes.sky.hdri, hdri) else { return setup };
        use crate::settings::passes::HdriLight;
        let light = match h.light {
            HdriLight::Extract => map.light.map(|l| (crate::scene::hdri::to_world(l.dir, h.rotation_deg), l.rgb_sr * h.intensity)),
            HdriLight::Manual => {
                let (az, el) = (h.light_azimuth_deg.to_radians(), h.light_elevation_deg.to_radians());
                let in_map = Vec3::new(el.cos() * az.sin(), el.sin(), -el.cos() * az.cos());
                Some((crate::scene::hdri::to_world(in_map, h.rotation_deg), Vec3::from(h.light_color) * h.light_illuminance_lux))
            }
            HdriLight::Sky => Some((setup.light_dir, setup.light_lux)).filter(|_| setup.light != LightSource::None),
            HdriLight::None => None,
        };
        let sky_e = match (h.light, &map.light) {
            (HdriLight::Extract, Some(_)) => map.horizontal_irradiance_without_light,
            _ => map.horizontal_irradiance,
        } * h.intensity;
        if h.light != HdriLight::Sky {
            // The map's light is the sun (the lanterns and clouds follow it); no moon.
            let (dir, lux) = light.unwrap_or((Vec3::Y, Vec3::ZERO));
            let up = lux.max_element() > 0.0 && dir.y > -0.05;
            setup.dir_to_sun = dir;
            setup.sun_top = lux;
            setup.sun_lux = if up { lux } else { Vec3::ZERO };
            setup.sun_visible = if up { 1.0 } else { 0.0 };
            setup.moon_top = Vec3::ZERO;
            setup.moon_lux = Vec3::ZERO;
            (setup.light, setup.light_dir, setup.light_lux) = if up { (LightSource::Sun, dir, lux) } else { (LightSource::None, Vec3::Y, Vec3::ZERO) };
        }
        setup.sky_luminance = sky_e / std::f32::consts::PI;
        if p.exposure.mode == ExposureMode::Auto {
            let elevation = setup.dir_to_sun.y.clamp(-1.0, 1.0).asin().to_degrees();
            let local = crate::render::passes::lanterns::meter_lux(&p.passes.lanterns, elevation, setup.camera.position);
            setup.ev100 = auto_ev100(setup.light_dir, setup.light_lux, setup.sky_luminance, local) - p.exposure.compensation_ev;
            setup.pre_exposure = pre_exposure(setup.ev100);
        }
        setup
    }

    /// The setup under the physical sky: the sun and moon from the ephemerides, through the
    /// atmosphere and the clouds.
    fn physical(p: &Preset, width: u32, height: u32) -> FrameSetup {
        let camera = Camera::from_params(&p.camera, width, height);
        let atmosphere = Atmosphere::from_params(&p.passes.sky);
        let cam_km = (camera.position.y * 1e-3).max(0.0005);
        let at_scene = |dir: Vec3| atmosphere.transmittance(atmosphere.ground_radius + cam_km, dir.y, 64);
        let dir = sun::dir_to_sun(&p.time);
        let sun_top = Vec3::from(p.sun.tint) * p.sun.illuminance_lux;
        let sun_visible = sun::disc_visible(dir);
        let sun_lux = at_scene(dir) * sun_top * sun_visible;
        let moon = moon::moon_state(&p.time);
        let moon_top = Vec3::from(p.moon.tint) * p.moon.illuminance_lux * moon::relative_brightness(moon.phase_angle);
        let moon_lux = at_scene(moon.dir) * moon_top * sun::disc_above_horizon(moon.dir, moon::MOON_ANGULAR_RADIUS);
        let through_clouds = |d: Vec3| crate::render::passes::clouds::light_through_clouds(&p.passes.clouds, d);
        let sun_lux = sun_lux * through_clouds(dir);
        let moon_lux_clear = moon_lux;
        let moon_lux = moon_lux * through_clouds(moon.dir);
        let (light, light_dir, light_lux) = if sun_lux.max_element() >= moon_lux.max_element() && sun_lux.max_element() > 0.0 {
            (LightSource::Sun, dir, sun_lux)
        } else if moon_lux.max_element() > 0.0 {
            (LightSource::Moon, moon.dir, moon_lux)
        } else {
            (LightSource::None, Vec3::Y, Vec3::ZERO)
        };
        let sky_luminance =
            (estimate_sky_luminance(&atmosphere, cam_km, &[(dir, sun_top), (moon.dir, moon_top)]) + p.passes.sky.airglow * 0.7) * p.passes.sky.intensity;
        let lum = |c: Vec3| c.dot(Vec3::new(0.2126, 0.7152, 0.0722));
        let above = lum(at_scene(dir) * sun_top * sun_visible) * dir.y.max(0.0) + lum(moon_lux_clear) * moon.dir.y.max(0.0);
        let sky_luminance = crate::render::passes::clouds::sky_under_clouds(&p.passes.clouds, sky_luminance, above);
        let ev100 = match p.exposure.mode {
            ExposureMode::Manual => p.exposure.ev100,
            ExposureMode::Auto => {
                let elevation = dir.y.clamp(-1.0, 1.0).asin().to_degrees();
                let local = crate::render::passes::lanterns::meter_lux(&p.passes.lanterns, elevation, camera.position);
                auto_ev100(light_dir, light_lux, sky_luminance, local)
            }
        } - p.exposure.compensation_ev;
        let clip = camera.clip_from_world();
        FrameSetup {
            width: width.max(1),
            height: height.max(1),
            camera,
            dir_to_sun: dir,
            sun_top,
            sun_lux,
            sun_visible,
            moon,
            moon_top,
            moon_lux,
            light,
            light_dir,
            light_lux,
            sky_luminance,
            celestial_from_world: sun::celestial_from_world(&p.time),
            ev100,
            pre_exposure: pre_exposure(ev100),
            time_s: p.time.hour * 3600.0,
            frame_index: 0,
            prev_clip_from_world: clip,
        }
    }

    pub fn view_gpu(&self, p: &Preset) -> ViewGpu {
        let clip_from_world = self.camera.clip_from_world();
        let v4 = |v: Vec3, w: f32| [v.x, v.y, v.z, w];
        let pixel_angle = 2.0 * (self.camera.fov_y_rad * 0.5).tan() / self.height as f32;
        let light_kind = match self.light {
            LightSource::None => 0.0,
            LightSource::Sun => 1.0,
            LightSource::Moon => 2.0,
        };
        ViewGpu {
            clip_from_world: clip_from_world.to_cols_array_2d(),
            world_from_clip: clip_from_world.inverse().to_cols_array_2d(),
            view_from_world: self.camera.view_from_world.to_cols_array_2d(),
            prev_clip_from_world: self.prev_clip_from_world.to_cols_array_2d(),
            celestial_from_world: Mat4::from_mat3(self.celestial_from_world).to_cols_array_2d(),
            camera_pos: v4(self.camera.position, self.pre_exposure),
            viewport: [self.width as f32, self.height as f32, 1.0 / self.width as f32, 1.0 / self.height as f32],
            dir_to_sun: v4(self.dir_to_sun, sun::SUN_ANGULAR_RADIUS * p.sun.disc_scale),
            sun_top: v4(self.sun_top, self.sun_visible),
            dir_to_moon: v4(self.moon.dir, moon::MOON_ANGULAR_RADIUS * p.moon.disc_scale),
            moon_top: v4(self.moon_top, self.moon.illuminated),
            light_dir: v4(self.light_dir, light_kind),
            light_illuminance: v4(self.light_lux, 0.0),
            near_far: [self.camera.near_m, self.camera.far_m, self.time_s, self.frame_index as f32],
            sky: [p.passes.sky.stars, pixel_angle, p.moon.albedo, p.passes.sky.airglow],
        }
    }

    pub fn clip_from_world(&self) -> Mat4 {
        self.camera.clip_from_world()
    }

    /// The sun's elevation above the horizon, degrees.
    pub fn sun_elevation_deg(&self) -> f32 {
        self.dir_to_sun.y.clamp(-1.0, 1.0).asin().to_degrees()
    }
}

/// Average sky luminance (cd/m^2) from the zenith and four directions 10 degrees above the
/// horizon, single scattering with a multiple-scattering factor, for each light.
pub fn estimate_sky_luminance(a: &Atmosphere, cam_km: f32, lights: &[(Vec3, Vec3)]) -> f32 {
    let lum = |c: Vec3| c.dot(Vec3::new(0.2126, 0.7152, 0.0722));
    let e = 10f32.to_radians();
    let dirs = [
        Vec3::Y,
        Vec3::new(e.cos(), e.sin(), 0.0),
        Vec3::new(-e.cos(), e.sin(), 0.0),
        Vec3::new(0.0, e.sin(), e.cos()),
        Vec3::new(0.0, e.sin(), -e.cos()),
    ];
    let mut total = 0.0;
    for d in dirs {
        for &(l, e_top) in lights {
            total += lum(a.sky_luminance(cam_km, d, l, e_top, 12));
        }
    }
    total / dirs.len() as f32
}

/// Exposure scale for an EV100 (Lagarde & de Rousiers 2014: saturation-based, q = 0.65).
impl FrameSetup {
    /// Meters the scene's glTF point and spot lights too (automatic exposure only): the
    /// exposure is the one [`FrameSetup::lit_by`] gives with their light added to the lanterns'.
    pub fn meter_scene_lights(&mut self, p: &Preset, lights: &[crate::scene::mesh::LightData]) {
        if p.exposure.mode != ExposureMode::Auto || lights.is_empty() {
            return;
        }
        let elevation = self.dir_to_sun.y.clamp(-1.0, 1.0).asin().to_degrees();
        let lanterns = &p.passes.lanterns;
        let local = crate::render::passes::lanterns::meter_lux(lanterns, elevation, self.camera.position)
            + crate::render::passes::lanterns::meter_scene_lights(lanterns, elevation, lights, self.camera.position);
        self.ev100 = auto_ev100(self.light_dir, self.light_lux, self.sky_luminance, local) - p.exposure.compensation_ev;
        self.pre_exposure = pre_exposure(self.ev100);
    }
}

pub fn pre_exposure(ev100: f32) -> f32 {
    1.0 / (1.2 * 2f32.powf(ev100))
}

/// EV100 from an estimate of the frame's average luminance (reflected-light meter, K = 12.5),
/// with dim scenes exposed darker than mid-grey so night still reads as night: up to three
/// stops darker for a moonlit scene, which spans the ~1e5 between noon and moonlight.
/// `local_lux` is what lit lanterns add (see `lanterns::meter_lux`).
pub fn auto_ev100(light_dir: Vec3, light_lux: Vec3, sky_luminance: f32, local_lux: f32) -> f32 {
    let lum = |c: Vec3| c.dot(Vec3::new(0.2126, 0.7152, 0.0722));
    let e_direct = lum(light_lux) * light_dir.y.max(0.0).sqrt() * 0.6;
    let e_total = e_direct + std::f32::consts::PI * sky_luminance + local_lux;
    let l_avg = 0.18 * e_total / std::f32::consts::PI + 0.3 * sky_luminance;
    dim_scene_bias((l_avg.max(1e-7) * 100.0 / 12.5).log2())
}

/// A metered EV100 as exposed: half a stop under (photographers keep the sky in sunlit
/// scenes) and up to three stops darker as the scene dims, so night still reads as night.
pub fn dim_scene_bias(ev: f32) -> f32 {
    (ev - 0.5 + 0.2 * (10.0 - ev).clamp(0.0, 15.0)).clamp(-10.0, 20.0)
}

/// What every pass records with: the device, the pipelines, this frame's `View` uniform, the
/// command encoder and the GPU timer; and the frame's log of what ran and why.
pub struct Frame<'a> {
    pub device: &'a wgpu::Device,
    pub queue: &'a wgpu::Queue,
    pub cache: &'a PipelineCache,
    /// The `View` uniform (shaders/lib/view.wgsl) of this frame.
    pub view: &'a wgpu::Buffer,
    pub enc: wgpu::CommandEncoder,
    pub timer: &'a mut GpuTimer,
    log: Vec<PassRun>,
    /// Submit and wait after every pass that recorded (see [`Frame::sliced`]).
    slice: bool,
    /// Set from another thread when this frame is no longer wanted (see [`Frame::cancelled_by`]).
    cancel: Option<&'a std::sync::atomic::AtomicBool>,
    /// Whether a pass was skipped because the frame was cancelled.
    pub cancelled: bool,
    /// A probe's frame ends after this pass, so its output holds what the probed shader wrote.
    stop_after: Option<&'static str>,
    stopped: bool,
    /// CPU time passes spent doing their work in the device's place, by pass (ms): counted in
    /// the pass's time (see [`Frame::host_time`]).
    host: Vec<(&'static str, f64)>,
}

impl<'a> Frame<'a> {
    /// A new frame's encoder, its timer started.
    pub fn begin(device: &'a wgpu::Device, queue: &'a wgpu::Queue, cache: &'a PipelineCache, view: &'a wgpu::Buffer, timer: &'a mut GpuTimer) -> Frame<'a> {
        timer.begin_frame();
        let enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        Frame { device, queue, cache, view, enc, timer, log: Vec::new(), slice: false, cancel: None, cancelled: false, stop_after: None, stopped: false, host: Vec::new() }
    }

    /// Submits each pass on its own and waits for it before the next is recorded. On a
    /// one-queue adapter another thread's submission (the workbench's paint) then waits behind
    /// one pass, not behind the whole frame. The image is the same either way.
    pub fn sliced(mut self, on: bool) -> Self {
        self.slice = on;
        self
    }

    /// Once `flag` is set, the passes not yet recorded skip (a frame nobody waits for any more
    /// ends at the next pass boundary); the frame says so in [`Frame::cancelled`].
    pub fn cancelled_by(mut self, flag: Option<&'a std::sync::atomic::AtomicBool>) -> Self {
        self.cancel = flag;
        self
    }

    /// Ends the frame after pass `name` has recorded (the passes after it skip).
    pub fn stop_after(mut self, name: Option<&'static str>) -> Self {
        self.stop_after = name;
        self
    }

    fn flush(&mut self) {
        let next = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        let done = std::mem::replace(&mut self.enc, next);
        self.queue.submit([done.finish()]);
        // A lost device shows up again at the frame's end, where it is reported.
        let _ = crate::gpu::wait_for_queue(self.device, self.queue);
    }

    /// Pass `name` of the recipe: records it when `gate` lets it (handing it what the gate
    /// carries), logs what happened — ran and why, reused, or skipped and why — and returns
    /// its output. The one place a pass's run is decided and explained.
    pub fn pass<G, T>(&mut self, name: &'static str, gate: Result<G, Skip>, record: impl FnOnce(&mut Self, G) -> Outcome<T>) -> Option<T> {
        let gate = match self.cancel.is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed)) {
            true => {
                self.cancelled = true;
                Err(Skip("cancelled: a newer frame was asked for".into()))
            }
            false if self.stopped => Err(Skip(format!("the probe ends the frame after `{}`", self.stop_after.unwrap_or_default()).into())),
            false => gate,
        };
        match gate.and_then(|g| record(self, g)) {
            Ok(done) => {
                self.log.push(PassRun { name, ran: done.recorded, reason: done.why.to_owned(), gpu_ms: None });
                if done.recorded && self.stop_after == Some(name) {
                    self.stopped = true;
                }
                if self.slice && done.recorded {
                    self.flush();
                }
                Some(done.out)
            }
            Err(Skip(why)) => {
                self.log.push(PassRun { name, ran: false, reason: why.into_owned(), gpu_ms: None });
                None
            }
        }
    }

    /// A timed render pass that draws one full-screen triangle into `target`.
    pub fn fullscreen_pass(&mut self, name: &'static str, target: &wgpu::TextureView, load: wgpu::LoadOp<wgpu::Color>) -> wgpu::RenderPass<'_> {
        super::passes::fullscreen_pass(&mut self.enc, name, target, load, self.timer.render_pass(name))
    }

    /// [`Self::fullscreen_pass`] shading only over the surfaces of `depth` (see
    /// [`super::passes::fullscreen_over_surfaces`]).
    pub fn fullscreen_pass_over(&mut self, name: &'static str, target: &wgpu::TextureView, load: wgpu::LoadOp<wgpu::Color>, depth: &wgpu::TextureView) -> wgpu::RenderPass<'_> {
        super::passes::fullscreen_pass_with_depth(&mut self.enc, name, target, load, Some(depth), self.timer.render_pass(name))
    }

    /// Submits the frame, waits for it, and returns the log with each pass's GPU time (the
    /// sum of every wgpu pass recorded under its name).
    pub fn finish(mut self) -> Vec<PassRun> {
        let mut log = std::mem::take(&mut self.log);
        let timings = self.finish_timings();
        for r in log.iter_mut() {
            let ms: Vec<f64> = timings.iter().filter(|t| t.name == r.name).filter_map(|t| t.gpu_ms).collect();
            r.gpu_ms = (!ms.is_empty()).then(|| ms.iter().sum());
        }
        log
    }

    /// Adds `ms` of CPU time to pass `name`'s time: work it did on the CPU where the device
    /// would otherwise have done it (the ocean's transform on a CPU adapter), so that its time
    /// stays what the frame pays for it.
    pub fn host_time(&mut self, name: &'static str, ms: f64) {
        self.host.push((name, ms));
    }

    /// Submits the frame, waits for it, and returns the timer's readings, each pass's with the
    /// CPU time it spent in the device's place ([`Frame::host_time`]). Without timestamps
    /// every time stays unknown.
    pub fn finish_timings(self) -> Vec<PassTiming> {
        let Frame { mut enc, timer, device, queue, host, .. } = self;
        let resolved = timer.resolve(device, &mut enc);
        queue.submit([enc.finish()]);
        let mut timings = timer.read(device, queue, resolved);
        for (name, ms) in host {
            if let Some(t) = timings.iter_mut().find(|t| t.name == name && t.gpu_ms.is_some()) {
                t.gpu_ms = t.gpu_ms.map(|g| g + ms);
            }
        }
        timings
    }
}
