//! Where the moon is and how much of it is lit: the Astronomical Almanac's low-precision lunar
//! ephemeris (about 0.3° in longitude, 0.2° in latitude), corrected for parallax to the
//! observer's place, and the phase from the sun–moon elongation.

use glam::{DVec3, Vec3};

use super::preset::TimeParams;
use super::sun::{world_of, Moment};

/// Mean angular radius of the moon (rad).
pub const MOON_ANGULAR_RADIUS: f32 = 0.004_519_8;

/// Geocentric ecliptic longitude, latitude (radians) and distance (Earth radii) at a Julian day.
pub fn moon_ecliptic(jd: f64) -> (f64, f64, f64) {
    let t = (jd - 2_451_545.0) / 36_525.0;
    let s = |a: f64, b: f64| (a + b * t).to_radians().sin();
    let c = |a: f64, b: f64| (a + b * t).to_radians().cos();
    let lambda = 218.32 + 481_267.881 * t + 6.29 * s(135.0, 477_198.87) - 1.27 * s(259.3, -413_335.36)
        + 0.66 * s(235.7, 890_534.22)
        + 0.21 * s(269.9, 954_397.74)
        - 0.19 * s(357.5, 35_999.05)
        - 0.11 * s(186.5, 966_404.03);
    let beta = 5.13 * s(93.3, 483_202.02) + 0.28 * s(228.2, 960_400.89) - 0.28 * s(318.3, 6_003.15) - 0.17 * s(217.6, -407_332.21);
    let parallax = 0.9508 + 0.0518 * c(135.0, 477_198.87) + 0.0095 * c(259.3, -413_335.36) + 0.0078 * c(235.7, 890_534.22)
        + 0.0028 * c(269.9, 954_397.74);
    (lambda.rem_euclid(360.0).to_radians(), beta.to_radians(), 1.0 / parallax.to_radians().sin())
}

/// Geocentric right ascension and declination (radians) and distance (Earth radii).
pub fn moon_equatorial(jd: f64) -> (f64, f64, f64) {
    let (l, b, r) = moon_ecliptic(jd);
    let eps = (23.439 - 0.013 * (jd - 2_451_545.0) / 36_525.0).to_radians();
    let (x, y, z) = (b.cos() * l.cos(), b.cos() * l.sin(), b.sin());
    let (ye, ze) = (y * eps.cos() - z * eps.sin(), y * eps.sin() + z * eps.cos());
    (ye.atan2(x).rem_euclid(std::f64::consts::TAU), ze.clamp(-1.0, 1.0).asin(), r)
}

/// The moon as seen from the preset's place.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MoonState {
    /// Unit direction to the moon in world space (topocentric).
    pub dir: Vec3,
    /// Phase angle: the sun–moon–observer angle (rad); 0 at full moon, pi at new moon.
    pub phase_angle: f32,
    /// Fraction of the disc that is lit, (1 + cos phase) / 2.
    pub illuminated: f32,
}

pub fn moon_state(t: &TimeParams) -> MoonState {
    let m = Moment::of(t);
    let (ra, dec, dist) = moon_equatorial(m.jd);
    // Topocentric: subtract the observer's position (one Earth radius up) from the geocentric vector.
    let geo = m.horizon_of(ra, dec) * dist;
    let topo = (geo - DVec3::Z).normalize();
    let sun = m.horizon_of(m.sun_ra, m.sun_dec);
    let elongation = geo.normalize().dot(sun).clamp(-1.0, 1.0).acos();
    // The sun is ~390 times farther than the moon: the phase angle is pi minus the elongation
    // to within a fraction of a degree.
    let phase_angle = (std::f64::consts::PI - elongation) as f32;
    MoonState { dir: world_of(t, topo), phase_angle, illuminated: 0.5 * (1.0 + phase_angle.cos()) }
}

/// Moon illuminance relative to full moon at the same distance, from its visual magnitude
/// m(a) = -12.73 + 0.026|a| + 4e-9 a^4 (a in degrees; Allen), which includes the opposition surge.
pub fn relative_brightness(phase_angle: f32) -> f32 {
    let a = phase_angle.abs().to_degrees().min(180.0);
    10f32.powf(-0.4 * (0.026 * a + 4e-9 * a.powi(4)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::sun::julian_day_jan1;

    #[test]
    fn lunar_ephemeris_matches_meeus() {
        // Meeus example 47.a: 1992 April 12, 0h TD: RA 134.688470 deg, dec 13.768368 deg,
        // distance 368409.7 km.
        let jd = julian_day_jan1(1992) + 102.0;
        assert!((jd - 2_448_724.5).abs() < 1e-9);
        let (ra, dec, r) = moon_equatorial(jd);
        assert!((ra.to_degrees() - 134.688470).abs() < 0.5, "RA {}", ra.to_degrees());
        assert!((dec.to_degrees() - 13.768368).abs() < 0.3, "dec {}", dec.to_degrees());
        assert!((r * 6378.14 - 368_409.7).abs() < 2000.0, "distance {} km", r * 6378.14);
    }

    fn at(year: u32, day: u32, ut_hour: f32) -> MoonState {
        // Longitude 0 and a latitude on the equator: local solar time is UT plus the equation of time.
        let t = TimeParams { year, day_of_year: day, hour: ut_hour, longitude_deg: 0.0, latitude_deg: 0.0, ..Default::default() };
        moon_state(&t)
    }

    #[test]
    fn phases_follow_the_calendar() {
        // Full moon 2024-01-25 17:54 UT (day 25), new moon 2024-01-11 11:57 UT (day 11).
        assert!(at(2024, 25, 18.0).illuminated > 0.99);
        assert!(at(2024, 11, 12.0).illuminated < 0.01);
        // First quarter 2024-01-18 03:53 UT: half lit.
        assert!((at(2024, 18, 4.0).illuminated - 0.5).abs() < 0.05);
        assert!(relative_brightness(0.0) == 1.0 && relative_brightness(std::f32::consts::FRAC_PI_2) < 0.15);
    }

    #[test]
    fn full_moon_rises_as_the_sun_sets() {
        // Opposite the sun: at the full moon of 2024-01-25 the moon is high near local midnight.
        let t = TimeParams { year: 2024, day_of_year: 26, hour: 0.0, longitude_deg: 0.0, latitude_deg: 0.0, ..Default::default() };
        let s = moon_state(&t);
        assert!(s.dir.y > 0.85, "{:?}", s.dir);
    }
}
