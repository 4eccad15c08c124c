//! particles: GPU-simulated snow and lantern flames. A compute pass integrates every particle
//! with a fixed step (1/60 s, one step per frame; a new sequence first runs `warmup_s` of
//! steps in one dispatch so the first frame is already full); a render pass draws them as
//! camera-facing quads — snow lit and blended over, flames emissive and added, both soft
//! against the scene and fogged for their own distance, and — drawn after the depth of field,
//! which cannot see them in the depth buffer — each spread over its own circle of confusion.
//! The flames' brightness is the
//! lanterns' flicker, so the light and the fire pulse together. The same seed always gives
//! the same particles. Settled snow whitens upward-facing ground through `snow_cover`.
//! Reads: lanterns, shadows.map, gbuffer.depth, volumetrics' march, the dof lens. Writes: lighting.hdr. Taps: none
//! (the particle buffer is read back by `Renderer::particle_state`).
//! Shaders: shaders/passes/particles_sim.wgsl, particles.wgsl (state: shaders/lib/particles.wgsl)

use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind};
use crate::render::targets::{Target, Targets, HDR_FORMAT};
use crate::settings;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

/// The simulation's time step, seconds: one per rendered frame.
pub const FRAME_DT: f32 = 1.0 / 60.0;
/// Bytes per particle (three vec4s).
pub const PARTICLE_BYTES: u64 = 48;

settings! {
    /// Tunables under `passes.particles`.
    pub struct ParticleParams {
        /// Particles (default false). Off, or with no snow and no lit lantern: nothing is recorded.
        enabled: bool = false,
        /// Seed of every random choice (default 1, range 0-1000000): the same seed gives the same particles.
        seed: u32 = 1 => 0..=1000000,
        /// Seconds simulated before the first frame of a sequence (default 6, range 0-60).
        warmup_s: f32 = 6.0 => 0.0..=60.0,
        /// Falling snow (default false).
        snow: bool = false,
        /// Number of snow flakes (default 20000, range 0-262144).
        snow_count: u32 = 20000 => 0..=262144,
        /// Half-width of the box of snow that follows the camera, metres (default 25, range 2-200).
        snow_radius_m: f32 = 25.0 => 2.0..=200.0,
        /// Height of that box above the camera (or the water), metres (default 18, range 2-200).
        snow_height_m: f32 = 18.0 => 2.0..=200.0,
        /// Terminal fall speed, m/s (default 1.0, snow falls at 0.5-1.5; range 0.05-10).
        fall_speed: f32 = 1.0 => 0.05..=10.0,
        /// Wind that carries the flakes, m/s in world x, y, z (default 1.2, 0, 0.6; range -30 to 30).
        wind: [f32; 3] = [1.2, 0.0, 0.6] => -30.0..=30.0,
        /// Sway of each flake around the wind, m/s (default 0.35, range 0-5).
        turbulence: f32 = 0.35 => 0.0..=5.0,
        /// Flake radius, metres (default 0.012, range 0.001-0.2).
        flake_size_m: f32 = 0.012 => 0.001..=0.2,
        /// Settled snow on upward-facing surfaces, 0 none to 1 covered (default 0, range 0-1).
        snow_cover: f32 = 0.0 => 0.0..=1.0,
        /// Flames in the lit lanterns (default true when particles are on).
        fire: bool = true,
        /// Flame particles per lantern (default 160, range 0-4096).
        fire_count: u32 = 160 => 0..=4096,
        /// Rise speed of the flame, m/s (default 0.9, range 0.05-10).
        fire_rise: f32 = 0.9 => 0.05..=10.0,
        /// Height of the flame, metres (default 0.3, range 0.02-5).
        fire_height_m: f32 = 0.3 => 0.02..=5.0,
        /// Radius of one flame particle, metres (default 0.045, range 0.002-1).
        fire_size_m: f32 = 0.045 => 0.002..=1.0,
        /// Luminance of one young flame particle, cd/m² (default 80, range 0-1000000). Overlapping particles add up: the flame's core is some twenty times brighter, about a wood fire's.
        fire_luminance: f32 = 80.0 => 0.0..=1000000.0,
    }
}

/// Mirrors `ParticleSim` in shaders/lib/particles.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ParticleSimGpu {
    pub counts: [u32; 4],
    pub step: [f32; 4],
    pub camera: [f32; 4],
    pub snow: [f32; 4],
    pub wind: [f32; 4],
    pub fire: [f32; 4],
    pub emitters: [[f32; 4]; 8],
    pub lens: [f32; 4],
    pub blur: [f32; 4],
}

const C: wgpu::ShaderStages = wgpu::ShaderStages::COMPUTE;
const VF: wgpu::ShaderStages = wgpu::ShaderStages::VERTEX_FRAGMENT;
const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;

pub const SIM_PIPELINE: PipelineDecl = PipelineDecl {
    label: "particles::sim",
    shader: "passes/particles_sim.wgsl",
    entries: &[EntryDecl { name: "cs_main", stage: Stage::Compute }],
    groups: &[&[BindingDecl::new(0, BindingKind::Uniform, C), BindingDecl::new(1, BindingKind::Storage { read_only: false }, C)]],
};

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "particles::draw",
    shader: "passes/particles.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[
            BindingDecl::new(0, BindingKind::Uniform, VF),
            BindingDecl::new(1, BindingKind::Uniform, VF),
            BindingDecl::new(2, BindingKind::Storage { read_only: true }, wgpu::ShaderStages::VERTEX),
            BindingDecl::new(3, BindingKind::Uniform, VF),
            BindingDecl::new(4, BindingKind::Uniform, VF),
        ],
        &[
            // The vertex stage reads the centre's depth for the lens's autofocus.
            BindingDecl::new(0, BindingKind::DepthTexture { dim: TexDim::D2 }, VF),
            BindingDecl::new(1, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(2, BindingKind::Sampler, F),
            BindingDecl::new(3, BindingKind::DepthTexture { dim: TexDim::D2Array }, wgpu::ShaderStages::VERTEX),
            BindingDecl::new(4, BindingKind::ComparisonSampler, wgpu::ShaderStages::VERTEX),
        ],
    ],
};

/// What the simulation must start again for: counts, seed and emitters.
fn sequence_key(g: &ParticleSimGpu) -> Vec<u32> {
    let mut k = g.counts.to_vec();
    k.extend(g.emitters[..g.counts[2] as usize].iter().flat_map(|e| e[..3].iter().map(|x| x.to_bits())));
    k
}

pub struct ParticlesPass {
    sim_pipeline: PipelineId,
    pipeline: PipelineId,
    uniform: wgpu::Buffer,
    pub buffer: Option<wgpu::Buffer>,
    no_fog: Target,
    fog_sampler: wgpu::Sampler,
    key: Vec<u32>,
    cleared: bool,
    /// Particles in the buffer.
    pub count: u32,
}

/// The uniform for this frame. `emitters` are the lit lanterns' positions with their flame strength.
pub fn sim_gpu(p: &ParticleParams, camera: glam::Vec3, emitters: &[[f32; 4]], sky_luminance: f32) -> ParticleSimGpu {
    let mut g: ParticleSimGpu = bytemuck::Zeroable::zeroed();
    let snow = if p.snow { p.snow_count } else { 0 };
    let lanterns = if p.fire { emitters.len().min(8) as u32 } else { 0 };
    g.counts = [snow, if lanterns > 0 { p.fire_count } else { 0 }, lanterns, p.seed];
    g.camera = [camera.x, camera.y, camera.z, p.snow_radius_m];
    g.snow = [p.fall_speed, p.flake_size_m, p.snow_height_m, p.turbulence];
    g.wind = [p.wind[0], p.wind[1], p.wind[2], sky_luminance];
    g.fire = [p.fire_rise, p.fire_height_m, p.fire_size_m, p.fire_luminance];
    for (i, e) in emitters.iter().take(8).enumerate() {
        g.emitters[i] = *e;
    }
    g
}

impl ParticlesPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        // Premultiplied: flakes (alpha > 0) blend over, flames (alpha 0) add.
        let draw = super::blended(HDR_FORMAT, wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING);
        ParticlesPass {
            sim_pipeline: cache.register(&SIM_PIPELINE, PipelineKind::Compute),
            pipeline: cache.register(&PIPELINE, draw),
            uniform: super::params_uniform_sized(device, "particles::sim", std::mem::size_of::<ParticleSimGpu>() as u64),
            buffer: None,
            no_fog: Target::new(device, "particles::no_fog", 1, 1, 1, HDR_FORMAT),
            fog_sampler: super::linear_sampler(device, "particles::fog", wgpu::AddressMode::ClampToEdge),
            key: Vec::new(),
            cleared: false,
            count: 0,
        }
    }

    /// Forgets the state: the next frame starts a new simulation (with its warm-up).
    pub fn reset(&mut self) {
        self.key.clear();
    }

    /// Advances the simulation from `clock.0` (s since the sequence started) by `clock.1` steps
    /// and draws it.
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &mut self,
        f: &mut Frame,
        targets: &Targets,
        fog: Option<&Target>,
        lights: (&wgpu::Buffer, &super::shadows::ShadowsPass),
        mut g: ParticleSimGpu,
        clock: (f32, u32),
        p: &ParticleParams,
    ) -> bool {
        // Seconds since the sequence started, and the steps this frame advances.
        let (t, frame_steps) = clock;
        let (lanterns, shadows) = lights;
        let count = g.counts[0] + g.counts[1] * g.counts[2];
        if count == 0 {
            return true;
        }
        let (Some(sim), Some(draw)) = (f.cache.get_compute(self.sim_pipeline), f.cache.get_render(self.pipeline)) else { return false };
        if !self.cleared {
            let _ = super::fullscreen_pass(&mut f.enc, "particles::no_fog", &self.no_fog.view, wgpu::LoadOp::Clear(wgpu::Color { r: 0.0, g: 0.0, b: 0.0, a: 1.0 }), None);
            self.cleared = true;
        }
        let key = sequence_key(&g);
        let fresh = key != self.key || self.buffer.is_none() || t <= 0.0;
        if self.buffer.as_ref().is_none_or(|b| b.size() < count as u64 * PARTICLE_BYTES) {
            self.buffer = Some(f.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("particles::state"),
                size: count as u64 * PARTICLE_BYTES,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }));
        }
        let Some(buffer) = self.buffer.as_ref() else { return false };
        // A new sequence initialises and runs the warm-up; otherwise one step per frame.
        let steps = if fresh { (p.warmup_s / FRAME_DT).round() as u32 } else { frame_steps };
        let start = if fresh { t - p.warmup_s } else { t };
        g.step = [FRAME_DT, steps as f32, if fresh { 0.0 } else { 1.0 }, start];
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&g));
        self.key = key;
        self.count = count;
        let bind = super::bind_group(f.device, "particles::sim", f.cache.layout(self.sim_pipeline, 0), &[self.uniform.as_entire_binding(), buffer.as_entire_binding()]);
        {
            let mut pass = f.enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("particles"), timestamp_writes: f.timer.compute_pass("particles") });
            pass.set_pipeline(sim);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(count.div_ceil(64), 1, 1);
        }
        let tex = wgpu::BindingResource::TextureView;
        let g0 = super::bind_group(
            f.device,
            "particles::draw",
            f.cache.layout(self.pipeline, 0),
            &[f.view.as_entire_binding(), self.uniform.as_entire_binding(), buffer.as_entire_binding(), lanterns.as_entire_binding(), shadows.uniform.as_entire_binding()],
        );
        let fog_view = fog.map_or(&self.no_fog.view, |t| &t.view);
        let g1 = super::bind_group(
            f.device,
            "particles::scene",
            f.cache.layout(self.pipeline, 1),
            &[
                tex(&targets.depth.view),
                tex(fog_view),
                wgpu::BindingResource::Sampler(&self.fog_sampler),
                tex(shadows.map_view()),
                wgpu::BindingResource::Sampler(&shadows.sampler),
            ],
        );
        let mut pass = f.fullscreen_pass("particles", &targets.hdr.view, wgpu::LoadOp::Load);
        pass.set_pipeline(draw);
        pass.set_bind_group(0, &g0, &[]);
        pass.set_bind_group(1, &g1, &[]);
        pass.draw(0..6, 0..count);
        true
    }
}
