//! reflection: the planar reflection of calm water. The scene is drawn once more with the
//! world mirrored about the mean water level (the frame's camera times the mirror, the eye
//! mirrored below the water), shaded forward by every light of the frame as the transparent
//! pass shades (sun through the cascades, image-based light, the lanterns' and the files'
//! lights, emission), with what lies below the water cut. A pixel of the result is what a still
//! surface at that pixel of the frame reflects: the pavilion's eaves from below, the island,
//! what stands behind the camera; the water samples it where its waves point. It runs with the
//! ocean while the wind is at most `max_wind_m_s`; rougher seas reflect by the water's
//! screen-space march.
//! Reads: scene geometry, materials, shadows.map, lanterns.shadow, environment.*,
//! lighting.brdf_lut. Writes: reflection.color (pre-exposed radiance; alpha coverage, 0 where
//! the sky is reflected) and its depth (the mirrored point, as the frame's own view
//! unprojects it). Taps: reflection.color.
//! Shader: shaders/passes/reflection.wgsl (lighting: shaders/lib/forward.wgsl)

use super::transparent::{forward_groups, TransparentInputs, FORWARD_GROUPS};
use super::{ran, LastFrame, Outcome, Pass, PassInit, PassKnobs, Skip, TapSpec};
use crate::render::frame::{Frame, ViewGpu};
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind, RenderState};
use crate::render::scene_gpu::GpuScene;
use crate::render::targets::{Target, DEPTH_FORMAT, HDR_FORMAT};
use crate::render::taps::TapKind;
use crate::scene::mesh::AlphaMode;
use crate::settings::preset::Preset;
use crate::settings::Quality;
use crate::shader::{EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::reflection::*;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "reflection::main",
    shader: "passes/reflection.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: FORWARD_GROUPS,
};

/// The variance shadow filters' pipeline (`passes.shadows.filter` Vsm or Evsm): the same
/// shader at another entry point, so the PCF pipeline holds none of the moments' code.
pub const VARIANCE_PIPELINE: PipelineDecl = PipelineDecl {
    label: "reflection::variance",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_variance", stage: Stage::Fragment }],
    ..PIPELINE
};

/// The water's mean level, the mirror plane (shaders/passes/reflection.wgsl cuts below it).
pub const MIRROR_LEVEL_M: f32 = 0.0;

/// The mirrored scene, for the water.
#[derive(Clone)]
pub struct Reflection {
    pub color: wgpu::TextureView,
    pub depth: wgpu::TextureView,
}

pub struct ReflectionPass {
    /// PCF then variance-filtered shadows.
    pipeline: [PipelineId; 2],
    view: wgpu::Buffer,
    /// Colour (alpha the path length) and depth, at the quality's fraction of the frame.
    targets: Option<(Target, Target)>,
    /// Leave out what the mirrored eye cannot see and what lies wholly below the water (the
    /// shader cuts it): default true; off draws every mesh whole, which gives the same image.
    pub cull: bool,
}

/// Whether the reflection runs: `Ok`, or why not.
pub fn when(p: &ReflectionParams, ocean: &super::OceanParams) -> Result<(), Skip> {
    super::enabled(p.enabled, "reflection")
        .and(super::enabled(ocean.enabled, "ocean"))
        .and(super::gate(ocean.wind_speed <= p.max_wind_m_s, "the wind is above passes.reflection.max_wind_m_s: the water reflects by its screen-space march"))
}

impl ReflectionPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        let state = PipelineKind::Render(RenderState {
            scene_vertices: true,
            position_only: false,
            targets: vec![Some(wgpu::ColorTargetState { format: HDR_FORMAT, blend: None, write_mask: wgpu::ColorWrites::ALL })],
            depth: Some(super::scene_depth_test(true)),
            // The mirror reverses the winding, and back faces are hidden by depth anyway.
            cull: None,
        });
        ReflectionPass {
            pipeline: [&PIPELINE, &VARIANCE_PIPELINE].map(|decl| cache.register(decl, state.clone())),
            view: super::uniform_buffer::<ViewGpu>(device, "reflection::view"),
            targets: None,
            cull: true,
        }
    }

    /// Draws the opaque and alpha-tested scene mirrored about the water into the reflection.
    pub fn record(&mut self, f: &mut Frame, scene: &GpuScene, view: &ViewGpu, (width, height): (u32, u32), inputs: TransparentInputs, p: &ReflectionParams) -> Outcome<Reflection> {
        let (w, h) = (((width as f32 * p.scale()).round() as u32).max(1), ((height as f32 * p.scale()).round() as u32).max(1));
        if self.targets.as_ref().is_none_or(|(c, _)| c.texture.width() != w || c.texture.height() != h) {
            self.targets = Some((Target::new(f.device, "reflection::color", w, h, 1, HDR_FORMAT), Target::new(f.device, "reflection::depth", w, h, 1, DEPTH_FORMAT)));
        }
        let id = self.pipeline[inputs.shadows.variance as usize];
        let (Some(pipeline), Some((color, depth))) = (f.cache.get_render(id), self.targets.as_ref()) else { return Err(Skip::NOT_COMPILED) };
        let mirrored = view.mirrored(MIRROR_LEVEL_M, w, h);
        f.queue.write_buffer(&self.view, 0, bytemuck::bytes_of(&mirrored));
        let (g0, g2) = forward_groups(f, id, &self.view, &inputs);
        let mut pass = f.enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("reflection"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &color.view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT), store: wgpu::StoreOp::Store },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth.view,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(crate::render::DEPTH_CLEAR), store: wgpu::StoreOp::Store }),
                stencil_ops: None,
            }),
            timestamp_writes: f.timer.render_pass("reflection"),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &g0, &[]);
        pass.set_bind_group(2, &g2, &[]);
        // Blended surfaces are left out: they are drawn over the frame, not into the G-buffer either.
        let keep = |d: &crate::render::scene_gpu::Draw| d.alpha != AlphaMode::Blend;
        if self.cull {
            // Every cluster at full detail.
            let frustum = crate::render::scene_gpu::Frustum::new(glam::Mat4::from_cols_array_2d(&mirrored.clip_from_world), false)
                .with_plane(glam::Vec4::new(0.0, 1.0, 0.0, -MIRROR_LEVEL_M));
            let pick = move |c: glam::Vec3, r: f32, _: &[f32]| frustum.sees_jittered(c, r).then_some(0);
            scene.draw_picked(&mut pass, Some(1), keep, &pick);
        } else {
            scene.draw(&mut pass, Some(1), keep);
        }
        drop(pass);
        ran(Reflection { color: color.view.clone(), depth: depth.view.clone() }, "the sea is calm enough to mirror the scene")
    }
}

impl Pass for ReflectionPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&PIPELINE, &VARIANCE_PIPELINE];
    const TAPS: &'static [&'static str] = &["reflection.color"];

    fn new(init: &mut PassInit) -> Self {
        ReflectionPass::new(init.device, init.cache)
    }

    fn tap(&self, _name: &str, last: &LastFrame) -> Result<TapSpec, String> {
        last.ran("reflection")?;
        let (color, _) = self.targets.as_ref().ok_or("the reflection pass has no targets yet")?;
        Ok(TapSpec::of(color, 0, TapKind::Hdr))
    }

    fn knobs(base: &Preset) -> Option<PassKnobs> {
        let on = |p: &mut Preset| {
            p.passes.ocean.enabled = true;
            p.passes.reflection.enabled = true;
            p.passes.reflection.max_wind_m_s = p.passes.reflection.max_wind_m_s.max(p.passes.ocean.wind_speed);
        };
        let knobs = PassKnobs::new("reflection", &["reflection", "water"], base, on, |p| p.passes.reflection.quality = Quality::Reference);
        Some(knobs.knob("quality (resolution)", &Quality::ALL, |p, q| p.passes.reflection.quality = q))
    }
}
