//! Settings of the `fxaa` pass: `passes.fxaa` in a preset. The pass is `render/passes/fxaa.rs`.

use crate::settings::Quality;
use crate::settings;

settings! {
    /// Tunables under `passes.fxaa` (defaults are FXAA 3.11's).
    pub struct FxaaParams {
        /// Anti-alias the final image (default false). Off: the pass records nothing.
        enabled: bool = false,
        /// Quality preset: Low 10, Medium 12 (FXAA's default), High 29, Reference 39 — more and finer edge-search steps.
        quality: Quality = Quality::Medium,
        /// Amount of sub-pixel aliasing removal (default 0.75, range 0-1).
        subpix: f32 = 0.75 => 0.0..=1.0,
        /// Minimum local contrast, relative to the local maximum, to process (default 0.166, range 0.05-0.35; FXAA suggests 0.063 overkill … 0.333 too little).
        edge_threshold: f32 = 0.166 => 0.05..=0.35,
        /// Darkness below which edges are skipped (default 0.0833, range 0-0.1; FXAA suggests 0.0312 … 0.0833).
        edge_threshold_min: f32 = 0.0833 => 0.0..=0.1,
    }
}
