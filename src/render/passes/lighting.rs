//! lighting: deferred shading — the directional light (sun by day, moon by night) through the
//! cascaded shadow map with the Cook–Torrance BRDF (GGX, height-correlated Smith, Schlick),
//! plus image-based sky light from the environment pass with a split-sum BRDF table computed
//! once on the GPU.
//! Reads: gbuffer.*, ssao.blurred, shadows.map, environment.*. Writes: lighting.hdr (pre-exposed radiance).
//! Taps: lighting.hdr, lighting.brdf_lut.
//! Shaders: shaders/passes/lighting.wgsl, lighting_brdf_lut.wgsl (BRDF: shaders/lib/brdf.wgsl)

use super::clouds::CloudShadow;
use super::environment::Environment;
use super::gbuffer::GBuffer;
use super::shadows::ShadowMaps;
use super::ssao::Occlusion;
use super::{ran, LastFrame, Outcome, Pass, PassInit, Skip, TapSpec};
use crate::render::taps::{TapKind, TapSource};
use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId};
use crate::render::targets::{Targets, HDR_FORMAT};
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::lighting::*;

const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "lighting::main",
    shader: "passes/lighting.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[
            BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, F),
            BindingDecl::uniform(1, &crate::render::passes::shadows::CascadesGpu::LAYOUT, F),
            BindingDecl::uniform(2, &crate::render::passes::lighting::LightingGpu::LAYOUT, F),
            BindingDecl::uniform(3, &crate::render::passes::clouds::CloudsGpu::LAYOUT, F),
        ],
        &[
            BindingDecl::new(0, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(1, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F),
            BindingDecl::new(2, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(3, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F),
            BindingDecl::new(4, BindingKind::DepthTexture { dim: TexDim::D2 }, F),
            BindingDecl::new(5, BindingKind::DepthTexture { dim: TexDim::D2Array }, F),
            BindingDecl::new(6, BindingKind::ComparisonSampler, F),
            BindingDecl::new(7, BindingKind::TextureUnfilterable { dim: TexDim::D2Array }, F),
        ],
        &[
            BindingDecl::new(0, BindingKind::Texture { dim: TexDim::Cube }, F),
            BindingDecl::new(1, BindingKind::Texture { dim: TexDim::Cube }, F),
            BindingDecl::new(2, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(3, BindingKind::Sampler, F),
            BindingDecl::new(4, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(5, BindingKind::Sampler, F),
            BindingDecl::new(6, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F),
        ],
    ],
};

/// The variance filters' pipeline (`passes.shadows.filter` Vsm or Evsm): the main pass's
/// shader at another entry point, so the PCF pipeline holds none of the moments' code (a driver
/// that compiles on first use compiles it only for the presets that filter by variance).
pub const VARIANCE_PIPELINE: PipelineDecl = PipelineDecl {
    label: "lighting::variance",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_variance", stage: Stage::Fragment }],
    ..PIPELINE
};

pub const BRDF_LUT_SIZE: u32 = 64;

pub const BRDF_LUT_PIPELINE: PipelineDecl = PipelineDecl {
    label: "lighting::brdf_lut",
    shader: "passes/lighting_brdf_lut.wgsl",
    entries: &[EntryDecl { name: "cs_main", stage: Stage::Compute }],
    groups: &[&[BindingDecl::new(
        0,
        BindingKind::StorageTexture { format: wgpu::TextureFormat::Rgba16Float, dim: TexDim::D2 },
        wgpu::ShaderStages::COMPUTE,
    )]],
};

/// What lighting reads besides its own settings: the G-buffer and every light's inputs.
pub struct LightingInputs<'a> {
    pub gbuffer: &'a GBuffer,
    pub shadows: &'a ShadowMaps,
    pub environment: &'a Environment,
    pub clouds: &'a CloudShadow,
    pub occlusion: &'a Occlusion,
    /// Fraction of up-facing surfaces under snow (0 without snow).
    pub snow_cover: f32,
    /// How far above the mean water level the waves wet what stands in them, m (0 without a sea).
    pub wet_to_m: f32,
}

/// The lit frame (in the HDR target) and the lighting parameters other lights reuse.
#[derive(Clone)]
pub struct Lit {
    /// The `LightingParams` uniform (the lanterns' light reads the snow cover from it).
    pub params: wgpu::Buffer,
    /// The split-sum BRDF table, for the surfaces lit forward.
    pub brdf_lut: wgpu::TextureView,
}

crate::uniform! {
    /// Mirrors `LightingParams` in shaders/lib/lighting.wgsl.
    pub struct LightingGpu {
        /// Ambient intensity, specular ambient intensity, shadows on (1/0), specular mip count.
        pub params: [f32; 4],
        /// Settled snow cover (0-1), the top of what the waves wet (m above the mean water level; 0 without a sea), unused ×2.
        pub snow: [f32; 4],
    }
}

pub struct LightingPass {
    pipeline: PipelineId,
    variance_pipeline: PipelineId,
    lut_pipeline: PipelineId,
    uniform: wgpu::Buffer,
    /// The split-sum table (r: scale A, g: bias B on F0) by N·V and roughness.
    pub brdf_lut: wgpu::Texture,
    pub brdf_lut_view: wgpu::TextureView,
    /// The LUT pipeline's build the table was computed with (None: not yet): a reload of its
    /// shader computes it again.
    lut_built: Option<u64>,
}

impl LightingPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        // The sky's pixels stay black: only the surfaces are lit.
        let pipeline = cache.register(&PIPELINE, super::fullscreen_over_surfaces(HDR_FORMAT));
        let variance_pipeline = cache.register(&VARIANCE_PIPELINE, super::fullscreen_over_surfaces(HDR_FORMAT));
        let uniform = super::uniform_buffer::<LightingGpu>(device, "lighting::params");
        let brdf_lut = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("lighting::brdf_lut"),
            size: wgpu::Extent3d { width: BRDF_LUT_SIZE, height: BRDF_LUT_SIZE, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba16Float,
            usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let brdf_lut_view = brdf_lut.create_view(&Default::default());
        let lut_pipeline = cache.register(&BRDF_LUT_PIPELINE, crate::render::pipelines::PipelineKind::Compute);
        LightingPass { pipeline, variance_pipeline, lut_pipeline, uniform, brdf_lut, brdf_lut_view, lut_built: None }
    }

    /// Computes the split-sum table on first use, and again after its shader is reloaded.
    fn ensure_lut(&mut self, f: &mut Frame) {
        let built = f.cache.built(&[self.lut_pipeline]);
        if self.lut_built == Some(built) {
            return;
        }
        let Some(pipeline) = f.cache.get_compute(self.lut_pipeline) else { return };
        let bind = super::bind_group(f.device, "lighting::brdf_lut", f.cache.layout(self.lut_pipeline, 0), &[wgpu::BindingResource::TextureView(&self.brdf_lut_view)]);
        let mut pass = f.enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("lighting::brdf_lut"), timestamp_writes: None });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(BRDF_LUT_SIZE / 8, BRDF_LUT_SIZE / 8, 1);
        drop(pass);
        self.lut_built = Some(built);
    }

    /// Lights the G-buffer into the HDR target.
    pub fn record(&mut self, f: &mut Frame, targets: &Targets, inputs: LightingInputs, p: &LightingParams) -> Outcome<Lit> {
        let LightingInputs { gbuffer: gbuf, shadows, environment, clouds, occlusion, snow_cover, wet_to_m } = inputs;
        let (env, env_sampler, shadows_on) = (&environment.maps, &environment.sampler, shadows.on);
        self.ensure_lut(f);
        let params = LightingGpu {
            params: [p.ambient_intensity, p.specular_ambient_intensity, if shadows_on { 1.0 } else { 0.0 }, env.specular.mips as f32],
            snow: [snow_cover, wet_to_m, 0.0, 0.0],
        };
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&params));
        let id = if shadows.variance { self.variance_pipeline } else { self.pipeline };
        let frame = [f.view.as_entire_binding(), shadows.uniform.as_entire_binding(), self.uniform.as_entire_binding(), clouds.uniform.as_entire_binding()];
        let g0 = super::bind_group(f.device, "lighting::frame", f.cache.layout(id, 0), &frame);
        let tex = wgpu::BindingResource::TextureView;
        let inputs = [
            tex(&gbuf.albedo),
            tex(&gbuf.normal),
            tex(&gbuf.material),
            tex(&gbuf.emissive),
            tex(&gbuf.depth),
            tex(&shadows.map),
            wgpu::BindingResource::Sampler(&shadows.sampler),
            tex(&shadows.moments),
        ];
        let g1 = super::bind_group(f.device, "lighting::gbuffer", f.cache.layout(id, 1), &inputs);
        let ibl = [
            tex(&env.irradiance.view),
            tex(&env.specular.view),
            tex(&self.brdf_lut_view),
            wgpu::BindingResource::Sampler(env_sampler),
            tex(&clouds.weather),
            wgpu::BindingResource::Sampler(&clouds.sampler),
            tex(&occlusion.ao),
        ];
        let g2 = super::bind_group(f.device, "lighting::environment", f.cache.layout(id, 2), &ibl);
        let Some(pipeline) = f.cache.get_render(id) else { return Err(Skip::NOT_COMPILED) };
        let clear = wgpu::LoadOp::Clear(wgpu::Color::BLACK);
        let mut pass = f.fullscreen_pass_over("lighting", &targets.hdr.view, clear, &gbuf.depth);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &g0, &[]);
        pass.set_bind_group(1, &g1, &[]);
        pass.set_bind_group(2, &g2, &[]);
        pass.draw(0..3, 0..1);
        ran(Lit { params: self.uniform.clone(), brdf_lut: self.brdf_lut_view.clone() }, "always")
    }
}

impl Pass for LightingPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&PIPELINE, &VARIANCE_PIPELINE, &BRDF_LUT_PIPELINE];
    const TAPS: &'static [&'static str] = &["lighting.hdr", "lighting.brdf_lut"];

    fn new(init: &mut PassInit) -> Self {
        LightingPass::new(init.device, init.cache)
    }

    fn tap(&self, name: &str, last: &LastFrame) -> Result<TapSpec, String> {
        Ok(match name {
            "lighting.hdr" => last.full(&last.targets.hdr.view, 0, TapKind::Hdr),
            _ => TapSpec { source: TapSource::Color(self.brdf_lut_view.clone(), 0), kind: TapKind::Data, size: (BRDF_LUT_SIZE, BRDF_LUT_SIZE) },
        })
    }
}
