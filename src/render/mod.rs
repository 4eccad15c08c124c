//! The renderer. `Renderer::render_frame` is THE RECIPE: every pass of the frame, in order,
//! with its inputs and outputs; a pass the preset does not need records nothing.

pub mod blue_noise;
pub mod brdf;
pub mod budget;
pub mod floor;
pub mod frame;
pub mod passes;
pub mod health;
pub mod hdri;
pub mod pipelines;
pub mod scene_gpu;
pub mod taps;
pub mod targets;
pub mod view;
pub mod viewport;

use std::path::Path;

use wgpu::util::DeviceExt;

use crate::gpu::{Gpu, GpuTimer};
use crate::scene::{Preset, SceneAssets};
use crate::shader::{ShaderError, ShaderLibrary};
use frame::{Frame, FrameSetup};
use passes::lighting::LightingInputs;
use passes::particles::ParticleInputs;
use passes::{enabled, gate, Skip};
pub use view::View;
use pipelines::{PipelineCache, PipelineId, PipelineKind};
use scene_gpu::GpuScene;
use targets::Targets;
use taps::{TapImage, TapPass};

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
    /// Its time on the device (ms, from timestamps; `None` without them), with any CPU time it
    /// spent doing the device's work instead (the ocean's transform on a CPU adapter).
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
    /// The frame was cancelled part way (the workbench asked for a newer one): not to be shown.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub cancelled: bool,
    /// NaN/Inf, clipped and crushed pixels and the luminance histogram of the finished frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub health: Option<health::ImageHealth>,
    /// The passes that ran a pipeline for the first time since it was built (their times
    /// include compiling it where the driver compiles on first use).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub first_use: Vec<&'static str>,
}

impl FrameReport {
    fn new(frame: &FrameSetup, passes: Vec<PassRun>, started: std::time::Instant) -> FrameReport {
        FrameReport {
            width: frame.width,
            height: frame.height,
            passes,
            ev100: frame.ev100,
            sun_elevation_deg: frame.sun_elevation_deg(),
            light: frame.light,
            cpu_ms: started.elapsed().as_secs_f64() * 1e3,
            cancelled: false,
            health: None,
            first_use: Vec::new(),
        }
    }

    pub fn ran(&self) -> Vec<&'static str> {
        self.passes.iter().filter(|p| p.ran).map(|p| p.name).collect()
    }
}

pub struct Renderer {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    /// The adapter it renders on (name, driver, backend), for reports and repro packs.
    pub adapter: wgpu::AdapterInfo,
    pub cache: PipelineCache,
    timer: GpuTimer,
    view_buffer: wgpu::Buffer,
    /// Every pass, from the registry.
    pub passes: passes::PassSet,
    taps: TapPass,
    probe: Option<PipelineId>,
    phase_probe: Option<PipelineId>,
    /// The expression probe's pass (the frame ends after it) and the tap that shows it.
    expression_probe: Option<(&'static str, &'static str)>,
    health: health::HealthPass,
    /// Measure every finished frame's image health (default true).
    pub measure_health: bool,
    floor: floor::FloorPass,
    targets: Option<Targets>,
    /// What the taps read: the last frame rendered, in whichever view.
    last: Option<LastRendered>,
    /// Submit frames pass by pass (the workbench's render thread; see [`Frame::sliced`]).
    pub slice_submissions: bool,
    /// Set from another thread to end the frame being rendered early (see [`Frame::cancelled_by`]).
    pub cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

/// The last frame's setup, the passes it ran and the view-owned outputs its taps read.
struct LastRendered {
    frame: Option<FrameSetup>,
    /// What the display passes need to run again over this frame's HDR image (see
    /// [`Renderer::rerender_display`]); None for a frame cut short.
    display: Option<Box<DisplayInputs>>,
    ran: Vec<&'static str>,
    environment: Option<passes::environment::Environment>,
    ocean: Option<passes::ocean::OceanFields>,
    particles: Option<(wgpu::Buffer, u32)>,
}

/// The last frame as the display passes (tone map, FXAA) saw it.
struct DisplayInputs {
    preset: Preset,
    /// The scene's object buffer: another scene uploaded since is another image.
    scene: wgpu::Buffer,
    bloom: passes::bloom::Bloom,
    report: FrameReport,
    /// The pipeline cache's build count when the frame ended.
    builds: u64,
}

/// The passes after which nothing writes the HDR image or anything earlier passes read: they
/// can run again over the last frame's image alone.
const DISPLAY_PASSES: [&str; 2] = ["tonemap", "fxaa"];

/// Whether a pipeline (by its label, `pass::name`) belongs to a display pass.
fn display_label(label: &str) -> bool {
    label.split_once("::").is_some_and(|(pass, _)| DISPLAY_PASSES.contains(&pass))
}

impl Renderer {
    /// Loads the shader library from `shader_root` and builds every pipeline. Pipelines that
    /// fail to build are reported by [`Renderer::pipeline_errors`] and their passes skip.
    pub fn new(gpu: &Gpu, shader_root: &Path) -> Result<Renderer, ShaderError> {
        Ok(Renderer::with_library(gpu, ShaderLibrary::load(shader_root)?))
    }

    /// A renderer whose pipelines are built from `library` as it is (a new device's renderer
    /// from the shaders the last one ran, not what is on disk now).
    pub fn with_library(gpu: &Gpu, library: ShaderLibrary) -> Renderer {
        let device = gpu.device.clone();
        let queue = gpu.queue.clone();
        let mut cache = PipelineCache::new(device.clone(), library);
        let view_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("frame::view"),
            contents: bytemuck::bytes_of(&<frame::ViewGpu as bytemuck::Zeroable>::zeroed()),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let blue_noise = blue_noise::texture(&device, &queue);
        // Every pipeline is registered first, then all are built at once on every core.
        cache.defer_builds();
        let mut passes = passes::PassSet::new(&mut passes::PassInit { device: &device, queue: &queue, cache: &mut cache, blue_noise: &blue_noise });
        passes.ocean.transform_on_cpu = passes::ocean::transform_on_cpu(gpu.adapter.get_info().device_type);
        let (taps, health, floor) = (TapPass::new(&device, &mut cache), health::HealthPass::new(&device, &mut cache), floor::FloorPass::new(&mut cache));
        cache.build_deferred();
        Renderer {
            adapter: gpu.adapter.get_info(),
            passes,
            taps,
            timer: GpuTimer::new(&device, gpu.timestamps),
            probe: None,
            phase_probe: None,
            expression_probe: None,
            health,
            measure_health: true,
            floor,
            targets: None,
            last: None,
            slice_submissions: false,
            cancel: None,
            view_buffer,
            cache,
            device,
            queue,
        }
    }

    pub fn pipeline_errors(&self) -> Vec<(&'static str, &[ShaderError])> {
        self.cache.all_errors()
    }

    /// Uploads a preset's loaded assets with its material overrides.
    pub fn upload_scene(&self, assets: &SceneAssets, preset: &Preset) -> GpuScene {
        GpuScene::upload(&self.device, &self.queue, assets, self.cache.layout(self.passes.gbuffer.pipeline, 1), &preset.materials)
    }

    /// Renders one frame of `preset` in `view` at `width`×`height` and waits for it. THE RECIPE:
    /// every pass in order, each with the condition it runs on and the typed outputs it reads.
    pub fn render_frame(&mut self, view: &mut View, scene: &GpuScene, preset: &Preset, width: u32, height: u32) -> FrameReport {
        let t0 = std::time::Instant::now();
        self.cache.begin_frame();
        // The shaders' own parameters are pipeline constants: a changed value rebuilds only
        // the pipelines that declare it (a failed rebuild keeps the last good one).
        self.cache.set_param_values(&pipelines::param_values(preset));
        // An HDRI the preset names and the scene has loaded replaces the physical sky.
        let hdri = preset.passes.sky.hdri.as_ref().zip(scene.hdri.as_ref());
        let (p, frame) = (&preset.passes, view.begin(preset, width, height, hdri.map(|(_, g)| &*g.map), &scene.lights));
        if let Some((hp, g)) = hdri {
            g.update(&self.queue, hp);
        }
        let hdri_background = hdri.filter(|(hp, _)| hp.background).map(|(_, g)| g);
        let clouds_wanted = p.clouds.enabled && hdri.is_none_or(|(hp, _)| hp.clouds);
        let targets: &Targets = match &mut self.targets {
            Some(t) if t.width == frame.width && t.height == frame.height => t,
            slot => slot.insert(Targets::new(&self.device, frame.width, frame.height)),
        };
        let view_gpu = frame.view_gpu(preset);
        self.queue.write_buffer(&self.view_buffer, 0, bytemuck::bytes_of(&view_gpu));
        let stop = self.expression_probe.filter(|_| self.cache.probe_error().is_none()).map(|(pass, _)| pass);
        let mut f = Frame::begin(&self.device, &self.queue, &self.cache, &self.view_buffer, &mut self.timer)
            .sliced(self.slice_submissions)
            .cancelled_by(self.cancel.as_deref())
            .stop_after(stop);
        let (ps, t) = (&mut self.passes, view.anim_time_s);
        let atmosphere = crate::scene::atmosphere::Atmosphere::from_params(&p.sky);
        let clouds_gpu = passes::clouds::CloudsGpu::new(&p.clouds, &frame, &atmosphere, clouds_wanted);
        // Lighting reads the clouds' parameters (their shadow) before the clouds are marched.
        let cloud_shadow = ps.clouds.shadow(&mut f, &clouds_gpu, clouds_wanted);
        // 1. the atmosphere's LUTs, for everything that sees the sky (logged as `sky` below).
        let physical_background = hdri_background.is_none() && (p.sky.enabled || p.sky.aerial_perspective);
        let sky_needed = physical_background || (p.environment.enabled && hdri.is_none()) || clouds_wanted;
        let luts = match sky_needed {
            true => ps.sky.prepare(&mut f, &p.sky, &view_gpu),
            false => Err(Skip("passes.sky.enabled and aerial_perspective are false and nothing else needs the atmosphere".into())),
        };
        let sky_luts = || luts.clone().map_err(|_| Skip("the sky LUTs are missing".into()));
        // 2. the sky (and clouds) captured for image-based light, when what it sees changed.
        let (cover, mut env_key) = (passes::clouds::environment_cover(&p.clouds, &clouds_gpu, &atmosphere), passes::environment::key(&view_gpu, &clouds_gpu, p));
        let env_on = enabled(p.environment.enabled, "environment").and_then(|()| match hdri {
            Some((hp, g)) => Ok(passes::environment::EnvSource::Hdri(g, hp)),
            None => luts.as_ref().map(|l| passes::environment::EnvSource::Sky(l, cover)).map_err(|_| Skip("the sky LUTs are missing".into())),
        });
        // A reloaded shader of the sky's LUTs or of the capture (or a module of theirs) captures
        // anew; other reloads keep the capture.
        let built = ps.sky.luts_built(&self.cache).max(ps.environment.built(&self.cache)).max(ps.clouds.noise_built(&self.cache));
        env_key.extend([built as u32, (built >> 32) as u32]);
        let captured = f.pass("environment", env_on, |f, src| ps.environment.record(f, &mut view.environment, &p.environment, src, env_key));
        // 3. the FFT ocean at this time of day.
        let ocean = f.pass("ocean", enabled(p.ocean.enabled, "ocean"), |f, ()| ps.ocean.record(f, &mut view.ocean, &p.ocean, frame.time_s));
        // 4. cascaded shadows of the sun, or the moon at night.
        let light_up = gate(frame.light != frame::LightSource::None, "neither the sun nor the moon is above the horizon");
        let shadows_on = enabled(p.shadows.enabled, "shadows").and(light_up);
        let shadows = f.pass("shadows", shadows_on, |f, ()| ps.shadows.record(f, scene, &frame, &p.shadows)).unwrap_or_else(|| ps.shadows.off(f.queue));
        // 5. the lanterns at dusk and night and the glTF files' lights, their cube shadows when stale.
        let caster = ps.shadows.caster();
        let lanterns_lit = passes::lanterns::lit(&p.lanterns, frame.sun_elevation_deg());
        let lanterns_on = passes::lanterns::when(&p.lanterns, frame.sun_elevation_deg(), scene.lights.len());
        let lanterns = f.pass("lanterns", lanterns_on, |f, ()| ps.lanterns.record(f, scene, caster, &p.lanterns, t, lanterns_lit));
        let lanterns = lanterns.unwrap_or_else(|| ps.lanterns.off(f.queue, &p.lanterns, t));
        // 6. materials into the G-buffer, then the occlusion of the sky light.
        let gbuffer = f.pass("gbuffer", Ok(()), |f, ()| ps.gbuffer.record(f, scene, targets, &frame.camera, &p.gbuffer));
        let ssao_on = enabled(p.ssao.enabled, "ssao").and(gbuffer.clone().ok_or(Skip("the G-buffer is missing".into())));
        let occlusion = f.pass("ssao", ssao_on, |f, g| ps.ssao.record(f, &g, &frame.camera, &p.ssao)).unwrap_or_else(|| ps.ssao.off(&mut f));
        // 7. lighting: the directional light and the image-based sky light; the lanterns' light.
        let environment = captured.clone().unwrap_or_else(|| ps.environment.black());
        let snow_cover = if p.particles.enabled { p.particles.snow_cover } else { 0.0 };
        let lighting_on = gbuffer.ok_or(Skip("the G-buffer is missing".into()));
        let lit = f.pass("lighting", lighting_on, |f, g| {
            // The waves wet what stands in them up to about half their significant height.
            let wet_to_m = ocean.as_ref().map_or(0.0, |o| 0.5 * o.hs_m);
            let inputs = LightingInputs { gbuffer: &g, shadows: &shadows, environment: &environment, clouds: &cloud_shadow, occlusion: &occlusion, snow_cover, wet_to_m };
            ps.lighting.record(f, targets, inputs, &p.lighting)
        });
        if let Some(lit) = &lit {
            ps.lanterns.record_light(&mut f, targets, &lanterns, &shadows, lit);
        }
        // 8. the scene mirrored about the water where the sea is calm, then the water surface
        // over the lit scene (before the sky's aerial perspective).
        let lantern_map = ps.lanterns.map_view().clone();
        // What the surfaces drawn forward (mirrored, blended) are lit by.
        let forward = lit.as_ref().map(|lit| passes::transparent::TransparentInputs { lit, shadows: &shadows, lanterns: &lanterns, lantern_map: &lantern_map, environment: &environment, options: &ps.gbuffer.options });
        let reflection_on = passes::reflection::when(&p.reflection, &p.ocean).and(ocean.as_ref().map(|_| ()).ok_or(Skip("the ocean did not run".into()))).and_then(|()| forward.ok_or(Skip("the scene was not lit".into())));
        let mirror = f.pass("reflection", reflection_on, |f, inputs| ps.reflection.record(f, scene, &view_gpu, (frame.width, frame.height), inputs, &p.reflection));
        let water_on = ocean.clone().ok_or(Skip(if p.ocean.enabled { "the ocean did not run" } else { "passes.ocean.enabled is false" }.into()));
        f.pass("water", water_on, |f, o| ps.water.record(f, targets, &frame.camera, &o, &shadows, &environment, mirror.as_ref(), &p.water));
        // 9. the sky behind the geometry and aerial perspective over it (or only its LUTs).
        let sky_on = match hdri_background {
            Some(g) => Ok(Some(g)),
            None => luts.clone().map(|_| None),
        };
        f.pass("sky", sky_on, |f, hdri| match (hdri, physical_background) {
            (Some(g), _) => ps.sky.record_hdri(f, targets, g),
            (None, true) => ps.sky.record(f, targets, &p.sky),
            (None, false) => passes::ran((), "LUTs only, for the environment and clouds (background and aerial perspective off)"),
        });
        // 10. volumetric clouds, marched and blended over the scene and sky.
        let clouds_on = enabled(p.clouds.enabled, "clouds")
            .and(gate(clouds_wanted, "an HDRI is the sky and passes.sky.hdri.clouds is false"))
            .and_then(|()| sky_luts());
        let clouds = f.pass("clouds", clouds_on, |f, l| ps.clouds.record(f, &mut view.clouds, targets, &l, &p.clouds, &clouds_gpu));
        if clouds.is_none() {
            view.clouds.reset();
        }
        // 10b. the glTF files' blended surfaces over the lit scene, the water, the sky and the
        // clouds (which paint wherever the depth buffer holds no geometry), farthest first.
        let transparent_on = passes::transparent::when(&p.transparent, scene).and_then(|()| forward.ok_or(Skip("the scene was not lit".into())));
        f.pass("transparent", transparent_on, |f, inputs| ps.transparent.record(f, scene, targets, frame.camera.position, inputs));
        // 11. light shafts in the fog, the lens's depth of field, then the particles blurred by it.
        let fog = f.pass("volumetrics", enabled(p.volumetrics.enabled, "volumetrics"), |f, ()| ps.volumetrics.record(f, targets, &shadows, &frame, &p.volumetrics));
        let lens = f.pass("dof", enabled(p.dof.enabled, "dof"), |f, ()| ps.dof.record(f, targets, preset.camera.fov_deg, &p.dof));
        let particle_in = ParticleInputs { lanterns: &lanterns, shadows: &shadows, fog: fog.as_ref(), lens: lens.as_ref(), ocean: ocean.as_ref(), clock: (t, view.anim_steps) };
        let particles_on = enabled(p.particles.enabled, "particles");
        f.pass("particles", particles_on, |f, ()| ps.particles.record(f, &mut view.particles, targets, particle_in, &frame, &p.particles));
        // 12. bloom of the finished HDR frame, the flare after it, tone mapping and FXAA.
        let bloom = f.pass("bloom", enabled(p.bloom.enabled, "bloom"), |f, ()| ps.bloom.record(f, targets, &p.bloom));
        f.pass("flare", enabled(p.flare.enabled, "flare"), |f, ()| ps.flare.record(f, targets, clouds.as_ref(), &lanterns, &p.flare));
        let bloom = bloom.unwrap_or_else(|| ps.bloom.off());
        f.pass("tonemap", Ok(()), |f, ()| ps.tonemap.record(f, targets, &p.tonemap, &bloom));
        f.pass("fxaa", enabled(p.fxaa.enabled, "fxaa"), |f, ()| ps.fxaa.record(f, targets, &p.fxaa));

        let cancelled = f.cancelled;
        let mut report = FrameReport::new(&frame, f.finish(), t0);
        report.cancelled = cancelled;
        report.first_use = self.cache.first_used();
        let particles = view.particles.buffer.clone().map(|b| (b, view.particles.count));
        let whole = !cancelled && stop.is_none();
        let display = whole.then(|| Box::new(DisplayInputs { preset: preset.clone(), scene: scene.objects.clone(), bloom, report: report.clone(), builds: self.cache.builds() }));
        self.last = Some(LastRendered { frame: Some(frame.clone()), display, ran: report.ran(), environment: captured, ocean, particles });
        view.end(frame);
        if self.measure_health && !cancelled {
            report.health = self.measure_health_of_last().ok();
        }
        report
    }

    /// Runs only the display passes (tone map, FXAA) again over the last frame's HDR image and
    /// gives that frame's report with their new times: the frame `render_frame` would render
    /// now, for a fraction of it, when nothing before them can have changed. That holds when
    /// the last frame was whole, was `preset` on `scene` (and the same `width` × `height`), and every
    /// pipeline built since belongs to a display pass (a tone-map edit). None otherwise: render
    /// the frame.
    pub fn rerender_display(&mut self, scene: &GpuScene, preset: &Preset, width: u32, height: u32) -> Option<FrameReport> {
        let last = self.last.as_ref()?;
        let (frame, d) = (last.frame.clone()?, last.display.as_ref()?);
        let built = self.cache.built_since(d.builds);
        if d.preset != *preset || d.scene != scene.objects || (frame.width, frame.height) != (width, height) || built.is_empty() || !built.iter().all(|l| display_label(l)) || self.expression_probe.is_some() {
            return None;
        }
        let targets = self.targets.as_ref().filter(|t| (t.width, t.height) == (width, height))?;
        let (mut report, bloom) = (d.report.clone(), d.bloom.clone());
        let t0 = std::time::Instant::now();
        self.cache.begin_frame();
        let p = &preset.passes;
        let ps = &mut self.passes;
        let mut f = Frame::begin(&self.device, &self.queue, &self.cache, &self.view_buffer, &mut self.timer).sliced(self.slice_submissions).cancelled_by(self.cancel.as_deref());
        f.pass("tonemap", Ok(()), |f, ()| ps.tonemap.record(f, targets, &p.tonemap, &bloom));
        f.pass("fxaa", enabled(p.fxaa.enabled, "fxaa"), |f, ()| ps.fxaa.record(f, targets, &p.fxaa));
        let cancelled = f.cancelled;
        let again = FrameReport::new(&frame, f.finish(), t0);
        for run in again.passes {
            if let Some(slot) = report.passes.iter_mut().find(|r| r.name == run.name) {
                *slot = run;
            }
        }
        report.cpu_ms = again.cpu_ms;
        report.cancelled = cancelled;
        report.first_use = self.cache.first_used();
        if self.measure_health && !cancelled {
            report.health = self.measure_health_of_last().ok();
        }
        if let Some(d) = self.last.as_mut().and_then(|l| l.display.as_mut()) {
            d.report = report.clone();
            d.builds = self.cache.builds();
        }
        Some(report)
    }

    /// Whether only display passes' pipelines depend on shader file `rel`: an edit of it can
    /// be shown by [`Self::rerender_display`].
    pub fn display_only(&self, rel: &str) -> bool {
        let labels = self.cache.dependent_labels(rel);
        !labels.is_empty() && labels.iter().all(|l| display_label(l))
    }

    /// The image health of the last frame (its HDR image and the image it displays).
    pub fn measure_health_of_last(&self) -> Result<health::ImageHealth, String> {
        let last = self.last_frame().ok_or("no frame has been rendered yet")?;
        let shown = if self.last_ran("fxaa") { "fxaa.ldr" } else { "tonemap.ldr" };
        last.ran("tonemap")?;
        let spec = self.passes.tap(shown, &last)?;
        let taps::TapSource::Color(ldr, _) = &spec.source else { return Err("the displayed image is not a colour target".into()) };
        let t = last.targets;
        self.health.measure(&self.device, &self.queue, &self.cache, &t.hdr.view, ldr, (t.width, t.height))
    }

    /// Runs only the ocean pass (evolve, FFT, resolve) at time `t` in `view` and waits;
    /// returns its GPU time in ms when the adapter has timestamps. For the ocean benchmark and tests.
    pub fn ocean_step(&mut self, view: &mut View, p: &crate::render::passes::OceanParams, t: f32) -> Result<Option<f64>, String> {
        let mut f = Frame::begin(&self.device, &self.queue, &self.cache, &self.view_buffer, &mut self.timer);
        let fields = self.passes.ocean.record(&mut f, &mut view.ocean, p, t).map_err(|s| format!("the ocean did not run: {}", s.0))?;
        let timings = f.finish_timings();
        let last = self.last.get_or_insert_with(|| LastRendered { frame: None, display: None, ran: Vec::new(), environment: None, ocean: None, particles: None });
        last.ocean = Some(fields.out);
        Ok(timings.iter().find(|t| t.name == "ocean").and_then(|t| t.gpu_ms))
    }

    /// GPU memory held by the frame's render targets and the shadow map (bytes).
    pub fn target_bytes(&self) -> u64 {
        let shadows = self.passes.shadows.map_target().map_or(0, |t| {
            let s = t.texture.size();
            s.width as u64 * s.height as u64 * s.depth_or_array_layers as u64 * 4
        });
        self.targets.as_ref().map_or(0, Targets::bytes) + shadows
    }

    /// Whether the last frame has tap `name` (shadow cascades exist only as many as were used).
    pub fn tap_exists(&self, name: &str) -> bool {
        let Ok(name) = self.tap_alias(name) else { return false };
        self.last_frame().is_some_and(|last| self.passes.tap(name, &last).is_ok())
    }

    /// Names of every tap.
    pub fn tap_names() -> Vec<&'static str> {
        passes::tap_names()
    }

    fn last_frame(&self) -> Option<passes::LastFrame<'_>> {
        let last = self.last.as_ref()?;
        Some(passes::LastFrame {
            targets: self.targets.as_ref()?,
            frame: last.frame.as_ref()?,
            ran: &last.ran,
            environment: last.environment.as_ref(),
            ocean: last.ocean.as_ref(),
        })
    }

    fn last_ran(&self, pass: &str) -> bool {
        self.last.as_ref().is_some_and(|l| l.ran.contains(&pass))
    }

    /// Reads a tap of the last frame; the pass its name starts with says where it lives.
    /// Shows `spec` (None: no probe) as the tap `probe` of the frames that follow: the pipelines
    /// of its shader write the probed value in place of their colour and the frame ends after
    /// their pass. An error names what could not be probed; the pipelines then stay as they were.
    pub fn set_probe(&mut self, spec: Option<crate::shader::probe::ProbeSpec>) -> Result<(), String> {
        let Some(spec) = spec else {
            self.expression_probe = None;
            return self.cache.set_probe(None);
        };
        let pass = passes::shader_pass(&spec.shader).ok_or_else(|| format!("'{}' is not a pass shader (passes/<pass>.wgsl)", spec.shader))?;
        let tap = passes::probe_tap(&spec.shader).ok_or_else(|| format!("'{}' writes no tap a probe can be shown in", spec.shader))?;
        let result = self.cache.set_probe(Some(spec));
        self.expression_probe = result.is_ok().then_some((pass, tap));
        if result.is_err() {
            let _ = self.cache.set_probe(None);
        }
        result
    }

    /// The tap a name reads: `probe` is the probed shader's output.
    fn tap_alias<'n>(&self, name: &'n str) -> Result<&'n str, String> {
        match (name, self.expression_probe) {
            ("probe", Some((_, tap))) => Ok(tap),
            ("probe", None) => Err("no expression is probed (render --probe SHADER:NAME)".into()),
            _ => Ok(name),
        }
    }

    pub fn read_tap(&self, name: &str) -> Result<TapImage, String> {
        let name = self.tap_alias(name)?;
        let last = self.last_frame().ok_or("no frame has been rendered yet")?;
        let spec = self.passes.tap(name, &last)?;
        self.read_spec(name, spec)
    }

    /// A tap of the last frame copied to a texture of its own, nothing read back (the workbench's
    /// viewport shows it on the GPU).
    pub fn tap_texture(&self, name: &str) -> Result<viewport::TapTexture, String> {
        let shown = name;
        let name = self.tap_alias(name)?;
        let last = self.last_frame().ok_or("no frame has been rendered yet")?;
        let spec = self.passes.tap(name, &last)?;
        let name = shown;
        let (w, h) = spec.size;
        let out = self.taps.copy(&self.device, &self.queue, &self.cache, spec.source, w, h)?;
        Ok(viewport::TapTexture { name: name.to_owned(), kind: spec.kind, texture: out.texture })
    }

    /// Reads back a tap copied earlier by [`Self::tap_texture`] (whatever frames ran since).
    pub fn read_tap_texture(&self, tap: &viewport::TapTexture) -> Result<TapImage, String> {
        let rgba = crate::gpu::read_texture_rgba32f(&self.device, &self.queue, &tap.texture).map_err(|e| e.to_string())?;
        let (width, height) = (tap.texture.width(), tap.texture.height());
        Ok(TapImage { name: tap.name.clone(), kind: tap.kind, width, height, rgba })
    }

    fn read_spec(&self, name: &str, spec: passes::TapSpec) -> Result<TapImage, String> {
        let (w, h) = spec.size;
        let out = self.taps.copy(&self.device, &self.queue, &self.cache, spec.source, w, h)?;
        let rgba = crate::gpu::read_texture_rgba32f(&self.device, &self.queue, &out.texture).map_err(|e| e.to_string())?;
        Ok(TapImage { name: name.to_owned(), kind: spec.kind, width: w, height: h, rgba })
    }

    /// A tap of the ocean's textures as the last ocean step left them (also after
    /// [`Renderer::ocean_step`], which renders no frame).
    pub fn ocean_tap(&self, n: &str) -> Result<TapImage, String> {
        let fields = self.last.as_ref().and_then(|l| l.ocean.as_ref()).ok_or("the ocean has not run")?;
        let spec = passes::ocean::field_tap(fields, n)?;
        self.read_spec(n, spec)
    }

    /// The ocean fields of the last frame (or ocean step) that ran the ocean.
    pub fn ocean_fields(&self) -> Option<&passes::ocean::OceanFields> {
        self.last.as_ref()?.ocean.as_ref()
    }

    /// The particle buffer as the last frame left it: 12 words per particle (position and age,
    /// velocity and lifetime, then respawn count, kind, emitter and a spare word as raw bits).
    pub fn particle_state(&self) -> Result<Vec<f32>, String> {
        let particles = self.last.as_ref().and_then(|l| l.particles.as_ref()).filter(|_| self.last_ran("particles"));
        let (buffer, count) = particles.ok_or("the particles pass did not run in the last frame")?;
        let bytes = crate::gpu::read_buffer(&self.device, &self.queue, buffer).map_err(|e| e.to_string())?;
        let used = *count as usize * passes::particles::PARTICLE_BYTES as usize;
        Ok(bytemuck::cast_slice::<u8, f32>(&bytes[..used.min(bytes.len())]).to_vec())
    }

    /// The final image of the last frame as RGBA8 sRGB (after FXAA when it ran).
    pub fn final_image(&self) -> Result<TapImage, String> {
        if self.last_ran("fxaa") {
            return self.read_tap("fxaa.ldr");
        }
        self.read_tap("tonemap.ldr")
    }

    /// GPU milliseconds of a trivial full-screen pass (one HDR texel copied per pixel) at
    /// `width`×`height`: the floor `bench` quotes the passes against. None without timestamps.
    pub fn floor_ms(&mut self, width: u32, height: u32) -> Option<f64> {
        let mut f = Frame::begin(&self.device, &self.queue, &self.cache, &self.view_buffer, &mut self.timer);
        if !self.floor.record(&mut f, width, height) {
            return None;
        }
        f.finish_timings().into_iter().find(|t| t.name == "floor").and_then(|t| t.gpu_ms)
    }

    /// The preset's `shader_params` checked against the parameters the pipelines declare.
    pub fn shader_param_errors(&self, loaded: &crate::scene::LoadedPreset) -> Vec<crate::scene::PresetError> {
        pipelines::shader_param_errors(self.cache.library().root(), &self.cache.shader_params(), loaded)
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
