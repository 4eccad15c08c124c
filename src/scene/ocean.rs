//! The ocean's wave spectrum and its CPU reference (Tessendorf 2001, "Simulating Ocean Water"):
//! Phillips (the seed's) or JONSWAP with directional spreading and a swell, sampled into an
//! initial spectrum h0(k) per cascade from a fixed seed, evolved with the deep-water dispersion
//! ω = √(g k), and transformed to height, choppy displacement, slopes and the displacement's
//! Jacobian by rustfft. The GPU (src/render/passes/ocean.rs) starts from the same h0 and is
//! tested against these fields; `height_at` answers "how high is the water here" for buoyancy.

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};
use rustfft::num_complex::Complex32;

use crate::settings::passes::{OceanParams, SpectrumKind};

pub const GRAVITY: f32 = 9.80665;

/// The ocean repeats every LOOP_S seconds: angular frequencies are quantised to multiples of
/// 2π/LOOP_S (as the seed did), so the phase ωt can be taken from the time modulo the loop and
/// stays precise in f32 at any hour of the day.
pub const LOOP_S: f32 = 1000.0;

/// Deep-water dispersion ω = √(g k), quantised to the loop.
pub fn omega(k: f32) -> f32 {
    let w0 = TAU / LOOP_S;
    ((GRAVITY * k).sqrt() / w0).floor() * w0
}

/// The time within the loop.
pub fn loop_time(t: f32) -> f32 {
    (t as f64).rem_euclid(LOOP_S as f64) as f32
}

/// Non-commensurate patch lengths of the three cascades (m): their ratios are far from
/// simple fractions, so the tiling of one never lines up with another's.
pub const PATCH_LENGTHS: [f32; 3] = [233.0, 37.3, 5.9];

/// The wavenumber band a cascade covers: from the previous cascade's cut to its own.
fn band(cascade: usize) -> (f32, f32) {
    // Each cascade hands over to the next at 4 of the next patch's fundamental wavenumbers.
    let cut = |i: usize| if i < PATCH_LENGTHS.len() { TAU / PATCH_LENGTHS[i] * 4.0 } else { f32::INFINITY };
    let lo = if cascade == 0 { 0.0 } else { cut(cascade) };
    (lo, cut(cascade + 1))
}

/// The normalisation of cos^(2s)(θ/2) over the circle, numerically.
fn spreading_norm(s: f32) -> f32 {
    let n = 720;
    (0..n).map(|i| (((i as f32 + 0.5) / n as f32 * TAU - PI) * 0.5).cos().abs().powf(2.0 * s)).sum::<f32>() * TAU / n as f32
}

/// Directional spreading cos^(2s)(θ/2) about the wind, normalised over the circle.
#[cfg(test)]
fn spreading(theta: f32, s: f32) -> f32 {
    (theta * 0.5).cos().abs().powf(2.0 * s) / spreading_norm(s)
}

/// One-sided JONSWAP frequency spectrum S(ω) (m² s) for wind speed `u` (m/s) over `fetch` (m).
pub fn jonswap(omega: f32, u: f32, fetch: f32, gamma: f32) -> f32 {
    if omega <= 0.0 || u <= 0.0 {
        return 0.0;
    }
    let g = GRAVITY;
    let alpha = 0.076 * (u * u / (fetch * g)).powf(0.22);
    let omega_p = 22.0 * (g * g / (u * fetch)).powf(1.0 / 3.0);
    let sigma = if omega <= omega_p { 0.07 } else { 0.09 };
    let r = (-(omega - omega_p).powi(2) / (2.0 * sigma * sigma * omega_p * omega_p)).exp();
    alpha * g * g / omega.powi(5) * (-1.25 * (omega_p / omega).powi(4)).exp() * gamma.powf(r)
}

/// The JONSWAP peak angular frequency (rad/s).
pub fn jonswap_peak(u: f32, fetch: f32) -> f32 {
    22.0 * (GRAVITY * GRAVITY / (u.max(1e-6) * fetch)).powf(1.0 / 3.0)
}

/// Phillips spectrum P(k) = A exp(-1/(kL)²) / k⁴ |k̂·ŵ|², L = V²/g, with small waves
/// suppressed by exp(-k² l²). P(0) = 0.
pub fn phillips(k: Vec2, wind_dir: Vec2, speed: f32, amplitude: f32, suppress: f32) -> f32 {
    let k_len = k.length();
    if k_len < 1e-6 || speed <= 0.0 {
        return 0.0;
    }
    let l = speed * speed / GRAVITY;
    let cos = k.dot(wind_dir) / k_len;
    amplitude * (-1.0 / (k_len * l).powi(2)).exp() / k_len.powi(4) * cos * cos * (-(k_len * suppress).powi(2)).exp()
}

/// Directional wavenumber spectrum Ψ(k) (m⁴) of the preset: wind sea plus swell.
pub fn spectrum(p: &OceanParams, k: Vec2) -> f32 {
    Spectrum::new(p).at(k)
}

/// The preset's spectrum with its spreading normalisations computed once.
pub struct Spectrum<'a> {
    p: &'a OceanParams,
    norm_sea: f32,
    norm_swell: f32,
}

impl<'a> Spectrum<'a> {
    pub fn new(p: &'a OceanParams) -> Spectrum<'a> {
        Spectrum { p, norm_sea: spreading_norm(p.spread), norm_swell: spreading_norm(16.0) }
    }

    pub fn at(&self, k: Vec2) -> f32 {
        let p = self.p;
        let spreading = |theta: f32, s: f32, norm: f32| (theta * 0.5).cos().abs().powf(2.0 * s) / norm;
        let k_len = k.length();
    if k_len < 1e-6 {
        return 0.0;
    }
    let wind = Vec2::from_angle(p.wind_direction_deg.to_radians()).rotate(Vec2::new(0.0, -1.0));
    let suppress = (-(k_len * p.small_wave_cutoff_m).powi(2)).exp();
    match p.spectrum {
        SpectrumKind::Phillips => phillips(k, wind, p.wind_speed, p.phillips_amplitude, p.small_wave_cutoff_m),
        SpectrumKind::Jonswap => {
            let omega = (GRAVITY * k_len).sqrt();
            let domega_dk = GRAVITY / (2.0 * omega);
            let theta = |dir: Vec2| (k.x * dir.y - k.y * dir.x).atan2(k.dot(dir));
            let sea = jonswap(omega, p.wind_speed, p.fetch_km * 1000.0, 3.3) * domega_dk * spreading(theta(wind), p.spread, self.norm_sea) / k_len;
            let swell_dir = Vec2::from_angle(p.swell_direction_deg.to_radians()).rotate(Vec2::new(0.0, -1.0));
            // Swell: a long-fetch, narrow-spread JONSWAP from afar, scaled by its strength.
            let swell = if p.swell > 0.0 {
                p.swell * jonswap(omega, p.wind_speed.max(1.0) * 0.8, 800_000.0, 3.3) * domega_dk * spreading(theta(swell_dir), 16.0, self.norm_swell) / k_len
            } else {
                0.0
            };
            (sea + swell) * suppress
        }
    }
    }
}

/// Standard normal pairs from a fixed integer hash (Box–Muller), so every run and both
/// implementations start from the same sea.
fn gaussian_pair(seed: u32, i: u32) -> (f32, f32) {
    let h = |x: u32| {
        let mut x = x ^ 0x9E37_79B9u32.wrapping_mul(seed.wrapping_add(1));
        x ^= x >> 16;
        x = x.wrapping_mul(0x7feb_352d);
        x ^= x >> 15;
        x = x.wrapping_mul(0x846c_a68b);
        x ^= x >> 16;
        (x >> 8) as f32 / 16_777_216.0
    };
    let u1 = h(2 * i).max(1e-7);
    let u2 = h(2 * i + 1);
    let r = (-2.0 * u1.ln()).sqrt();
    (r * (TAU * u2).cos(), r * (TAU * u2).sin())
}

/// A cascade's initial spectrum: h0(k) for k = 2π/L (m - N/2, n - N/2), row-major by n then m.
#[derive(Clone, Debug)]
pub struct Cascade {
    pub size: usize,
    pub length: f32,
    pub h0: Vec<Complex32>,
    /// Variance of the surface slope this cascade carries (Σ k² Ψ Δk²): what it adds to the
    /// glint's roughness where it is too fine to resolve.
    pub slope_variance: f32,
}

impl Cascade {
    pub fn new(p: &OceanParams, cascade: usize, size: usize) -> Cascade {
        let length = PATCH_LENGTHS[cascade];
        let dk = TAU / length;
        let (lo, hi) = band(cascade);
        let mut h0 = vec![Complex32::new(0.0, 0.0); size * size];
        let mut slope_variance = 0.0;
        let half = size as i32 / 2;
        let spec = Spectrum::new(p);
        for n in 0..size {
            for m in 0..size {
                let k = Vec2::new((m as i32 - half) as f32, (n as i32 - half) as f32) * dk;
                let kl = k.length();
                if kl < lo || kl >= hi || kl < 1e-6 {
                    continue;
                }
                let psi = spec.at(k).max(0.0);
                // Phillips is in the seed's units (h0 = ξ √(P/2)); JONSWAP is physical
                // (E|h0|² = Ψ Δk² / 2, so the height variance is Σ Ψ Δk²).
                let amp = match p.spectrum {
                    SpectrumKind::Phillips => (psi * 0.5).sqrt(),
                    SpectrumKind::Jonswap => (psi * 0.25).sqrt() * dk,
                };
                // Keyed by the integer wave vector, not the array index: a smaller FFT holds
                // exactly the larger one's waves below its Nyquist limit, so levels converge.
                let (ix, iz) = ((m as i32 - half + 4096) as u32, (n as i32 - half + 4096) as u32);
                let (a, b) = gaussian_pair(p.seed + 7919 * cascade as u32, ix * 8192 + iz);
                h0[n * size + m] = Complex32::new(a, b) * amp;
                // E|h(k)|² = 2 E|h0|² = 4 amp².
                slope_variance += kl * kl * 4.0 * amp * amp;
            }
        }
        Cascade { size, length, h0, slope_variance }
    }

    fn k_of(&self, m: usize, n: usize) -> Vec2 {
        let half = self.size as i32 / 2;
        Vec2::new((m as i32 - half) as f32, (n as i32 - half) as f32) * (TAU / self.length)
    }

    /// h(k, t) = h0(k) e^{iωt} + conj(h0(-k)) e^{-iωt}: Hermitian, so the height is real.
    pub fn h_at(&self, t: f32) -> Vec<Complex32> {
        let n = self.size;
        let t = loop_time(t);
        let mut out = vec![Complex32::new(0.0, 0.0); n * n];
        for j in 0..n {
            for i in 0..n {
                let k = self.k_of(i, j);
                let omega = omega(k.length());
                // -k's index; the Nyquist row and column (index 0) map to themselves.
                let (mi, mj) = ((n - i) % n, (n - j) % n);
                let a = self.h0[j * n + i];
                let b = self.h0[mj * n + mi].conj();
                let (s, c) = (omega * t).sin_cos();
                out[j * n + i] = a * Complex32::new(c, s) + b * Complex32::new(c, -s);
            }
        }
        out
    }
}

/// The eight real fields of one cascade at time t, each N×N row-major (z rows, x columns):
/// height, displacement x and z (choppiness applied), slopes ∂h/∂x and ∂h/∂z, and the
/// Jacobian terms ∂Dx/∂x, ∂Dz/∂z, ∂Dx/∂z.
#[derive(Clone, Debug)]
pub struct Fields {
    pub size: usize,
    pub height: Vec<f32>,
    pub dx: Vec<f32>,
    pub dz: Vec<f32>,
    pub slope_x: Vec<f32>,
    pub slope_z: Vec<f32>,
    pub dxdx: Vec<f32>,
    pub dzdz: Vec<f32>,
    pub dxdz: Vec<f32>,
}

/// The spectra of the eight fields, packed two real fields per complex FFT (a + i b) in the
/// order the GPU uses: (h, Dx), (Dz, ∂h/∂x), (∂h/∂z, ∂Dx/∂x), (∂Dz/∂z, ∂Dx/∂z).
pub fn packed_spectra(c: &Cascade, t: f32, choppiness: f32) -> [Vec<Complex32>; 4] {
    let n = c.size;
    let h = c.h_at(t);
    let i = Complex32::new(0.0, 1.0);
    let mut out: [Vec<Complex32>; 4] = std::array::from_fn(|_| vec![Complex32::new(0.0, 0.0); n * n]);
    for row in 0..n {
        for col in 0..n {
            let idx = row * n + col;
            let k = c.k_of(col, row);
            let kl = k.length();
            let hk = h[idx];
            let (ux, uz) = if kl > 1e-6 { (k.x / kl, k.y / kl) } else { (0.0, 0.0) };
            let dx = -i * ux * choppiness * hk;
            let dz = -i * uz * choppiness * hk;
            let sx = i * k.x * hk;
            let sz = i * k.y * hk;
            let dxdx = i * k.x * dx;
            let dzdz = i * k.y * dz;
            let dxdz = i * k.y * dx;
            out[0][idx] = hk + i * dx;
            out[1][idx] = dz + i * sx;
            out[2][idx] = sz + i * dxdx;
            out[3][idx] = dzdz + i * dxdz;
        }
    }
    out
}

/// In-place 2D inverse DFT (unnormalised, e^{+i}) of an N×N row-major array, then the
/// (-1)^(x+z) factor that moves k = 0 from the array's centre to its corner.
pub fn inverse_fft_2d(data: &mut [Complex32], n: usize) {
    let mut planner = rustfft::FftPlanner::<f32>::new();
    let fft = planner.plan_fft_inverse(n);
    for row in data.chunks_exact_mut(n) {
        fft.process(row);
    }
    let mut col = vec![Complex32::new(0.0, 0.0); n];
    for x in 0..n {
        for z in 0..n {
            col[z] = data[z * n + x];
        }
        fft.process(&mut col);
        for z in 0..n {
            data[z * n + x] = col[z];
        }
    }
    for z in 0..n {
        for x in 0..n {
            if (x + z) % 2 == 1 {
                data[z * n + x] = -data[z * n + x];
            }
        }
    }
}

/// The fields of one cascade at time t, by rustfft.
pub fn reference_fields(c: &Cascade, t: f32, choppiness: f32) -> Fields {
    let n = c.size;
    let mut spectra = packed_spectra(c, t, choppiness);
    for s in spectra.iter_mut() {
        inverse_fft_2d(s, n);
    }
    let re = |s: &[Complex32]| s.iter().map(|v| v.re).collect::<Vec<f32>>();
    let im = |s: &[Complex32]| s.iter().map(|v| v.im).collect::<Vec<f32>>();
    Fields {
        size: n,
        height: re(&spectra[0]),
        dx: im(&spectra[0]),
        dz: re(&spectra[1]),
        slope_x: im(&spectra[1]),
        slope_z: re(&spectra[2]),
        dxdx: im(&spectra[2]),
        dzdz: re(&spectra[3]),
        dxdz: im(&spectra[3]),
    }
}

impl Fields {
    /// Bilinear, tiling sample of a field at world (x, z) for a patch of `length` metres.
    pub fn sample(&self, field: &[f32], length: f32, x: f32, z: f32) -> f32 {
        let n = self.size as f32;
        let (u, v) = (x / length * n - 0.5, z / length * n - 0.5);
        let (x0, z0) = (u.floor(), v.floor());
        let (fx, fz) = (u - x0, v - z0);
        let at = |i: f32, j: f32| {
            let (i, j) = ((i.rem_euclid(n)) as usize, (j.rem_euclid(n)) as usize);
            field[j * self.size + i]
        };
        let a = at(x0, z0) * (1.0 - fx) + at(x0 + 1.0, z0) * fx;
        let b = at(x0, z0 + 1.0) * (1.0 - fx) + at(x0 + 1.0, z0 + 1.0) * fx;
        a * (1.0 - fz) + b * fz
    }

    /// The displacement (x, height, z) at an undisplaced world point.
    pub fn displacement(&self, length: f32, x: f32, z: f32) -> Vec3 {
        Vec3::new(self.sample(&self.dx, length, x, z), self.sample(&self.height, length, x, z), self.sample(&self.dz, length, x, z))
    }
}

/// The ocean's state on the CPU at one time: every cascade's fields.
pub struct OceanState {
    pub cascades: Vec<(f32, Fields)>,
}

impl OceanState {
    pub fn new(p: &OceanParams, size: usize, t: f32) -> OceanState {
        let cascades = (0..PATCH_LENGTHS.len())
            .map(|i| {
                let c = Cascade::new(p, i, size);
                (c.length, reference_fields(&c, t, p.choppiness))
            })
            .collect();
        OceanState { cascades }
    }

    /// Total displacement of the undisplaced point (x, z).
    pub fn displacement(&self, x: f32, z: f32) -> Vec3 {
        self.cascades.iter().map(|(l, f)| f.displacement(*l, x, z)).sum()
    }

    /// Height of the water surface above world (x, z): the choppy displacement moves points
    /// sideways, so the undisplaced point whose displaced position lands on (x, z) is found
    /// by fixed-point iteration first.
    pub fn height_at(&self, x: f32, z: f32) -> f32 {
        let target = Vec2::new(x, z);
        let mut p = target;
        for _ in 0..6 {
            let d = self.displacement(p.x, p.y);
            p = target - Vec2::new(d.x, d.z);
        }
        self.displacement(p.x, p.y).y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> OceanParams {
        OceanParams { enabled: true, ..Default::default() }
    }

    #[test]
    fn spectrum_is_zero_at_k0_and_peaks_where_theory_says() {
        let mut p = params();
        p.spectrum = SpectrumKind::Phillips;
        p.small_wave_cutoff_m = 0.0;
        assert_eq!(spectrum(&p, Vec2::ZERO), 0.0);
        // Phillips radial peak (of k⁴-weighted... P itself along the wind) at k = 1/(√2 L).
        let wind = Vec2::from_angle(p.wind_direction_deg.to_radians()).rotate(Vec2::new(0.0, -1.0));
        let l = p.wind_speed * p.wind_speed / GRAVITY;
        let best = (1..20000).map(|i| i as f32 * 1e-4).max_by(|a, b| spectrum(&p, wind * *a).total_cmp(&spectrum(&p, wind * *b))).unwrap_or(0.0);
        assert!((best - 1.0 / (2f32.sqrt() * l)).abs() / best < 0.01, "peak {best} vs {}", 1.0 / (2f32.sqrt() * l));
        // JONSWAP peaks at its ω_p.
        let wp = jonswap_peak(p.wind_speed, p.fetch_km * 1000.0);
        let best_w = (1..4000).map(|i| i as f32 * 1e-3).max_by(|a, b| jonswap(*a, p.wind_speed, p.fetch_km * 1000.0, 3.3).total_cmp(&jonswap(*b, p.wind_speed, p.fetch_km * 1000.0, 3.3))).unwrap_or(0.0);
        assert!((best_w - wp).abs() / wp < 0.01, "JONSWAP peak {best_w} vs {wp}");
        assert!(spreading(0.3, 4.0) > spreading(2.5, 4.0));
    }

    #[test]
    fn evolved_spectrum_is_hermitian_so_height_is_real() {
        let c = Cascade::new(&params(), 1, 64);
        let h = c.h_at(3.7);
        let n = 64;
        for j in 1..n {
            for i in 1..n {
                let (a, b) = (h[j * n + i], h[(n - j) * n + (n - i)]);
                assert!((a - b.conj()).norm() <= 1e-5 * (1.0 + a.norm()), "h(k) != conj h(-k) at ({i},{j})");
            }
        }
        // The packed transform of (h, Dx) has Dx in the imaginary part: h's own transform is real.
        let mut only_h: Vec<Complex32> = h.clone();
        inverse_fft_2d(&mut only_h, n);
        let max_im = only_h.iter().enumerate().filter(|(k, _)| k % n != 0 && k / n != 0).map(|(_, v)| v.im.abs()).fold(0.0, f32::max);
        let max_re = only_h.iter().map(|v| v.re.abs()).fold(0.0, f32::max);
        assert!(max_im <= 1e-3 * max_re + 1e-6, "imaginary height {max_im} vs {max_re}");
    }

    #[test]
    fn parseval_relates_height_variance_to_the_spectrum() {
        let c = Cascade::new(&params(), 0, 64);
        let f = reference_fields(&c, 1.0, 1.0);
        let mean_sq = f.height.iter().map(|h| h * h).sum::<f32>() / f.height.len() as f32;
        let sum: f32 = c.h_at(1.0).iter().map(|v| v.norm_sqr()).sum();
        assert!((mean_sq - sum).abs() / sum < 1e-3, "{mean_sq} vs {sum}");
    }

    #[test]
    fn no_wind_means_flat_water() {
        let mut p = params();
        p.wind_speed = 0.0;
        p.swell = 0.0;
        let s = OceanState::new(&p, 64, 5.0);
        assert!(s.cascades.iter().all(|(_, f)| f.height.iter().all(|h| *h == 0.0)));
        assert_eq!(s.height_at(3.0, -4.0), 0.0);
    }
}
