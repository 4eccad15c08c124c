//! Settings of the `water` pass: `passes.water` in a preset. The pass is `render/passes/water.rs`.

use crate::settings;

settings! {
    /// Tunables under `passes.water` (the ocean's shading; it runs when `passes.ocean` is enabled).
    pub struct WaterParams {
        /// Frostbite translucency: how far the light direction is bent by the normal (default 0.3, range 0-2).
        sss_distortion: f32 = 0.3 => 0.0..=2.0,
        /// Frostbite translucency: power of the view term; higher is a tighter glow looking into the light (default 4, range 0.1-64).
        sss_power: f32 = 4.0 => 0.1..=64.0,
        /// Frostbite translucency: scale of the view term (default 1.5, range 0-20).
        sss_scale: f32 = 1.5 => 0.0..=20.0,
        /// Frostbite translucency: view-independent part (default 0.05, range 0-2).
        sss_ambient: f32 = 0.05 => 0.0..=2.0,
        /// Frostbite translucency: thickness multiplier; crests are thinner, so they glow more (default 0.6, range 0-4).
        sss_thickness: f32 = 0.6 => 0.0..=4.0,
        /// Colour of the light that passes through the crests (linear RGB, default sea green 0.05, 0.35, 0.3; range 0-4).
        sss_color: [f32; 3] = [0.05, 0.35, 0.3] => 0.0..=4.0,
        /// Absorption of the water body, 1/m per RGB channel (default 0.45, 0.09, 0.06: clear coastal water; range 0-100).
        absorption: [f32; 3] = [0.45, 0.09, 0.06] => 0.0..=100.0,
        /// Albedo of the water body's in-scattering: the light it sends back up is this times the
        /// light reaching it over π (linear RGB, default 0.003, 0.02, 0.022: π times the remote-sensing
        /// reflectance of clear coastal water, about 0.006 per steradian in green; range 0-1).
        scattering_color: [f32; 3] = [0.003, 0.02, 0.022] => 0.0..=1.0,
        /// Scattering coefficient of the water body, 1/m (default 0.15, range 0-100).
        scattering: f32 = 0.15 => 0.0..=100.0,
        /// Screen-space offset of the refraction by the normal (default 0.03, range 0-0.5).
        refraction: f32 = 0.03 => 0.0..=0.5,
        /// Roughness of a still surface's micro-ripples (default 0.04, range 0-1); the wind adds the
        /// spectrum's waves below the finest grid, distance those the pixel cannot resolve.
        roughness: f32 = 0.04 => 0.0..=1.0,
        /// Foam brightness multiplier (default 1, range 0-10).
        foam: f32 = 1.0 => 0.0..=10.0,
        /// Width of the broken foam line where the water meets rocks, stilts and shore, metres
        /// of water in front of them, in a sea of no height (default 0.5, range 0-5); it widens
        /// with the significant wave height (× 1 + Hs/m). Still water has none.
        foam_line_m: f32 = 0.5 => 0.0..=5.0,
        /// Screen-space reflections (default true); off uses only the environment map.
        ssr: bool = true,
        /// Steps of the reflection march (default 24, range 1-256).
        ssr_steps: u32 = 24 => 1..=256,
        /// Longest reflection ray, metres (default 120, range 1-10000).
        ssr_distance_m: f32 = 120.0 => 1.0..=10000.0,
        /// Rings of the polar grid (default 160, range 16-1024).
        rings: u32 = 160 => 16..=1024,
        /// Segments around the polar grid (default 128, range 16-2048). Beyond 128 they buy
        /// no measurable accuracy in the presets' views (the error is in the rings).
        segments: u32 = 128 => 16..=2048,
        /// Radius the surface reaches, metres (default 20000, range 100-200000); beyond the far plane it is drawn at it.
        radius_m: f32 = 20000.0 => 100.0..=200000.0,
    }
}
