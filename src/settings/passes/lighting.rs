//! Settings of the `lighting` pass: `passes.lighting` in a preset. The pass is `render/passes/lighting.rs`.

use crate::settings;

settings! {
    /// Tunables under `passes.lighting`.
    pub struct LightingParams {
        /// Multiplier on the environment's diffuse sky light (default 1, range 0-4).
        ambient_intensity: f32 = 1.0 => 0.0..=4.0,
        /// Multiplier on the environment seen in reflections (default 1, range 0-4).
        specular_ambient_intensity: f32 = 1.0 => 0.0..=4.0,
    }
}
