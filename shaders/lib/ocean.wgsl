// What the ocean's compute passes share: the per-cascade parameters and the complex helpers.
// Layout of the work buffers: cascade c, row z, column x at c * N * N + z * N + x; each vec4
// holds two packed complex fields (xy and zw). Rust mirror: src/render/passes/ocean.rs.
#define_import_path pavilion::ocean

struct OceanFrame {
    // x N (texels per side), y time within the loop (s), z choppiness, w this sea's foam decay
    // time (s: longer as its waves are higher).
    params: vec4<f32>,
    // xyz patch length of each cascade (m), w 2 pi / loop period (rad/s).
    lengths: vec4<f32>,
    // x foam threshold on the Jacobian, y cover per unit breaking probability at balance (birth
    // rate x this sea's decay time), z seconds since the last frame, w 1 = keep the foam history.
    foam: vec4<f32>,
    // xyz per cascade: standard deviation of the Jacobian's first-order part that the other
    // cascades and the sub-grid waves add (what this cascade's grid cannot see); w that of the
    // sub-grid waves alone.
    breaking: vec4<f32>,
};

// Texture coordinates of world position xz (m) on a cascade of patch `length` (m) and n texels
// a side. Grid point j is the FFT's value at j * length / n, so it lies at its texel's centre:
// without the half texel each FFT size would shift the waves by its own half texel, and the
// levels would differ by where the waves are rather than by what they hold.
fn cascade_uv(xz: vec2<f32>, length: f32, n: f32) -> vec2<f32> {
    return xz / length + 0.5 / n;
}

// The standard normal distribution function (Abramowitz and Stegun 7.1.26, |error| < 1.5e-7).
fn normal_cdf(z: f32) -> f32 {
    let x = abs(z) * 0.70710678;
    let t = 1.0 / (1.0 + 0.3275911 * x);
    let poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
    let erf = 1.0 - poly * exp(-x * x);
    return 0.5 + 0.5 * sign(z) * erf;
}

// Complex multiply of a by b.
fn cmul(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x);
}

fn conj(a: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(a.x, -a.y);
}

// i * a.
fn mul_i(a: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(-a.y, a.x);
}
