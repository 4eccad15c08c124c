//! Settings of the `lanterns` pass: `passes.lanterns` in a preset. The pass is `render/passes/lanterns.rs`.

use crate::settings::Quality;
use crate::settings;

pub const MAX_LANTERNS: usize = 8;

/// Four lanterns on the balustrade posts beside the pavilion's entrance and at its back corners.
fn default_positions() -> Vec<[f32; 3]> {
    vec![[-2.1, 2.25, -4.2], [2.1, 2.25, -4.2], [-4.2, 2.25, 4.2], [4.2, 2.25, 4.2]]
}

settings! {
    /// Tunables under `passes.lanterns`: point lights with cube-map shadows.
    pub struct LanternParams {
        /// Point lights (default false). Off, or while the sun is above `lit_below_deg`: nothing is recorded.
        enabled: bool = false,
        /// The lanterns are lit while the sun's elevation is below this, degrees (default 4, range -90 to 90; 90 keeps them always lit).
        lit_below_deg: f32 = 4.0 => -90.0..=90.0,
        /// Light positions in world metres (default four on the balustrade posts; at most 8).
        positions: Vec<[f32; 3]> = default_positions(),
        /// Luminous power of each lantern, lumens (default 600, about a 40 W bulb or a large torch; range 0-100000).
        luminous_power_lm: f32 = 600.0 => 0.0..=100000.0,
        /// Colour temperature of the flame, kelvin (default 1900, range 1000-12000).
        color_temperature_k: f32 = 1900.0 => 1000.0..=12000.0,
        /// Distance at which the light has faded to zero, metres (default 16, range 0.5-200).
        range_m: f32 = 16.0 => 0.5..=200.0,
        /// Radius of the glowing source, metres (default 0.08, range 0.01-2): bounds the light near it.
        source_radius_m: f32 = 0.08 => 0.01..=2.0,
        /// Flicker depth (default 0.25, range 0-1): 0 steady, 1 the flames dim to nothing at times.
        flicker: f32 = 0.25 => 0.0..=1.0,
        /// Cube-map shadows (default true).
        shadows: bool = true,
        /// Size of each cube face in texels (default 512, range 64-2048).
        shadow_resolution: u32 = 512 => 64..=2048,
        /// PCF spread: Low 0.5, Medium 1, High 1.5 (default), Reference 2.5 texels (3×3 hardware 2×2 taps).
        quality: Quality = Quality::High,
    }
}
