//! water: the ocean's surface, shaded forward over the lit scene (model in
//! shaders/passes/water.wgsl): a polar grid to the horizon displaced by the ocean's cascades,
//! Fresnel, screen-space and environment reflection, refraction with depth absorption and
//! scattering, the light's glint with roughness from unresolved slopes, foam, and the Frostbite
//! fast subsurface-scattering term whose parameters are live here.
//! Reads: ocean.*, lighting.hdr (copied), gbuffer.depth (copied), shadows.map, environment.*.
//! Writes: lighting.hdr, gbuffer.depth. Taps: lighting.hdr.
//! Shader: shaders/passes/water.wgsl

use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind, RenderState};
use crate::render::targets::{Target, Targets, DEPTH_FORMAT, HDR_FORMAT};
use crate::scene::ocean::PATCH_LENGTHS;
use crate::settings;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};

settings! {
    /// Tunables under `passes.water` (the ocean's shading; it runs when `passes.ocean` is enabled).
    pub struct WaterParams {
        /// Frostbite translucency: how far the light direction is bent by the normal (default 0.3, range 0-2).
        sss_distortion: f32 = 0.3 => 0.0..=2.0,
        /// Frostbite translucency: power of the view term; higher is a tighter glow looking into the light (default 4, range 0.1-64).
        sss_power: f32 = 4.0 => 0.1..=64.0,
        /// Frostbite translucency: scale of the view term (default 1.5, range 0-20).
        sss_scale: f32 = 1.5 => 0.0..=20.0,
        /// Frostbite translucency: view-independent part (default 0.05, range 0-2).
        sss_ambient: f32 = 0.05 => 0.0..=2.0,
        /// Frostbite translucency: thickness multiplier; crests are thinner, so they glow more (default 0.6, range 0-4).
        sss_thickness: f32 = 0.6 => 0.0..=4.0,
        /// Colour of the light that passes through the crests (linear RGB, default sea green 0.05, 0.35, 0.3; range 0-4).
        sss_color: [f32; 3] = [0.05, 0.35, 0.3] => 0.0..=4.0,
        /// Absorption of the water body, 1/m per RGB channel (default 0.45, 0.09, 0.06: clear coastal water; range 0-100).
        absorption: [f32; 3] = [0.45, 0.09, 0.06] => 0.0..=100.0,
        /// Albedo of the water body's in-scattering (linear RGB, default 0.02, 0.08, 0.09; range 0-1).
        scattering_color: [f32; 3] = [0.02, 0.08, 0.09] => 0.0..=1.0,
        /// Scattering coefficient of the water body, 1/m (default 0.15, range 0-100).
        scattering: f32 = 0.15 => 0.0..=100.0,
        /// Screen-space offset of the refraction by the normal (default 0.03, range 0-0.5).
        refraction: f32 = 0.03 => 0.0..=0.5,
        /// Roughness of a still surface's micro-ripples (default 0.04, range 0-1); distance adds the unresolved waves.
        roughness: f32 = 0.04 => 0.0..=1.0,
        /// Foam brightness multiplier (default 1, range 0-10).
        foam: f32 = 1.0 => 0.0..=10.0,
        /// Screen-space reflections (default true); off uses only the environment map.
        ssr: bool = true,
        /// Steps of the reflection march (default 24, range 1-256).
        ssr_steps: u32 = 24 => 1..=256,
        /// Longest reflection ray, metres (default 120, range 1-10000).
        ssr_distance_m: f32 = 120.0 => 1.0..=10000.0,
        /// Rings of the polar grid (default 160, range 16-1024).
        rings: u32 = 160 => 16..=1024,
        /// Segments around the polar grid (default 256, range 16-2048).
        segments: u32 = 256 => 16..=2048,
        /// Radius the surface reaches, metres (default 20000, range 100-200000); beyond the far plane it is drawn at it.
        radius_m: f32 = 20000.0 => 100.0..=200000.0,
    }
}

const V: wgpu::ShaderStages = wgpu::ShaderStages::VERTEX_FRAGMENT;
const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "water::main",
    shader: "passes/water.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[BindingDecl::new(0, BindingKind::Uniform, V), BindingDecl::new(1, BindingKind::Uniform, V), BindingDecl::new(2, BindingKind::Uniform, F)],
        &[
            BindingDecl::new(0, BindingKind::Texture { dim: TexDim::D2Array }, V),
            BindingDecl::new(1, BindingKind::Texture { dim: TexDim::D2Array }, F),
            BindingDecl::new(2, BindingKind::Sampler, V),
            BindingDecl::new(3, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(4, BindingKind::DepthTexture { dim: TexDim::D2 }, F),
            BindingDecl::new(5, BindingKind::Sampler, F),
            BindingDecl::new(6, BindingKind::DepthTexture { dim: TexDim::D2Array }, F),
            BindingDecl::new(7, BindingKind::ComparisonSampler, F),
        ],
        &[
            BindingDecl::new(0, BindingKind::Texture { dim: TexDim::Cube }, F),
            BindingDecl::new(1, BindingKind::Texture { dim: TexDim::Cube }, F),
            BindingDecl::new(2, BindingKind::Sampler, F),
        ],
    ],
};

pub struct WaterPass {
    pipeline: PipelineId,
    uniform: wgpu::Buffer,
    ocean_sampler: wgpu::Sampler,
    linear: wgpu::Sampler,
    copies: Option<(Target, Target)>,
}

impl WaterPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        let state = PipelineKind::Render(RenderState {
            scene_vertices: false,
            position_only: false,
            targets: vec![Some(wgpu::ColorTargetState { format: HDR_FORMAT, blend: None, write_mask: wgpu::ColorWrites::ALL })],
            depth: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Greater),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            cull: None,
        });
        WaterPass {
            pipeline: cache.register(&PIPELINE, state),
            uniform: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("water::params"),
                size: 128,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            ocean_sampler: super::linear_sampler(device, "water::ocean", wgpu::AddressMode::Repeat),
            linear: super::linear_sampler(device, "water::linear", wgpu::AddressMode::ClampToEdge),
            copies: None,
        }
    }

    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &mut self,
        f: &mut Frame,
        targets: &Targets,
        ocean: &super::ocean::OceanPass,
        shadows: &super::shadows::ShadowsPass,
        env: &super::environment::EnvMaps,
        env_sampler: &wgpu::Sampler,
        p: &WaterParams,
    ) -> bool {
        let (w, h) = (targets.width, targets.height);
        if self.copies.as_ref().is_none_or(|(c, _)| c.texture.width() != w || c.texture.height() != h) {
            self.copies = Some((Target::new(f.device, "water::scene_color", w, h, 1, HDR_FORMAT), Target::new(f.device, "water::scene_depth", w, h, 1, DEPTH_FORMAT)));
        }
        let (Some(pipeline), Some((disp, deriv)), Some((color, depth))) = (f.cache.get_render(self.pipeline), ocean.textures(), self.copies.as_ref()) else {
            return false;
        };
        let size = wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 };
        f.enc.copy_texture_to_texture(targets.hdr.texture.as_image_copy(), color.texture.as_image_copy(), size);
        f.enc.copy_texture_to_texture(targets.depth.texture.as_image_copy(), depth.texture.as_image_copy(), size);
        let sv = ocean.slope_variance;
        let b = |x: bool| if x { 1.0f32 } else { 0.0 };
        let params: [f32; 32] = [
            p.rings as f32, p.segments as f32, p.radius_m, b(p.ssr),
            PATCH_LENGTHS[0], PATCH_LENGTHS[1], PATCH_LENGTHS[2], 0.0,
            sv[0], sv[1], sv[2], p.roughness,
            p.absorption[0], p.absorption[1], p.absorption[2], p.refraction,
            p.scattering_color[0], p.scattering_color[1], p.scattering_color[2], p.scattering,
            p.sss_distortion, p.sss_power, p.sss_scale, p.sss_ambient,
            p.sss_color[0], p.sss_color[1], p.sss_color[2], p.sss_thickness,
            p.foam, p.ssr_steps as f32, p.ssr_distance_m, 0.0,
        ];
        f.queue.write_buffer(&self.uniform, 0, bytemuck::cast_slice(&params));
        let tex = wgpu::BindingResource::TextureView;
        let g0 = super::bind_group(f.device, "water::frame", f.cache.layout(self.pipeline, 0), &[f.view.as_entire_binding(), self.uniform.as_entire_binding(), shadows.uniform.as_entire_binding()]);
        let g1 = super::bind_group(
            f.device,
            "water::inputs",
            f.cache.layout(self.pipeline, 1),
            &[
                tex(&disp.view),
                tex(&deriv.view),
                wgpu::BindingResource::Sampler(&self.ocean_sampler),
                tex(&color.view),
                tex(&depth.view),
                wgpu::BindingResource::Sampler(&self.linear),
                tex(shadows.map_view()),
                wgpu::BindingResource::Sampler(&shadows.sampler),
            ],
        );
        let g2 = super::bind_group(
            f.device,
            "water::environment",
            f.cache.layout(self.pipeline, 2),
            &[tex(&env.irradiance.view), tex(&env.specular.view), wgpu::BindingResource::Sampler(env_sampler)],
        );
        let mut pass = f.enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("water"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &targets.hdr.view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth.view,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store }),
                stencil_ops: None,
            }),
            timestamp_writes: f.timer.render_pass("water"),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &g0, &[]);
        pass.set_bind_group(1, &g1, &[]);
        pass.set_bind_group(2, &g2, &[]);
        pass.draw(0..p.rings * p.segments * 6, 0..1);
        true
    }
}
