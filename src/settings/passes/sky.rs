//! Settings of the `sky` pass: `passes.sky` in a preset. The pass is `render/passes/sky.rs`.

use serde::{Deserialize, Serialize};
use crate::settings::Quality;
use crate::settings;

/// How the aerosol (Mie) layer of the atmosphere is specified.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum AerosolModel {
    /// From a turbidity: `aerosol_optical_depth` at 550 nm and `angstrom_exponent` set the
    /// spectral scattering and absorption; the phase asymmetry and scale height follow from
    /// them (`scene/atmosphere.rs`, `Aerosol::from_turbidity`). The `mie_*` settings are unused.
    #[default]
    Turbidity,
    /// The `mie_*` coefficients as given, grey (the same in every channel): for experts and
    /// for reproducing Hillaire's reference atmosphere.
    Coefficients,
}

/// Where the directional light comes from when an HDRI lights the scene.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum HdriLight {
    /// From the map's brightest region (its sun): the region's light becomes the directional
    /// light, shadowed, and is taken out of the image-based light so it is not counted twice.
    /// A map with no distinct bright region gets no directional light.
    #[default]
    Extract,
    /// Set by hand: `light_azimuth_deg`, `light_elevation_deg`, `light_illuminance_lux` and
    /// `light_color` (the map is left whole).
    Manual,
    /// The preset's sun and moon as without a map (`time`, `sun`, `moon`, through the
    /// atmosphere).
    Sky,
    /// No directional light: the map alone lights the scene.
    None,
}

settings! {
    /// An HDRI environment: a lat-long (equirectangular) map, Radiance `.hdr` or OpenEXR, as
    /// the background and the image-based light. The map's centre (u = 0.5) lies towards -Z
    /// (where the default camera looks), +X at u = 0.75, the zenith on the top row.
    pub struct HdriParams {
        /// The map's file (`.hdr` or `.exr`), relative to the preset file.
        path: String = String::new(),
        /// Rotation of the map about +Y in degrees, counter-clockwise seen from above (default 0, range -360 to 360).
        rotation_deg: f32 = 0.0 => -360.0..=360.0,
        /// Luminance of a map value of 1, cd/m^2 (default 1, range 0-1000000): the map's values times this are the radiance the scene is lit and seen by.
        intensity: f32 = 1.0 => 0.0..=1000000.0,
        /// Draw the map behind the scene (default true). Off shows the physical sky of `passes.sky` there, with its aerial perspective over the scene.
        background: bool = true,
        /// The directional light: Extract (the map's brightest region, default), Manual (the `light_*` settings), Sky (the preset's sun and moon) or None.
        light: HdriLight = HdriLight::Extract,
        /// With `light: Manual`: azimuth of the light in the map's frame, degrees from the map's centre towards u = 0.75 (default 0, range -360 to 360); it turns with `rotation_deg`.
        light_azimuth_deg: f32 = 0.0 => -360.0..=360.0,
        /// With `light: Manual`: elevation of the light above the horizon, degrees (default 45, range -90 to 90).
        light_elevation_deg: f32 = 45.0 => -90.0..=90.0,
        /// With `light: Manual`: illuminance of the light on a surface facing it, lux (default 50000, range 0-200000).
        light_illuminance_lux: f32 = 50000.0 => 0.0..=200000.0,
        /// With `light: Manual`: colour of the light, linear RGB (default white, range 0-4 per channel).
        light_color: [f32; 3] = [1.0, 1.0, 1.0] => 0.0..=4.0,
        /// Draw the volumetric clouds of `passes.clouds` over the map (default false).
        clouds: bool = false,
    }
}

settings! {
    /// Tunables under `passes.sky`: the atmosphere model (defaults from Hillaire 2020) and
    /// what is drawn.
    pub struct SkyParams {
        /// An HDRI environment instead of the physical sky (default none): `Some((path: "hdri/forest.exr", rotation_deg: 0.0, intensity: 1.0))`. It is the background and the image-based light; the physical sky, sun and clouds are off unless asked for (`background`, `light`, `clouds`).
        hdri: Option<HdriParams> = None,
        /// Draw the sky behind the scene (default true). Off leaves the background black; the atmosphere still lights the scene and the environment.
        enabled: bool = true,
        /// Low/Medium/High: sky-view LUT with 16/24/32 march steps; Reference: a per-pixel march of 256 steps with the light's transmittance integrated directly (slow; the ground truth).
        quality: Quality = Quality::High,
        /// Draw the sun disc (default true).
        sun_disc: bool = true,
        /// Draw the moon (default true).
        moon_disc: bool = true,
        /// Brightness multiplier of the stars (default 1, range 0-100; 0 hides them). Real magnitudes at 1.
        stars: f32 = 1.0 => 0.0..=100.0,
        /// Luminance of the night sky's airglow and unresolved starlight above the atmosphere, cd/m^2 (default 0.0002, a dark rural site; range 0-0.1). Raise it to mimic light pollution.
        airglow: f32 = 0.0002 => 0.0..=0.1,
        /// Multiplier on the sky's luminance (default 1, range 0-10), for looks.
        intensity: f32 = 1.0 => 0.0..=10.0,
        /// Apply aerial perspective (the atmosphere between the camera and the scene) to geometry (default true).
        aerial_perspective: bool = true,
        /// Multiplier on distances for aerial perspective (default 1, range 0-100), to exaggerate haze for looks.
        aerial_distance_scale: f32 = 1.0 => 0.0..=100.0,
        /// Include multiple scattering (Hillaire's LUT) (default true). Off darkens twilight and the horizon.
        multiple_scattering: bool = true,
        /// Albedo of the planet's ground seen below the horizon and bouncing light into the sky (default 0.1, range 0-1).
        ground_albedo: f32 = 0.1 => 0.0..=1.0,
        /// How the aerosol is specified: `Turbidity` (default) from the optical depth and Ångström exponent below, or `Coefficients` from the `mie_*` settings.
        aerosol: AerosolModel = AerosolModel::Turbidity,
        /// Aerosol optical depth at 550 nm, vertical from sea level to space (default 0.12, an average clear day; range 0-5). About 0.05 is very clean air, 0.3 hazy, above 1 smoke or dust. Used with `aerosol: Turbidity`.
        aerosol_optical_depth: f32 = 0.12 => 0.0..=5.0,
        /// Ångström exponent α: the aerosol's optical depth goes as (λ / 550 nm)^-α (default 1.3, Ångström's continental average; range 0-3). Near 0 for coarse sea salt and dust, about 2 for fine smoke. Used with `aerosol: Turbidity`.
        angstrom_exponent: f32 = 1.3 => 0.0..=3.0,
        /// Rayleigh scattering at sea level, 1/Mm (1e-6/m) per RGB channel (default 5.802, 13.558, 33.1; range 0-1000).
        rayleigh_scattering: [f32; 3] = [5.802, 13.558, 33.1] => 0.0..=1000.0,
        /// Rayleigh scale height in km (default 8, range 0.1-100).
        rayleigh_scale_height_km: f32 = 8.0 => 0.1..=100.0,
        /// With `aerosol: Coefficients`: Mie (aerosol) scattering at sea level, 1/Mm (default 3.996, Hillaire's; range 0-10000). Raise for haze.
        mie_scattering: f32 = 3.996 => 0.0..=10000.0,
        /// With `aerosol: Coefficients`: Mie absorption at sea level, 1/Mm (default 0.444, so extinction is 4.44; range 0-10000).
        mie_absorption: f32 = 0.444 => 0.0..=10000.0,
        /// With `aerosol: Coefficients`: Mie scale height in km (default 1.2, range 0.1-100).
        mie_scale_height_km: f32 = 1.2 => 0.1..=100.0,
        /// With `aerosol: Coefficients`: Mie phase parameter g (Cornette–Shanks; default 0.8, range -0.999 to 0.999). Higher concentrates the glow around the sun.
        mie_g: f32 = 0.8 => -0.999..=0.999,
        /// Ozone absorption at its peak, 1/Mm per RGB channel (default 0.650, 1.881, 0.085; range 0-1000). Ozone keeps the twilight zenith blue.
        ozone_absorption: [f32; 3] = [0.650, 1.881, 0.085] => 0.0..=1000.0,
        /// Altitude of the ozone tent's peak in km (default 25, range 0-1000).
        ozone_peak_km: f32 = 25.0 => 0.0..=1000.0,
        /// Half width of the ozone tent in km (default 15: from 10 to 40 km; range 0.1-1000).
        ozone_half_width_km: f32 = 15.0 => 0.1..=1000.0,
        /// Planet radius in km (default 6360, range 100-100000).
        ground_radius_km: f32 = 6360.0 => 100.0..=100000.0,
        /// Thickness of the atmosphere in km (default 100, range 1-1000).
        atmosphere_height_km: f32 = 100.0 => 1.0..=1000.0,
    }
}
