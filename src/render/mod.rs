//! The renderer. `Renderer::render_frame` is THE RECIPE: every pass of the frame, in order,
//! with its inputs and outputs; a pass the preset does not need records nothing.

pub mod blue_noise;
pub mod brdf;
pub mod frame;
pub mod passes;
pub mod pipelines;
pub mod scene_gpu;
pub mod taps;
pub mod targets;

use std::path::Path;

use wgpu::util::DeviceExt;

use crate::gpu::{Gpu, GpuTimer};
use crate::scene::{Preset, SceneAssets};
use crate::shader::{ShaderError, ShaderLibrary};
use frame::{Frame, FrameSetup};
use pipelines::{PipelineCache, PipelineId, PipelineKind};
use scene_gpu::GpuScene;
use targets::Targets;
use taps::{TapImage, TapKind, TapPass, TapSource};

/// Depth convention: reverse-Z (1 near, 0 far), see shaders/lib/view.wgsl.
pub const REVERSE_Z: bool = true;
/// What the depth buffer clears to: the far plane under reverse-Z.
pub const DEPTH_CLEAR: f32 = 0.0;

/// What happened to one pass in one frame.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PassRun {
    pub name: &'static str,
    pub ran: bool,
    /// Why it ran or was skipped.
    pub reason: String,
    pub gpu_ms: Option<f64>,
}

/// The result of one frame.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FrameReport {
    pub width: u32,
    pub height: u32,
    pub passes: Vec<PassRun>,
    pub ev100: f32,
    pub sun_elevation_deg: f32,
    /// Which body was the directional light.
    pub light: frame::LightSource,
    pub cpu_ms: f64,
}

impl FrameReport {
    pub fn ran(&self) -> Vec<&'static str> {
        self.passes.iter().filter(|p| p.ran).map(|p| p.name).collect()
    }
}

pub struct Renderer {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub cache: PipelineCache,
    timer: GpuTimer,
    view_buffer: wgpu::Buffer,
    shadows: passes::shadows::ShadowsPass,
    pub lanterns: passes::lanterns::LanternsPass,
    gbuffer: passes::gbuffer::GBufferPass,
    ssao: passes::ssao::SsaoPass,
    lighting: passes::lighting::LightingPass,
    pub sky: passes::sky::SkyPass,
    pub environment: passes::environment::EnvironmentPass,
    pub clouds: passes::clouds::CloudsPass,
    volumetrics: passes::volumetrics::VolumetricsPass,
    pub ocean: passes::ocean::OceanPass,
    water: passes::water::WaterPass,
    pub particles: passes::particles::ParticlesPass,
    dof: passes::dof::DofPass,
    bloom: passes::bloom::BloomPass,
    flare: passes::flare::FlarePass,
    fxaa: passes::fxaa::FxaaPass,
    tonemap: passes::tonemap::TonemapPass,
    taps: TapPass,
    probe: Option<PipelineId>,
    phase_probe: Option<PipelineId>,
    targets: Option<Targets>,
    last: Option<FrameSetup>,
    /// Seconds of animation since the sequence started (particles, flicker): 1/60 s per frame.
    pub anim_time_s: f32,
    /// Simulation steps of 1/60 s each frame advances (default 1, so frame N is the same on
    /// every machine; the workbench sets it from the wall time between frames, 0 freezes).
    pub anim_steps: u32,
    /// Passes that ran in the last frame.
    last_ran: Vec<&'static str>,
}

fn frame_ran(r: &Renderer, pass: &str) -> bool {
    r.last_ran.contains(&pass)
}

/// What the environment capture depends on, as bits: a new capture only when it changes.
fn environment_key(v: &frame::ViewGpu, sky: &passes::sky::SkyPass, clouds: &passes::clouds::CloudsGpu, p: &crate::scene::preset::Passes) -> Vec<u32> {
    let _ = sky;
    let mut key: Vec<u32> = Vec::new();
    let mut push = |xs: &[f32]| key.extend(xs.iter().map(|x| x.to_bits()));
    push(&v.dir_to_sun);
    push(&v.sun_top);
    push(&v.dir_to_moon);
    push(&v.moon_top);
    push(&[v.camera_pos[1], v.camera_pos[3]]);
    let atmosphere = crate::scene::atmosphere::Atmosphere::from_params(&p.sky).gpu();
    push(bytemuck::cast_slice(&[atmosphere]));
    push(&[p.sky.intensity, if p.sky.quality == crate::scene::Quality::Low { 0.0 } else { 1.0 }]);
    if p.clouds.enabled {
        push(bytemuck::cast_slice(&[*clouds]));
    }
    key
}

impl Renderer {
    /// Loads the shader library from `shader_root` and builds every pipeline. Pipelines that
    /// fail to build are reported by [`Renderer::pipeline_errors`] and their passes skip.
    pub fn new(gpu: &Gpu, shader_root: &Path) -> Result<Renderer, ShaderError> {
        let device = gpu.device.clone();
        let queue = gpu.queue.clone();
        let mut cache = PipelineCache::new(device.clone(), ShaderLibrary::load(shader_root)?);
        let view_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("frame::view"),
            contents: bytemuck::bytes_of(&<frame::ViewGpu as bytemuck::Zeroable>::zeroed()),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        Ok(Renderer {
            shadows: passes::shadows::ShadowsPass::new(&device, &mut cache),
            lanterns: passes::lanterns::LanternsPass::new(&device, &mut cache),
            gbuffer: passes::gbuffer::GBufferPass::new(&device, &mut cache),
            ssao: passes::ssao::SsaoPass::new(&device, &mut cache),
            lighting: passes::lighting::LightingPass::new(&device, &mut cache),
            sky: passes::sky::SkyPass::new(&device, &mut cache),
            environment: passes::environment::EnvironmentPass::new(&device, &mut cache),
            clouds: passes::clouds::CloudsPass::new(&device, &queue, &mut cache),
            volumetrics: passes::volumetrics::VolumetricsPass::new(&device, &mut cache),
            ocean: passes::ocean::OceanPass::new(&device, &mut cache),
            water: passes::water::WaterPass::new(&device, &mut cache),
            particles: passes::particles::ParticlesPass::new(&device, &mut cache),
            dof: passes::dof::DofPass::new(&device, &mut cache),
            bloom: passes::bloom::BloomPass::new(&device, &mut cache),
            flare: passes::flare::FlarePass::new(&device, &mut cache),
            fxaa: passes::fxaa::FxaaPass::new(&device, &mut cache),
            tonemap: passes::tonemap::TonemapPass::new(&device, &mut cache),
            taps: TapPass::new(&device, &mut cache),
            timer: GpuTimer::new(&device, gpu.timestamps),
            probe: None,
            phase_probe: None,
            targets: None,
            last: None,
            last_ran: Vec::new(),
            anim_time_s: 0.0,
            anim_steps: 1,
            view_buffer,
            cache,
            device,
            queue,
        })
    }

    pub fn pipeline_errors(&self) -> Vec<(&'static str, &[ShaderError])> {
        self.cache.all_errors()
    }

    /// Uploads a preset's loaded assets with its material overrides.
    pub fn upload_scene(&self, assets: &SceneAssets, preset: &Preset) -> GpuScene {
        GpuScene::upload(&self.device, &self.queue, assets, self.cache.layout(self.gbuffer.pipeline, 1), &preset.materials)
    }

    /// Renders one frame of `preset` at `width`×`height` and waits for it.
    pub fn render_frame(&mut self, scene: &GpuScene, preset: &Preset, width: u32, height: u32) -> FrameReport {
        let t0 = std::time::Instant::now();
        let p = &preset.passes;
        let mut frame = FrameSetup::new(preset, width, height);
        if let Some(last) = &self.last {
            frame.frame_index = last.frame_index.wrapping_add(1);
            frame.prev_clip_from_world = last.clip_from_world();
        }
        let targets: &Targets = match &mut self.targets {
            Some(t) if t.width == frame.width && t.height == frame.height => t,
            slot => slot.insert(Targets::new(&self.device, frame.width, frame.height)),
        };
        let view_gpu = frame.view_gpu(preset);
        self.queue.write_buffer(&self.view_buffer, 0, bytemuck::bytes_of(&view_gpu));
        self.timer.begin_frame();
        let enc = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        let mut f = Frame { device: &self.device, queue: &self.queue, cache: &self.cache, view: &self.view_buffer, enc, timer: &mut self.timer };
        let mut runs = Vec::new();
        let mut run = |name: &'static str, ran: bool, why: &str| {
            let reason = if !ran && why.is_empty() { "its pipeline has not compiled".to_owned() } else { why.to_owned() };
            runs.push(PassRun { name, ran, reason, gpu_ms: None });
        };
        let atmosphere = crate::scene::atmosphere::Atmosphere::from_params(&p.sky);
        let clouds_gpu = passes::clouds::CloudsGpu::new(&p.clouds, &frame, &atmosphere, p.clouds.enabled);
        // Lighting reads the clouds' parameters (their shadow) before the clouds pass runs.
        self.queue.write_buffer(&self.clouds.uniform, 0, bytemuck::bytes_of(&clouds_gpu));

        // 1. sky LUTs: transmittance and multiple scattering (only when the atmosphere
        //    changed), sky view and aerial perspective; everything below that sees the sky reads them.
        let sky_needed = p.sky.enabled || p.sky.aerial_perspective || p.environment.enabled || p.clouds.enabled;
        let luts_ok = sky_needed && self.sky.prepare(&mut f, &p.sky);
        // 2. environment: the sky (and clouds) into cube maps for image-based light.
        let mut env_ok = false;
        if p.environment.enabled && luts_ok {
            let key = environment_key(&view_gpu, &self.sky, &clouds_gpu, p);
            let cover = passes::clouds::environment_cover(&p.clouds, &clouds_gpu, &atmosphere);
            match self.environment.record(&mut f, &p.environment, &self.sky, cover, key) {
                Ok(true) => {
                    env_ok = true;
                    run("environment", true, "the sky it captures changed");
                }
                Ok(false) => {
                    env_ok = true;
                    run("environment", false, "the sky it captured is unchanged; the maps are reused");
                }
                Err(()) => run("environment", false, ""),
            }
        } else {
            run("environment", false, if p.environment.enabled { "the sky LUTs are missing" } else { "passes.environment.enabled is false" });
        }
        // 2b. ocean: the FFT cascades at this time of day.
        if p.ocean.enabled {
            let ok = self.ocean.record(&mut f, &p.ocean, frame.time_s);
            run("ocean", ok, if ok { "passes.ocean.enabled" } else { "" });
        } else {
            run("ocean", false, "passes.ocean.enabled is false");
        }
        // 3. shadows: depth per cascade from the directional light (the sun, or the moon at night).
        let light_up = frame.light != frame::LightSource::None;
        let shadows_on = p.shadows.enabled && light_up;
        if shadows_on {
            let ok = self.shadows.record(&mut f, scene, &frame, &p.shadows);
            run("shadows", ok, if ok { "shadows enabled" } else { "" });
        } else {
            self.shadows.disable(f.queue);
            run("shadows", false, if p.shadows.enabled { "neither the sun nor the moon is above the horizon" } else { "passes.shadows.enabled is false" });
        }
        // 3b. lanterns: point lights at dusk and night; their cube shadows when stale.
        let sun_elevation = frame.dir_to_sun.y.clamp(-1.0, 1.0).asin().to_degrees();
        let lanterns_lit = passes::lanterns::lit(&p.lanterns, sun_elevation);
        let lanterns_gpu = passes::lanterns::gpu(&p.lanterns, lanterns_lit, self.anim_time_s);
        if lanterns_lit {
            let (ok, rendered) = self.lanterns.record(&mut f, scene, self.shadows.pipeline, &lanterns_gpu, &p.lanterns);
            let why = if rendered { "lit; cube shadows re-rendered (lights or scene changed)" } else { "lit; cube shadows unchanged, reused" };
            run("lanterns", ok, if ok { why } else { "" });
        } else {
            f.queue.write_buffer(&self.lanterns.uniform, 0, bytemuck::bytes_of(&lanterns_gpu));
            run("lanterns", false, if p.lanterns.enabled { "the sun is above passes.lanterns.lit_below_deg" } else { "passes.lanterns.enabled is false" });
        }
        // 4. gbuffer: materials into the G-buffer.
        let ok = self.gbuffer.record(&mut f, scene, targets, &p.gbuffer);
        run("gbuffer", ok, if ok { "always" } else { "" });
        // 4b. ssao: occlusion of the sky light from depth and normals.
        if p.ssao.enabled {
            let ok = self.ssao.record(&mut f, targets, preset.camera.fov_deg, &p.ssao);
            run("ssao", ok, if ok { "passes.ssao.enabled" } else { "" });
        } else {
            self.ssao.disable(&mut f);
            run("ssao", false, "passes.ssao.enabled is false");
        }
        // 5. lighting: directional light + image-based sky light into the HDR target.
        let env = if env_ok { &self.environment.maps } else { &self.environment.black };
        if p.clouds.enabled {
            // The weather map for the clouds' shadow (generated once).
            self.clouds.noise(&mut f);
        }
        let weather = self.clouds.weather_or_dummy();
        let clouds_in = (&self.clouds.uniform, weather.0, weather.1);
        let ok = self.lighting.record(&mut f, &self.shadows, shadows_on, env, self.environment.sampler(), clouds_in, self.ssao.output(), targets, &p.lighting, if p.particles.enabled { p.particles.snow_cover } else { 0.0 });
        run("lighting", ok, if ok { "always" } else { "" });
        // 5a. the lanterns' light, added where they are lit (timed as `lanterns`).
        if lanterns_lit && ok {
            self.lanterns.record_light(&mut f, targets, &self.shadows.sampler, &self.lighting.uniform);
        }
        // 5b. water: the ocean surface over the lit scene (before the sky's aerial perspective).
        if p.ocean.enabled {
            let env = if env_ok { &self.environment.maps } else { &self.environment.black };
            let ok = self.water.record(&mut f, targets, &self.ocean, &self.shadows, env, self.environment.sampler(), &p.water);
            run("water", ok, if ok { "the ocean is enabled" } else { "" });
        } else {
            run("water", false, "passes.ocean.enabled is false");
        }
        // 6. sky: the sky behind the geometry and aerial perspective over it.
        if p.sky.enabled || p.sky.aerial_perspective {
            let ok = luts_ok && self.sky.record(&mut f, targets, &p.sky);
            let why = if p.sky.enabled { "sky enabled" } else { "aerial perspective only (passes.sky.enabled is false)" };
            run("sky", ok, if ok { why } else { "" });
        } else if luts_ok {
            run("sky", true, "LUTs only, for the environment and clouds (background and aerial perspective off)");
        } else {
            run("sky", false, "passes.sky.enabled and aerial_perspective are false and nothing else needs the atmosphere");
        }
        // 7. clouds: marched and blended over the scene and sky.
        if p.clouds.enabled && luts_ok {
            let ok = self.clouds.record(&mut f, targets, &self.sky, &p.clouds, &clouds_gpu);
            run("clouds", ok, if ok { "clouds enabled" } else { "" });
        } else {
            self.clouds.reset_history();
            run("clouds", false, if p.clouds.enabled { "the sky LUTs are missing" } else { "passes.clouds.enabled is false" });
        }
        // 8. volumetrics: light shafts in the fog over everything.
        if p.volumetrics.enabled {
            let ambient = glam::Vec3::splat(frame.sky_luminance);
            let ok = self.volumetrics.record(&mut f, targets, &self.shadows, shadows_on, self.clouds.blue_noise(), ambient, frame.pre_exposure, &p.volumetrics);
            run("volumetrics", ok, if ok { "volumetrics enabled" } else { "" });
        } else {
            run("volumetrics", false, "passes.volumetrics.enabled is false");
        }
        // 8a. dof: the thin lens's blur of the HDR frame.
        if p.dof.enabled {
            let ok = self.dof.record(&mut f, targets, preset.camera.fov_deg, &p.dof);
            run("dof", ok, if ok { "passes.dof.enabled" } else { "" });
        } else {
            run("dof", false, "passes.dof.enabled is false");
        }
        // 8b. particles: snow and flames, simulated and drawn over the fogged, focused scene, each
        //     sprite blurred by its own circle of confusion (they are not in the depth buffer).
        if p.particles.enabled {
            let emitters: Vec<[f32; 4]> = if lanterns_lit {
                let n = (lanterns_gpu.params[0] as usize).min(passes::lanterns::MAX_LANTERNS);
                (0..n)
                    .map(|i| {
                        let l = lanterns_gpu.lights[i];
                        // The flame sits just below the light's centre.
                        [l[0], l[1] - 0.12, l[2], passes::lanterns::flame_strength(self.anim_time_s, i, p.lanterns.flicker)]
                    })
                    .collect()
            } else {
                Vec::new()
            };
            let mut g = passes::particles::sim_gpu(&p.particles, frame.camera.position, &emitters, frame.sky_luminance);
            if p.dof.enabled {
                g.lens = passes::dof::lens(&p.dof, preset.camera.fov_deg, frame.height);
                g.blur = [p.dof.max_coc_px, 1.0, 0.0, 0.0];
            }
            if g.counts[0] + g.counts[1] * g.counts[2] == 0 {
                run("particles", false, "nothing to simulate: snow is off and no flame burns (fire off or no lantern lit)");
            } else {
                let fog = self.volumetrics.march_target().filter(|_| p.volumetrics.enabled);
                let clock = (self.anim_time_s, self.anim_steps);
                let ok = self.particles.record(&mut f, targets, fog, (&self.lanterns.uniform, &self.shadows), g, clock, &p.particles);
                run("particles", ok, if ok { "passes.particles.enabled" } else { "" });
            }
        } else {
            run("particles", false, "passes.particles.enabled is false");
        }
        // 8c. bloom: the mip chain (or Gaussian) of the finished HDR frame.
        if p.bloom.enabled {
            let ok = self.bloom.record(&mut f, targets, &p.bloom);
            run("bloom", ok, if ok { "passes.bloom.enabled" } else { "" });
        } else {
            self.bloom.result = None;
            run("bloom", false, "passes.bloom.enabled is false");
        }
        // 8d. flare: ghosts of the bright sources, added after the bloom has read the frame.
        if p.flare.enabled {
            let clouds = self.clouds.march_targets().filter(|_| p.clouds.enabled && luts_ok).map(|(c, _)| c);
            let ok = self.flare.record(&mut f, targets, clouds, &self.lanterns.uniform, &p.flare);
            run("flare", ok, if ok { "passes.flare.enabled" } else { "" });
        } else {
            run("flare", false, "passes.flare.enabled is false");
        }
        // 9. tonemap: HDR to display.
        let bloom_in = self.bloom.result.map(|(norm, add)| (p.bloom.intensity, norm, add));
        let ok = self.tonemap.record(&mut f, targets, &p.tonemap, (self.bloom.output(), bloom_in));
        run("tonemap", ok, if ok { "always" } else { "" });
        // 10. fxaa: anti-aliasing of the display image (then the final image).
        if p.fxaa.enabled {
            let ok = self.fxaa.record(&mut f, targets, &p.fxaa);
            run("fxaa", ok, if ok { "passes.fxaa.enabled" } else { "" });
        } else {
            run("fxaa", false, "passes.fxaa.enabled is false");
        }

        let Frame { mut enc, timer, device, queue, .. } = f;
        let resolved = timer.resolve(device, &mut enc);
        queue.submit([enc.finish()]);
        let timings = timer.read(device, queue, resolved);
        for r in runs.iter_mut() {
            // A pass may record several wgpu passes under its name (LUTs, march, composite).
            let ms: Vec<f64> = timings.iter().filter(|t| t.name == r.name).filter_map(|t| t.gpu_ms).collect();
            r.gpu_ms = (!ms.is_empty()).then(|| ms.iter().sum());
        }
        let report = FrameReport {
            width: frame.width,
            height: frame.height,
            passes: runs,
            ev100: frame.ev100,
            sun_elevation_deg: frame.dir_to_sun.y.clamp(-1.0, 1.0).asin().to_degrees(),
            light: frame.light,
            cpu_ms: t0.elapsed().as_secs_f64() * 1e3,
        };
        self.last = Some(frame);
        self.last_ran = report.ran();
        self.anim_time_s += passes::particles::FRAME_DT * self.anim_steps as f32;
        report
    }

    /// Runs only the ocean pass (evolve, FFT, resolve) at time `t` and waits; returns its GPU
    /// time in ms when the adapter has timestamps. For the ocean benchmark and tests.
    pub fn ocean_step(&mut self, p: &crate::render::passes::OceanParams, t: f32) -> Result<Option<f64>, String> {
        self.timer.begin_frame();
        let enc = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("ocean_step") });
        let mut f = Frame { device: &self.device, queue: &self.queue, cache: &self.cache, view: &self.view_buffer, enc, timer: &mut self.timer };
        if !self.ocean.record(&mut f, p, t) {
            return Err("the ocean pipelines did not compile".into());
        }
        let Frame { mut enc, timer, device, queue, .. } = f;
        let resolved = timer.resolve(device, &mut enc);
        queue.submit([enc.finish()]);
        let timings = timer.read(device, queue, resolved);
        Ok(timings.iter().find(|t| t.name == "ocean").and_then(|t| t.gpu_ms))
    }

    /// Starts a new frame sequence: frame index 0 and no temporal history, so the next frame
    /// is the same for the same settings whatever was rendered before (jitter is per frame).
    pub fn restart_sequence(&mut self) {
        self.last = None;
        self.anim_time_s = 0.0;
        self.particles.reset();
        self.clouds.reset_history();
    }

    /// GPU memory held by the frame's render targets and the shadow map (bytes).
    pub fn target_bytes(&self) -> u64 {
        let shadows = self.shadows.map_target().map_or(0, |t| {
            let s = t.texture.size();
            s.width as u64 * s.height as u64 * s.depth_or_array_layers as u64 * 4
        });
        self.targets.as_ref().map_or(0, Targets::bytes) + shadows
    }

    /// Whether the last frame has tap `name` (shadow cascades exist only as many as were used).
    pub fn tap_exists(&self, name: &str) -> bool {
        match name.strip_prefix("shadows.cascade") {
            Some(i) => i.parse::<u32>().is_ok_and(|i| i < self.shadows.cascades().params[0] as u32),
            None => Self::tap_names().contains(&name),
        }
    }

    /// Names of every tap.
    pub fn tap_names() -> Vec<&'static str> {
        passes::PASSES.iter().flat_map(|p| p.taps.iter().copied()).collect()
    }

    /// Reads a tap of the last frame.
    pub fn read_tap(&self, name: &str) -> Result<TapImage, String> {
        let (targets, frame) = match (self.targets.as_ref(), self.last.as_ref()) {
            (Some(t), Some(f)) => (t, f),
            _ => return Err("no frame has been rendered yet".into()),
        };
        let (w, h) = (targets.width, targets.height);
        let depth_array;
        let shadow_array;
        let aerial_layer;
        let (source, kind, size) = match name {
            "gbuffer.albedo" => (TapSource::Color(&targets.albedo.view, 0), TapKind::Color, (w, h)),
            "gbuffer.normal" => (TapSource::Color(&targets.normal.view, 0), TapKind::Normal, (w, h)),
            "gbuffer.roughness" => (TapSource::Color(&targets.material.view, 1), TapKind::Data, (w, h)),
            "gbuffer.metalness" => (TapSource::Color(&targets.material.view, 2), TapKind::Data, (w, h)),
            "gbuffer.ao" => (TapSource::Color(&targets.albedo.view, 4), TapKind::Data, (w, h)),
            "gbuffer.emissive" => (TapSource::Color(&targets.emissive.view, 0), TapKind::Hdr, (w, h)),
            "gbuffer.depth" => {
                depth_array = targets.depth.array_view();
                let kind = TapKind::Depth { near: frame.camera.near_m, far: frame.camera.far_m };
                (TapSource::Depth(&depth_array, 0), kind, (w, h))
            }
            "ssao.raw" | "ssao.blurred" => {
                let (raw, blurred) = self.ssao.targets.as_ref().filter(|_| frame_ran(self, "ssao")).ok_or("the ssao pass did not run in the last frame")?;
                let t = if name == "ssao.raw" { raw } else { blurred };
                (TapSource::Color(&t.view, 1), TapKind::Data, (w, h))
            }
            "lighting.hdr" => (TapSource::Color(&targets.hdr.view, 0), TapKind::Hdr, (w, h)),
            "lighting.brdf_lut" => {
                let n = passes::lighting::BRDF_LUT_SIZE;
                (TapSource::Color(&self.lighting.brdf_lut_view, 0), TapKind::Data, (n, n))
            }
            "sky.transmittance" => (TapSource::Color(&self.sky.transmittance.view, 0), TapKind::Color, passes::sky::TRANSMITTANCE_SIZE),
            "sky.multiscatter" => {
                let n = passes::sky::MULTISCATTER_SIZE;
                (TapSource::Color(&self.sky.multiscatter.view, 0), TapKind::Hdr, (n, n))
            }
            "sky.view" => (TapSource::Color(&self.sky.sky_view.view, 0), TapKind::Hdr, passes::sky::SKY_VIEW_SIZE),
            "sky.aerial" => {
                aerial_layer = self.sky.aerial.layer_view(8);
                let n = passes::sky::AERIAL_SIZE;
                (TapSource::Color(&aerial_layer, 0), TapKind::Hdr, (n, n))
            }
            "clouds.transmittance" | "clouds.density" => {
                let (color, data) = self.clouds.march_targets().filter(|_| frame_ran(self, "clouds")).ok_or("the clouds pass did not run in the last frame")?;
                let (t, ch) = if name == "clouds.density" { (data, 1) } else { (color, 4) };
                (TapSource::Color(&t.view, ch), TapKind::Data, (t.texture.width(), t.texture.height()))
            }
            n if n.starts_with("ocean.") => {
                if !frame_ran(self, "ocean") {
                    return Err("the ocean pass did not run in the last frame".into());
                }
                return self.ocean_tap(n);
            }
            "clouds.weather" => {
                let noise = self.clouds.noise_ref().ok_or("the clouds have not been generated yet")?;
                (TapSource::Color(&noise.weather, 0), TapKind::Color, (256, 256))
            }
            n if n.starts_with("bloom.mip") => {
                let i: usize = n["bloom.mip".len()..].parse().map_err(|_| format!("unknown tap '{n}'"))?;
                let m = self.bloom.mips.get(i).filter(|_| frame_ran(self, "bloom")).ok_or_else(|| format!("tap '{n}' does not exist in this frame (bloom off or fewer levels)"))?;
                (TapSource::Color(&m.view, 0), TapKind::Hdr, (m.texture.width(), m.texture.height()))
            }
            "volumetrics.inscatter" | "volumetrics.transmittance" => {
                let t = self.volumetrics.march_target().filter(|_| frame_ran(self, "volumetrics")).ok_or("the volumetrics pass did not run in the last frame")?;
                let ch = if name == "volumetrics.transmittance" { 4 } else { 0 };
                let kind = if ch == 4 { TapKind::Data } else { TapKind::Hdr };
                (TapSource::Color(&t.view, ch), kind, (t.texture.width(), t.texture.height()))
            }
            "dof.coc" => {
                let (coc, _, _) = self.dof.targets.as_ref().filter(|_| frame_ran(self, "dof")).ok_or("the dof pass did not run in the last frame")?;
                (TapSource::Color(&coc.view, 1), TapKind::Data, (w, h))
            }
            n if n.starts_with("lanterns.face") => {
                let i: u32 = n["lanterns.face".len()..].parse().ok().filter(|&i| i < 6).ok_or_else(|| format!("unknown tap '{n}'"))?;
                let map = self.lanterns.map_target().filter(|_| frame_ran(self, "lanterns") || self.lanterns.renders > 0).ok_or("the lanterns have no shadows (not lit, or shadows off)")?;
                shadow_array = map.array_view();
                let s = map.texture.width();
                (TapSource::Depth(&shadow_array, i), TapKind::ShadowDepth, (s, s))
            }
            "tonemap.ldr" => (TapSource::Color(&targets.ldr.view, 0), TapKind::Color, (w, h)),
            "fxaa.ldr" => {
                let t = self.fxaa.target.as_ref().filter(|_| frame_ran(self, "fxaa")).ok_or("the fxaa pass did not run in the last frame")?;
                (TapSource::Color(&t.view, 0), TapKind::Color, (w, h))
            }
            n if n.starts_with("shadows.cascade") => {
                let i: u32 = n["shadows.cascade".len()..].parse().map_err(|_| format!("unknown tap '{n}'"))?;
                let count = self.shadows.cascades().params[0] as u32;
                let map = self.shadows.map_target().filter(|_| i < count).ok_or_else(|| {
                    format!("tap '{n}' does not exist in this frame (the frame has {count} shadow cascades)")
                })?;
                shadow_array = map.array_view();
                let s = map.texture.width();
                (TapSource::Depth(&shadow_array, i), TapKind::ShadowDepth, (s, s))
            }
            other => {
                return Err(format!("unknown tap '{other}'; taps are: {}", Self::tap_names().join(", ")));
            }
        };
        let rgba = self.taps.read(&self.device, &self.queue, &self.cache, source, size.0, size.1)?;
        Ok(TapImage { name: name.to_owned(), kind, width: size.0, height: size.1, rgba })
    }

    /// A tap of the ocean's textures as the last ocean step left them (also after
    /// [`Renderer::ocean_step`], which renders no frame).
    pub fn ocean_tap(&self, n: &str) -> Result<TapImage, String> {
        let size = self.ocean.size().ok_or("the ocean has not run")? as u32;
        let (disp, deriv) = self.ocean.textures().ok_or("the ocean has no textures yet")?;
        let layer;
        let (source, kind) = if n == "ocean.spectrum" {
            layer = self.ocean.spectrum_texture().ok_or("no spectrum")?.layer(0);
            (TapSource::Color(&layer, 0), TapKind::Data)
        } else {
            let rest = n.strip_prefix("ocean.cascade").ok_or_else(|| format!("unknown tap '{n}'"))?;
            let (i, what) = rest.split_once('.').ok_or_else(|| format!("unknown tap '{n}'"))?;
            let i: u32 = i.parse().ok().filter(|&i| i < 3).ok_or_else(|| format!("unknown tap '{n}'"))?;
            let (t, ch) = match what {
                "displacement" => (disp, 0),
                "slope" => (deriv, 0),
                "jacobian" => (deriv, 3),
                "foam" => (deriv, 4),
                _ => return Err(format!("unknown tap '{n}'")),
            };
            layer = t.layer(i);
            (TapSource::Color(&layer, ch), TapKind::Data)
        };
        let rgba = self.taps.read(&self.device, &self.queue, &self.cache, source, size, size)?;
        Ok(TapImage { name: n.to_owned(), kind, width: size, height: size, rgba })
    }

    /// The particle buffer as the last frame left it: 12 words per particle (position and age,
    /// velocity and lifetime, then respawn count, kind, emitter and a spare word as raw bits).
    pub fn particle_state(&self) -> Result<Vec<f32>, String> {
        let buffer = self.particles.buffer.as_ref().filter(|_| frame_ran(self, "particles")).ok_or("the particles pass did not run in the last frame")?;
        let bytes = crate::gpu::read_buffer(&self.device, &self.queue, buffer).map_err(|e| e.to_string())?;
        let used = self.particles.count as usize * passes::particles::PARTICLE_BYTES as usize;
        Ok(bytemuck::cast_slice::<u8, f32>(&bytes[..used.min(bytes.len())]).to_vec())
    }

    /// The final image of the last frame as RGBA8 sRGB (after FXAA when it ran).
    pub fn final_image(&self) -> Result<TapImage, String> {
        if frame_ran(self, "fxaa") {
            return self.read_tap("fxaa.ldr");
        }
        self.read_tap("tonemap.ldr")
    }

    /// Evaluates the shader BRDF for each probe on the GPU (returns rgb per probe).
    pub fn brdf_probe(&mut self, probes: &[brdf::ProbeGpu]) -> Result<Vec<[f32; 3]>, String> {
        let id = *self.probe.get_or_insert_with(|| self.cache.register(&brdf::PROBE_PIPELINE, PipelineKind::Compute));
        let v = self.run_probe(id, bytemuck::cast_slice(probes), probes.len())?;
        Ok(v.iter().map(|c| [c[0], c[1], c[2]]).collect())
    }

    /// Evaluates the shaders' phase functions at (g, cos θ) pairs: (Rayleigh, HG, Cornette–Shanks) each.
    pub fn phase_probe(&mut self, inputs: &[(f32, f32)]) -> Result<Vec<[f32; 3]>, String> {
        let id = *self.phase_probe.get_or_insert_with(|| self.cache.register(&brdf::PHASE_PROBE_PIPELINE, PipelineKind::Compute));
        let data: Vec<[f32; 4]> = inputs.iter().map(|&(g, c)| [g, c, 0.0, 0.0]).collect();
        let v = self.run_probe(id, bytemuck::cast_slice(&data), data.len())?;
        Ok(v.iter().map(|c| [c[0], c[1], c[2]]).collect())
    }

    /// Runs a probe compute pipeline: storage input at binding 0, one vec4 out per item at binding 1.
    fn run_probe(&self, id: PipelineId, input_bytes: &[u8], count: usize) -> Result<Vec<[f32; 4]>, String> {
        let pipeline = self.cache.get_compute(id).ok_or_else(|| format!("{:?}", self.cache.errors(id)))?;
        let input = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("probe::in"),
            contents: input_bytes,
            usage: wgpu::BufferUsages::STORAGE,
        });
        let size = (count * 16) as u64;
        let output = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("brdf_probe::out"),
            size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let bind = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("brdf_probe"),
            layout: self.cache.layout(id, 0),
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: input.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: output.as_entire_binding() },
            ],
        });
        let mut enc = self.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups((count as u32).div_ceil(64), 1, 1);
        }
        self.queue.submit([enc.finish()]);
        let bytes = crate::gpu::read_buffer(&self.device, &self.queue, &output).map_err(|e| e.to_string())?;
        Ok(bytemuck::cast_slice::<u8, [f32; 4]>(&bytes).to_vec())
    }
}
