//! lanterns: point lights around the pavilion, lit at dusk and night, each with a cube-map
//! shadow (six 90° perspective depth faces). The faces are re-rendered only when a light, its
//! range, the resolution or the scene changes. Their intensity flickers with the flames of
//! the particles pass (the same function of the particle clock). Lighting, the particles and
//! the lens flare read the `Lanterns` uniform.
//! Their light is a pass of its own, added to the lit G-buffer after `lighting` only while
//! they are lit, so by day they cost nothing.
//! Reads: scene geometry, gbuffer.*. Writes: lanterns.shadow (Depth32Float array, light × 6 +
//! face), lighting.hdr (added).
//! Taps: lanterns.face0 … lanterns.face5 (the first lantern's cube faces: +X, −X, +Y, −Y, +Z, −Z).
//! Shaders: shaders/passes/shadows.wgsl (depth), lanterns_light.wgsl, shaders/lib/lanterns.wgsl

use glam::{Mat4, Vec3};

use crate::scene::mesh::{LightData, LightKind};

use super::lighting::Lit;
use super::shadows::{CascadeViewGpu, DepthCaster, ShadowMaps};
use super::{ran, LastFrame, Outcome, Pass, PassInit, PassKnobs, Skip, TapSpec};
use crate::render::taps::{TapKind, TapSource};
use crate::settings::preset::Preset;
use crate::render::frame::Frame;
use crate::render::pipelines::{PipelineCache, PipelineId};
use crate::render::scene_gpu::GpuScene;
use crate::render::targets::{Target, Targets, DEPTH_FORMAT, HDR_FORMAT};
use crate::settings::Quality;
use crate::shader::layout::TexDim;
use crate::shader::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use crate::settings::passes::lanterns::*;

crate::uniform! {
    /// Mirrors `Lanterns` in shaders/lib/lanterns.wgsl.
    pub struct LanternsGpu {
        pub params: [f32; 4],
        pub lights: [[f32; 4]; MAX_LANTERNS],
        pub colors: [[f32; 4]; MAX_LANTERNS],
        pub faces: [[[f32; 4]; 4]; MAX_LANTERNS * 6],
        /// Per light: cos of the outer cone (-2 for a point light), 1 / (cos inner - cos outer), shadowed (1/0), unused.
        pub cones: [[f32; 4]; MAX_LANTERNS],
        /// Per light: xyz the spot's axis (where it points), w unused.
        pub spots: [[f32; 4]; MAX_LANTERNS],
    }
}

/// Linear sRGB of a black body at `kelvin`, scaled to unit luminance (Kang et al. 2002's
/// Planckian-locus fit to CIE xy, then XYZ to linear sRGB).
pub fn blackbody_rgb(kelvin: f32) -> Vec3 {
    let t = kelvin.clamp(1000.0, 15000.0) as f64;
    let x = if t <= 4000.0 {
        -0.2661239e9 / (t * t * t) - 0.2343589e6 / (t * t) + 0.8776956e3 / t + 0.179910
    } else {
        -3.0258469e9 / (t * t * t) + 2.1070379e6 / (t * t) + 0.2226347e3 / t + 0.240390
    };
    let y = if t <= 2222.0 {
        -1.1063814 * x * x * x - 1.34811020 * x * x + 2.18555832 * x - 0.20219683
    } else if t <= 4000.0 {
        -0.9549476 * x * x * x - 1.37418593 * x * x + 2.09137015 * x - 0.16748867
    } else {
        3.0817580 * x * x * x - 5.87338670 * x * x + 3.75112997 * x - 0.37001483
    };
    let (cx, cy, cz) = (x / y, 1.0, (1.0 - x - y) / y);
    let r = 3.2406 * cx - 1.5372 * cy - 0.4986 * cz;
    let g = -0.9689 * cx + 1.8758 * cy + 0.0415 * cz;
    let b = 0.0557 * cx - 0.2040 * cy + 1.0570 * cz;
    let c = Vec3::new(r as f32, g as f32, b as f32).max(Vec3::ZERO);
    let lum = 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
    c / lum.max(1e-6)
}

/// The flames' brightness at time `t` (s) for lantern `i`, around 1: a sum of incommensurate
/// sines, so it never repeats visibly. The particles pass scales its flames by the same value.
pub fn flame_strength(t: f32, i: usize, flicker: f32) -> f32 {
    let k = i as f32 * 1.731;
    let n = 0.5 * (t * 7.3 + k).sin() + 0.3 * (t * 13.1 + 2.0 * k).sin() + 0.2 * (t * 23.7 + 3.1 * k).sin();
    (1.0 + flicker * 0.5 * n).max(0.0)
}

/// Whether the lanterns are lit for this sun elevation.
pub fn lit(p: &LanternParams, sun_elevation_deg: f32) -> bool {
    p.enabled && !p.positions.is_empty() && sun_elevation_deg < p.lit_below_deg && p.luminous_power_lm > 0.0
}

/// What the lit lanterns add to the exposure meter, lux: the illuminance they give what stands
/// about 3 m from them, weighted by the inverse square of the camera's distance beyond 5 m, as
/// they light less of the frame. Auto exposure otherwise meters only the sun, moon and sky and
/// would burn out a lantern-lit night; with this the lakeside at 21:00 meters about EV -1.5.
pub fn meter_lux(p: &LanternParams, sun_elevation_deg: f32, camera: Vec3) -> f32 {
    if !lit(p, sun_elevation_deg) {
        return 0.0;
    }
    let intensity = p.luminous_power_lm / (4.0 * std::f32::consts::PI);
    meter_lights(p.positions.iter().take(MAX_LANTERNS).map(|&q| (Vec3::from(q), intensity)), camera)
}

/// What point lights (position, candela) add to the exposure meter, lux (see [`meter_lux`]).
pub fn meter_lights(lights: impl Iterator<Item = (Vec3, f32)>, camera: Vec3) -> f32 {
    let sum: f32 = lights.map(|(q, intensity)| {
        let d2 = q.distance_squared(camera).max(1e-6);
        intensity / 9.0 * (25.0 / d2).clamp(0.005, 1.0)
    }).sum();
    0.5 * sum
}

/// What the scene's glTF lights (as many as are drawn beside the lanterns) add to the meter, lux.
pub fn meter_scene_lights(p: &LanternParams, sun_elevation_deg: f32, lights: &[LightData], camera: Vec3) -> f32 {
    let room = MAX_LANTERNS - if lit(p, sun_elevation_deg) { p.positions.len().min(MAX_LANTERNS) } else { 0 };
    meter_lights(lights.iter().take(room).map(|l| (l.position, l.intensity_cd * (0.2126 * l.color[0] + 0.7152 * l.color[1] + 0.0722 * l.color[2]))), camera)
}

fn pcf_texels(q: Quality) -> f32 {
    match q {
        Quality::Low => 0.5,
        Quality::Medium => 1.0,
        Quality::High => 1.5,
        Quality::Reference => 2.5,
    }
}

/// clip_from_world of the six faces around `pos` (standard 0..1 depth, LessEqual).
pub fn face_matrices(pos: Vec3, range: f32) -> [Mat4; 6] {
    let proj = glam::camera::rh::proj::directx::perspective(std::f32::consts::FRAC_PI_2, 1.0, 0.05, range.max(0.1));
    let faces = [(Vec3::X, -Vec3::Y), (-Vec3::X, -Vec3::Y), (Vec3::Y, Vec3::Z), (-Vec3::Y, -Vec3::Z), (Vec3::Z, -Vec3::Y), (-Vec3::Z, -Vec3::Y)];
    faces.map(|(dir, up)| proj * glam::camera::rh::view::look_to_mat4(pos, dir, up))
}

/// Lowest illuminance a glTF light without a range is drawn to, lux: its range is where its
/// inverse-square falls to this (then windowed to zero there, as the lanterns are).
const UNRANGED_FLOOR_LUX: f32 = 0.01;

/// Where a glTF light fades to zero, metres: its own range, else where it falls below
/// [`UNRANGED_FLOOR_LUX`] (0.5 to 200 m).
pub fn light_range(l: &LightData) -> f32 {
    l.range_m.unwrap_or_else(|| (l.intensity_cd / UNRANGED_FLOOR_LUX).sqrt()).clamp(0.5, 200.0)
}

/// The uniform for this frame: the preset's lanterns when `lit` (flickering at particle
/// time `t`), then the scene's glTF point and spot lights (steady, always on, shadowed), up
/// to [`MAX_LANTERNS`] in all.
pub fn gpu(p: &LanternParams, lit: bool, t: f32, scene_lights: &[LightData]) -> LanternsGpu {
    let mut g: LanternsGpu = bytemuck::Zeroable::zeroed();
    let lanterns = if lit { p.positions.len().min(MAX_LANTERNS) } else { 0 };
    let color = blackbody_rgb(p.color_temperature_k);
    let intensity = p.luminous_power_lm / (4.0 * std::f32::consts::PI);
    let point = [-2.0, 1.0, if p.shadows { 1.0 } else { 0.0 }, 0.0];
    for (i, pos) in p.positions.iter().take(lanterns).enumerate() {
        g.lights[i] = [pos[0], pos[1], pos[2], p.range_m];
        let c = color * intensity * flame_strength(t, i, p.flicker);
        g.colors[i] = [c.x, c.y, c.z, p.source_radius_m];
        g.cones[i] = point;
        for (k, m) in face_matrices(Vec3::from(*pos), p.range_m).iter().enumerate() {
            g.faces[i * 6 + k] = m.to_cols_array_2d();
        }
    }
    let mut n = lanterns;
    for l in scene_lights.iter().take(MAX_LANTERNS - lanterns) {
        let range = light_range(l);
        g.lights[n] = [l.position.x, l.position.y, l.position.z, range];
        let c = Vec3::from(l.color) * l.intensity_cd;
        g.colors[n] = [c.x, c.y, c.z, SCENE_LIGHT_RADIUS_M];
        g.cones[n] = match l.kind {
            LightKind::Point => [-2.0, 1.0, 1.0, 0.0],
            LightKind::Spot { inner, outer } => {
                let (ci, co) = (inner.cos(), outer.cos());
                [co, 1.0 / (ci - co).max(1e-4), 1.0, 0.0]
            }
        };
        g.spots[n] = [l.direction.x, l.direction.y, l.direction.z, 0.0];
        for (k, m) in face_matrices(l.position, range).iter().enumerate() {
            g.faces[n * 6 + k] = m.to_cols_array_2d();
        }
        n += 1;
    }
    let shadowed = (0..n).any(|i| g.cones[i][2] > 0.5);
    g.params = [n as f32, if shadowed { 1.0 } else { 0.0 }, pcf_texels(p.quality), p.shadow_resolution as f32];
    g
}

/// The radius bounding a glTF light's falloff near it, metres (the files give none).
const SCENE_LIGHT_RADIUS_M: f32 = 0.05;

const F: wgpu::ShaderStages = wgpu::ShaderStages::FRAGMENT;

pub const LIGHT_PIPELINE: PipelineDecl = PipelineDecl {
    label: "lanterns::light",
    shader: "passes/lanterns_light.wgsl",
    entries: &[EntryDecl { name: "vs_main", stage: Stage::Vertex }, EntryDecl { name: "fs_main", stage: Stage::Fragment }],
    groups: &[
        &[BindingDecl::uniform(0, &crate::render::frame::ViewGpu::LAYOUT, F), BindingDecl::uniform(1, &crate::render::passes::lanterns::LanternsGpu::LAYOUT, F), BindingDecl::uniform(2, &crate::render::passes::lighting::LightingGpu::LAYOUT, F)],
        &[
            BindingDecl::new(0, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(1, BindingKind::TextureUnfilterable { dim: TexDim::D2 }, F),
            BindingDecl::new(2, BindingKind::Texture { dim: TexDim::D2 }, F),
            BindingDecl::new(3, BindingKind::DepthTexture { dim: TexDim::D2 }, F),
            BindingDecl::new(4, BindingKind::DepthTexture { dim: TexDim::D2Array }, F),
            BindingDecl::new(5, BindingKind::ComparisonSampler, F),
        ],
    ],
};

/// The lanterns of this frame, as the passes they light read them.
#[derive(Clone)]
pub struct LanternLights {
    /// The `Lanterns` uniform (no lights when unlit).
    pub uniform: wgpu::Buffer,
    /// Whether they burn this frame.
    pub lit: bool,
    /// The flames, for the particles: each just below its light, with its flicker strength.
    pub flames: Vec<[f32; 4]>,
}

/// Whether the pass has lights: the lanterns burn, or the scene's glTF files have point or
/// spot lights (always on). `Ok`, or why not.
pub fn when(p: &LanternParams, sun_elevation_deg: f32, scene_lights: usize) -> Result<(), Skip> {
    let why = if p.enabled { "the sun is above passes.lanterns.lit_below_deg and the scene has no glTF lights" } else { "passes.lanterns.enabled is false and the scene has no glTF lights" };
    super::gate(lit(p, sun_elevation_deg) || scene_lights > 0, why)
}

pub struct LanternsPass {
    light_pipeline: PipelineId,
    uniform: wgpu::Buffer,
    map: Option<Target>,
    dummy: Target,
    face_buffers: Vec<wgpu::Buffer>,
    /// What the faces were rendered for; equal means they are reused.
    key: Vec<u32>,
    /// The scene they were rendered from (wgpu buffers compare by identity: a new upload differs).
    scene: Option<wgpu::Buffer>,
    /// Cube faces rendered since creation (for tests).
    pub renders: u32,
}

impl LanternsPass {
    pub fn new(device: &wgpu::Device, cache: &mut PipelineCache) -> Self {
        let uniform = super::uniform_buffer::<LanternsGpu>(device, "lanterns::lights");
        let kind = super::blended(HDR_FORMAT, super::add_blend());
        LanternsPass { light_pipeline: cache.register(&LIGHT_PIPELINE, kind), uniform, map: None, dummy: Target::new(device, "lanterns::none", 1, 1, 2, DEPTH_FORMAT), face_buffers: Vec::new(), key: Vec::new(), scene: None, renders: 0 }
    }

    /// The shadow faces as a 2D array view (a placeholder when there are none).
    pub fn map_view(&self) -> &wgpu::TextureView {
        self.map.as_ref().map_or(&self.dummy.view, |t| &t.view)
    }

    pub fn map_target(&self) -> Option<&Target> {
        self.map.as_ref()
    }

    /// The lights of a frame in which they do not burn: the uniform says there are none.
    pub fn off(&mut self, queue: &wgpu::Queue, p: &LanternParams, t: f32) -> LanternLights {
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&gpu(p, false, t, &[])));
        LanternLights { uniform: self.uniform.clone(), lit: false, flames: Vec::new() }
    }

    /// Adds the lit lanterns' light to the HDR target (timed as `lanterns`); nothing when unlit.
    pub fn record_light(&self, f: &mut Frame, targets: &Targets, lights: &LanternLights, shadows: &ShadowMaps, lit: &Lit) {
        let Some(pipeline) = f.cache.get_render(self.light_pipeline).filter(|_| lights.lit) else { return };
        let (compare, lighting_params) = (&shadows.sampler, &lit.params);
        let tex = wgpu::BindingResource::TextureView;
        let g0 = super::bind_group(
            f.device,
            "lanterns::frame",
            f.cache.layout(self.light_pipeline, 0),
            &[f.view.as_entire_binding(), self.uniform.as_entire_binding(), lighting_params.as_entire_binding()],
        );
        let g1 = super::bind_group(
            f.device,
            "lanterns::gbuffer",
            f.cache.layout(self.light_pipeline, 1),
            &[
                tex(&targets.albedo.view),
                tex(&targets.normal.view),
                tex(&targets.material.view),
                tex(&targets.depth.view),
                tex(self.map_view()),
                wgpu::BindingResource::Sampler(compare),
            ],
        );
        let mut pass = f.fullscreen_pass("lanterns", &targets.hdr.view, wgpu::LoadOp::Load);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &g0, &[]);
        pass.set_bind_group(1, &g1, &[]);
        pass.draw(0..3, 0..1);
    }

    /// Lights the lanterns (when `lanterns_lit`) at animation time `t` (their flicker) and
    /// the scene's glTF lights: writes the uniform and renders their cube shadows when the
    /// lights or the scene changed.
    pub fn record(&mut self, f: &mut Frame, scene: &GpuScene, caster: DepthCaster, p: &LanternParams, t: f32, lanterns_lit: bool) -> Outcome<LanternLights> {
        let g = &gpu(p, lanterns_lit, t, &scene.lights);
        f.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(g));
        let n = g.params[0] as usize;
        // Flames burn in the lanterns only, not in the file's lights.
        let lanterns = if lanterns_lit { p.positions.len().min(MAX_LANTERNS) } else { 0 };
        let flames = (0..lanterns)
            .map(|i| {
                let l = g.lights[i];
                // The flame sits just below the light's centre.
                [l[0], l[1] - 0.12, l[2], flame_strength(t, i, p.flicker)]
            })
            .collect();
        let out = LanternLights { uniform: self.uniform.clone(), lit: true, flames };
        let reused = "lit; cube shadows unchanged, reused";
        if g.params[1] < 0.5 || n == 0 {
            return ran(out, reused);
        }
        let depth_pipeline = caster.pipeline;
        let res = p.shadow_resolution.clamp(16, 4096);
        let mut key: Vec<u32> = vec![res, n as u32];
        key.extend(g.lights[..n].iter().flatten().map(|x| x.to_bits()));
        let (lo, hi) = scene.caster_bounds;
        key.extend(lo.to_array().iter().chain(hi.to_array().iter()).map(|x| x.to_bits()));
        if self.map.is_some() && key == self.key && self.scene.as_ref() == Some(&scene.objects) {
            return ran(out, reused);
        }
        let layers = (n * 6) as u32;
        if self.map.as_ref().is_none_or(|t| t.texture.width() != res || t.texture.depth_or_array_layers() != layers) {
            self.map = Some(Target::new(f.device, "lanterns::shadow", res, res, layers, DEPTH_FORMAT));
        }
        while self.face_buffers.len() < n * 6 {
            self.face_buffers.push(super::uniform_buffer::<CascadeViewGpu>(f.device, "lanterns::face"));
        }
        let Some(map) = self.map.as_ref() else { return Err(Skip::NOT_COMPILED) };
        for layer in 0..n * 6 {
            f.queue.write_buffer(&self.face_buffers[layer], 0, bytemuck::bytes_of(&CascadeViewGpu { light_from_world: g.faces[layer] }));
            let resources = [self.face_buffers[layer].as_entire_binding()];
            let bind = super::bind_group(f.device, "lanterns::face", f.cache.layout(depth_pipeline, 0), &resources);
            let view = map.layer_view(layer as u32);
            let mut pass = super::depth_pass(&mut f.enc, "lanterns", &view, 1.0, f.timer.span_pass("lanterns", layer == 0, layer + 1 == n * 6));
            // Only what the face sees (the nearest depth wins, so leaving out the rest changes nothing).
            let frustum = crate::render::scene_gpu::Frustum::new(glam::Mat4::from_cols_array_2d(&g.faces[layer]), true);
            let pick = |c: glam::Vec3, r: f32, _: &[f32]| frustum.sees(c, r).then_some(0);
            caster.draw(&mut pass, f.cache, scene, &bind, Some(&pick))?;
        }
        self.renders += (n * 6) as u32;
        self.key = key;
        self.scene = Some(scene.objects.clone());
        ran(out, "lit; cube shadows re-rendered (lights or scene changed)")
    }
}

impl Pass for LanternsPass {
    const PIPELINES: &'static [&'static PipelineDecl] = &[&LIGHT_PIPELINE];
    const TAPS: &'static [&'static str] = &["lanterns.face0", "lanterns.face1", "lanterns.face2", "lanterns.face3", "lanterns.face4", "lanterns.face5"];

    fn new(init: &mut PassInit) -> Self {
        LanternsPass::new(init.device, init.cache)
    }

    fn tap(&self, name: &str, last: &LastFrame) -> Result<TapSpec, String> {
        let i: u32 = name["lanterns.face".len()..].parse().ok().filter(|&i| i < 6).ok_or_else(|| super::unknown_tap(name))?;
        let map = self
            .map_target()
            .filter(|_| last.ran("lanterns").is_ok() || self.renders > 0)
            .ok_or("the lanterns have no shadows (not lit, or shadows off)")?;
        let s = map.texture.width();
        Ok(TapSpec { source: TapSource::Depth(map.array_view(), i), kind: TapKind::ShadowDepth, size: (s, s) })
    }

    fn knobs(base: &Preset) -> Option<PassKnobs> {
        // Their light pass filters the cube shadows; the faces are rendered once.
        let knobs = PassKnobs::new("lanterns", &["lanterns"], base, |p| p.passes.lanterns.enabled = true, |p| p.passes.lanterns.quality = Quality::Reference);
        Some(knobs.knob("quality", &Quality::ALL, |p, q| p.passes.lanterns.quality = q))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blackbody_is_white_at_6500_k_and_red_for_a_flame() {
        let d65 = blackbody_rgb(6504.0);
        assert!((d65 - Vec3::ONE).abs().max_element() < 0.08, "{d65}");
        let flame = blackbody_rgb(1900.0);
        assert!(flame.x > flame.y && flame.y > flame.z, "{flame}");
        for k in [1000.0, 1900.0, 4000.0, 6504.0, 12000.0] {
            let c = blackbody_rgb(k);
            let lum = 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
            assert!((lum - 1.0).abs() < 1e-4 && c.is_finite(), "{k} K: {c}");
        }
    }

    #[test]
    fn flicker_stays_positive_and_averages_to_one() {
        let n = 60_000;
        let mean: f32 = (0..n).map(|i| flame_strength(i as f32 / 60.0, 1, 0.25)).sum::<f32>() / n as f32;
        assert!((mean - 1.0).abs() < 0.01, "mean {mean}");
        assert!((0..n).all(|i| flame_strength(i as f32 * 0.013, 2, 1.0) >= 0.0));
        assert_eq!(flame_strength(3.0, 0, 0.0), 1.0);
    }

    #[test]
    fn faces_cover_every_direction_with_their_own_frustum() {
        let pos = Vec3::new(1.0, 2.0, 3.0);
        let m = face_matrices(pos, 10.0);
        for d in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z, Vec3::new(0.6, 0.5, -0.62)] {
            // The face of the largest axis, as shaders/lib/lanterns.wgsl picks it.
            let a = d.abs();
            let face = if a.x >= a.y && a.x >= a.z { if d.x > 0.0 { 0 } else { 1 } } else if a.y >= a.z { if d.y > 0.0 { 2 } else { 3 } } else if d.z > 0.0 { 4 } else { 5 };
            let c = m[face] * (pos + d.normalize() * 4.0).extend(1.0);
            let ndc = c.truncate() / c.w;
            assert!(c.w > 0.0 && ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0 && (0.0..=1.0).contains(&ndc.z), "{d} on face {face}: {ndc}");
        }
    }
}
