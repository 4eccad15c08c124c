//! Settings of the `bloom` pass: `passes.bloom` in a preset. The pass is `render/passes/bloom.rs`.

use serde::{Deserialize, Serialize};
use crate::settings::Quality;
use crate::settings;

/// How the bloom is made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum BloomMethod {
    /// Jimenez 2014's mip chain, blended as lerp(hdr, bloom, intensity): energy-conserving.
    #[default]
    MipChain,
    /// The seed's: pixels above `threshold`, blurred by ping-pong Gaussian passes, added on top.
    Gaussian,
}

settings! {
    /// Tunables under `passes.bloom`.
    pub struct BloomParams {
        /// Bloom (default false). Off: the pass records nothing.
        enabled: bool = false,
        /// MipChain or Gaussian (default MipChain).
        method: BloomMethod = BloomMethod::MipChain,
        /// Mip-chain levels: Low 4, Medium 5, High 6, Reference 8 (default High).
        quality: Quality = Quality::High,
        /// Overrides the level count when non-zero (default 0, range 0-10).
        levels: u32 = 0 => 0..=10,
        /// Strength: the lerp weight of the bloom (MipChain) or its added weight (Gaussian) (default 0.05, range 0-1).
        intensity: f32 = 0.05 => 0.0..=1.0,
        /// Karis average on the first downsample (default true): stops single very bright pixels from flickering, at the cost of darkening the brightest highlights' bloom.
        firefly_filter: bool = true,
        /// Upsample tent radius in source texels (default 1, range 0.25-4); larger spreads wider.
        radius: f32 = 1.0 => 0.25..=4.0,
        /// Gaussian method: luminance above which pixels bloom, in exposed units (default 1, range 0-100).
        threshold: f32 = 1.0 => 0.0..=100.0,
        /// Gaussian method: horizontal + vertical blur pairs (default 5, the seed's 10 passes; range 1-20).
        gaussian_passes: u32 = 5 => 1..=20,
    }
}
