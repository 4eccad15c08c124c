//! Settings of the `particles` pass: `passes.particles` in a preset. The pass is `render/passes/particles.rs`.

use crate::settings;

settings! {
    /// Tunables under `passes.particles`.
    pub struct ParticleParams {
        /// Particles (default false). Off, or with no snow and no lit lantern: nothing is recorded.
        enabled: bool = false,
        /// Seed of every random choice (default 1, range 0-1000000): the same seed gives the same particles.
        seed: u32 = 1 => 0..=1000000,
        /// Seconds simulated before the first frame of a sequence (default 6, range 0-60).
        warmup_s: f32 = 6.0 => 0.0..=60.0,
        /// Falling snow (default false).
        snow: bool = false,
        /// Number of snow flakes (default 20000, range 0-262144).
        snow_count: u32 = 20000 => 0..=262144,
        /// Half-width of the box of snow that follows the camera, metres (default 25, range 2-200).
        snow_radius_m: f32 = 25.0 => 2.0..=200.0,
        /// Height of that box above the camera (or the water), metres (default 18, range 2-200).
        snow_height_m: f32 = 18.0 => 2.0..=200.0,
        /// Terminal fall speed, m/s (default 1.0, snow falls at 0.5-1.5; range 0.05-10).
        fall_speed: f32 = 1.0 => 0.05..=10.0,
        /// Wind that carries the flakes, m/s in world x, y, z (default 1.2, 0, 0.6; range -30 to 30).
        wind: [f32; 3] = [1.2, 0.0, 0.6] => -30.0..=30.0,
        /// Sway of each flake around the wind, m/s (default 0.35, range 0-5).
        turbulence: f32 = 0.35 => 0.0..=5.0,
        /// Flake radius, metres (default 0.012, range 0.001-0.2).
        flake_size_m: f32 = 0.012 => 0.001..=0.2,
        /// Rain instead of snow (default false): the falling particles are raindrops at their
        /// terminal speed with the wind, in the same box around the camera, drawn as streaks.
        rain: bool = false,
        /// Number of raindrops (default 30000, range 0-262144).
        rain_count: u32 = 30000 => 0..=262144,
        /// Raindrop diameter, millimetres (default 2, range 0.5-6): it sets the terminal speed
        /// (Atlas et al. 1973, from Gunn and Kinzer's measurements: 9.65 − 10.3 e^(−0.6 D) m/s,
        /// 6.5 m/s at 2 mm) and the streak's width.
        drop_diameter_mm: f32 = 2.0 => 0.5..=6.0,
        /// Spray torn from breaking crests (default false; needs the ocean): drops are born where
        /// the sea is white with foam once the wind passes `spray_onset_m_s`, carried by the wind
        /// at their height above the water and pulled down by gravity until they fall back.
        spray: bool = false,
        /// Number of spray particles the sea may have airborne at once (default 8000, range
        /// 0-262144); how many fly is the sea's: the foam under them and the wind.
        spray_count: u32 = 8000 => 0..=262144,
        /// Wind at 10 m above which the crests give spray, m/s (default 9: spume drops are torn
        /// from the crests above about 9 m/s, Monahan et al. 1986; range 0-50).
        spray_onset_m_s: f32 = 9.0 => 0.0..=50.0,
        /// Spray drop diameter, millimetres (default 0.3, range 0.05-3): it sets the drops'
        /// terminal speed and how quickly they take up the wind (a relaxation time of terminal
        /// speed / g, 0.1 s at 0.3 mm).
        spray_drop_diameter_mm: f32 = 0.3 => 0.05..=3.0,
        /// Radius of one spray particle, metres (default 0.15, range 0.01-2): each stands for a
        /// puff of drops, drawn streaked along its flight.
        spray_puff_m: f32 = 0.15 => 0.01..=2.0,
        /// Half-width of the square around the camera where spray is born, metres (default 40, range 2-400).
        spray_radius_m: f32 = 40.0 => 2.0..=400.0,
        /// Settled snow on upward-facing surfaces, 0 none to 1 covered (default 0, range 0-1).
        snow_cover: f32 = 0.0 => 0.0..=1.0,
        /// Flames in the lit lanterns (default true when particles are on).
        fire: bool = true,
        /// Flame particles per lantern (default 160, range 0-4096).
        fire_count: u32 = 160 => 0..=4096,
        /// Rise speed of the flame, m/s (default 0.9, range 0.05-10).
        fire_rise: f32 = 0.9 => 0.05..=10.0,
        /// Height of the flame, metres (default 0.3, range 0.02-5).
        fire_height_m: f32 = 0.3 => 0.02..=5.0,
        /// Radius of one flame particle, metres (default 0.045, range 0.002-1).
        fire_size_m: f32 = 0.045 => 0.002..=1.0,
        /// Luminance of one young flame particle, cd/m² (default 80, range 0-1000000). Overlapping particles add up: the flame's core is some twenty times brighter, about a wood fire's.
        fire_luminance: f32 = 80.0 => 0.0..=1000000.0,
    }
}
