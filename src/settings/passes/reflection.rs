//! Settings of the `reflection` pass: `passes.reflection` in a preset. The pass is `render/passes/reflection.rs`.

use crate::settings::Quality;
use crate::settings;

settings! {
    /// Tunables under `passes.reflection`: the planar reflection of the scene in calm water.
    pub struct ReflectionParams {
        /// Mirror the scene about the mean water level for the water's reflection (default true).
        /// It runs only with the ocean and a calm enough sea (`max_wind_m_s`); otherwise the water
        /// reflects by its screen-space march and the environment, and nothing is recorded here.
        enabled: bool = true,
        /// Resolution of the mirrored image: Low a quarter of the frame's, Medium half, High
        /// three quarters, Reference the frame's own (default Medium).
        quality: Quality = Quality::Medium,
        /// The strongest wind at which the sea is still a mirror, m/s (default 4, range 0-50):
        /// above it the waves scatter the reflection past recognition and the cheaper
        /// screen-space march serves.
        max_wind_m_s: f32 = 4.0 => 0.0..=50.0,
    }
}

impl ReflectionParams {
    /// The mirrored image's size as a fraction of the frame's.
    pub fn scale(&self) -> f32 {
        match self.quality {
            Quality::Low => 0.25,
            Quality::Medium => 0.5,
            Quality::High => 0.75,
            Quality::Reference => 1.0,
        }
    }
}
