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
use glam::{Mat4, Vec2, Vec3, Vec4};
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

/// Chunks of rings the grid is cut into for culling: each chunk's wedges in view are one run
/// of indices, a chunk's ring outwards from a wedge's inner edge to its outer.
const CHUNKS: u32 = 16;

/// Rings in one chunk of a grid of `rings`.
fn chunk_rings(rings: u32) -> u32 {
    rings.div_ceil(CHUNKS).max(1)
}

/// The shader's ring radius (shaders/passes/water.wgsl `ring_radius`), metres from the centre.
fn ring_radius(i: u32, rings: u32, radius_m: f32) -> f32 {
    let t = i as f32 / rings.max(1) as f32;
    0.25 * i as f32 + radius_m * t * t * t * t
}

/// The grid's triangles, two per quad as the shader's vertex `seg * (rings + 1) + ring` names
/// them: quads by chunk of rings, then by segment, then ring outwards. A chunk's wedges are
/// contiguous (culling draws runs of them) and a quad's vertices are mostly the last quads'
/// (the driver shades each vertex once, not once per triangle).
pub fn grid_indices(rings: u32, segments: u32) -> Vec<u32> {
    let per = chunk_rings(rings);
    let v = |r: u32, s: u32| s * (rings + 1) + r;
    let mut out = Vec::with_capacity(rings as usize * segments as usize * 6);
    for r0 in (0..rings).step_by(per as usize) {
        for s in 0..segments {
            for r in r0..(r0 + per).min(rings) {
                out.extend([v(r, s), v(r + 1, s), v(r, s + 1), v(r + 1, s), v(r + 1, s + 1), v(r, s + 1)]);
            }
        }
    }
    out
}

/// The runs of [`grid_indices`] that may be in view. A chunk of a wedge is left out when its
/// annular sector on the water's mean level, grown by `reach` (how far the waves move the
/// surface: across, up or down, m), lies wholly outside one side plane or the near plane of
/// `clip_from_world`. The far plane culls nothing: the shader holds the grid at it.
pub fn visible_runs(clip_from_world: Mat4, eye: Vec3, rings: u32, segments: u32, radius_m: f32, reach: [f32; 2]) -> Vec<std::ops::Range<u32>> {
    let row = |i: usize| clip_from_world.row(i);
    // Reverse-Z: the near plane is depth = w.
    let planes: Vec<Vec4> = [row(3) + row(0), row(3) - row(0), row(3) + row(1), row(3) - row(1), row(3) - row(2)]
        .into_iter()
        .filter_map(|p| {
            let l = p.truncate().length();
            (l > 0.0 && l.is_finite()).then(|| p / l)
        })
        .collect();
    // The shader's centre, snapped to a quarter metre.
    let centre = (Vec2::new(eye.x, eye.z) / 0.25).floor() * 0.25;
    let [across, up] = reach.map(|r| if r.is_finite() { r.max(0.0) } else { f32::MAX });
    let outside = |points: &[Vec3]| {
        planes.iter().any(|pl| {
            let n = pl.truncate();
            let grow = across * Vec2::new(n.x, n.z).length() + up * n.y.abs() + 0.05;
            points.iter().all(|p| n.dot(*p) + pl.w < -(grow + 1e-4 * p.distance(eye)))
        })
    };
    let per = chunk_rings(rings);
    let step = std::f32::consts::TAU / segments.max(1) as f32;
    let at = |a: f32, r: f32| Vec3::new(centre.x + a.cos() * r, 0.0, centre.y + a.sin() * r);
    let mut runs: Vec<std::ops::Range<u32>> = Vec::new();
    for r0 in (0..rings).step_by(per as usize) {
        let r1 = (r0 + per).min(rings);
        let (inner, outer) = (ring_radius(r0, rings, radius_m), ring_radius(r1, rings, radius_m));
        let base = 6 * r0 * segments;
        for s in 0..segments {
            let (a0, a1) = (s as f32 * step, (s + 1) as f32 * step);
            // The sector's hull: its inner chord, its outer corners and where the tangents at
            // them meet (the outer arc bulges out to that).
            let hull = [at(a0, inner), at(a1, inner), at(a0, outer), at(a1, outer), at(0.5 * (a0 + a1), outer / (0.5 * step).cos())];
            if outside(&hull) {
                continue;
            }
            let run = base + 6 * (r1 - r0) * s..base + 6 * (r1 - r0) * (s + 1);
            match runs.last_mut() {
                Some(last) if last.end == run.start => last.end = run.end,
                _ => runs.push(run),
            }
        }
    }
    runs
}

/// A grid's index buffer, for the resolution it was built for.
struct Grid {
    rings: u32,
    segments: u32,
    indices: wgpu::Buffer,
}

pub struct WaterPass {
    pipeline: PipelineId,
    /// The grids of the last resolutions drawn (the budget's preview and the refined frame
    /// alternate), the newest last.
    grids: Vec<Grid>,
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
            grids: Vec::new(),
            copies: None,
            no_mirror: (Target::new(device, "water::no_mirror", 1, 1, 1, HDR_FORMAT), Target::new(device, "water::no_mirror_depth", 1, 1, 1, DEPTH_FORMAT)),
        }
    }

    /// The index of the grid of this resolution in `grids`, built if it is not there.
    fn grid(&mut self, device: &wgpu::Device, rings: u32, segments: u32) -> usize {
        if let Some(i) = self.grids.iter().position(|g| (g.rings, g.segments) == (rings, segments)) {
            return i;
        }
        if self.grids.len() >= 3 {
            self.grids.remove(0);
        }
        use wgpu::util::DeviceExt;
        let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("water::grid"),
            contents: bytemuck::cast_slice(&grid_indices(rings, segments)),
            usage: wgpu::BufferUsages::INDEX,
        });
        self.grids.push(Grid { rings, segments, indices });
        self.grids.len() - 1
    }

    #[allow(clippy::too_many_arguments)]
    pub fn record(&mut self, f: &mut Frame, targets: &Targets, camera: &crate::scene::camera::Camera, ocean: &OceanFields, shadows: &ShadowMaps, environment: &Environment, mirror: Option<&Reflection>, p: &WaterParams) -> Outcome<()> {
        let (env, env_sampler) = (&environment.maps, &environment.sampler);
        let (w, h) = (targets.width, targets.height);
        if self.copies.as_ref().is_none_or(|(c, _)| c.texture.width() != w || c.texture.height() != h) {
            self.copies = Some((Target::new(f.device, "water::scene_color", w, h, 1, HDR_FORMAT), Target::new(f.device, "water::scene_depth", w, h, 1, DEPTH_FORMAT)));
        }
        let grid = self.grid(f.device, p.rings.max(1), p.segments.max(1));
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
        let (rings, segments) = (p.rings.max(1), p.segments.max(1));
        pass.set_index_buffer(self.grids[grid].indices.slice(..), wgpu::IndexFormat::Uint32);
        for run in visible_runs(camera.clip_from_world(), camera.position, rings, segments, p.radius_m, ocean.reach) {
            pass.draw_indexed(run, 0, 0..1);
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::camera::Camera;
    use crate::settings::preset::CameraParams;

    /// Every quad of the runs, as (ring, segment), read back from the indices they draw.
    fn drawn(rings: u32, segments: u32, runs: &[std::ops::Range<u32>]) -> std::collections::HashSet<(u32, u32)> {
        let indices = grid_indices(rings, segments);
        let mut out = std::collections::HashSet::new();
        for run in runs {
            assert!(run.start % 6 == 0 && run.end % 6 == 0 && run.end as usize <= indices.len(), "run {run:?}");
            for q in (run.start..run.end).step_by(6) {
                let v = indices[q as usize];
                assert!(out.insert((v % (rings + 1), v / (rings + 1))), "quad drawn twice");
            }
        }
        out
    }

    #[test]
    fn the_grid_holds_every_quad_once_with_its_two_triangles() {
        let (rings, segments) = (37, 19);
        let indices = grid_indices(rings, segments);
        assert_eq!(indices.len(), (rings * segments * 6) as usize);
        let v = |r: u32, s: u32| s * (rings + 1) + r;
        let mut seen = std::collections::HashSet::new();
        for quad in indices.chunks(6) {
            let (r, s) = (quad[0] % (rings + 1), quad[0] / (rings + 1));
            assert_eq!(quad, [v(r, s), v(r + 1, s), v(r, s + 1), v(r + 1, s), v(r + 1, s + 1), v(r, s + 1)]);
            assert!(r < rings && s < segments && seen.insert((r, s)));
        }
        assert_eq!(seen.len(), (rings * segments) as usize);
    }

    #[test]
    fn culling_leaves_out_only_quads_wholly_out_of_view_and_most_of_those() {
        let (rings, segments, radius) = (160, 128, 20000.0);
        let reach = [1.5, 0.8];
        // Along the water, down at it, up from it, from under it, across a wedge's seam, wide and narrow.
        let views = [
            ([-15.0, 4.2, 29.0], [0.0, 4.2, -4.0], 45.0, 16.0 / 9.0),
            ([3.0, 40.0, 2.0], [3.5, 0.0, 2.5], 60.0, 1.0),
            ([0.0, 1.0, 0.0], [10.0, 30.0, 0.0], 45.0, 16.0 / 9.0),
            ([7.0, -3.0, 1.0], [20.0, -1.0, 3.0], 30.0, 2.0),
            ([0.3, 2.0, 0.1], [-5.0, 1.0, 0.0], 90.0, 16.0 / 9.0),
            ([100.0, 15.0, -50.0], [101.0, 14.9, -50.2], 5.0, 16.0 / 9.0),
        ];
        for (position, target, fov_deg, aspect) in views {
            let params = CameraParams { position, target, fov_deg, near_m: 0.1, far_m: 4000.0 };
            let camera = Camera::from_params(&params, (1000.0 * aspect) as u32, 1000);
            let m = camera.clip_from_world();
            let runs = visible_runs(m, camera.position, rings, segments, radius, reach);
            let seen = drawn(rings, segments, &runs);
            let centre = (Vec2::new(camera.position.x, camera.position.z) / 0.25).floor() * 0.25;
            let point = |r: f32, s: f32| {
                let (t, a) = (r / rings as f32, s / segments as f32 * std::f32::consts::TAU);
                let rad = 0.25 * r + radius * t * t * t * t;
                Vec3::new(centre.x + a.cos() * rad, 0.0, centre.y + a.sin() * rad)
            };
            let in_view = |p: Vec3| {
                let c = m * p.extend(1.0);
                c.w > 0.0 && c.x.abs() <= c.w && c.y.abs() <= c.w && c.z <= c.w
            };
            let mut missed = 0;
            for r in 0..rings {
                for s in 0..segments {
                    if seen.contains(&(r, s)) {
                        continue;
                    }
                    // Points across the quad, each moved as far as the waves may move it.
                    for (i, j) in (0..=4).flat_map(|i| (0..=4).map(move |j| (i, j))) {
                        let p = point(r as f32 + i as f32 / 4.0, s as f32 + j as f32 / 4.0);
                        for (dx, dy, dz) in [(0.0, 0.0, 0.0), (1.0, 1.0, 0.0), (-1.0, 1.0, 0.0), (0.0, -1.0, 1.0), (0.0, -1.0, -1.0), (0.7, 1.0, 0.7), (-0.7, -1.0, -0.7)] {
                            if in_view(p + Vec3::new(dx * reach[0], dy * reach[1], dz * reach[0])) {
                                missed += 1;
                            }
                        }
                    }
                }
            }
            assert_eq!(missed, 0, "{position:?} → {target:?}: points in view of quads left out");
            let total = (rings * segments) as usize;
            if fov_deg < 60.0 {
                assert!(seen.len() < total / 2, "{position:?} → {target:?}: {} of {total} quads drawn", seen.len());
            }
        }
    }

    #[test]
    fn culling_keeps_every_quad_it_cannot_judge() {
        let camera = Camera::from_params(&CameraParams::default(), 64, 36);
        let m = camera.clip_from_world();
        let all = (160 * 128) as usize;
        // Waves of unknown height, and a matrix of NaNs.
        assert_eq!(drawn(160, 128, &visible_runs(m, camera.position, 160, 128, 20000.0, [f32::NAN, f32::INFINITY])).len(), all);
        assert_eq!(drawn(160, 128, &visible_runs(Mat4::from_cols_array(&[f32::NAN; 16]), camera.position, 160, 128, 20000.0, [0.0, 0.0])).len(), all);
    }
}
