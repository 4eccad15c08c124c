//! The sun's position from time of day, date and latitude (a low-precision solar ephemeris:
//! declination from the day of the year, hour angle from local solar time), and the sunlight
//! that reaches the ground through the atmosphere.

use glam::Vec3;

use super::preset::{SunParams, TimeParams};

/// Sun's angular radius in radians (IAU: R = 695 700 km at 1 AU).
pub const SUN_ANGULAR_RADIUS: f32 = 0.004_650_5;

/// Zenith optical depths (Hillaire 2020 reference atmosphere): Rayleigh scattering
/// coefficients times their 8 km scale height, Mie extinction times 1.2 km, ozone absorption
/// times the 15 km equivalent thickness of its tent profile.
const TAU_ZENITH: [f32; 3] = [
    5.802e-6 * 8000.0 + 4.440e-6 * 1200.0 + 0.650e-6 * 15000.0,
    13.558e-6 * 8000.0 + 4.440e-6 * 1200.0 + 1.881e-6 * 15000.0,
    33.1e-6 * 8000.0 + 4.440e-6 * 1200.0 + 0.085e-6 * 15000.0,
];

/// Unit direction towards the sun in world space (east +X, north -Z rotated by the north offset).
pub fn dir_to_sun(t: &TimeParams) -> Vec3 {
    let lat = t.latitude_deg.to_radians();
    let decl = (-23.44f32).to_radians() * (std::f32::consts::TAU / 365.0 * (t.day_of_year as f32 + 10.0)).cos();
    let hour_angle = ((t.hour - 12.0) * 15.0).to_radians();
    let east = -decl.cos() * hour_angle.sin();
    let north = lat.cos() * decl.sin() - lat.sin() * decl.cos() * hour_angle.cos();
    let up = lat.sin() * decl.sin() + lat.cos() * decl.cos() * hour_angle.cos();
    let rot = glam::Quat::from_rotation_y(-t.north_offset_deg.to_radians());
    let (east_w, north_w) = (rot * Vec3::X, rot * -Vec3::Z);
    (east_w * east + north_w * north + Vec3::Y * up).normalize_or(Vec3::Y)
}

/// Relative air mass at a zenith angle (Kasten & Young 1989), finite down to the horizon.
pub fn air_mass(cos_zenith: f32) -> f32 {
    let z_deg = cos_zenith.clamp(-1.0, 1.0).acos().to_degrees().min(90.0);
    1.0 / (z_deg.to_radians().cos().max(0.0) + 0.50572 * (96.07995 - z_deg).powf(-1.6364))
}

/// Atmospheric transmittance along the path to the sun.
pub fn transmittance(dir_to_sun: Vec3) -> Vec3 {
    let m = air_mass(dir_to_sun.y);
    Vec3::new((-TAU_ZENITH[0] * m).exp(), (-TAU_ZENITH[1] * m).exp(), (-TAU_ZENITH[2] * m).exp())
}

/// Fraction of the sun's disc above the horizon (0 below, 1 fully up).
pub fn disc_visible(dir_to_sun: Vec3) -> f32 {
    let elev = dir_to_sun.y.clamp(-1.0, 1.0).asin();
    ((elev / SUN_ANGULAR_RADIUS + 1.0) * 0.5).clamp(0.0, 1.0)
}

/// Sunlight at the ground on a surface facing the sun (lux, linear RGB) and the visible disc fraction.
pub fn sun_at_ground(sun: &SunParams, dir: Vec3) -> (Vec3, f32) {
    let vis = disc_visible(dir);
    (transmittance(dir) * Vec3::from(sun.tint) * sun.illuminance_lux * vis, vis)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(hour: f32, day: u32, lat: f32) -> Vec3 {
        dir_to_sun(&TimeParams { hour, day_of_year: day, latitude_deg: lat, north_offset_deg: 0.0 })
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
    fn sunlight_reddens_and_vanishes_at_the_horizon() {
        let high = transmittance(Vec3::Y);
        let low = transmittance(Vec3::new(1.0, 0.02, 0.0).normalize());
        assert!(high.x > 0.9 && high.z > 0.7);
        assert!(low.x / low.z > 50.0, "low sun is red: {low}");
        assert_eq!(disc_visible(Vec3::new(1.0, -0.1, 0.0).normalize()), 0.0);
        assert!(air_mass(0.0).is_finite() && (air_mass(1.0) - 1.0).abs() < 1e-3);
    }
}
