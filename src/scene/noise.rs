//! Deterministic value noise for procedural assets (same output on every machine).

/// Integer hash to [0, 1).
pub fn hash3(x: i32, y: i32, z: i32, seed: u32) -> f32 {
    let mut h = (x as u32).wrapping_mul(0x8da6_b343)
        ^ (y as u32).wrapping_mul(0xd816_3841)
        ^ (z as u32).wrapping_mul(0xcb1a_b31f)
        ^ seed.wrapping_mul(0x1656_67b1);
    h ^= h >> 13;
    h = h.wrapping_mul(0x5bd1_e995);
    h ^= h >> 15;
    (h & 0x00ff_ffff) as f32 / 16_777_216.0
}

fn smooth(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// 2D value noise in [0, 1]; `period` > 0 makes it tile every `period` units.
pub fn value2(x: f32, y: f32, period: i32, seed: u32) -> f32 {
    let (xi, yi) = (x.floor() as i32, y.floor() as i32);
    let (fx, fy) = (smooth(x - x.floor()), smooth(y - y.floor()));
    let w = |v: i32| if period > 0 { v.rem_euclid(period) } else { v };
    let h = |dx: i32, dy: i32| hash3(w(xi + dx), w(yi + dy), 0, seed);
    let a = h(0, 0) + (h(1, 0) - h(0, 0)) * fx;
    let b = h(0, 1) + (h(1, 1) - h(0, 1)) * fx;
    a + (b - a) * fy
}

/// 3D value noise in [0, 1].
pub fn value3(x: f32, y: f32, z: f32, seed: u32) -> f32 {
    let (xi, yi, zi) = (x.floor() as i32, y.floor() as i32, z.floor() as i32);
    let (fx, fy, fz) = (smooth(x - x.floor()), smooth(y - y.floor()), smooth(z - z.floor()));
    let h = |dx, dy, dz| hash3(xi + dx, yi + dy, zi + dz, seed);
    let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
    let x00 = lerp(h(0, 0, 0), h(1, 0, 0), fx);
    let x10 = lerp(h(0, 1, 0), h(1, 1, 0), fx);
    let x01 = lerp(h(0, 0, 1), h(1, 0, 1), fx);
    let x11 = lerp(h(0, 1, 1), h(1, 1, 1), fx);
    lerp(lerp(x00, x10, fy), lerp(x01, x11, fy), fz)
}

/// Tileable 2D fBm in [0, 1] over `octaves`, base frequency `freq` cells per unit square.
pub fn fbm2(u: f32, v: f32, freq: i32, octaves: u32, seed: u32) -> f32 {
    let (mut sum, mut amp, mut norm, mut f) = (0.0, 0.5, 0.0, freq);
    for o in 0..octaves {
        sum += amp * value2(u * f as f32, v * f as f32, f, seed.wrapping_add(o * 101));
        norm += amp;
        amp *= 0.5;
        f *= 2;
    }
    sum / norm
}

/// 3D fBm in [0, 1].
pub fn fbm3(x: f32, y: f32, z: f32, octaves: u32, seed: u32) -> f32 {
    let (mut sum, mut amp, mut norm, mut f) = (0.0, 0.5, 0.0, 1.0);
    for o in 0..octaves {
        sum += amp * value3(x * f, y * f, z * f, seed.wrapping_add(o * 101));
        norm += amp;
        amp *= 0.5;
        f *= 2.0;
    }
    sum / norm
}
