//! Settings of the `ocean` pass: `passes.ocean` in a preset. The pass is `render/passes/ocean.rs`.

use serde::{Deserialize, Serialize};
use crate::settings::Quality;
use crate::settings;

/// Which wave spectrum.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum SpectrumKind {
    /// Phillips (Tessendorf; the seed's), amplitude in the seed's units.
    Phillips,
    /// JONSWAP (Hasselmann et al. 1973) for a fetch-limited sea, physical units, plus swell;
    /// beyond full development (g F / U² = 17000) it is Pierson–Moskowitz's.
    Jonswap,
    /// Elfouhaily et al. 1997: JONSWAP-like long waves plus the wind-dependent gravity–capillary
    /// range, so heights follow Pierson–Moskowitz and JONSWAP and slopes Cox–Munk; plus swell.
    #[default]
    Unified,
}

settings! {
    /// Tunables under `passes.ocean`.
    pub struct OceanParams {
        /// Simulate the FFT ocean (default false). Off: the pass records nothing and the water pass does not run.
        enabled: bool = false,
        /// FFT size per cascade: Low 64, Medium 128, High 256, Reference 512 (default Medium).
        quality: Quality = Quality::Medium,
        /// FFT size per cascade overriding `quality` (default 0: by quality; else rounded down to
        /// a power of two, 16-1024). 1024 is beyond the Reference level: what `tradeoff
        /// --converge` checks the reference against.
        fft_size: u32 = 0 => 0..=1024,
        /// Unified (Elfouhaily), Jonswap or Phillips (default Unified).
        spectrum: SpectrumKind = SpectrumKind::Unified,
        /// Wind speed at 10 m, m/s (default 7, range 0-50). The seed used 30.
        wind_speed: f32 = 7.0 => 0.0..=50.0,
        /// Direction the wind blows towards, degrees clockwise from north (default 30, range -360 to 360).
        wind_direction_deg: f32 = 30.0 => -360.0..=360.0,
        /// Fetch: the distance over which the wind has blown, km (default 20, range 0.1-10000). Short fetch, young steep sea.
        fetch_km: f32 = 20.0 => 0.1..=10000.0,
        /// Spreading exponent s of cos^(2s)(θ/2) about the wind (default 6, range 0.5-64). Higher is more aligned.
        spread: f32 = 6.0 => 0.5..=64.0,
        /// Strength of a long swell from afar (default 0.3, range 0-4).
        swell: f32 = 0.3 => 0.0..=4.0,
        /// Direction the swell travels towards, degrees clockwise from north (default 70, range -360 to 360).
        swell_direction_deg: f32 = 70.0 => -360.0..=360.0,
        /// Phillips amplitude A (default 0.001, the seed's; range 0-1). Jonswap and Unified ignore it.
        phillips_amplitude: f32 = 0.001 => 0.0..=1.0,
        /// Horizontal displacement scale λ (default 0.8, range 0-2). Sharper crests; too high folds the surface.
        choppiness: f32 = 0.8 => 0.0..=2.0,
        /// Waves shorter than this are suppressed by exp(-k² l²), m (default 0: the whole
        /// spectrum, which Unified rolls off by itself below capillary scales; range 0-10). It
        /// also removes their share of the roughness the water adds for unresolved waves.
        small_wave_cutoff_m: f32 = 0.0 => 0.0..=10.0,
        /// The surface breaks where the Jacobian of the linear sea's own horizontal displacement
        /// (resolved cascades plus the sub-grid waves' first-order part; the orbital motion, so
        /// `choppiness` does not change it) falls below this (default 0.5, range -2 to 2);
        /// higher gives more foam, and whitecaps that grow less steeply with the wind.
        foam_threshold: f32 = 0.5 => -2.0..=2.0,
        /// Whitecap cover per unit probability of breaking, once birth and decay balance, on a
        /// sea too low for its foam to last longer than `foam_decay_s` (default 0.41, range
        /// 0-100); `foam_plume_m` raises it with the waves.
        foam_gain: f32 = 0.41 => 0.0..=100.0,
        /// Time for foam to build and, once the surface stops breaking, to fade to 1/e on a low
        /// sea, seconds (default 3.5, the order of observed whitecap decay times; range 0.01-60).
        foam_decay_s: f32 = 3.5 => 0.01..=60.0,
        /// Significant wave height at which foam lasts twice `foam_decay_s`, m (default 3,
        /// range 0.1-1000): bigger breakers carry their bubbles deeper and the foam lasts while
        /// they rise, so the decay time and the cover are (1 + Hs / this) times a low sea's.
        /// 1000: every sea's foam lasts `foam_decay_s`.
        foam_plume_m: f32 = 3.0 => 0.1..=1000.0,
        /// Seed of the random sea (default 1, range 0-1000000).
        seed: u32 = 1 => 0..=1000000,
    }
}
