//! water: the ocean's surface, shaded forward over the lit scene (model in
//! shaders/passes/water.wgsl): a polar grid to the horizon displaced by the ocean's cascades,
//! Fresnel, the mirrored scene's (calm seas), screen-space and environment reflection, refraction with depth absorption and
//! scattering, the light's glint with roughness from unresolved slopes, foam, and the Frostbite
//! fast subsurface-scattering term whose parameters are live here.
//! Reads: ocean.*, lighting.hdr (copied), gbuffer.depth (copied), shadows.map, environment.*,
//! reflection.color and its depth.
//! Writes: lighting.hdr, gbuffer.depth. Taps: lighting.hdr.
//! Shader: shaders/passes/water.wgsl

use super::environment::Environment;
use super::ocean::OceanFields;
use super::reflection::Reflection;
use super::shadows::ShadowMaps;
use super::{ran, Outcome, Pass, PassInit, PassKnobs, Skip};
use crate::settings::preset::Preset;
use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind, RenderState};
use crate::render::targets::{Target, Targets, DEPTH_FORMAT, HDR_FORMAT};
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::water::*;

const V: wgpu::ShaderStages = wgpu::ShaderStages::VERTEX_FRAGMENT;
const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "water::main",
    shader: "passes/water.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, V), BindingDecl::uniform(1, &crate::render::passes::water::WaterGpu::LAYOUT, V), BindingDecl::uniform(2, &crate::render::passes::shadows::CascadesGpu::LAYOUT, F)],
        &[
            BindingDecl::new(0, BindingKind::Texture { dim: TexDim::D2Array }, V),
            BindingDecl::new(1, BindingKind::Texture { dim: TexDim::D2Array }, F),
            BindingDecl::new(2, BindingKind::Sampler, V),
            BindingDecl::new(3, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(4, BindingKind::DepthTexture { dim: TexDim::D2 }, F),
            BindingDecl::new(5, BindingKind::Sampler, F),
            BindingDecl::new(6, BindingKind::DepthTexture { dim: TexDim::D2Array }, F),
            BindingDecl::new(7, BindingKind::ComparisonSampler, F),
            BindingDecl::new(8, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(9, BindingKind::DepthTexture { dim: TexDim::D2 }, F),
        ],
        &[
            BindingDecl::new(0, BindingKind::Texture { dim: TexDim::Cube }, F),
            BindingDecl::new(1, BindingKind::Texture { dim: TexDim::Cube }, F),
            BindingDecl::new(2, BindingKind::Sampler, F),
        ],
    ],
};

crate::uniform! {
    /// Mirrors `WaterParams` in shaders/passes/water.wgsl.
    pub struct WaterGpu {
        /// Rings, segments, max radius (m), reflections (0 environment, 1 screen-space, 2 the mirrored scene).
        pub grid: [f32; 4],
        /// Patch length of each cascade (m), the wind's direction on the water (rad from +x towards +z).
        pub lengths: [f32; 4],
        /// Slope variance of each cascade, base roughness.
        pub slope_variance: [f32; 4],
        /// rgb absorption (1/m), refraction strength.
        pub absorption: [f32; 4],
        /// rgb scattering colour, scattering coefficient (1/m).
        pub scattering: [f32; 4],
        /// SSS distortion, power, scale, ambient.
        pub sss: [f32; 4],
        /// rgb SSS colour, SSS thickness.
        pub sss_color: [f32; 4],
        /// Foam intensity, SSR steps, SSR max distance (m), slope variance below the grids.
        pub misc: [f32; 4],
        /// The shortest wave each cascade holds (m), how much longer foam streaks are along the wind.
        pub shortest: [f32; 4],
        /// How far above the mean level the waves reach (m), the foam line's width (m), unused ×2.
        pub shore: [f32; 4],
        /// The slope variance bilinear filtering takes from each cascade, the FFT size.
        pub filtered_out: [f32; 4],
    }
}

pub struct WaterPass {
    pipeline: PipelineId,
    uniform: wgpu::Buffer,
    ocean_sampler: wgpu::Sampler,
    linear: wgpu::Sampler,
    copies: Option<(Target, Target)>,
    /// Stand-ins for the mirrored scene when the reflection pass did not run.
    no_mirror: (Target, Target),
}

impl WaterPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        let state = PipelineKind::Render(RenderState {
            scene_vertices: false,
            position_only: false,
            targets: vec![Some(wgpu::ColorTargetState { format: HDR_FORMAT, blend: None, write_mask: wgpu::ColorWrites::ALL })],
            depth: Some(super::scene_depth_test(true)),
            cull: None,
        });
        WaterPass {
            pipeline: cache.register(&PIPELINE, state),
            uniform: super::uniform_buffer::<WaterGpu>(device, "water::params"),
            ocean_sampler: super::linear_sampler(device, "water::ocean", wgpu::AddressMode::Repeat),
            linear: super::linear_sampler(device, "water::linear", wgpu::AddressMode::ClampToEdge),
            copies: None,
            no_mirror: (Target::new(device, "water::no_mirror", 1, 1, 1, HDR_FORMAT), Target::new(device, "water::no_mirror_depth", 1, 1, 1, DEPTH_FORMAT)),
        }
    }

    #[allow(clippy::too_many_arguments)]
    pub fn record(&mut self, f: &mut Frame, targets: &Targets, ocean: &OceanFields, shadows: &ShadowMaps, environment: &Environment, mirror: Option<&Reflection>, p: &WaterParams) -> Outcome<()> {
        let (env, env_sampler) = (&environment.maps, &environment.sampler);
        let (w, h) = (targets.width, targets.height);
        if self.copies.as_ref().is_none_or(|(c, _)| c.texture.width() != w || c.texture.height() != h) {
            self.copies = Some((Target::new(f.device, "water::scene_color", w, h, 1, HDR_FORMAT), Target::new(f.device, "water::scene_depth", w, h, 1, DEPTH_FORMAT)));
        }
        let (disp, deriv) = (&ocean.displacement, &ocean.derivatives);
        let (Some(pipeline), Some((color, depth))) = (f.cache.get_render(self.pipeline), self.copies.as_ref()) else {
            return Err(Skip::NOT_COMPILED);
        };
        let size = wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 };
        f.enc.copy_texture_to_texture(targets.hdr.texture.as_image_copy(), color.texture.as_image_copy(), size);
        f.enc.copy_texture_to_texture(targets.depth.texture.as_image_copy(), depth.texture.as_image_copy(), size);
        let sv = ocean.slopes.cascades;
        let l = ocean.lengths;
        let shortest = crate::scene::ocean::shortest_wavelengths(&l, ocean.n as usize);
        let b = |x: bool| if x { 1.0f32 } else { 0.0 };
        let params = WaterGpu {
            grid: [p.rings as f32, p.segments as f32, p.radius_m, if mirror.is_some() { 2.0 } else { b(p.ssr) }],
            lengths: [l[0], l[1], l[2], ocean.wind.0[1].atan2(ocean.wind.0[0])],
            slope_variance: [sv[0], sv[1], sv[2], p.roughness],
            absorption: [p.absorption[0], p.absorption[1], p.absorption[2], p.refraction],
            scattering: [p.scattering_color[0], p.scattering_color[1], p.scattering_color[2], p.scattering],
            sss: [p.sss_distortion, p.sss_power, p.sss_scale, p.sss_ambient],
            sss_color: [p.sss_color[0], p.sss_color[1], p.sss_color[2], p.sss_thickness],
            misc: [p.foam, p.ssr_steps as f32, p.ssr_distance_m, ocean.slopes.unresolved],
            // Foam streaks along the wind grow with it (windrows): round in a breeze, 4:1 in a gale.
            shortest: [shortest[0], shortest[1], shortest[2], 1.0 + ocean.wind.1.max(0.0) / 8.0],
            // Bigger waves wash further up and out: the line widens with them.
            shore: [0.5 * ocean.hs_m, p.foam_line_m * (1.0 + ocean.hs_m), 0.0, 0.0],
            filtered_out: [ocean.slopes.filtered_out[0], ocean.slopes.filtered_out[1], ocean.slopes.filtered_out[2], ocean.n as f32],
        };
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&params));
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
                tex(&shadows.map),
                wgpu::BindingResource::Sampler(&shadows.sampler),
                tex(mirror.map_or(&self.no_mirror.0.view, |m| &m.color)),
                tex(mirror.map_or(&self.no_mirror.1.view, |m| &m.depth)),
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
        ran((), "the ocean is enabled")
    }
}

impl Pass for WaterPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&PIPELINE];

    fn new(init: &mut PassInit) -> Self {
        WaterPass::new(init.device, init.cache)
    }

    /// The polar grid's resolution and the reflection march's steps: what the interactive
    /// budget may coarsen.
    fn knobs(base: &Preset) -> Option<PassKnobs> {
        let reference = |p: &mut Preset| (p.passes.water.rings, p.passes.water.segments, p.passes.water.ssr_steps) = (640, 1024, 48);
        let knobs = PassKnobs::new("water", &["water"], base, |p| p.passes.ocean.enabled = true, reference)
            .knob("rings", &[40u32, 80, 160, 320, 640], |p, r| p.passes.water.rings = r)
            .knob("segments", &[64u32, 128, 256, 512, 1024], |p, s| p.passes.water.segments = s)
            .knob("ssr_steps", &[4u32, 8, 16, 24, 48], |p, s| p.passes.water.ssr_steps = s);
        Some(knobs)
    }
}
