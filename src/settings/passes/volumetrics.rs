//! Settings of the `volumetrics` pass: `passes.volumetrics` in a preset. The pass is `render/passes/volumetrics.rs`.

use crate::settings::Quality;
use crate::settings;

settings! {
    /// Tunables under `passes.volumetrics`.
    pub struct VolumetricsParams {
        /// Scatter light in a height fog (default false). Off: the pass records nothing.
        enabled: bool = false,
        /// Low: half resolution, 16 steps; Medium: half resolution, 32 steps; High: full resolution, 48 steps; Reference: full resolution, 256 steps, no jitter.
        quality: Quality = Quality::Medium,
        /// Overrides the level's step count when non-zero (default 0, range 0-1024).
        steps: u32 = 0 => 0..=1024,
        /// Extinction of the fog at sea level, 1/m (default 0.002, range 0-1). 0.002 is a light haze; 0.05 a thick mist.
        density: f32 = 0.002 => 0.0..=1.0,
        /// Height over which the density falls by e, metres (default 40, range 0.1-10000).
        height_scale_m: f32 = 40.0 => 0.1..=10000.0,
        /// Henyey–Greenstein asymmetry g (default 0.6, range -0.999 to 0.999); the seed used 0.9. Positive scatters forward (bright towards the sun).
        g: f32 = 0.6 => -0.999..=0.999,
        /// Multiplier on the directional light in the fog (default 1, range 0-100), for looks.
        intensity: f32 = 1.0 => 0.0..=100.0,
        /// Multiplier on the sky light the fog scatters (default 1, range 0-10).
        ambient: f32 = 1.0 => 0.0..=10.0,
        /// Longest distance marched, metres (default 400, range 1-100000); the sky beyond is left clear.
        max_distance_m: f32 = 400.0 => 1.0..=100000.0,
        /// Sample the shadow map at each step (default true). Off gives fog without shafts.
        shadows: bool = true,
    }
}
