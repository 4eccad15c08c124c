//! Settings of the `clouds` pass: `passes.clouds` in a preset. The pass is `render/passes/clouds.rs`.

use crate::settings::Quality;
use crate::settings;

settings! {
    /// Tunables under `passes.clouds`.
    pub struct CloudParams {
        /// Draw clouds (default false). Off: the pass records nothing.
        enabled: bool = false,
        /// Low: half resolution, 24 steps, temporal; Medium: half resolution, 48 steps, temporal; High: full resolution, 64 steps; Reference: full resolution, 256 steps, 8 light steps, no jitter.
        quality: Quality = Quality::Medium,
        /// Overrides the level's step count when non-zero (default 0, range 0-1024).
        steps: u32 = 0 => 0..=1024,
        /// Overrides the level's march resolution (fraction of the frame) when non-zero (default 0, range 0-1).
        resolution_scale: f32 = 0.0 => 0.0..=1.0,
        /// Blend with the previous frame reprojected (default true at Low and Medium): removes jitter noise when the view is still.
        temporal: bool = true,
        /// Weather: fraction of the sky the layer covers, from clear (0) through scattered to overcast (1) (default 0.45, range 0-1). Also thickens the 2D layer.
        coverage: f32 = 0.45 => 0.0..=1.0,
        /// Cloud type from flat stratus (0) to towering cumulus (1) (default 0.6, range 0-1).
        cloud_type: f32 = 0.6 => 0.0..=1.0,
        /// Altitude of the layer's base in metres (default 1500, range 0-20000).
        bottom_m: f32 = 1500.0 => 0.0..=20000.0,
        /// Thickness of the layer in metres (default 2500, range 10-20000).
        thickness_m: f32 = 2500.0 => 10.0..=20000.0,
        /// Extinction per metre at full density (default 0.04, range 0-10). Real cumulus is 0.02-0.1.
        density: f32 = 0.04 => 0.0..=10.0,
        /// Erosion of the shapes' edges by the detail noise (default 0.6, range 0-1).
        detail_erosion: f32 = 0.6 => 0.0..=1.0,
        /// Period of the shape noise in metres (default 9000, range 100-100000).
        shape_scale_m: f32 = 9000.0 => 100.0..=100000.0,
        /// Period of the detail noise in metres (default 1200, range 10-100000).
        detail_scale_m: f32 = 1200.0 => 10.0..=100000.0,
        /// Period of the weather map in metres (default 60000, range 1000-1000000).
        weather_scale_m: f32 = 60000.0 => 1000.0..=1000000.0,
        /// Wind speed in m/s (default 12, range 0-200): the clouds drift with time of day.
        wind_speed: f32 = 12.0 => 0.0..=200.0,
        /// Direction the wind blows towards, degrees clockwise from north (default 60, range -360 to 360).
        wind_direction_deg: f32 = 60.0 => -360.0..=360.0,
        /// Forward lobe g of the dual-lobe Henyey–Greenstein phase (default 0.8, range -0.999 to 0.999).
        g_forward: f32 = 0.8 => -0.999..=0.999,
        /// Backward lobe g (default -0.3, range -0.999 to 0.999).
        g_backward: f32 = -0.3 => -0.999..=0.999,
        /// Weight of the forward lobe (default 0.7, range 0-1).
        forward_weight: f32 = 0.7 => 0.0..=1.0,
        /// Strength of the powder (dark edge) term, 0 = Beer only (default 0.5, range 0-1).
        powder: f32 = 0.5 => 0.0..=1.0,
        /// Multiplier on the sky light the clouds receive (default 1, range 0-10).
        ambient: f32 = 1.0 => 0.0..=10.0,
        /// Opacity of the thin 2D layer at 8 km (default 0.4, range 0-1); the seed's 2D clouds.
        layer_2d: f32 = 0.4 => 0.0..=1.0,
        /// Longest distance marched through the layer in metres (default 60000, range 1000-1000000).
        max_distance_m: f32 = 60000.0 => 1000.0..=1000000.0,
    }
}
