//! Settings of the `ssao` pass: `passes.ssao` in a preset. The pass is `render/passes/ssao.rs`.

use crate::settings::Quality;
use crate::settings;

settings! {
    /// Tunables under `passes.ssao`.
    pub struct SsaoParams {
        /// Ambient occlusion (default false). Off: the pass records nothing and the sky light is unoccluded.
        enabled: bool = false,
        /// Low / Medium: hemisphere kernel with 8 / 16 samples; High: GTAO 3 slices × 6 steps (default); Reference: GTAO 32 × 32, no noise or blur.
        quality: Quality = Quality::High,
        /// World-space radius of the occlusion search, metres (default 1, range 0.05-10).
        radius_m: f32 = 1.0 => 0.05..=10.0,
        /// Exponent on the visibility (default 1, range 0-4): 0 removes the effect, above 1 darkens creases more.
        intensity: f32 = 1.0 => 0.0..=4.0,
        /// Hemisphere method: depth bias against self-occlusion, metres (default 0.025, range 0-0.5).
        bias_m: f32 = 0.025 => 0.0..=0.5,
        /// Overrides the sample count (hemisphere) or slice count (GTAO) when non-zero (default 0, range 0-64).
        samples: u32 = 0 => 0..=64,
        /// Blur radius in pixels, a (2r)² depth-aware box (default 2 = the seed's 4×4, range 0-4;
        /// Reference never blurs). At half resolution the box spans whole traced texels of 2×2
        /// pixels, so 1 blurs as 2 does.
        blur_radius_px: u32 = 2 => 0..=4,
        /// Trace the occlusion at half the frame's size each way, a quarter of the pixels, and
        /// bring it up with depth-aware weights (default true). Reference always traces every pixel.
        half_resolution: bool = true,
    }
}
