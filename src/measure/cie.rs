//! `pavilion sky-compare`: the rendered sky's relative luminance distribution against the CIE
//! standard general skies (ISO 15469 / CIE S 011), measured as a user would: a camera at the
//! origin with a 4° field of view and a fixed manual exposure looks at each direction, and
//! the luminance at the image centre is divided by the zenith's.

use glam::Vec3;

use crate::render::scene_gpu::GpuScene;
use crate::render::{Renderer, View};
use crate::settings::preset::{ExposureMode, Preset};

/// A CIE standard sky's gradation (a, b) and indicatrix (c, d, e) parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CieSky {
    /// 1 to 15, as in ISO 15469; 0 is the traditional CIE overcast sky (1 + 2 cos Z) / 3.
    pub kind: u32,
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub d: f64,
    pub e: f64,
}

impl CieSky {
    /// Type 12: CIE standard clear sky, low illuminance turbidity.
    pub const CLEAR: CieSky = CieSky { kind: 12, a: -1.0, b: -0.32, c: 10.0, d: -3.0, e: 0.45 };
    /// Type 13: CIE standard clear sky, polluted atmosphere.
    pub const TURBID: CieSky = CieSky { kind: 13, a: -1.0, b: -0.32, c: 16.0, d: -3.0, e: 0.3 };
    /// The traditional overcast sky (Moon & Spencer 1942), uniform in azimuth.
    pub const OVERCAST: CieSky = CieSky { kind: 0, a: 0.0, b: 0.0, c: 0.0, d: 0.0, e: 0.0 };

    pub fn by_kind(kind: u32) -> Option<CieSky> {
        [CieSky::CLEAR, CieSky::TURBID, CieSky::OVERCAST].into_iter().find(|s| s.kind == kind)
    }

    fn gradation(&self, zenith: f64) -> f64 {
        1.0 + self.a * (self.b / zenith.cos().max(1e-6)).exp()
    }

    fn indicatrix(&self, chi: f64) -> f64 {
        1.0 + self.c * ((self.d * chi).exp() - (self.d * std::f64::consts::FRAC_PI_2).exp()) + self.e * chi.cos().powi(2)
    }

    /// Angular distance from the sun of the element at zenith angle `zenith` and azimuth
    /// `azimuth_from_sun` from the sun's, for the sun at zenith angle `sun_zenith` (radians).
    pub fn angle_from_sun(zenith: f64, azimuth_from_sun: f64, sun_zenith: f64) -> f64 {
        (sun_zenith.cos() * zenith.cos() + sun_zenith.sin() * zenith.sin() * azimuth_from_sun.cos()).clamp(-1.0, 1.0).acos()
    }

    /// L / L_zenith of the element at zenith angle `zenith` and angular distance `chi` from
    /// the sun, for the sun at zenith angle `sun_zenith` (radians).
    pub fn relative(&self, zenith: f64, chi: f64, sun_zenith: f64) -> f64 {
        if self.kind == 0 {
            return (1.0 + 2.0 * zenith.cos()) / 3.0;
        }
        self.indicatrix(chi) * self.gradation(zenith) / (self.indicatrix(sun_zenith) * (1.0 + self.a * self.b.exp()))
    }
}

/// One sampled direction, or for the overcast sky one ring of directions at an elevation.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Sample {
    pub elevation_deg: f64,
    /// Azimuth from the sun's, degrees (none for a ring).
    pub azimuth_from_sun_deg: Option<f64>,
    /// Angular distance from the sun, degrees (none for a ring).
    pub from_sun_deg: Option<f64>,
    pub rendered: f64,
    pub standard: f64,
}

/// The comparison at one sun elevation.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Comparison {
    pub sun_elevation_deg: f64,
    pub cie_type: u32,
    /// Zenith luminance of the render, cd/m² (for the overcast sky, the mean of the ring at
    /// `ZENITH_RING_DEG`).
    pub zenith_cd_m2: f64,
    pub samples: Vec<Sample>,
    /// Mean |ln(rendered / standard)| over the samples.
    pub mean_abs_log_ratio: f64,
    /// The largest |rendered / standard - 1| over the samples at least 15° up.
    pub max_deviation_above_15deg: f64,
    /// What this sky and sun give a horizontal surface.
    pub horizontal: HorizontalIlluminance,
}

/// The directions compared with the clear skies: three elevations by five azimuths from the sun.
pub const ELEVATIONS_DEG: [f64; 3] = [15.0, 40.0, 65.0];
pub const AZIMUTHS_DEG: [f64; 5] = [0.0, 45.0, 90.0, 135.0, 180.0];
/// The overcast sky depends on elevation alone (its gradation): rings of eight azimuths at
/// these elevations, each averaged, relative to the ring nearest the zenith. The average is
/// what the standard describes; a single 4° view sees one patch of the deck's texture.
pub const OVERCAST_ELEVATIONS_DEG: [f64; 7] = [10.0, 15.0, 25.0, 40.0, 55.0, 70.0, 85.0];
pub const ZENITH_RING_DEG: f64 = 85.0;
const RING_AZIMUTHS: usize = 8;
/// The overcast rings are averaged over this many cloud fields (the preset's wind turned by
/// 90° each time, which moves the deck hundreds of kilometres at the preset's hour).
const CLOUD_FIELDS: usize = 4;

/// The hour (on the preset's day and place) at which the sun stands `elevation_deg` above
/// the horizon in the morning, by bisection; None if it never climbs that high.
pub fn hour_for_elevation(p: &Preset, elevation_deg: f64) -> Option<f32> {
    let elev = |h: f32| {
        let mut t = p.time.clone();
        t.hour = h;
        (crate::scene::sun::dir_to_sun(&t).y as f64).clamp(-1.0, 1.0).asin().to_degrees()
    };
    let (mut a, mut b) = (0.0f32, 12.0f32);
    if elev(b) < elevation_deg || elev(a) > elevation_deg {
        return None;
    }
    for _ in 0..40 {
        let m = 0.5 * (a + b);
        if elev(m) < elevation_deg { a = m } else { b = m }
    }
    Some(0.5 * (a + b))
}

/// The rendered luminance (cd/m²) at the centre of a 4° view along `dir`.
/// Each view starts a fresh sequence in `view` (no temporal history, frame 0), keeping only
/// the captured environment.
fn luminance_towards(renderer: &mut Renderer, view: &mut View, scene: &GpuScene, p: &Preset, dir: Vec3) -> Result<f64, String> {
    let mut q = p.clone();
    let eye = Vec3::new(0.0, 1.5, 0.0);
    q.camera.position = eye.to_array();
    q.camera.target = (eye + dir).to_array();
    q.camera.fov_deg = 4.0;
    let size = 16;
    view.restart();
    let report = renderer.render_frame(view, scene, &q, size, size);
    let tap = renderer.read_tap("lighting.hdr")?;
    let pre_exposure = crate::render::frame::pre_exposure(report.ev100) as f64;
    let lum = |c: &[f32]| 0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64;
    let (w, h) = (tap.width as usize, tap.height as usize);
    let mut sum = 0.0;
    for y in h / 2 - 2..h / 2 + 2 {
        for x in w / 2 - 2..w / 2 + 2 {
            let i = (y * w + x) * 4;
            sum += lum(&tap.rgba[i..i + 4]);
        }
    }
    Ok(sum / 16.0 / pre_exposure)
}

/// Renders the sky of `base` with the sun at `sun_elevation_deg` and compares it with `sky`.
pub fn compare(renderer: &mut Renderer, scene: &GpuScene, base: &Preset, sun_elevation_deg: f64, sky: CieSky) -> Result<Comparison, String> {
    let mut p = base.clone();
    p.time.hour = hour_for_elevation(base, sun_elevation_deg).ok_or_else(|| format!("the sun does not reach {sun_elevation_deg}° on this day and latitude"))?;
    (p.exposure.mode, p.exposure.ev100, p.exposure.compensation_ev) = (ExposureMode::Manual, 12.0, 0.0);
    // What the standards describe: the sky itself, without the disc's glare or the scene.
    (p.passes.sky.enabled, p.passes.sky.sun_disc, p.passes.sky.moon_disc, p.passes.sky.stars) = (true, false, false, 0.0);
    (p.passes.bloom.enabled, p.passes.flare.enabled, p.passes.dof.enabled) = (false, false, false);
    (p.passes.ocean.enabled, p.passes.particles.enabled) = (false, false);
    let sun = crate::scene::sun::dir_to_sun(&p.time);
    let sun_azimuth = (sun.x as f64).atan2(sun.z as f64);
    let sun_zenith = (sun.y as f64).clamp(-1.0, 1.0).acos();
    let dir = |elev_deg: f64, az: f64| {
        let (e, a) = (elev_deg.to_radians(), az);
        Vec3::new((e.cos() * a.sin()) as f32, e.sin() as f32, (e.cos() * a.cos()) as f32)
    };
    let mut samples = Vec::new();
    let view = &mut View::new();
    let zenith;
    if sky.kind == 0 {
        // Four wind directions put four unrelated patches of the deck overhead.
        let winds: Vec<Preset> = (0..CLOUD_FIELDS)
            .map(|k| {
                let mut q = p.clone();
                q.passes.clouds.wind_direction_deg = (q.passes.clouds.wind_direction_deg + 90.0 * k as f32) % 360.0;
                q
            })
            .collect();
        let mut ring = |elevation: f64| -> Result<f64, String> {
            let mut sum = 0.0;
            for q in &winds {
                for k in 0..RING_AZIMUTHS {
                    let az = sun_azimuth + std::f64::consts::TAU * k as f64 / RING_AZIMUTHS as f64;
                    sum += luminance_towards(renderer, view, scene, q, dir(elevation, az))?;
                }
            }
            Ok(sum / (RING_AZIMUTHS * winds.len()) as f64)
        };
        zenith = ring(ZENITH_RING_DEG)?;
        let standard_at = |e: f64| sky.relative((90.0 - e).to_radians(), 0.0, sun_zenith);
        for elevation in OVERCAST_ELEVATIONS_DEG {
            let l = ring(elevation)?;
            samples.push(Sample {
                elevation_deg: elevation,
                azimuth_from_sun_deg: None,
                from_sun_deg: None,
                rendered: l / zenith,
                standard: standard_at(elevation) / standard_at(ZENITH_RING_DEG),
            });
        }
    } else {
        // Straight up makes the camera's up vector degenerate: 89.5° is within the 4° view of it.
        zenith = luminance_towards(renderer, view, scene, &p, dir(89.5, sun_azimuth))?;
        for elevation in ELEVATIONS_DEG {
            for az in AZIMUTHS_DEG {
                let d = dir(elevation, sun_azimuth + az.to_radians());
                let z = (90.0 - elevation).to_radians();
                let chi = CieSky::angle_from_sun(z, az.to_radians(), sun_zenith);
                let l = luminance_towards(renderer, view, scene, &p, d)?;
                samples.push(Sample {
                    elevation_deg: elevation,
                    azimuth_from_sun_deg: Some(az),
                    from_sun_deg: Some(chi.to_degrees()),
                    rendered: l / zenith,
                    standard: sky.relative(z, chi, sun_zenith),
                });
            }
        }
    }
    let mean = samples.iter().map(|s| (s.rendered / s.standard).ln().abs()).sum::<f64>() / samples.len() as f64;
    let horizontal = horizontal_illuminance(renderer, view, scene, &p)?;
    let max_dev = samples.iter().filter(|s| s.elevation_deg >= 15.0).map(|s| (s.rendered / s.standard - 1.0).abs()).fold(0.0, f64::max);
    Ok(Comparison {
        sun_elevation_deg,
        cie_type: sky.kind,
        zenith_cd_m2: zenith,
        samples,
        mean_abs_log_ratio: mean,
        max_deviation_above_15deg: max_dev,
        horizontal,
    })
}

/// What the sky and the sun give a horizontal surface, lux: the sun's direct light as it
/// reaches the scene (the directional light) times the sine of its elevation, and the sky's
/// luminance in the view's captured environment integrated as L cos θ dΩ over the upper
/// hemisphere (the discs are not in the capture: they are the directional light).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct HorizontalIlluminance {
    pub sun_lux: f64,
    pub sky_lux: f64,
    pub global_lux: f64,
}

/// A cube texel's direction in wgpu's convention (faces +X, -X, +Y, -Y, +Z, -Z; u right, v
/// down), as `cube_dir` in shaders/lib/cubemap.wgsl.
fn cube_dir(face: usize, u: f64, v: f64) -> [f64; 3] {
    let s = if face % 2 == 1 { -1.0 } else { 1.0 };
    let d = match face / 2 {
        0 => [s, -v, -s * u],
        1 => [u, s, s * v],
        _ => [s * u, -v, s],
    };
    let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    [d[0] / n, d[1] / n, d[2] / n]
}

/// Solid angle of the texel of a `size`-texel face centred at (u, v) in [-1, 1]².
fn texel_solid_angle(u: f64, v: f64, size: usize) -> f64 {
    let h = 1.0 / size as f64;
    let a = |x: f64, y: f64| (x * y).atan2((x * x + y * y + 1.0).sqrt());
    a(u - h, v - h) - a(u - h, v + h) - a(u + h, v - h) + a(u + h, v + h)
}

/// Renders `p` once (the environment captured for its sky) and measures the illuminance on a
/// horizontal surface.
pub fn horizontal_illuminance(renderer: &mut Renderer, view: &mut View, scene: &GpuScene, p: &Preset) -> Result<HorizontalIlluminance, String> {
    view.restart();
    let report = renderer.render_frame(view, scene, p, 16, 16);
    let pre_exposure = crate::render::frame::pre_exposure(report.ev100) as f64;
    let lum = |c: &[f32]| 0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64;
    let mut sky = 0.0;
    for face in 0..6 {
        let tap = renderer.read_tap(&format!("environment.face{face}"))?;
        let n = tap.width as usize;
        for y in 0..n {
            for x in 0..n {
                let (u, v) = ((2.0 * x as f64 + 1.0) / n as f64 - 1.0, (2.0 * y as f64 + 1.0) / n as f64 - 1.0);
                let cos = cube_dir(face, u, v)[1];
                if cos > 0.0 {
                    let i = (y * n + x) * 4;
                    sky += lum(&tap.rgba[i..i + 4]) / pre_exposure * cos * texel_solid_angle(u, v, n);
                }
            }
        }
    }
    let frame = crate::render::frame::FrameSetup::new(p, 16, 16);
    let sun = if frame.light == crate::render::frame::LightSource::Sun { frame.light_lux } else { Vec3::ZERO };
    let sun_lux = (0.2126 * sun.x + 0.7152 * sun.y + 0.0722 * sun.z) as f64 * (frame.dir_to_sun.y.max(0.0) as f64);
    Ok(HorizontalIlluminance { sun_lux, sky_lux: sky, global_lux: sun_lux + sky })
}

impl Comparison {
    /// The table `sky-compare` prints.
    pub fn table(&self) -> String {
        let name = if self.cie_type == 0 { "the CIE overcast sky".to_owned() } else { format!("CIE type {}", self.cie_type) };
        let ring = if self.cie_type == 0 { format!(" (rings of {RING_AZIMUTHS} azimuths over {CLOUD_FIELDS} cloud fields, relative to the ring at {ZENITH_RING_DEG}°)") } else { String::new() };
        let mut s = format!(
            "sun {:.1}° up, against {name}{ring}: zenith {:.0} cd/m², mean |ln(ratio)| {:.3}, largest deviation 15° and up {:.0}%\n{:>6} {:>8} {:>9} {:>9} {:>9} {:>7}\n",
            self.sun_elevation_deg,
            self.zenith_cd_m2,
            self.mean_abs_log_ratio,
            self.max_deviation_above_15deg * 100.0,
            "elev",
            "az-sun",
            "from sun",
            "rendered",
            "standard",
            "ratio"
        );
        let opt = |v: Option<f64>, prec: usize| v.map_or("ring".to_owned(), |v| format!("{v:.prec$}"));
        let h = &self.horizontal;
        s.push_str(&format!(
            "horizontal illuminance: sun {:.1} klx + sky {:.1} klx = {:.1} klx\n",
            h.sun_lux * 1e-3,
            h.sky_lux * 1e-3,
            h.global_lux * 1e-3
        ));
        for x in &self.samples {
            s.push_str(&format!(
                "{:>6.0} {:>8} {:>9} {:>9.3} {:>9.3} {:>7.2}\n",
                x.elevation_deg,
                opt(x.azimuth_from_sun_deg, 0),
                opt(x.from_sun_deg, 1),
                x.rendered,
                x.standard,
                x.rendered / x.standard
            ));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_standard_skies_are_one_at_the_zenith_and_brightest_near_the_sun() {
        for sky in [CieSky::CLEAR, CieSky::TURBID, CieSky::OVERCAST] {
            for sun_zenith in [0.3f64, 0.8, 1.2] {
                // The zenith is at angular distance sun_zenith from the sun.
                assert!((sky.relative(0.0, sun_zenith, sun_zenith) - 1.0).abs() < 1e-12, "{sky:?}");
            }
        }
        let zs = 45f64.to_radians();
        let near = CieSky::CLEAR.relative(zs, 0.1, zs);
        let away = CieSky::CLEAR.relative(zs, 2.5, zs);
        assert!(near > 5.0 * away, "the clear sky's aureole: {near} vs {away}");
        // The overcast sky at the horizon is a third of the zenith.
        assert!((CieSky::OVERCAST.relative(std::f64::consts::FRAC_PI_2, 1.0, 0.5) - 1.0 / 3.0).abs() < 1e-12);
    }
}
