//! Settings of the `shadows` pass: `passes.shadows` in a preset. The pass is `render/passes/shadows.rs`.

use serde::{Deserialize, Serialize};
use crate::settings::Quality;
use crate::settings;

/// How the sun's shadow map is filtered.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ShadowFilter {
    /// Percentage-closer filtering of the depth map (the quality sets the kernel).
    #[default]
    Pcf,
    /// Variance shadow maps (Donnelly & Lauritzen 2006): blurred depth moments and Chebyshev's bound.
    Vsm,
    /// Exponential variance shadow maps (Lauritzen 2008): warped moments, far less light bleeding.
    Evsm,
}

settings! {
    /// Tunables under `passes.shadows`.
    pub struct ShadowParams {
        /// Whether the sun casts shadows (default true). Off: the pass records nothing and lighting treats everything as lit.
        enabled: bool = true,
        /// PCF kernel size: Low 1×1, Medium 3×3, High 5×5 (default), Reference 9×9 taps.
        quality: Quality = Quality::High,
        /// Number of cascades (default 3, range 1-4). More keeps detail near the camera over a long distance.
        cascades: u32 = 3 => 1..=4,
        /// Shadow-map size per cascade in texels (default 2048, range 256-4096). Memory grows with its square.
        resolution: u32 = 2048 => 256..=4096,
        /// View distance the cascades cover, metres (default 160, range 10-2000). Beyond it everything is lit.
        distance_m: f32 = 160.0 => 10.0..=2000.0,
        /// Blend of logarithmic (1) and uniform (0) cascade splits (default 0.8, range 0-1).
        split_lambda: f32 = 0.8 => 0.0..=1.0,
        /// Half-width of the PCF kernel in texels (default 1.5, range 0-8). Wider is softer and blurs contact detail.
        pcf_radius_texels: f32 = 1.5 => 0.0..=8.0,
        /// Receiver offset along the normal, in texels, scaled by the slope (default 1.5, range 0-8). Raise if acne shows on slopes.
        normal_offset_texels: f32 = 1.5 => 0.0..=8.0,
        /// Constant depth bias in texels (default 1.0, range 0-8). Too large detaches shadows from their casters.
        depth_bias_texels: f32 = 1.0 => 0.0..=8.0,
        /// Fraction of each cascade over which it blends into the next (default 0.1, range 0-0.5).
        blend_band: f32 = 0.1 => 0.0..=0.5,
        /// Pcf (default), Vsm or Evsm. The variance filters soften by blurring moments at half the map's resolution.
        filter: ShadowFilter = ShadowFilter::Pcf,
        /// Variance filters: radius of the moments' Gaussian blur in (half-resolution) texels (default 2, range 0-8).
        blur_texels: f32 = 2.0 => 0.0..=8.0,
        /// Variance filters: light-bleeding reduction, the part of Chebyshev's bound cut off (default 0.3, range 0-0.95). Higher removes leaks and darkens penumbrae.
        light_bleed_reduction: f32 = 0.3 => 0.0..=0.95,
        /// EVSM: exponent of the positive warp (default 40, range 1-42; 42 is the largest 32-bit floats hold).
        evsm_exponent: f32 = 40.0 => 1.0..=42.0,
        /// Largest error of the casters' simplified levels, in texels of each cascade (default 1,
        /// range 0-64; 0: every caster at full detail). Each cascade draws a large mesh's
        /// clusters at the coarsest level within it (a texel's error moves a shadow edge by
        /// less than the PCF kernel blurs it); what is outside a cascade is never drawn into it.
        lod_error_texels: f32 = 1.0 => 0.0..=64.0,
    }
}
