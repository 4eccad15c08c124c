//! Where the sun is: a low-precision solar ephemeris (the Astronomical Almanac's, good to about
//! 0.01°) for the preset's date, place and local solar time, the clock that the moon and the
//! stars share, and the fraction of the sun's disc above the horizon.

use glam::{DVec3, Mat3, Vec3};

use super::preset::TimeParams;

/// Sun's angular radius in radians (IAU: R = 695 700 km at 1 AU).
pub const SUN_ANGULAR_RADIUS: f32 = 0.004_650_5;

/// Julian day of 0h UT on 1 January of `year` (Gregorian calendar, Meeus ch. 7).
pub fn julian_day_jan1(year: i32) -> f64 {
    let (y, m): (f64, f64) = (year as f64 - 1.0, 13.0);
    let a = (y / 100.0).floor();
    let b = 2.0 - a + (a / 4.0).floor();
    (365.25 * (y + 4716.0)).floor() + (30.6001 * (m + 1.0)).floor() + 1.0 + b - 1524.5
}

/// Right ascension, declination (radians) and the equation of time (hours) of the sun at a
/// Julian day, from the Astronomical Almanac's low-precision formulas.
pub fn sun_equatorial(jd: f64) -> (f64, f64, f64) {
    let n = jd - 2_451_545.0;
    let l = (280.460 + 0.985_647_4 * n).rem_euclid(360.0);
    let g = (357.528 + 0.985_600_3 * n).rem_euclid(360.0).to_radians();
    let lambda = (l + 1.915 * g.sin() + 0.020 * (2.0 * g).sin()).to_radians();
    let eps = (23.439 - 0.000_000_4 * n).to_radians();
    let ra = (eps.cos() * lambda.sin()).atan2(lambda.cos()).rem_euclid(std::f64::consts::TAU);
    let dec = (eps.sin() * lambda.sin()).asin();
    // Equation of time: mean minus apparent right ascension, wrapped to +-12 h.
    let eot_deg = (l - ra.to_degrees() + 180.0).rem_euclid(360.0) - 180.0;
    (ra, dec, eot_deg / 15.0)
}

/// The moment a preset describes: the Julian day (UT) and the local sidereal angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Moment {
    /// Julian day, UT.
    pub jd: f64,
    /// Hour angle of the sun (radians, 0 at local apparent noon, positive westwards).
    pub sun_hour_angle: f64,
    pub sun_ra: f64,
    pub sun_dec: f64,
    /// Local sidereal time (radians): the right ascension on the meridian.
    pub lst: f64,
    pub latitude: f64,
}

impl Moment {
    /// `hour` is local apparent solar time (the sun crosses the meridian at 12:00); the civil
    /// instant follows from the longitude and the equation of time.
    pub fn of(t: &TimeParams) -> Moment {
        let jd0 = julian_day_jan1(t.year as i32) + (t.day_of_year as f64 - 1.0);
        let mut jd = jd0 + (t.hour as f64 - t.longitude_deg as f64 / 15.0) / 24.0;
        // The equation of time depends on the instant; two fixed-point steps converge.
        for _ in 0..2 {
            let (_, _, eot) = sun_equatorial(jd);
            jd = jd0 + (t.hour as f64 - t.longitude_deg as f64 / 15.0 - eot) / 24.0;
        }
        let (ra, dec, _) = sun_equatorial(jd);
        let sun_hour_angle = ((t.hour as f64 - 12.0) * 15.0).to_radians();
        Moment { jd, sun_hour_angle, sun_ra: ra, sun_dec: dec, lst: ra + sun_hour_angle, latitude: (t.latitude_deg as f64).to_radians() }
    }

    /// Local horizon direction (east, north, up) of an equatorial direction.
    pub fn horizon_of(&self, ra: f64, dec: f64) -> DVec3 {
        let h = self.lst - ra;
        let lat = self.latitude;
        let east = -dec.cos() * h.sin();
        let north = lat.cos() * dec.sin() - lat.sin() * dec.cos() * h.cos();
        let up = lat.sin() * dec.sin() + lat.cos() * dec.cos() * h.cos();
        DVec3::new(east, north, up)
    }
}

/// World direction of a local (east, north, up) vector, with the preset's compass rotation.
pub fn world_of(t: &TimeParams, enu: DVec3) -> Vec3 {
    let rot = glam::Quat::from_rotation_y(-t.north_offset_deg.to_radians());
    let (east_w, north_w) = (rot * Vec3::X, rot * -Vec3::Z);
    (east_w * enu.x as f32 + north_w * enu.y as f32 + Vec3::Y * enu.z as f32).normalize_or(Vec3::Y)
}

/// Unit direction towards the sun in world space (east +X, north -Z rotated by the north offset).
pub fn dir_to_sun(t: &TimeParams) -> Vec3 {
    let m = Moment::of(t);
    world_of(t, m.horizon_of(m.sun_ra, m.sun_dec))
}

/// Rotation from world space to the celestial (equatorial) frame: x towards RA 0 on the
/// equator, z towards the north celestial pole. The stars are fixed in this frame.
pub fn celestial_from_world(t: &TimeParams) -> Mat3 {
    let m = Moment::of(t);
    let axis = |ra: f64, dec: f64| world_of(t, m.horizon_of(ra, dec));
    let x = axis(0.0, 0.0);
    let y = axis(std::f64::consts::FRAC_PI_2, 0.0);
    let z = axis(0.0, std::f64::consts::FRAC_PI_2);
    Mat3::from_cols(x, y, z).transpose()
}

/// Fraction of a disc of angular radius `radius` above the horizon (0 below, 1 fully up).
pub fn disc_above_horizon(dir: Vec3, radius: f32) -> f32 {
    let elev = dir.y.clamp(-1.0, 1.0).asin();
    ((elev / radius + 1.0) * 0.5).clamp(0.0, 1.0)
}

/// Fraction of the sun's disc above the horizon.
pub fn disc_visible(dir_to_sun: Vec3) -> f32 {
    disc_above_horizon(dir_to_sun, SUN_ANGULAR_RADIUS)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(hour: f32, day: u32, lat: f32) -> Vec3 {
        dir_to_sun(&TimeParams { hour, day_of_year: day, latitude_deg: lat, ..Default::default() })
    }

    #[test]
    fn noon_elevation_matches_latitude_and_declination() {
        // June solstice at 30.25 N: noon elevation 90 - 30.25 + 23.44 = 83.2 degrees, due south.
        let d = at(12.0, 172, 30.25);
        let elev = d.y.asin().to_degrees();
        assert!((elev - 83.19).abs() < 0.3, "elevation {elev}");
        assert!(d.z > 0.0 && d.x.abs() < 1e-3, "sun at noon is due south (+Z): {d}");
        // Equinox at the equator: overhead at noon, on the horizon at 6:00 in the east.
        let e = at(12.0, 80, 0.0);
        assert!(e.y > 0.999);
        let dawn = at(6.0, 80, 0.0);
        assert!(dawn.y.abs() < 0.02 && dawn.x > 0.99, "{dawn}");
    }

    #[test]
    fn solar_ephemeris_matches_meeus() {
        // Meeus, Astronomical Algorithms, example 25.a: 1992 October 13.0 TD,
        // apparent RA 198.38083 deg, declination -7.78507 deg.
        let jd = julian_day_jan1(1992) + 286.0;
        assert!((jd - 2_448_908.5).abs() < 1e-9, "JD {jd}");
        let (ra, dec, eot) = sun_equatorial(jd);
        assert!((ra.to_degrees() - 198.38083).abs() < 0.02, "RA {}", ra.to_degrees());
        assert!((dec.to_degrees() + 7.78507).abs() < 0.02, "dec {}", dec.to_degrees());
        // Meeus example 28.a: the equation of time on 1992 Oct 13 is +13m 42.6s.
        assert!((eot * 60.0 - 13.71).abs() < 0.3, "EoT {} min", eot * 60.0);
    }

    #[test]
    fn stars_turn_about_the_celestial_pole() {
        let t = TimeParams { latitude_deg: 30.25, ..Default::default() };
        let m = celestial_from_world(&t);
        // The pole star sits due north at the latitude's elevation.
        let pole = m.transpose() * Vec3::Z;
        assert!((pole.y.asin().to_degrees() - 30.25).abs() < 0.01 && pole.z < 0.0, "{pole}");
        assert!((m.determinant() - 1.0).abs() < 1e-4);
    }
}
