//! Settings of the `flare` pass: `passes.flare` in a preset. The pass is `render/passes/flare.rs`.

use crate::settings::Quality;
use crate::settings;

settings! {
    /// Tunables under `passes.flare`.
    pub struct FlareParams {
        /// Lens flare (default false). Off: the pass records nothing.
        enabled: bool = false,
        /// Occlusion samples around each source: Low 4, Medium 8, High 16 (default), Reference 64.
        quality: Quality = Quality::High,
        /// Brightness of the ghosts relative to the source's illuminance at the lens (default 1, range 0-20).
        intensity: f32 = 1.0 => 0.0..=20.0,
        /// Number of ghosts (default 6, range 0-8).
        ghosts: u32 = 6 => 0..=8,
        /// Strength of the halo ring (default 1, range 0-10).
        halo: f32 = 1.0 => 0.0..=10.0,
    }
}
