//! sky: the physical atmosphere after Hillaire 2020. Four lookup tables — transmittance
//! (256×64) and multiple scattering (32×32), recomputed only when the atmosphere's parameters
//! change; the sky view (192×108) and aerial perspective (32×32×32), recomputed each frame from
//! the sun, moon and camera — then a full-screen pass that draws the sky, sun, moon and stars
//! where there is no geometry and applies aerial perspective where there is. The Reference
//! level ray-marches the same model per pixel, integrating the light's transmittance directly.
//! Reads: gbuffer.depth. Writes: lighting.hdr. Taps: sky.transmittance, sky.multiscatter,
//! sky.view, sky.aerial.
//! Shaders: shaders/passes/sky*.wgsl (model: shaders/lib/atmosphere.wgsl, sky_model.wgsl)

use super::{ran, LastFrame, Outcome, Pass, PassInit, PassKnobs, Skip, TapSpec};
use crate::render::taps::{TapKind, TapSource};
use crate::settings::preset::Preset;
use crate::render::frame::{Frame, ViewGpu};
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind};
use crate::render::targets::{Targets, HDR_FORMAT};
use crate::scene::atmosphere::{Atmosphere, AtmosphereGpu};
use crate::settings::Quality;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::sky::*;

pub const TRANSMITTANCE_SIZE: (u32, u32) = (256, 64);
pub const MULTISCATTER_SIZE: u32 = 32;
pub const SKY_VIEW_SIZE: (u32, u32) = (192, 108);
pub const AERIAL_SIZE: u32 = 32;
pub const LUT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

const C: wgpu::ShaderStages = wgpu::ShaderStages::COMPUTE;
const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;
const STORE_2D: BindingKind = BindingKind::StorageTexture { format: LUT_FORMAT, dim: TexDim::D2 };
const TEX_2D: BindingKind = BindingKind::Texture { dim: TexDim::D2 };

const CS: &[EntryDecl] = &[EntryDecl { name: "cs_main", stage: Stage::Compute }];

pub const TRANSMITTANCE_PIPELINE: PipelineDecl = PipelineDecl {
    label: "sky::transmittance",
    shader: "passes/sky_transmittance.wgsl",
    entries: CS,
    groups: &[&[BindingDecl::uniform(0, &crate::scene::atmosphere::AtmosphereGpu::LAYOUT, C), BindingDecl::new(1, STORE_2D, C)]],
};

pub const MULTISCATTER_PIPELINE: PipelineDecl = PipelineDecl {
    label: "sky::multiscatter",
    shader: "passes/sky_multiscatter.wgsl",
    entries: CS,
    groups: &[&[
        BindingDecl::uniform(0, &crate::scene::atmosphere::AtmosphereGpu::LAYOUT, C),
        BindingDecl::new(1, TEX_2D, C),
        BindingDecl::new(2, BindingKind::Sampler, C),
        BindingDecl::new(3, STORE_2D, C),
    ]],
};

const LUT_INPUTS_VIEW: &[BindingDecl] = &[
    BindingDecl::new(0, TEX_2D, C),
    BindingDecl::new(1, TEX_2D, C),
    BindingDecl::new(2, BindingKind::Sampler, C),
    BindingDecl::new(3, STORE_2D, C),
];
const LUT_FRAME: &[BindingDecl] =
    &[BindingDecl::uniform(0, &ViewGpu::LAYOUT, C), BindingDecl::uniform(1, &AtmosphereGpu::LAYOUT, C), BindingDecl::uniform(2, &SkyLutGpu::LAYOUT, C)];

pub const VIEW_PIPELINE: PipelineDecl =
    PipelineDecl { label: "sky::view", shader: "passes/sky_view.wgsl", entries: CS, groups: &[LUT_FRAME, LUT_INPUTS_VIEW] };

pub const AERIAL_PIPELINE: PipelineDecl = PipelineDecl {
    label: "sky::aerial",
    shader: "passes/sky_aerial.wgsl",
    entries: CS,
    groups: &[
        LUT_FRAME,
        &[
            BindingDecl::new(0, TEX_2D, C),
            BindingDecl::new(1, TEX_2D, C),
            BindingDecl::new(2, BindingKind::Sampler, C),
            BindingDecl::new(3, BindingKind::StorageTexture { format: LUT_FORMAT, dim: TexDim::D2Array }, C),
        ],
    ],
};

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "sky::main",
    shader: "passes/sky.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, F), BindingDecl::uniform(1, &crate::scene::atmosphere::AtmosphereGpu::LAYOUT, F), BindingDecl::uniform(2, &crate::render::passes::sky::SkyGpu::LAYOUT, F)],
        &[
            BindingDecl::new(0, BindingKind::DepthTexture { dim: TexDim::D2 }, F),
            BindingDecl::new(1, TEX_2D, F),
            BindingDecl::new(2, TEX_2D, F),
            BindingDecl::new(3, TEX_2D, F),
            BindingDecl::new(4, BindingKind::Texture { dim: TexDim::D2Array }, F),
            BindingDecl::new(5, BindingKind::Sampler, F),
            BindingDecl::new(6, BindingKind::Sampler, F),
        ],
    ],
};

/// The per-pixel reference march (`passes.sky.quality: Reference`): the main pass's shader
/// at another entry point, so the pipeline the other levels run holds none of the march's
/// code (a driver that compiles on first use compiles it only for those who ask for it).
pub const REFERENCE_PIPELINE: PipelineDecl = PipelineDecl {
    label: "sky::reference",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_reference", stage: Stage::Fragment }],
    ..PIPELINE
};

/// Aerial perspective over the surfaces: the main pass's shader at another entry point, drawn
/// over the pixels that hold a surface while the sky's entry point draws the others.
pub const SURFACES_PIPELINE: PipelineDecl = PipelineDecl {
    label: "sky::surfaces",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_aerial", stage: Stage::Fragment }],
    ..PIPELINE
};

pub const HDRI_PIPELINE: PipelineDecl = PipelineDecl {
    label: "sky::hdri",
    shader: "passes/sky_hdri.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, F), BindingDecl::uniform(1, &crate::render::hdri::HdriGpu::LAYOUT, F)],
        &[BindingDecl::new(0, BindingKind::DepthTexture { dim: TexDim::D2 }, F), BindingDecl::new(1, TEX_2D, F), BindingDecl::new(2, BindingKind::Sampler, F)],
    ],
};

/// A lookup table: its texture, the view passes sample, and (for arrays) the storage view.
pub struct Lut {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
}

impl Lut {
    fn new(device: &wgpu::Device, label: &str, w: u32, h: u32, layers: u32) -> Lut {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: layers },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: LUT_FORMAT,
            usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let dim = if layers > 1 { wgpu::TextureViewDimension::D2Array } else { wgpu::TextureViewDimension::D2 };
        let view = texture.create_view(&wgpu::TextureViewDescriptor { dimension: Some(dim), ..Default::default() });
        Lut { texture, view }
    }

    /// A 2D view of one layer, for taps.
    pub fn layer_view(&self, layer: u32) -> wgpu::TextureView {
        self.texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2),
            base_array_layer: layer,
            array_layer_count: Some(1),
            ..Default::default()
        })
    }
}

/// Steps of the sky-view march per quality level, and of the per-pixel reference.
pub fn view_steps(q: Quality) -> u32 {
    match q {
        Quality::Low => 16,
        Quality::Medium => 24,
        Quality::High | Quality::Reference => 32,
    }
}
pub const REFERENCE_STEPS: u32 = 256;

/// The atmosphere's lookup tables for this frame, as the passes that see the sky read them.
#[derive(Clone)]
pub struct SkyLuts {
    /// The `Atmosphere` uniform.
    pub atmosphere: wgpu::Buffer,
    pub transmittance: wgpu::TextureView,
    pub multiscatter: wgpu::TextureView,
    pub sky_view: wgpu::TextureView,
    pub aerial: wgpu::TextureView,
    pub clamp_sampler: wgpu::Sampler,
    /// Wraps in azimuth, for the sky view.
    pub wrap_sampler: wgpu::Sampler,
}

crate::uniform! {
    /// Mirrors `SkyLutParams` in shaders/passes/sky_view.wgsl and sky_aerial.wgsl.
    pub struct SkyLutGpu {
        /// Steps (view) or steps per slice (aerial), intensity, 1 / aerial distance scale, unused.
        pub params: [f32; 4],
    }
}
crate::uniform! {
    /// Mirrors `SkyParams` in shaders/passes/sky.wgsl.
    pub struct SkyGpu {
        /// Sun disc (1/0), intensity, moon disc (1/0), ray-marched reference (1/0).
        pub params: [f32; 4],
        /// Reference steps, aerial perspective (1/0), background (1/0), unused.
        pub more: [f32; 4],
    }
}

pub struct SkyPass {
    transmittance_pipeline: PipelineId,
    multiscatter_pipeline: PipelineId,
    view_pipeline: PipelineId,
    aerial_pipeline: PipelineId,
    pipeline: PipelineId,
    reference_pipeline: PipelineId,
    surfaces_pipeline: PipelineId,
    hdri_pipeline: PipelineId,
    pub atmosphere_buffer: wgpu::Buffer,
    lut_uniform: wgpu::Buffer,
    aerial_uniform: wgpu::Buffer,
    uniform: wgpu::Buffer,
    pub transmittance: Lut,
    pub multiscatter: Lut,
    pub sky_view: Lut,
    pub aerial: Lut,
    pub clamp_sampler: wgpu::Sampler,
    pub wrap_sampler: wgpu::Sampler,
    /// What the transmittance and multiscattering LUTs were baked from: the atmosphere and
    /// the latest build of their pipelines (a reload of their shaders bakes them again).
    baked: Option<(AtmosphereGpu, u64)>,
    /// What the sky-view and aerial-perspective LUTs were last computed from (the atmosphere,
    /// the pipelines, their parameters and the view's fields they read).
    viewed: Option<Vec<u32>>,
    /// Times the sky-view and aerial LUTs were computed (for tests).
    pub views: u32,
    /// How many times those two LUTs have been computed (for tests and `--explain`).
    pub bakes: u32,
}

impl SkyPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        let state = super::fullscreen_over(HDR_FORMAT);
        let uniform = |label, size: usize| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        SkyPass {
            transmittance_pipeline: cache.register(&TRANSMITTANCE_PIPELINE, PipelineKind::Compute),
            multiscatter_pipeline: cache.register(&MULTISCATTER_PIPELINE, PipelineKind::Compute),
            view_pipeline: cache.register(&VIEW_PIPELINE, PipelineKind::Compute),
            aerial_pipeline: cache.register(&AERIAL_PIPELINE, PipelineKind::Compute),
            pipeline: cache.register(&PIPELINE, super::shading(state.clone(), super::Where::Sky)),
            reference_pipeline: cache.register(&REFERENCE_PIPELINE, super::shading(state.clone(), super::Where::Sky)),
            surfaces_pipeline: cache.register(&SURFACES_PIPELINE, super::shading(state.clone(), super::Where::Surfaces)),
            hdri_pipeline: cache.register(&HDRI_PIPELINE, super::shading(state, super::Where::Sky)),
            atmosphere_buffer: uniform("sky::atmosphere", std::mem::size_of::<AtmosphereGpu>()),
            lut_uniform: uniform("sky::view_params", 16),
            aerial_uniform: uniform("sky::aerial_params", 16),
            uniform: uniform("sky::params", 32),
            transmittance: Lut::new(device, "sky::transmittance", TRANSMITTANCE_SIZE.0, TRANSMITTANCE_SIZE.1, 1),
            multiscatter: Lut::new(device, "sky::multiscatter", MULTISCATTER_SIZE, MULTISCATTER_SIZE, 1),
            sky_view: Lut::new(device, "sky::view", SKY_VIEW_SIZE.0, SKY_VIEW_SIZE.1, 1),
            aerial: Lut::new(device, "sky::aerial", AERIAL_SIZE, AERIAL_SIZE, AERIAL_SIZE),
            clamp_sampler: super::linear_sampler(device, "sky::clamp", wgpu::AddressMode::ClampToEdge),
            // Wraps in azimuth (u); v never leaves [0, 1] (sky_view_uv clamps it to texel centres).
            wrap_sampler: super::linear_sampler(device, "sky::wrap", wgpu::AddressMode::Repeat),
            baked: None,
            viewed: None,
            views: 0,
            bakes: 0,
        }
    }

    /// Computes the LUTs the frame needs: transmittance and multiple scattering only if the
    /// atmosphere changed, then the sky view and aerial perspective.
    /// The latest build of the LUTs' pipelines: what was computed from the LUTs is stale when
    /// it changes.
    pub fn luts_built(&self, cache: &PipelineCache) -> u64 {
        cache.built(&[self.transmittance_pipeline, self.multiscatter_pipeline, self.view_pipeline, self.aerial_pipeline])
    }

    pub fn prepare(&mut self, f: &mut Frame, p: &SkyParams, view: &ViewGpu) -> Result<SkyLuts, Skip> {
        let atmosphere = Atmosphere::from_params(p).gpu();
        let ids = [self.transmittance_pipeline, self.multiscatter_pipeline, self.view_pipeline, self.aerial_pipeline];
        // The two LUTs of the atmosphere alone are kept until it or their shaders change.
        let built = f.cache.built(&ids[..2]);
        let rebake = self.baked != Some((atmosphere, built));
        let Some(pipes) = ids.iter().map(|&id| f.cache.get_compute(id)).collect::<Option<Vec<_>>>() else { return Err(Skip::NOT_COMPILED) };
        let lut_params = SkyLutGpu { params: [view_steps(p.quality) as f32, p.intensity, 1.0, 0.0] };
        let aerial_params = SkyLutGpu { params: [4.0f32, p.intensity, p.aerial_distance_scale, 0.0] };
        // The view-dependent LUTs read only these of the view: while they hold (a still
        // camera, the same time of day) the last ones are still right.
        let mut viewed: Vec<u32> = bytemuck::cast_slice(bytemuck::bytes_of(&atmosphere)).to_vec();
        viewed.extend(bytemuck::cast_slice::<_, u32>(bytemuck::bytes_of(&lut_params)));
        viewed.extend(bytemuck::cast_slice::<_, u32>(bytemuck::bytes_of(&aerial_params)));
        viewed.extend(bytemuck::cast_slice::<_, u32>(bytemuck::cast_slice::<[f32; 4], u8>(&view.world_from_clip)));
        for v in [view.camera_pos, view.viewport, view.dir_to_sun, view.sun_top, view.dir_to_moon, view.moon_top] {
            viewed.extend(v.map(f32::to_bits));
        }
        let built_all = f.cache.built(&ids);
        viewed.extend([built_all as u32, (built_all >> 32) as u32]);
        let review = rebake || self.viewed.as_ref() != Some(&viewed);
        f.queue.write_buffer(&self.atmosphere_buffer, 0, bytemuck::bytes_of(&atmosphere));
        f.queue.write_buffer(&self.lut_uniform, 0, bytemuck::bytes_of(&lut_params));
        f.queue.write_buffer(&self.aerial_uniform, 0, bytemuck::bytes_of(&aerial_params));
        let tex = wgpu::BindingResource::TextureView;
        let samp = wgpu::BindingResource::Sampler(&self.clamp_sampler);
        let atm = self.atmosphere_buffer.as_entire_binding();
        let t_bind = super::bind_group(f.device, "sky::transmittance", f.cache.layout(ids[0], 0), &[atm.clone(), tex(&self.transmittance.view)]);
        let m_bind = super::bind_group(
            f.device,
            "sky::multiscatter",
            f.cache.layout(ids[1], 0),
            &[atm.clone(), tex(&self.transmittance.view), samp.clone(), tex(&self.multiscatter.view)],
        );
        let v0_res = [f.view.as_entire_binding(), atm.clone(), self.lut_uniform.as_entire_binding()];
        let v0 = super::bind_group(f.device, "sky::view_frame", f.cache.layout(ids[2], 0), &v0_res);
        let v1 = super::bind_group(
            f.device,
            "sky::view_inputs",
            f.cache.layout(ids[2], 1),
            &[tex(&self.transmittance.view), tex(&self.multiscatter.view), samp.clone(), tex(&self.sky_view.view)],
        );
        let a0_res = [f.view.as_entire_binding(), atm.clone(), self.aerial_uniform.as_entire_binding()];
        let a0 = super::bind_group(f.device, "sky::aerial_frame", f.cache.layout(ids[3], 0), &a0_res);
        let a1 = super::bind_group(
            f.device,
            "sky::aerial_inputs",
            f.cache.layout(ids[3], 1),
            &[tex(&self.transmittance.view), tex(&self.multiscatter.view), samp, tex(&self.aerial.view)],
        );
        let mut pass = f.enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("sky::luts"), timestamp_writes: f.timer.compute_pass("sky") });
        if rebake {
            pass.set_pipeline(pipes[0]);
            pass.set_bind_group(0, &t_bind, &[]);
            pass.dispatch_workgroups(TRANSMITTANCE_SIZE.0.div_ceil(8), TRANSMITTANCE_SIZE.1.div_ceil(8), 1);
            pass.set_pipeline(pipes[1]);
            pass.set_bind_group(0, &m_bind, &[]);
            pass.dispatch_workgroups(MULTISCATTER_SIZE.div_ceil(8), MULTISCATTER_SIZE.div_ceil(8), 1);
        }
        if review {
            pass.set_pipeline(pipes[2]);
            pass.set_bind_group(0, &v0, &[]);
            pass.set_bind_group(1, &v1, &[]);
            pass.dispatch_workgroups(SKY_VIEW_SIZE.0.div_ceil(8), SKY_VIEW_SIZE.1.div_ceil(8), 1);
            pass.set_pipeline(pipes[3]);
            pass.set_bind_group(0, &a0, &[]);
            pass.set_bind_group(1, &a1, &[]);
            pass.dispatch_workgroups(AERIAL_SIZE.div_ceil(8), AERIAL_SIZE.div_ceil(8), 1);
        }
        drop(pass);
        if review {
            self.viewed = Some(viewed);
            self.views += 1;
        }
        if rebake {
            self.baked = Some((atmosphere, built));
            self.bakes += 1;
        }
        Ok(SkyLuts {
            atmosphere: self.atmosphere_buffer.clone(),
            transmittance: self.transmittance.view.clone(),
            multiscatter: self.multiscatter.view.clone(),
            sky_view: self.sky_view.view.clone(),
            aerial: self.aerial.view.clone(),
            clamp_sampler: self.clamp_sampler.clone(),
            wrap_sampler: self.wrap_sampler.clone(),
        })
    }

    /// Draws the sky and applies aerial perspective over the lit scene.
    pub fn record(&self, f: &mut Frame, targets: &Targets, p: &SkyParams) -> Outcome<()> {
        let b = |x: bool| if x { 1.0f32 } else { 0.0 };
        let params = SkyGpu {
            params: [b(p.sun_disc), p.intensity, b(p.moon_disc), b(p.quality == Quality::Reference)],
            more: [REFERENCE_STEPS as f32, b(p.aerial_perspective), b(p.enabled), 0.0],
        };
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&params));
        let id = if p.quality == Quality::Reference { self.reference_pipeline } else { self.pipeline };
        let g0 = super::bind_group(
            f.device,
            "sky::frame",
            f.cache.layout(id, 0),
            &[f.view.as_entire_binding(), self.atmosphere_buffer.as_entire_binding(), self.uniform.as_entire_binding()],
        );
        let tex = wgpu::BindingResource::TextureView;
        let inputs = [
            tex(&targets.depth.view),
            tex(&self.transmittance.view),
            tex(&self.multiscatter.view),
            tex(&self.sky_view.view),
            tex(&self.aerial.view),
            wgpu::BindingResource::Sampler(&self.clamp_sampler),
            wgpu::BindingResource::Sampler(&self.wrap_sampler),
        ];
        let g1 = super::bind_group(f.device, "sky::inputs", f.cache.layout(id, 1), &inputs);
        let (Some(pipeline), Some(surfaces)) = (f.cache.get_render(id), f.cache.get_render(self.surfaces_pipeline)) else { return Err(Skip::NOT_COMPILED) };
        let mut pass = f.fullscreen_pass_over("sky", &targets.hdr.view, wgpu::LoadOp::Load, &targets.depth.view);
        pass.set_bind_group(0, &g0, &[]);
        pass.set_bind_group(1, &g1, &[]);
        pass.set_pipeline(pipeline);
        pass.draw(0..3, 0..1);
        // Without aerial perspective the surfaces are left as they are.
        if p.aerial_perspective {
            pass.set_pipeline(surfaces);
            pass.draw(0..3, 0..1);
        }
        ran((), if p.enabled { "sky enabled" } else { "aerial perspective only (passes.sky.enabled is false)" })
    }
}

impl SkyPass {
    /// Draws an HDRI behind the scene in place of the physical sky.
    pub fn record_hdri(&self, f: &mut Frame, targets: &Targets, hdri: &crate::render::hdri::GpuHdri) -> Outcome<()> {
        let map = &hdri.background;
        let g0 = super::bind_group(f.device, "sky::hdri_frame", f.cache.layout(self.hdri_pipeline, 0), &[f.view.as_entire_binding(), map.uniform.as_entire_binding()]);
        let tex = wgpu::BindingResource::TextureView;
        let g1 = super::bind_group(
            f.device,
            "sky::hdri_inputs",
            f.cache.layout(self.hdri_pipeline, 1),
            &[tex(&targets.depth.view), tex(&map.view), wgpu::BindingResource::Sampler(&hdri.sampler)],
        );
        let Some(pipeline) = f.cache.get_render(self.hdri_pipeline) else { return Err(Skip::NOT_COMPILED) };
        let mut pass = f.fullscreen_pass_over("sky", &targets.hdr.view, wgpu::LoadOp::Load, &targets.depth.view);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &g0, &[]);
        pass.set_bind_group(1, &g1, &[]);
        pass.draw(0..3, 0..1);
        ran((), "the HDRI behind the scene (passes.sky.hdri)")
    }
}

impl Pass for SkyPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&TRANSMITTANCE_PIPELINE, &MULTISCATTER_PIPELINE, &VIEW_PIPELINE, &AERIAL_PIPELINE, &PIPELINE, &REFERENCE_PIPELINE, &SURFACES_PIPELINE, &HDRI_PIPELINE];
    const TAPS: &'static [&'static str] = &["sky.transmittance", "sky.multiscatter", "sky.view", "sky.aerial"];

    fn new(init: &mut PassInit) -> Self {
        SkyPass::new(init.device, init.cache)
    }

    fn tap(&self, name: &str, _last: &LastFrame) -> Result<TapSpec, String> {
        let color = |view: wgpu::TextureView, kind, size| TapSpec { source: TapSource::Color(view, 0), kind, size };
        Ok(match name {
            "sky.transmittance" => color(self.transmittance.view.clone(), TapKind::Color, TRANSMITTANCE_SIZE),
            "sky.multiscatter" => color(self.multiscatter.view.clone(), TapKind::Hdr, (MULTISCATTER_SIZE, MULTISCATTER_SIZE)),
            "sky.view" => color(self.sky_view.view.clone(), TapKind::Hdr, SKY_VIEW_SIZE),
            _ => color(self.aerial.layer_view(8), TapKind::Hdr, (AERIAL_SIZE, AERIAL_SIZE)),
        })
    }

    fn knobs(base: &Preset) -> Option<PassKnobs> {
        let knobs = PassKnobs::new("sky", &["sky"], base, |_| {}, |p| p.passes.sky.quality = Quality::Reference);
        Some(knobs.knob("quality", &Quality::ALL, |p, q| p.passes.sky.quality = q))
    }
}
