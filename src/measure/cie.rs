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

    /// L / L_zenith of the element at zenith angle `zenith` and angular distance `chi` from
    /// the sun, for the sun at zenith angle `sun_zenith` (radians).
    pub fn relative(&self, zenith: f64, chi: f64, sun_zenith: f64) -> f64 {
        if self.kind == 0 {
            return (1.0 + 2.0 * zenith.cos()) / 3.0;
        }
        self.indicatrix(chi) * self.gradation(zenith) / (self.indicatrix(sun_zenith) * (1.0 + self.a * self.b.exp()))
    }
}

/// One sampled direction.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Sample {
    pub elevation_deg: f64,
    /// Azimuth from the sun's, degrees.
    pub azimuth_from_sun_deg: f64,
    /// Angular distance from the sun, degrees.
    pub from_sun_deg: f64,
    pub rendered: f64,
    pub standard: f64,
}

/// The comparison at one sun elevation.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Comparison {
    pub sun_elevation_deg: f64,
    pub cie_type: u32,
    /// Zenith luminance of the render, cd/m².
    pub zenith_cd_m2: f64,
    pub samples: Vec<Sample>,
    /// Mean |ln(rendered / standard)| over the samples.
    pub mean_abs_log_ratio: f64,
}

/// The directions compared: three elevations by five azimuths from the sun.
pub const ELEVATIONS_DEG: [f64; 3] = [15.0, 40.0, 65.0];
pub const AZIMUTHS_DEG: [f64; 5] = [0.0, 45.0, 90.0, 135.0, 180.0];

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
fn luminance_towards(renderer: &mut Renderer, scene: &GpuScene, p: &Preset, dir: Vec3) -> Result<f64, String> {
    let mut q = p.clone();
    let eye = Vec3::new(0.0, 1.5, 0.0);
    q.camera.position = eye.to_array();
    q.camera.target = (eye + dir).to_array();
    q.camera.fov_deg = 4.0;
    let size = 16;
    let report = renderer.render_frame(&mut View::new(), scene, &q, size, size);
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
    let sun = crate::scene::sun::dir_to_sun(&p.time);
    let sun_azimuth = (sun.x as f64).atan2(sun.z as f64);
    let sun_zenith = (sun.y as f64).clamp(-1.0, 1.0).acos();
    let dir = |elev_deg: f64, az: f64| {
        let (e, a) = (elev_deg.to_radians(), az);
        Vec3::new((e.cos() * a.sin()) as f32, e.sin() as f32, (e.cos() * a.cos()) as f32)
    };
    // Straight up makes the camera's up vector degenerate: 89.5° is within the 4° view of it.
    let zenith = luminance_towards(renderer, scene, &p, dir(89.5, sun_azimuth))?;
    let mut samples = Vec::new();
    for elevation in ELEVATIONS_DEG {
        for az in AZIMUTHS_DEG {
            let d = dir(elevation, sun_azimuth + az.to_radians());
            let z = (90.0 - elevation).to_radians();
            let chi = (sun_zenith.cos() * z.cos() + sun_zenith.sin() * z.sin() * az.to_radians().cos()).clamp(-1.0, 1.0).acos();
            let l = luminance_towards(renderer, scene, &p, d)?;
            samples.push(Sample {
                elevation_deg: elevation,
                azimuth_from_sun_deg: az,
                from_sun_deg: chi.to_degrees(),
                rendered: l / zenith,
                standard: sky.relative(z, chi, sun_zenith),
            });
        }
    }
    let mean = samples.iter().map(|s| (s.rendered / s.standard).ln().abs()).sum::<f64>() / samples.len() as f64;
    Ok(Comparison { sun_elevation_deg, cie_type: sky.kind, zenith_cd_m2: zenith, samples, mean_abs_log_ratio: mean })
}

impl Comparison {
    /// The table `sky-compare` prints.
    pub fn table(&self) -> String {
        let name = if self.cie_type == 0 { "the CIE overcast sky".to_owned() } else { format!("CIE type {}", self.cie_type) };
        let mut s = format!(
            "sun {:.1}° up, against {name}: zenith {:.0} cd/m², mean |ln(ratio)| {:.3}\n{:>6} {:>8} {:>9} {:>9} {:>9} {:>7}\n",
            self.sun_elevation_deg, self.zenith_cd_m2, self.mean_abs_log_ratio, "elev", "az-sun", "from sun", "rendered", "standard", "ratio"
        );
        for x in &self.samples {
            s.push_str(&format!(
                "{:>6.0} {:>8.0} {:>9.1} {:>9.3} {:>9.3} {:>7.2}\n",
                x.elevation_deg,
                x.azimuth_from_sun_deg,
                x.from_sun_deg,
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
