//! lighting: deferred shading — the directional light (sun by day, moon by night) through the
//! cascaded shadow map with the Cook–Torrance BRDF (GGX, height-correlated Smith, Schlick),
//! plus image-based sky light from the environment pass with a split-sum BRDF table computed
//! once on the GPU.
//! Reads: gbuffer.*, ssao.blurred, shadows.map, environment.*. Writes: lighting.hdr (pre-exposed radiance).
//! Taps: lighting.hdr, lighting.brdf_lut.
//! Shaders: shaders/passes/lighting.wgsl, lighting_brdf_lut.wgsl (BRDF: shaders/lib/brdf.wgsl)

use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId};
use crate::render::targets::{Targets, HDR_FORMAT};
use crate::settings;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

settings! {
    /// Tunables under `passes.lighting`.
    pub struct LightingParams {
        /// Multiplier on the environment's diffuse sky light (default 1, range 0-4).
        ambient_intensity: f32 = 1.0 => 0.0..=4.0,
        /// Multiplier on the environment seen in reflections (default 1, range 0-4).
        specular_ambient_intensity: f32 = 1.0 => 0.0..=4.0,
    }
}

const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "lighting::main",
    shader: "passes/lighting.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[
            BindingDecl::new(0, BindingKind::Uniform, F),
            BindingDecl::new(1, BindingKind::Uniform, F),
            BindingDecl::new(2, BindingKind::Uniform, F),
            BindingDecl::new(3, BindingKind::Uniform, F),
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

pub struct LightingPass {
    pipeline: PipelineId,
    lut_pipeline: PipelineId,
    /// Its parameters (the lanterns' light reads the snow cover from it too).
    pub uniform: wgpu::Buffer,
    /// The split-sum table (r: scale A, g: bias B on F0) by N·V and roughness.
    pub brdf_lut: wgpu::Texture,
    pub brdf_lut_view: wgpu::TextureView,
    lut_ready: bool,
}

impl LightingPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        let pipeline = cache.register(
            &PIPELINE,
            super::fullscreen(HDR_FORMAT),
        );
        let uniform = super::params_uniform_sized(device, "lighting::params", 32);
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
        LightingPass { pipeline, lut_pipeline, uniform, brdf_lut, brdf_lut_view, lut_ready: false }
    }

    /// Computes the split-sum table on first use.
    fn ensure_lut(&mut self, f: &mut Frame) {
        if self.lut_ready {
            return;
        }
        let Some(pipeline) = f.cache.get_compute(self.lut_pipeline) else { return };
        let bind = super::bind_group(f.device, "lighting::brdf_lut", f.cache.layout(self.lut_pipeline, 0), &[wgpu::BindingResource::TextureView(&self.brdf_lut_view)]);
        let mut pass = f.enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("lighting::brdf_lut"), timestamp_writes: None });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(BRDF_LUT_SIZE / 8, BRDF_LUT_SIZE / 8, 1);
        drop(pass);
        self.lut_ready = true;
    }

    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &mut self,
        f: &mut Frame,
        shadows: &super::shadows::ShadowsPass,
        shadows_on: bool,
        env: &super::environment::EnvMaps,
        env_sampler: &wgpu::Sampler,
        clouds: (&wgpu::Buffer, &wgpu::TextureView, &wgpu::Sampler),
        ssao: &wgpu::TextureView,
        targets: &Targets,
        p: &LightingParams,
        snow_cover: f32,
    ) -> bool {
        self.ensure_lut(f);
        let params = [p.ambient_intensity, p.specular_ambient_intensity, if shadows_on { 1.0 } else { 0.0 }, env.specular.mips as f32, snow_cover, 0.0, 0.0, 0.0];
        f.queue.write_buffer(&self.uniform, 0, bytemuck::cast_slice(&params));
        let frame = [f.view.as_entire_binding(), shadows.uniform.as_entire_binding(), self.uniform.as_entire_binding(), clouds.0.as_entire_binding()];
        let g0 = super::bind_group(f.device, "lighting::frame", f.cache.layout(self.pipeline, 0), &frame);
        let tex = wgpu::BindingResource::TextureView;
        let inputs = [
            tex(&targets.albedo.view),
            tex(&targets.normal.view),
            tex(&targets.material.view),
            tex(&targets.emissive.view),
            tex(&targets.depth.view),
            tex(shadows.map_view()),
            wgpu::BindingResource::Sampler(&shadows.sampler),
            tex(shadows.moments_view()),
        ];
        let g1 = super::bind_group(f.device, "lighting::gbuffer", f.cache.layout(self.pipeline, 1), &inputs);
        let ibl = [
            tex(&env.irradiance.view),
            tex(&env.specular.view),
            tex(&self.brdf_lut_view),
            wgpu::BindingResource::Sampler(env_sampler),
            tex(clouds.1),
            wgpu::BindingResource::Sampler(clouds.2),
            tex(ssao),
        ];
        let g2 = super::bind_group(f.device, "lighting::environment", f.cache.layout(self.pipeline, 2), &ibl);
        let Some(pipeline) = f.cache.get_render(self.pipeline) else { return false };
        let clear = wgpu::LoadOp::Clear(wgpu::Color::BLACK);
        let mut pass = f.fullscreen_pass("lighting", &targets.hdr.view, clear);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &g0, &[]);
        pass.set_bind_group(1, &g1, &[]);
        pass.set_bind_group(2, &g2, &[]);
        pass.draw(0..3, 0..1);
        true
    }
}
