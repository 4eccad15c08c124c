//! Settings of the `tonemap` pass: `passes.tonemap` in a preset. The pass is `render/passes/tonemap.rs`.

use serde::{Deserialize, Serialize};
use crate::settings;

/// Tone-mapping curve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ToneMapper {
    /// x / (1 + x) per channel, as the seed program did: desaturates and dulls highlights.
    Reinhard,
    /// Stephen Hill's fit of the ACES RRT + sRGB ODT: filmic contrast, saturated highlights.
    Aces,
    /// Troy Sobotka's AgX (polynomial fit): highlights desaturate towards white gracefully.
    #[default]
    Agx,
    /// Clamp to [0, 1]: for inspecting exposure, not for looks.
    Clamp,
}

impl ToneMapper {
    pub fn index(self) -> u32 {
        match self {
            ToneMapper::Reinhard => 0,
            ToneMapper::Aces => 1,
            ToneMapper::Agx => 2,
            ToneMapper::Clamp => 3,
        }
    }
}

settings! {
    /// Tunables under `passes.tonemap`.
    pub struct TonemapParams {
        /// The curve (default Agx): Reinhard, Aces, Agx or Clamp.
        operator: ToneMapper = ToneMapper::Agx,
        /// Linear gain before the curve (default 1, range 0-16); exposure proper lives in `exposure`.
        gain: f32 = 1.0 => 0.0..=16.0,
        /// Add triangular noise of one 8-bit step after the curve (default true), so smooth skies do not band.
        dither: bool = true,
    }
}
