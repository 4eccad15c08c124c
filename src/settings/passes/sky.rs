//! Settings of the `sky` pass: `passes.sky` in a preset. The pass is `render/passes/sky.rs`.

use crate::settings::Quality;
use crate::settings;

settings! {
    /// Tunables under `passes.sky`: the atmosphere model (defaults from Hillaire 2020) and
    /// what is drawn.
    pub struct SkyParams {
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
        /// Rayleigh scattering at sea level, 1/Mm (1e-6/m) per RGB channel (default 5.802, 13.558, 33.1; range 0-1000).
        rayleigh_scattering: [f32; 3] = [5.802, 13.558, 33.1] => 0.0..=1000.0,
        /// Rayleigh scale height in km (default 8, range 0.1-100).
        rayleigh_scale_height_km: f32 = 8.0 => 0.1..=100.0,
        /// Mie (aerosol) scattering at sea level, 1/Mm (default 3.996, range 0-10000). Raise for haze.
        mie_scattering: f32 = 3.996 => 0.0..=10000.0,
        /// Mie absorption at sea level, 1/Mm (default 0.444, so extinction is 4.44; range 0-10000).
        mie_absorption: f32 = 0.444 => 0.0..=10000.0,
        /// Mie scale height in km (default 1.2, range 0.1-100).
        mie_scale_height_km: f32 = 1.2 => 0.1..=100.0,
        /// Mie phase asymmetry g (Cornette–Shanks; default 0.8, range -0.999 to 0.999). Higher concentrates the glow around the sun.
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
