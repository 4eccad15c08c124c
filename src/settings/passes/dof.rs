//! Settings of the `dof` pass: `passes.dof` in a preset. The pass is `render/passes/dof.rs`.

use crate::settings::Quality;
use crate::settings;

settings! {
    /// Tunables under `passes.dof`: a thin-lens camera.
    pub struct DofParams {
        /// Depth of field (default false). Off: the pass records nothing.
        enabled: bool = false,
        /// Low: the seed's depth-band box blur; Medium / High (default) / Reference: gather bokeh with 24 / 48 / 160 samples.
        quality: Quality = Quality::High,
        /// Focal length in millimetres (default 0 = from the camera's field of view and the sensor height; range 0-1000).
        focal_length_mm: f32 = 0.0 => 0.0..=1000.0,
        /// Aperture as an f-number N = focal length / aperture diameter (default 2.8, range 0.7-10000; 10000 is a pinhole: nothing blurs).
        f_stop: f32 = 2.8 => 0.7..=10000.0,
        /// Distance in focus, metres (default 0 = autofocus on whatever is at the image centre; range 0-100000).
        focus_distance_m: f32 = 0.0 => 0.0..=100000.0,
        /// Sensor height, millimetres (default 24, full frame; range 1-100).
        sensor_height_mm: f32 = 24.0 => 1.0..=100.0,
        /// Largest blur radius, pixels (default 16, range 1-64): bounds the cost.
        max_coc_px: f32 = 16.0 => 1.0..=64.0,
    }
}
