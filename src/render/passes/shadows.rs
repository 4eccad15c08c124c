//! shadows: cascaded shadow maps for the sun, filtered with PCF in the lighting pass.
//! Reads: scene geometry. Writes: shadows.map (Depth32Float, one layer per cascade).
//! Taps: shadows.cascade0 .. shadows.cascade3.
//! Shader: shaders/passes/shadows.wgsl (filtering: shaders/lib/shadow.wgsl)
//!
//! Cascades split the view distance with the practical scheme (Zhang et al. 2006), each fitted
//! with a bounding sphere of its frustum slice and snapped to whole texels so edges do not
//! shimmer as the camera moves. PCF kernel: a taps×taps grid of bilinear 2×2 comparisons
//! spanning ±`pcf_radius_texels` (Low 1×1, Medium 3×3, High 5×5 like the seed, Reference 9×9);
//! the shader loads the block of texels the taps read once each and weights each by the
//! taps' summed bilinear weights on it (the same filter, one fetch a texel).
//! Bias: a slope-scaled normal offset plus a constant depth bias, both in texels of the
//! cascade, so they scale with the cascade's resolution (no acne, no peter-panning).

use glam::{Mat4, Vec3, Vec4};
use wgpu::util::DeviceExt;

use super::{ran, reused, LastFrame, Outcome, Pass, PassInit, PassKnobs, Skip, TapSpec};
use crate::render::taps::{TapKind, TapSource};
use crate::settings::preset::Preset;
use crate::render::frame::{Frame, FrameSetup};
use crate::render::pipelines::{PipelineCache, PipelineId, PipelineKind, RenderState};
use crate::render::scene_gpu::{Frustum, GpuScene, Pick};
use crate::render::targets::{Target, DEPTH_FORMAT};
use crate::settings::Quality;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::shadows::*;

pub const MAX_CASCADES: usize = 4;

pub const PIPELINE: PipelineDecl = PipelineDecl {
    label: "shadows::depth",
    shader: "passes/shadows.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }],
    groups: &[&[
        BindingDecl::uniform(0, &crate::render::passes::shadows::CascadeViewGpu::LAYOUT, wgpu::ShaderStages::VERTEX),
    ]],
};

crate::uniform! {
    /// Mirrors `Cascades` in shaders/lib/shadow.wgsl.
    pub struct CascadesGpu {
        pub light_from_world: [[[f32; 4]; 4]; MAX_CASCADES],
        pub splits: [f32; 4],
        pub texel_world: [f32; 4],
        pub depth_range: [f32; 4],
        pub params: [f32; 4],
        pub filtering: [f32; 4],
        pub variance: [f32; 4],
    }
}

/// Depth of the alpha-tested casters (MASK, and BLEND at 0.5): the material's base colour alpha decides.
pub const MASKED_PIPELINE: PipelineDecl = PipelineDecl {
    label: "shadows::masked",
    shader: "passes/shadows_masked.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[
            BindingDecl::uniform(0, &crate::render::passes::shadows::CascadeViewGpu::LAYOUT, wgpu::ShaderStages::VERTEX),
        ],
        crate::render::passes::gbuffer::MATERIAL_GROUP,
    ],
};

pub fn pcf_taps(q: Quality) -> u32 {
    match q {
        Quality::Low => 1,
        Quality::Medium => 3,
        Quality::High => 5,
        Quality::Reference => 9,
    }
}

pub const MOMENTS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

pub const MOMENTS_PIPELINE: PipelineDecl = PipelineDecl {
    label: "shadows::moments",
    shader: "passes/shadows_moments.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[&[
        BindingDecl::uniform(0, &crate::render::passes::shadows::MomentsGpu::LAYOUT, wgpu::ShaderStages::FRAGMENT),
        BindingDecl::new(1, BindingKind::DepthTexture { dim: TexDim::D2Array }, wgpu::ShaderStages::FRAGMENT),
    ]],
};

pub const BLUR_PIPELINE: PipelineDecl = PipelineDecl {
    label: "shadows::blur",
    shader: "passes/shadows_blur.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[&[
        BindingDecl::uniform(0, &crate::render::passes::shadows::ShadowBlurGpu::LAYOUT, wgpu::ShaderStages::FRAGMENT),
        BindingDecl::new(1, BindingKind::TextureUnfilterable { dim: TexDim::D2Array }, wgpu::ShaderStages::FRAGMENT),
    ]],
};

/// The variance filters' moment maps: one layer per cascade, and a one-layer scratch for the blur.
struct Moments {
    maps: Target,
    scratch: Target,
    uniforms: Vec<wgpu::Buffer>,
}

crate::uniform! {
    /// Mirrors `CascadeView` in shaders/passes/shadows.wgsl: one cascade's (or cube face's) clip_from_world.
    pub struct CascadeViewGpu {
        /// Clip from world of the light's view.
        pub light_from_world: [[f32; 4]; 4],
    }
}
crate::uniform! {
    /// Mirrors `MomentParams` in shaders/passes/shadows_moments.wgsl.
    pub struct MomentsGpu {
        /// Mode (1 VSM, 2 EVSM), EVSM exponent, cascade layer, unused.
        pub params: [f32; 4],
    }
}
crate::uniform! {
    /// Mirrors `BlurParams` in shaders/passes/shadows_blur.wgsl.
    pub struct ShadowBlurGpu {
        /// Radius (texels), direction (0 horizontal, 1 vertical), source layer, unused.
        pub params: [f32; 4],
    }
}

/// The sun's (or moon's) shadows as the shadowed passes read them.
#[derive(Clone)]
pub struct ShadowMaps {
    /// The `Cascades` uniform (zeroed: no shadows).
    pub uniform: wgpu::Buffer,
    /// Depth per cascade, as a 2D array.
    pub map: wgpu::TextureView,
    /// Blurred moments per cascade (a placeholder unless a variance filter is on).
    pub moments: wgpu::TextureView,
    pub sampler: wgpu::Sampler,
    /// Whether the maps hold this frame's shadows.
    pub on: bool,
    /// Whether the passes that read them filter by variance (VSM or EVSM: the moments are
    /// this frame's) rather than by PCF.
    pub variance: bool,
}

/// How to render scene depth from a light: the lanterns' cube faces use the same pipelines.
#[derive(Clone, Copy)]
pub struct DepthCaster {
    /// Opaque casters, positions only.
    pub pipeline: PipelineId,
    /// Alpha-tested casters, with their materials in group 1.
    pub masked: PipelineId,
}

impl DepthCaster {
    /// Draws every shadow caster of `scene` into `pass`, whose group 0 is `view` (a
    /// `CascadeView` and the objects): opaque ones, then the alpha-tested ones.
    /// With `pick`, the casters are drawn as it sees them (clusters it cannot see left out;
    /// depth keeps the nearest, so the order does not matter).
    pub fn draw<'a>(&self, pass: &mut wgpu::RenderPass<'a>, cache: &'a PipelineCache, scene: &'a GpuScene, view: &'a wgpu::BindGroup, pick: Option<Pick>) -> Result<(), Skip> {
        use crate::scene::mesh::AlphaMode;
        let (Some(opaque), Some(masked)) = (cache.get_render(self.pipeline), cache.get_render(self.masked)) else { return Err(Skip::NOT_COMPILED) };
        pass.set_bind_group(0, view, &[]);
        let draw = |pass: &mut wgpu::RenderPass<'a>, group, keep: &dyn Fn(&crate::render::scene_gpu::Draw) -> bool| match pick {
            Some(pick) => scene.draw_picked(pass, group, keep, pick),
            None => scene.draw(pass, group, keep),
        };
        pass.set_pipeline(opaque);
        draw(pass, None, &|d| d.casts_shadow && d.alpha == AlphaMode::Opaque);
        if scene.draws.iter().any(|d| d.casts_shadow && d.alpha != AlphaMode::Opaque) {
            pass.set_pipeline(masked);
            draw(pass, Some(1), &|d| d.casts_shadow && d.alpha != AlphaMode::Opaque);
        }
        Ok(())
    }
}

pub struct ShadowsPass {
    /// Scene depth from a light.
    pipeline: PipelineId,
    /// Scene depth of the alpha-tested casters.
    masked: PipelineId,
    map: Option<(Target, u32, u32)>,
    dummy: Target,
    cascade_buffers: Vec<wgpu::Buffer>,
    /// The `Cascades` uniform the lighting pass reads.
    uniform: wgpu::Buffer,
    sampler: wgpu::Sampler,
    last: CascadesGpu,
    moments_pipeline: PipelineId,
    blur_pipeline: PipelineId,
    moments: Option<Moments>,
    moments_dummy: Target,
    /// What the maps were last drawn from.
    drawn: Option<DrawnFrom>,
    /// Keep the maps while what they were drawn from holds (default true). `bench` and
    /// `tradeoff` turn it off: they time the pass's work, frame after still frame.
    pub reuse: bool,
    /// Leave out of each cascade what its box does not hold (default true; off draws every
    /// caster whole into every cascade, which gives the same maps).
    pub cull: bool,
}

/// Everything the sun's cascades depend on: while it is the same, the maps are still right
/// (the light, the camera's cascade fit, the settings, the casters and the pipelines).
#[derive(PartialEq)]
struct DrawnFrom {
    cascades: Vec<u8>,
    settings: [u32; 6],
    casters: [wgpu::Buffer; 3],
    pipelines: [Option<wgpu::RenderPipeline>; 4],
}

impl ShadowsPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        let depth = |position_only| {
            PipelineKind::Render(RenderState {
                scene_vertices: true,
                position_only,
                targets: vec![],
                depth: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::LessEqual),
                    stencil: Default::default(),
                    // A small slope-scaled raster bias on top of the shader's texel-sized bias.
                    bias: wgpu::DepthBiasState { constant: 0, slope_scale: 1.5, clamp: 0.0 },
                }),
                // Both faces cast, whatever the material's sidedness (a single-sided roof still shades).
                cull: None,
            })
        };
        let pipeline = cache.register(&PIPELINE, depth(true));
        let masked = cache.register(&MASKED_PIPELINE, depth(false));
        let cascade_buffers = (0..MAX_CASCADES)
            .map(|_| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("shadows::cascade_view"),
                    size: 64,
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            })
            .collect();
        let last: CascadesGpu = bytemuck::Zeroable::zeroed();
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("shadows::cascades"),
            contents: bytemuck::bytes_of(&last),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadows::compare"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let dummy = Target::new(device, "shadows::none", 1, 1, 2, DEPTH_FORMAT);
        let moments_pipeline = cache.register(&MOMENTS_PIPELINE, super::fullscreen(MOMENTS_FORMAT));
        let blur_pipeline = cache.register(&BLUR_PIPELINE, super::fullscreen(MOMENTS_FORMAT));
        let moments_dummy = Target::new(device, "shadows::no_moments", 1, 1, 2, MOMENTS_FORMAT);
        ShadowsPass { pipeline, masked, map: None, dummy, cascade_buffers, uniform, sampler, last, moments_pipeline, blur_pipeline, moments: None, moments_dummy, drawn: None, reuse: true, cull: true }
    }

    /// What the shadowed passes read; `on` says whether it holds this frame's shadows.
    fn maps(&self, on: bool) -> ShadowMaps {
        ShadowMaps { uniform: self.uniform.clone(), map: self.map_view().clone(), moments: self.moments_view().clone(), sampler: self.sampler.clone(), on, variance: on && self.last.variance[0] > 0.5 }
    }

    /// The depth pipeline, for other lights' shadow maps.
    pub fn caster(&self) -> DepthCaster {
        DepthCaster { pipeline: self.pipeline, masked: self.masked }
    }

    /// The shadow map as a 2D array view (a 1×1 placeholder when the pass is off).
    fn map_view(&self) -> &wgpu::TextureView {
        self.map.as_ref().map_or(&self.dummy.view, |(t, _, _)| &t.view)
    }

    /// The blurred moments (a placeholder unless a variance filter is on).
    fn moments_view(&self) -> &wgpu::TextureView {
        self.moments.as_ref().filter(|_| self.last.variance[0] > 0.0).map_or(&self.moments_dummy.view, |m| &m.maps.view)
    }

    /// Moments of every cascade, at half resolution, blurred horizontally then vertically.
    fn record_moments(&mut self, f: &mut Frame, p: &ShadowParams, count: u32, res: u32) -> Result<(), Skip> {
        let half = (res / 2).max(1);
        if self.moments.as_ref().is_none_or(|m| m.maps.texture.width() != half || m.maps.texture.depth_or_array_layers() != count.max(2)) {
            self.moments = Some(Moments {
                maps: Target::new(f.device, "shadows::moments", half, half, count.max(2), MOMENTS_FORMAT),
                scratch: Target::new(f.device, "shadows::moments_scratch", half, half, 2, MOMENTS_FORMAT),
                uniforms: (0..MAX_CASCADES * 3).map(|_| super::uniform_buffer::<MomentsGpu>(f.device, "shadows::moments_params")).collect(),
            });
        }
        let (Some(mp), Some(bp), Some(m), Some((map, _, _))) =
            (f.cache.get_render(self.moments_pipeline), f.cache.get_render(self.blur_pipeline), self.moments.as_ref(), self.map.as_ref())
        else {
            return Err(Skip::NOT_COMPILED);
        };
        let mode = if p.filter == ShadowFilter::Evsm { 2.0 } else { 1.0 };
        let map_view = map.array_view();
        let maps_array = m.maps.array_view();
        let scratch_array = m.scratch.array_view();
        let scratch = m.scratch.layer_view(0);
        let tex = wgpu::BindingResource::TextureView;
        for i in 0..count as usize {
            let u = &m.uniforms[i * 3..i * 3 + 3];
            f.queue.write_buffer(&u[0], 0, bytemuck::bytes_of(&MomentsGpu { params: [mode, p.evsm_exponent, i as f32, 0.0] }));
            // The horizontal blur reads layer i of the maps, the vertical one the scratch's layer 0.
            f.queue.write_buffer(&u[1], 0, bytemuck::bytes_of(&ShadowBlurGpu { params: [p.blur_texels, 0.0, i as f32, 0.0] }));
            f.queue.write_buffer(&u[2], 0, bytemuck::bytes_of(&ShadowBlurGpu { params: [p.blur_texels, 1.0, 0.0, 0.0] }));
            let layer = m.maps.layer_view(i as u32);
            let g_moments = super::bind_group(f.device, "shadows::moments", f.cache.layout(self.moments_pipeline, 0), &[u[0].as_entire_binding(), tex(&map_view)]);
            // Moments into the cascade's layer, blurred across into the scratch, then down back into it.
            let g_h = super::bind_group(f.device, "shadows::blur_h", f.cache.layout(self.blur_pipeline, 0), &[u[1].as_entire_binding(), tex(&maps_array)]);
            let g_v = super::bind_group(f.device, "shadows::blur_v", f.cache.layout(self.blur_pipeline, 0), &[u[2].as_entire_binding(), tex(&scratch_array)]);
            let steps: [(&wgpu::RenderPipeline, &wgpu::TextureView, &wgpu::BindGroup); 3] = [(mp, &layer, &g_moments), (bp, &scratch, &g_h), (bp, &layer, &g_v)];
            for (pipeline, target, group) in steps {
                let mut pass = f.fullscreen_pass("shadows", target, wgpu::LoadOp::Clear(wgpu::Color::BLACK));
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, group, &[]);
                pass.draw(0..3, 0..1);
            }
        }
        Ok(())
    }

    pub fn map_target(&self) -> Option<&Target> {
        self.map.as_ref().map(|(t, _, _)| t)
    }

    pub fn cascades(&self) -> &CascadesGpu {
        &self.last
    }

    /// Fits the cascades for this frame and renders each one's depth.
    pub fn record(&mut self, f: &mut Frame, scene: &GpuScene, frame: &FrameSetup, p: &ShadowParams) -> Outcome<ShadowMaps> {
        let count = p.cascades.clamp(1, MAX_CASCADES as u32);
        let res = p.resolution.clamp(16, 8192);
        if self.map.as_ref().is_none_or(|(_, c, r)| *c != count || *r != res) {
            // Always at least two layers so the view is an array even for one cascade.
            self.map = Some((Target::new(f.device, "shadows::map", res, res, count.max(2), DEPTH_FORMAT), count, res));
            self.drawn = None;
        }
        let cascades = fit_cascades(frame, scene.caster_bounds, p, count, res);
        self.last = cascades;
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&cascades));
        let drawn = DrawnFrom {
            cascades: bytemuck::bytes_of(&cascades).to_vec(),
            settings: [count, res, p.filter as u32, p.evsm_exponent.to_bits(), p.blur_texels.to_bits(), p.lod_error_texels.to_bits()],
            casters: [scene.vertices.clone(), scene.indices.clone(), scene.objects.clone()],
            pipelines: [self.pipeline, self.masked, self.moments_pipeline, self.blur_pipeline].map(|id| f.cache.get_render(id).cloned()),
        };
        if self.reuse && self.drawn.as_ref() == Some(&drawn) {
            return reused(self.maps(true), "the light, the cascades and the casters are unchanged; the maps are reused");
        }
        self.drawn = None;
        let Some((map, _, _)) = self.map.as_ref() else { return Err(Skip::NOT_COMPILED) };
        let caster = self.caster();
        for i in 0..count as usize {
            f.queue.write_buffer(&self.cascade_buffers[i], 0, bytemuck::bytes_of(&CascadeViewGpu { light_from_world: cascades.light_from_world[i] }));
            let resources = [self.cascade_buffers[i].as_entire_binding()];
            let bind = super::bind_group(f.device, "shadows::cascade", f.cache.layout(self.pipeline, 0), &resources);
            let layer = map.layer_view(i as u32);
            let mut pass = super::depth_pass(&mut f.enc, "shadows", &layer, 1.0, f.timer.span_pass("shadows", i == 0, i + 1 == count as usize));
            // Only what the cascade's box holds, at the level its texels resolve.
            let frustum = Frustum::new(Mat4::from_cols_array_2d(&cascades.light_from_world[i]), true);
            let allowed = p.lod_error_texels.max(0.0) * cascades.texel_world[i];
            let pick = |c: Vec3, r: f32, errors: &[f32]| frustum.sees(c, r).then(|| crate::scene::lod::pick(errors.iter().copied(), allowed));
            caster.draw(&mut pass, f.cache, scene, &bind, (self.cull || allowed > 0.0).then_some(&pick as Pick))?;
        }
        if p.filter != ShadowFilter::Pcf {
            self.record_moments(f, p, count, res)?;
        }
        self.drawn = Some(drawn);
        ran(self.maps(true), "shadows enabled")
    }

    /// No shadows this frame: the uniform says so to the passes that read it.
    pub fn off(&mut self, queue: &wgpu::Queue) -> ShadowMaps {
        self.last = bytemuck::Zeroable::zeroed();
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&self.last));
        self.maps(false)
    }
}

/// Split distances with the practical split scheme.
pub fn split_distances(near: f32, far: f32, count: u32, lambda: f32) -> Vec<f32> {
    (1..=count)
        .map(|i| {
            let t = i as f32 / count as f32;
            let log = near * (far / near).powf(t);
            let uni = near + (far - near) * t;
            lambda * log + (1.0 - lambda) * uni
        })
        .collect()
}

/// Light matrices and parameters of every cascade.
pub fn fit_cascades(frame: &FrameSetup, casters: (Vec3, Vec3), p: &ShadowParams, count: u32, res: u32) -> CascadesGpu {
    let cam = &frame.camera;
    let near = cam.near_m.max(0.05);
    let far = p.distance_m.min(cam.far_m).max(near * 2.0);
    let splits = split_distances(near, far, count, p.split_lambda);
    let dir = frame.light_dir.normalize_or(Vec3::Y);
    let up = if dir.cross(Vec3::Y).length_squared() < 1e-6 { Vec3::Z } else { Vec3::Y };
    // A fixed light orientation; only the translation changes with the camera.
    let light_rot = glam::camera::rh::view::look_to_mat4(Vec3::ZERO, -dir, up);
    let (lo, hi) = casters;
    let caster_corners: Vec<Vec3> = (0..8)
        .map(|k| Vec3::new(if k & 1 == 0 { lo.x } else { hi.x }, if k & 2 == 0 { lo.y } else { hi.y }, if k & 4 == 0 { lo.z } else { hi.z }))
        .collect();
    let mut out: CascadesGpu = bytemuck::Zeroable::zeroed();
    let mut start = near;
    for (i, &end) in splits.iter().enumerate().take(count as usize) {
        let corners = cam.frustum_corners(start, end);
        let centre = corners.iter().copied().sum::<Vec3>() / 8.0;
        let radius = corners.iter().map(|c| c.distance(centre)).fold(0.0, f32::max);
        // Quantise the radius so the texel size stays constant while the camera turns.
        let radius = (radius * 16.0).ceil() / 16.0;
        let texel = 2.0 * radius / res as f32;
        let mut c = light_rot.transform_point3(centre);
        c.x = (c.x / texel).floor() * texel;
        c.y = (c.y / texel).floor() * texel;
        // Depth range: the sphere, extended towards the sun to every caster that could shade it.
        let caster_z: Vec<f32> = caster_corners.iter().map(|&k| light_rot.transform_point3(k).z).collect();
        let z_near = caster_z.iter().copied().fold(c.z + radius, f32::max).max(c.z + radius);
        let z_far = c.z - radius;
        let proj = glam::camera::rh::proj::directx::orthographic(c.x - radius, c.x + radius, c.y - radius, c.y + radius, -z_near, -z_far);
        out.light_from_world[i] = (proj * light_rot).to_cols_array_2d();
        out.splits[i] = end;
        out.texel_world[i] = texel;
        out.depth_range[i] = z_near - z_far;
        start = end;
    }
    out.params = Vec4::new(count as f32, p.pcf_radius_texels, p.normal_offset_texels, p.depth_bias_texels).to_array();
    out.filtering = [pcf_taps(p.quality) as f32, res as f32, p.blend_band, 1.0];
    let mode = match p.filter {
        ShadowFilter::Pcf => 0.0,
        ShadowFilter::Vsm => 1.0,
        ShadowFilter::Evsm => 2.0,
    };
    out.variance = [mode, p.light_bleed_reduction, p.evsm_exponent, (res / 2).max(1) as f32];
    out
}

impl Pass for ShadowsPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&PIPELINE, &MASKED_PIPELINE, &MOMENTS_PIPELINE, &BLUR_PIPELINE];
    const TAPS: &'static [&'static str] = &["shadows.cascade0", "shadows.cascade1", "shadows.cascade2", "shadows.cascade3"];

    fn new(init: &mut PassInit) -> Self {
        ShadowsPass::new(init.device, init.cache)
    }

    fn tap(&self, name: &str, _last: &LastFrame) -> Result<TapSpec, String> {
        let i: u32 = name["shadows.cascade".len()..].parse().map_err(|_| super::unknown_tap(name))?;
        let count = self.cascades().params[0] as u32;
        let map = self
            .map_target()
            .filter(|_| i < count)
            .ok_or_else(|| format!("tap '{name}' does not exist in this frame (the frame has {count} shadow cascades)"))?;
        let s = map.texture.width();
        Ok(TapSpec { source: TapSource::Depth(map.array_view(), i), kind: TapKind::ShadowDepth, size: (s, s) })
    }

    fn knobs(base: &Preset) -> Option<PassKnobs> {
        let reference = |p: &mut Preset| {
            let s = &mut p.passes.shadows;
            (s.quality, s.resolution, s.cascades, s.lod_error_texels) = (Quality::Reference, 4096, 4, 0.0);
        };
        let knobs = PassKnobs::new("shadows", &["shadows", "lighting"], base, |p| p.passes.shadows.enabled = true, reference)
            .knob("quality", &Quality::ALL, |p, q| p.passes.shadows.quality = q)
            .knob("resolution", &[512u32, 1024, 2048, 4096], |p, r| p.passes.shadows.resolution = r)
            .knob("cascades", &[1u32, 2, 3, 4], |p, c| p.passes.shadows.cascades = c)
            .knob("filter", &[ShadowFilter::Vsm, ShadowFilter::Evsm], |p, f| p.passes.shadows.filter = f)
            .knob("lod_error_texels", &[0.0f32, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0], |p, e| p.passes.shadows.lod_error_texels = e);
        Some(knobs)
    }
}
