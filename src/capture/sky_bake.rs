//! `bake sky`: the physical sky of a preset — atmosphere, clouds, moon and stars, and the sun —
//! as a lat-long OpenEXR map in cd/m^2 that Blender, Unreal or Pavilion itself
//! (`passes.sky.hdri`) can light a scene with.
//!
//! The renderer draws six 90° views from the preset's camera position with no geometry, at one
//! fixed exposure; each texel of the map is resampled (2×2 per texel) from the view that sees
//! its direction. The sun's disc is far smaller than a texel at any useful size, so it is not
//! resampled from the views: its light at the scene (through the atmosphere and the clouds,
//! as the directional light gets it) is put on the texels its disc covers, or on the one texel
//! it falls in, conserving its illuminance exactly.

use glam::{Vec3, Vec3Swizzles, Vec4Swizzles};

use crate::render::{Renderer, View};
use crate::render::frame::{pre_exposure, FrameSetup};
use crate::render::scene_gpu::GpuScene;
use crate::scene::camera::Camera;
use crate::scene::hdri::{texel_dir, texel_solid_angle, uv_of_dir};
use crate::scene::{Preset, SceneAssets};

/// A baked sky: linear RGB rows in cd/m^2, zenith first, in the map frame of
/// [`crate::scene::hdri`] (rotation 0: the map's directions are the world's).
pub struct BakedSky {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[f32; 3]>,
    /// The EV100 the views were rendered at, the sun's direction and its illuminance at the scene (lux).
    pub ev100: f32,
    pub dir_to_sun: Vec3,
    pub sun_lux: Vec3,
}

/// The six view directions (+X, -X, +Y, -Y, +Z, -Z).
const FACES: [Vec3; 6] = [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];

/// The preset as one view of the bake draws it: no geometry, nothing but the sky and clouds.
fn view_preset(p: &Preset, dir: Vec3, ev100: f32) -> Preset {
    let mut v = p.clone();
    v.assets.clear();
    v.materials.clear();
    let pos = Vec3::from(p.camera.position);
    v.camera.target = (pos + dir).into();
    v.camera.fov_deg = 90.0;
    v.exposure.mode = crate::settings::preset::ExposureMode::Manual;
    (v.exposure.ev100, v.exposure.compensation_ev) = (ev100, 0.0);
    let s = &mut v.passes;
    s.sky.hdri = None;
    s.sky.sun_disc = false;
    s.sky.enabled = true;
    (s.ocean.enabled, s.shadows.enabled, s.lanterns.enabled, s.ssao.enabled, s.particles.enabled) = (false, false, false, false, false);
    (s.dof.enabled, s.bloom.enabled, s.flare.enabled, s.fxaa.enabled, s.volumetrics.enabled) = (false, false, false, false, false);
    v
}

/// Renders the bake. `frames` per view lets the clouds' temporal accumulation converge.
pub fn bake(renderer: &mut Renderer, p: &Preset, width: u32, height: u32, frames: u32) -> Result<BakedSky, String> {
    let setup = FrameSetup::new(p, 16, 16);
    let ev100 = setup.ev100;
    let face = (width / 4).clamp(16, 4096);
    let empty = SceneAssets { assets: Vec::new(), hdri: None };
    let mut views: Vec<(Camera, Vec<f32>)> = Vec::new();
    let mut scene: Option<GpuScene> = None;
    for dir in FACES {
        let vp = view_preset(p, dir, ev100);
        let scene = scene.get_or_insert_with(|| renderer.upload_scene(&empty, &vp));
        let mut view = View::new();
        for _ in 0..frames.max(1) {
            renderer.render_frame(&mut view, scene, &vp, face, face);
        }
        let hdr = renderer.read_tap("lighting.hdr")?;
        let k = 1.0 / pre_exposure(ev100);
        views.push((Camera::from_params(&vp.camera, face, face), hdr.rgba.iter().map(|v| v * k).collect()));
    }
    let pos = Vec3::from(p.camera.position);
    let sample = |d: Vec3| -> [f32; 3] {
        let i = (0..6).max_by(|&a, &b| d.dot(FACES[a]).total_cmp(&d.dot(FACES[b]))).unwrap_or(0);
        let (cam, px) = &views[i];
        let clip = cam.clip_from_world() * (pos + d).extend(1.0);
        let ndc = clip.xy() / clip.w.max(1e-9);
        let fx = ((ndc.x + 1.0) * 0.5 * face as f32 - 0.5).clamp(0.0, face as f32 - 1.0);
        let fy = ((1.0 - ndc.y) * 0.5 * face as f32 - 0.5).clamp(0.0, face as f32 - 1.0);
        let (x0, y0) = (fx.floor() as usize, fy.floor() as usize);
        let (x1, y1) = ((x0 + 1).min(face as usize - 1), (y0 + 1).min(face as usize - 1));
        let (tx, ty) = (fx - x0 as f32, fy - y0 as f32);
        let at = |x: usize, y: usize| Vec3::from_slice(&px[(y * face as usize + x) * 4..][..3]);
        let c = at(x0, y0).lerp(at(x1, y0), tx).lerp(at(x0, y1).lerp(at(x1, y1), tx), ty);
        if c.is_finite() { c.max(Vec3::ZERO).into() } else { [0.0; 3] }
    };
    let mut pixels = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        for x in 0..width {
            let mut s = Vec3::ZERO;
            for (ox, oy) in [(-0.25, -0.25), (0.25, -0.25), (-0.25, 0.25), (0.25, 0.25)] {
                s += Vec3::from(sample(texel_dir(x as f32 + ox, y as f32 + oy, width, height)));
            }
            pixels.push((s * 0.25).into());
        }
    }
    add_sun(&mut pixels, width, height, setup.dir_to_sun, setup.sun_lux, setup.sun_visible, p.sun.disc_scale);
    Ok(BakedSky { width, height, pixels, ev100, dir_to_sun: setup.dir_to_sun, sun_lux: setup.sun_lux })
}

/// Puts the sun's illuminance `lux` on the texels its disc covers (or the one it falls in).
fn add_sun(pixels: &mut [[f32; 3]], w: u32, h: u32, dir: Vec3, lux: Vec3, visible: f32, disc_scale: f32) {
    if lux.max_element() <= 0.0 || visible <= 0.0 {
        return;
    }
    let radius = crate::scene::sun::SUN_ANGULAR_RADIUS * disc_scale;
    let cos_r = radius.cos();
    let (u, v) = uv_of_dir(dir);
    let (cx, cy) = ((u * w as f32) as i64, (v * h as f32) as i64);
    // Texels within a few of the centre's can hold the disc (wider rows near the poles).
    let reach = ((radius / (std::f32::consts::PI / h as f32)).ceil() as i64 + 2).min(h as i64);
    let wide = (reach as f32 / dir.xz().length().max(1e-3)).ceil() as i64;
    let mut covered: Vec<(usize, f32)> = Vec::new();
    for y in (cy - reach).max(0)..=(cy + reach).min(h as i64 - 1) {
        for x in cx - wide.min(w as i64)..=cx + wide.min(w as i64) {
            let xi = x.rem_euclid(w as i64) as u32;
            if texel_dir(xi as f32, y as f32, w, h).dot(dir) >= cos_r {
                covered.push(((y as u32 * w + xi) as usize, texel_solid_angle(y as u32, w, h)));
            }
        }
    }
    if covered.is_empty() {
        let (x, y) = ((cx.rem_euclid(w as i64)) as u32, cy.clamp(0, h as i64 - 1) as u32);
        covered.push(((y * w + x) as usize, texel_solid_angle(y, w, h)));
    }
    covered.dedup_by_key(|c| c.0);
    let omega: f32 = covered.iter().map(|c| c.1).sum();
    let l = lux / omega.max(1e-12);
    for (i, _) in covered {
        let p = &mut pixels[i];
        *p = (Vec3::from(*p) + l).min(Vec3::splat(crate::scene::hdri::MAX_VALUE)).into();
    }
}
