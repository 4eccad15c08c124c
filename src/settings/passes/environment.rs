//! Settings of the `environment` pass: `passes.environment` in a preset. The pass is `render/passes/environment.rs`.

use crate::settings;

settings! {
    /// Tunables under `passes.environment`.
    pub struct EnvironmentParams {
        /// Light the scene from the captured sky (default true). Off: no ambient or reflected sky light (black environment).
        enabled: bool = true,
        /// Face size of the captured cube map in texels (default 32, range 8-256). The specular map has one mip per halving.
        resolution: u32 = 32 => 8..=256,
        /// Include the clouds' average cover in the capture (default true; only when the clouds pass is enabled).
        clouds: bool = true,
    }
}
