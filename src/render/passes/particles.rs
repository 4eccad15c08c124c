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

use super::dof::Lens;
use super::lanterns::LanternLights;
use super::shadows::ShadowMaps;
use super::ocean::OceanFields;
use super::volumetrics::Fog;
use super::{ran, Outcome, Pass, PassInit, Skip};
use crate::render::frame::FrameSetup;
use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind};
use crate::render::targets::{Target, Targets, HDR_FORMAT};
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::particles::*;

/// The simulation's time step, seconds: one per rendered frame.
pub const FRAME_DT: f32 = 1.0 / 60.0;
/// Bytes per particle (three vec4s).
pub const PARTICLE_BYTES: u64 = 48;

crate::uniform! {
    /// Mirrors `ParticleSim` in shaders/lib/particles.wgsl.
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
        pub spray_count: [u32; 4],
        pub spray: [f32; 4],
        pub spray_drop: [f32; 4],
        pub ocean: [f32; 4],
    }
}

const C: wgpu::ShaderStages = wgpu::ShaderStages::COMPUTE;
const VF: wgpu::ShaderStages = wgpu::ShaderStages::VERTEX_FRAGMENT;
const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;

pub const SIM_PIPELINE: PipelineDecl = PipelineDecl {
    label: "particles::sim",
    shader: "passes/particles_sim.wgsl",
    entries: &[EntryDecl { name: "cs_main", stage: Stage::Compute }],
    groups: &[&[
        BindingDecl::uniform(0, &crate::render::passes::particles::ParticleSimGpu::LAYOUT, C),
        BindingDecl::new(1, BindingKind::Storage { read_only: false }, C),
        BindingDecl::new(2, BindingKind::Texture { dim: TexDim::D2Array }, C),
        BindingDecl::new(3, BindingKind::Texture { dim: TexDim::D2Array }, C),
        BindingDecl::new(4, BindingKind::Sampler, C),
    ]],
};

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "particles::draw",
    shader: "passes/particles.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[
            BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, VF),
            BindingDecl::uniform(1, &crate::render::passes::particles::ParticleSimGpu::LAYOUT, VF),
            BindingDecl::new(2, BindingKind::Storage { read_only: true }, wgpu::ShaderStages::VERTEX),
            BindingDecl::uniform(3, &crate::render::passes::lanterns::LanternsGpu::LAYOUT, VF),
            BindingDecl::new(4, BindingKind::Storage { read_only: true }, wgpu::ShaderStages::VERTEX),
        ],
        &[
            BindingDecl::new(0, BindingKind::DepthTexture { dim: TexDim::D2 }, F),
            BindingDecl::new(1, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(2, BindingKind::Sampler, F),
        ],
    ],
};

/// What a particle's vertices share, once per particle: the light's visibility and the focus.
pub const LIGHT_PIPELINE: PipelineDecl = PipelineDecl {
    label: "particles::light",
    shader: "passes/particles_light.wgsl",
    entries: &[EntryDecl { name: "cs_main", stage: Stage::Compute }],
    groups: &[
        &[
            BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, C),
            BindingDecl::uniform(1, &crate::render::passes::particles::ParticleSimGpu::LAYOUT, C),
            BindingDecl::new(2, BindingKind::Storage { read_only: true }, C),
            BindingDecl::uniform(3, &crate::render::passes::shadows::CascadesGpu::LAYOUT, C),
            BindingDecl::new(4, BindingKind::Storage { read_only: false }, C),
        ],
        &[
            BindingDecl::new(0, BindingKind::DepthTexture { dim: TexDim::D2 }, C),
            BindingDecl::new(1, BindingKind::DepthTexture { dim: TexDim::D2Array }, C),
            BindingDecl::new(2, BindingKind::ComparisonSampler, C),
        ],
    ],
};

/// Bytes per particle of the light buffer (two floats).
const LIGHT_BYTES: u64 = 8;

/// What the simulation must start again for: counts (the spray's too: the buffer is laid out by
/// them), seed and emitters.
fn sequence_key(g: &ParticleSimGpu) -> Vec<u32> {
    let mut k = g.counts.to_vec();
    k.push(g.spray_count[0]);
    k.extend(g.emitters[..g.counts[2] as usize].iter().flat_map(|e| e[..3].iter().map(|x| x.to_bits())));
    k
}

/// A view's particle simulation (see [`crate::render::View`]): it carries from frame to frame.
#[derive(Default)]
pub struct ParticleState {
    /// 12 words per particle (see [`PARTICLE_BYTES`]).
    pub buffer: Option<wgpu::Buffer>,
    /// What the simulation was started for; a change starts it again.
    key: Vec<u32>,
    /// Particles in the buffer.
    pub count: u32,
}

impl ParticleState {
    /// The next frame starts a new simulation (with its warm-up).
    pub fn reset(&mut self) {
        self.key.clear();
    }
}

/// What the particles are lit, fogged and blurred by.
pub struct ParticleInputs<'a> {
    pub lanterns: &'a LanternLights,
    pub shadows: &'a ShadowMaps,
    pub fog: Option<&'a Fog>,
    pub lens: Option<&'a Lens>,
    /// The sea the spray is torn from (none: no spray).
    pub ocean: Option<&'a OceanFields>,
    /// Seconds since the sequence started, and the 1/60 s steps this frame advances.
    pub clock: (f32, u32),
}

pub struct ParticlesPass {
    sim_pipeline: PipelineId,
    light_pipeline: PipelineId,
    pipeline: PipelineId,
    /// Per particle, what its vertices share (see [`LIGHT_PIPELINE`]); grown as needed.
    lit: Option<wgpu::Buffer>,
    uniform: wgpu::Buffer,
    no_fog: Target,
    /// Stands in for the ocean's textures when there is none.
    no_ocean: wgpu::TextureView,
    ocean_sampler: wgpu::Sampler,
    fog_sampler: wgpu::Sampler,
    cleared: bool,
}

/// Terminal fall speed of a raindrop of diameter `d_mm` in still air at sea level, m/s (Atlas,
/// Srivastava and Sekhon 1973's fit to Gunn and Kinzer 1949): 9.65 − 10.3 e^(−0.6 D).
pub fn rain_terminal_speed(d_mm: f32) -> f32 {
    (9.65 - 10.3 * (-0.6 * d_mm).exp()).max(0.1)
}

/// Terminal fall speed of a spray drop of diameter `d_mm` (m/s): Stokes' law (water in air,
/// μ = 1.8·10⁻⁵ Pa s) up to 0.1 mm, where the drop's Reynolds number is about one; Atlas et
/// al.'s fit of Gunn and Kinzer from 0.3 mm; linear between.
pub fn spray_terminal_speed(d_mm: f32) -> f32 {
    let stokes = |d: f32| 9.81 * (d * 1e-3).powi(2) * 1000.0 / (18.0 * 1.8e-5);
    match d_mm {
        d if d <= 0.1 => stokes(d).max(1e-3),
        d if d >= 0.3 => rain_terminal_speed(d),
        d => stokes(0.1) + (rain_terminal_speed(0.3) - stokes(0.1)) * (d - 0.1) / 0.2,
    }
}

/// The uniform for this frame. `emitters` are the lit lanterns' positions with their flame strength.
pub fn sim_gpu(p: &ParticleParams, camera: glam::Vec3, emitters: &[[f32; 4]], sky_luminance: f32) -> ParticleSimGpu {
    let mut g: ParticleSimGpu = bytemuck::Zeroable::zeroed();
    let falling = if p.rain { p.rain_count } else if p.snow { p.snow_count } else { 0 };
    let lanterns = if p.fire { emitters.len().min(8) as u32 } else { 0 };
    g.counts = [falling, if lanterns > 0 { p.fire_count } else { 0 }, lanterns, p.seed];
    g.camera = [camera.x, camera.y, camera.z, p.snow_radius_m];
    g.snow = if p.rain {
        // Drops fall straight at their terminal speed (no sway); the size is the radius.
        [rain_terminal_speed(p.drop_diameter_mm), p.drop_diameter_mm * 0.5e-3, p.snow_height_m, 0.0]
    } else {
        [p.fall_speed, p.flake_size_m, p.snow_height_m, p.turbulence]
    };
    g.blur[2] = if p.rain { 1.0 } else { 0.0 };
    g.wind = [p.wind[0], p.wind[1], p.wind[2], sky_luminance];
    g.fire = [p.fire_rise, p.fire_height_m, p.fire_size_m, p.fire_luminance];
    for (i, e) in emitters.iter().take(8).enumerate() {
        g.emitters[i] = *e;
    }
    g
}

/// The spray of a sea: how many particles, the wind over the water and the drops (see
/// `ParticleSim` in shaders/lib/particles.wgsl).
pub fn with_spray(g: &mut ParticleSimGpu, p: &ParticleParams, ocean: &OceanFields) {
    let (dir, u10) = ocean.wind;
    let us = crate::scene::ocean::friction_velocity(u10.max(0.1));
    g.spray_count = [p.spray_count, 0, 0, 0];
    g.spray = [u10, dir[0], dir[1], p.spray_onset_m_s];
    g.spray_drop = [spray_terminal_speed(p.spray_drop_diameter_mm), p.spray_puff_m, p.spray_radius_m, crate::scene::ocean::roughness_length(us)];
    let l = ocean.lengths;
    g.ocean = [l[0], l[1], l[2], ocean.n as f32];
}

impl ParticlesPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        // Premultiplied: flakes (alpha > 0) blend over, flames (alpha 0) add.
        let draw = super::blended(HDR_FORMAT, wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING);
        ParticlesPass {
            sim_pipeline: cache.register(&SIM_PIPELINE, PipelineKind::Compute),
            light_pipeline: cache.register(&LIGHT_PIPELINE, PipelineKind::Compute),
            lit: None,
            pipeline: cache.register(&PIPELINE, draw),
            uniform: super::uniform_buffer::<ParticleSimGpu>(device, "particles::sim"),
            no_fog: Target::new(device, "particles::no_fog", 1, 1, 1, HDR_FORMAT),
            no_ocean: Target::new(device, "particles::no_ocean", 1, 1, 1, HDR_FORMAT)
                .texture
                .create_view(&wgpu::TextureViewDescriptor { dimension: Some(wgpu::TextureViewDimension::D2Array), ..Default::default() }),
            ocean_sampler: super::linear_sampler(device, "particles::ocean", wgpu::AddressMode::Repeat),
            fog_sampler: super::linear_sampler(device, "particles::fog", wgpu::AddressMode::ClampToEdge),
            cleared: false,
        }
    }

    /// Advances the view's simulation by the inputs' clock and draws it.
    pub fn record(&mut self, f: &mut Frame, state: &mut ParticleState, targets: &Targets, inputs: ParticleInputs, frame: &FrameSetup, p: &ParticleParams) -> Outcome<()> {
        let ParticleInputs { lanterns, shadows, fog, lens, ocean, clock: (t, frame_steps) } = inputs;
        let mut g = sim_gpu(p, frame.camera.position, &lanterns.flames, frame.sky_luminance);
        if let (Some(o), true) = (ocean, p.spray) {
            with_spray(&mut g, p, o);
        }
        if let Some(l) = lens {
            (g.lens, g.blur[0], g.blur[1]) = (l.lens, l.max_coc_px, 1.0);
        }
        let count = g.counts[0] + g.counts[1] * g.counts[2] + g.spray_count[0];
        if count == 0 {
            return Err(Skip("nothing to simulate: snow, rain and spray (or the ocean it needs) are off and no flame burns (fire off or no lantern lit)".into()));
        }
        let (Some(sim), Some(light), Some(draw)) = (f.cache.get_compute(self.sim_pipeline), f.cache.get_compute(self.light_pipeline), f.cache.get_render(self.pipeline)) else {
            return Err(Skip::NOT_COMPILED);
        };
        if self.lit.as_ref().is_none_or(|b| b.size() < count as u64 * LIGHT_BYTES) {
            self.lit = Some(f.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("particles::lit"),
                size: count as u64 * LIGHT_BYTES,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            }));
        }
        let Some(lit) = self.lit.as_ref() else { return Err(Skip::NOT_COMPILED) };
        if !self.cleared {
            let _ = super::fullscreen_pass(&mut f.enc, "particles::no_fog", &self.no_fog.view, wgpu::LoadOp::Clear(wgpu::Color { r: 0.0, g: 0.0, b: 0.0, a: 1.0 }), None);
            self.cleared = true;
        }
        let key = sequence_key(&g);
        let fresh = key != state.key || state.buffer.is_none() || t <= 0.0;
        if state.buffer.as_ref().is_none_or(|b| b.size() < count as u64 * PARTICLE_BYTES) {
            state.buffer = Some(f.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("particles::state"),
                size: count as u64 * PARTICLE_BYTES,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }));
        }
        let Some(buffer) = state.buffer.as_ref() else { return Err(Skip::NOT_COMPILED) };
        // A new sequence initialises and runs the warm-up; otherwise one step per frame.
        let steps = if fresh { (p.warmup_s / FRAME_DT).round() as u32 } else { frame_steps };
        let start = if fresh { t - p.warmup_s } else { t };
        g.step = [FRAME_DT, steps as f32, if fresh { 0.0 } else { 1.0 }, start];
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&g));
        state.key = key;
        state.count = count;
        let tex = wgpu::BindingResource::TextureView;
        let (displacement, derivatives) = match ocean {
            Some(o) if g.spray_count[0] > 0 => (&o.displacement.view, &o.derivatives.view),
            _ => (&self.no_ocean, &self.no_ocean),
        };
        let bind = super::bind_group(
            f.device,
            "particles::sim",
            f.cache.layout(self.sim_pipeline, 0),
            &[self.uniform.as_entire_binding(), buffer.as_entire_binding(), tex(displacement), tex(derivatives), wgpu::BindingResource::Sampler(&self.ocean_sampler)],
        );
        {
            let mut pass = f.enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("particles"), timestamp_writes: f.timer.compute_pass("particles") });
            pass.set_pipeline(sim);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(count.div_ceil(64), 1, 1);
        }
        // Bound to this frame's count: the buffers may be larger.
        let (state_now, lit_now) = (
            wgpu::BufferBinding { buffer, offset: 0, size: std::num::NonZeroU64::new(count as u64 * PARTICLE_BYTES) },
            wgpu::BufferBinding { buffer: lit, offset: 0, size: std::num::NonZeroU64::new(count as u64 * LIGHT_BYTES) },
        );
        let l0 = super::bind_group(
            f.device,
            "particles::light",
            f.cache.layout(self.light_pipeline, 0),
            &[
                f.view.as_entire_binding(),
                self.uniform.as_entire_binding(),
                wgpu::BindingResource::Buffer(state_now.clone()),
                shadows.uniform.as_entire_binding(),
                wgpu::BindingResource::Buffer(lit_now.clone()),
            ],
        );
        let l1 = super::bind_group(
            f.device,
            "particles::light_maps",
            f.cache.layout(self.light_pipeline, 1),
            &[tex(&targets.depth.view), tex(&shadows.map), wgpu::BindingResource::Sampler(&shadows.sampler)],
        );
        {
            let mut pass = f.enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("particles::light"), timestamp_writes: f.timer.compute_pass("particles") });
            pass.set_pipeline(light);
            pass.set_bind_group(0, &l0, &[]);
            pass.set_bind_group(1, &l1, &[]);
            pass.dispatch_workgroups(count.div_ceil(64), 1, 1);
        }
        let g0 = super::bind_group(
            f.device,
            "particles::draw",
            f.cache.layout(self.pipeline, 0),
            &[f.view.as_entire_binding(), self.uniform.as_entire_binding(), buffer.as_entire_binding(), lanterns.uniform.as_entire_binding(), wgpu::BindingResource::Buffer(lit_now)],
        );
        let fog_view = fog.map_or(&self.no_fog.view, |t| &t.inscatter);
        let g1 = super::bind_group(
            f.device,
            "particles::scene",
            f.cache.layout(self.pipeline, 1),
            &[tex(&targets.depth.view), tex(fog_view), wgpu::BindingResource::Sampler(&self.fog_sampler)],
        );
        let mut pass = f.fullscreen_pass("particles", &targets.hdr.view, wgpu::LoadOp::Load);
        pass.set_pipeline(draw);
        pass.set_bind_group(0, &g0, &[]);
        pass.set_bind_group(1, &g1, &[]);
        pass.draw(0..count.saturating_mul(6), 0..1);
        ran((), "passes.particles.enabled")
    }
}

impl Pass for ParticlesPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&SIM_PIPELINE, &LIGHT_PIPELINE, &PIPELINE];

    fn new(init: &mut PassInit) -> Self {
        ParticlesPass::new(init.device, init.cache)
    }
}
