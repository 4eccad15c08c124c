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

/// Non-commensurate patch lengths of the three cascades at moderate winds (m): their ratios
/// are far from simple fractions, so the tiling of one never lines up with another's.
pub const PATCH_LENGTHS: [f32; 3] = [233.0, 37.3, 5.9];

/// The patch lengths of a sea (m): [`PATCH_LENGTHS`] doubled until the longest patch holds three
/// of the wind sea's peak wavelengths, so a gale's 500 m waves fit (a patch shorter than the peak wavelength
/// cannot hold the waves that carry most of the height). Powers of two: dragging the wind
/// changes the grid only at those steps.
pub fn patch_lengths(p: &OceanParams) -> [f32; 3] {
    let longest = TAU / peak_wavenumber(p).max(1e-6);
    let mut scale = 1.0f32;
    while PATCH_LENGTHS[0] * scale < 3.0 * longest && scale < 64.0 {
        scale *= 2.0;
    }
    PATCH_LENGTHS.map(|l| l * scale)
}

/// The wind sea's peak wavenumber (rad/m). The swell does not size the grids: its long waves
/// beyond the longest patch are left out rather than coarsening every cascade.
pub fn peak_wavenumber(p: &OceanParams) -> f32 {
    let u = p.wind_speed.max(0.1);
    match p.spectrum {
        // Along the wind, P(k) peaks at k = 1 / (sqrt 2 L), L = V^2 / g.
        SpectrumKind::Phillips => GRAVITY / (u * u * 2f32.sqrt()),
        SpectrumKind::Jonswap => jonswap_peak(u, p.fetch_km * 1000.0).powi(2) / GRAVITY,
        SpectrumKind::Unified => Unified::new(u, p.fetch_km * 1000.0).kp,
    }
}

/// The shortest wave each cascade holds at FFT size `n` (m): a finer cascade takes over at 4 of
/// its fundamentals, so only the finest is limited by its grid (2 texels). What a pixel can
/// resolve of a cascade depends on this, not on its texel: the same waves look the same at
/// every size.
pub fn shortest_wavelengths(lengths: &[f32; 3], n: usize) -> [f32; 3] {
    let grid = |c: usize| 2.0 * lengths[c] / n as f32;
    std::array::from_fn(|c| if c + 1 < lengths.len() { grid(c).max(lengths[c + 1] / 4.0) } else { grid(c) })
}

/// The wavenumber band a cascade covers: from the previous cascade's cut to its own.
fn band(lengths: &[f32; 3], cascade: usize) -> (f32, f32) {
    // Each cascade hands over to the next at 4 of the next patch's fundamental wavenumbers.
    let cut = |i: usize| if i < lengths.len() { TAU / lengths[i] * 4.0 } else { f32::INFINITY };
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

/// Dimensionless fetch g F / U² at which a JONSWAP sea stops growing: its peak frequency
/// 22 X^(-1/3) g / U has come down to Pierson–Moskowitz's 0.855 g / U, (22 / 0.855)³.
pub const FULLY_DEVELOPED_FETCH: f32 = 17_036.0;

/// The fetch a JONSWAP sea of wind `u` grows over (m): the given one, up to full development.
fn effective_fetch(u: f32, fetch: f32) -> f32 {
    fetch.min(FULLY_DEVELOPED_FETCH * u * u / GRAVITY).max(1.0)
}

/// One-sided JONSWAP frequency spectrum S(ω) (m² s) for wind speed `u` (m/s) over `fetch` (m);
/// beyond full development a longer fetch changes nothing.
pub fn jonswap(omega: f32, u: f32, fetch: f32, gamma: f32) -> f32 {
    jonswap_at_fetch(omega, u, effective_fetch(u, fetch), gamma)
}

fn jonswap_at_fetch(omega: f32, u: f32, fetch: f32, gamma: f32) -> f32 {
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
    let u = u.max(1e-6);
    22.0 * (GRAVITY * GRAVITY / (u * effective_fetch(u, fetch))).powf(1.0 / 3.0)
}

/// The swell: JONSWAP's shape for 0.8 of the wind over 800 km, taken as it is (not capped at
/// full development), so its peak lies well beyond the wind sea's: long, regular waves from afar.
const SWELL_FETCH_M: f32 = 800_000.0;

fn swell_wind(u: f32) -> f32 {
    u.max(1.0) * 0.8
}

/// Friction velocity u* (m/s) of a neutral wind `u10` at 10 m over the sea: the log profile
/// u10 = u*/κ ln(10 / z0) with Charnock's roughness plus the smooth-flow term (Smith 1988),
/// z0 = 0.011 u*²/g + 0.11 ν/u*, solved by fixed-point iteration.
pub fn friction_velocity(u10: f32) -> f32 {
    if u10 <= 0.0 {
        return 0.0;
    }
    let mut us = 0.035 * u10;
    for _ in 0..40 {
        us = 0.4 * u10 / (10.0 / roughness_length(us)).ln();
    }
    us
}

/// The sea's aerodynamic roughness length z0 (m) for friction velocity `us`: Charnock's term
/// plus the smooth-flow term with air's kinematic viscosity 1.5·10⁻⁵ m²/s.
pub fn roughness_length(us: f32) -> f32 {
    0.011 * us * us / GRAVITY + 0.11 * 1.5e-5 / us
}

/// The wind at height `z` (m) of the same log profile as [`friction_velocity`] (for laws
/// stated at 19.5 m, as Pierson–Moskowitz's).
pub fn wind_at_height(u10: f32, z: f32) -> f32 {
    let us = friction_velocity(u10);
    if us <= 0.0 {
        return 0.0;
    }
    let z0 = roughness_length(us);
    u10 * (z / z0).ln() / (10.0 / z0).ln()
}

/// Elfouhaily, Chapron, Katsaros and Vandemark (1997), "A unified directional spectrum for long
/// and short wind-driven waves" (JGR 102, C7): the curvature spectrum B(k) = B_l + B_h, a
/// JONSWAP-like peak whose growth with fetch follows the inverse wave age Ω_c, and a gravity–
/// capillary range whose level α_m rises with the friction velocity. Its integrals give the
/// observed significant heights and Cox–Munk's slopes from one model.
#[derive(Clone, Copy, Debug)]
pub struct Unified {
    /// Peak wavenumber (rad/m).
    pub kp: f32,
    /// Inverse wave age U10 / c_p at the peak (0.84 fully developed).
    pub omega_c: f32,
    /// Friction velocity (m/s).
    pub ustar: f32,
    cp: f32,
    alpha_p: f32,
    alpha_m: f32,
    gamma: f32,
    sigma: f32,
}

impl Unified {
    const KM: f32 = 370.0;
    const CM: f32 = 0.23;

    pub fn new(u10: f32, fetch_m: f32) -> Unified {
        let u = u10.max(1e-3);
        let k0 = GRAVITY / (u * u);
        let x = k0 * fetch_m.max(1.0);
        let omega_c = 0.84 * ((x / 2.2e4).powf(0.4).tanh()).powf(-0.75);
        let kp = k0 * omega_c * omega_c;
        let ustar = friction_velocity(u);
        let ratio = ustar / Self::CM;
        let alpha_m = if ratio <= 1.0 { 0.01 * (1.0 + ratio.ln()) } else { 0.01 * (1.0 + 3.0 * ratio.ln()) };
        let gamma = if omega_c <= 1.0 { 1.7 } else { 1.7 + 6.0 * omega_c.min(5.0).log10() };
        Unified {
            kp,
            omega_c,
            ustar,
            cp: (GRAVITY / kp).sqrt(),
            alpha_p: 0.006 * omega_c.powf(0.55),
            alpha_m,
            gamma,
            sigma: 0.08 * (1.0 + 4.0 * omega_c.powi(-3)),
        }
    }

    /// The omnidirectional spectrum S(k) = B(k) / k³ (m³): ∫ S dk is the height variance,
    /// ∫ k² S dk the mean square slope. B is kept non-negative where the paper's α_m, negative
    /// below u* = c_m / e (light air), would cancel more than the long waves hold.
    pub fn omni(&self, k: f32) -> f32 {
        if k <= 0.0 {
            return 0.0;
        }
        let c = (GRAVITY / k * (1.0 + (k / Self::KM).powi(2))).sqrt();
        let l_pm = (-1.25 * (self.kp / k).powi(2)).exp();
        let r = (k / self.kp).sqrt();
        let jp = self.gamma.powf((-(r - 1.0).powi(2) / (2.0 * self.sigma * self.sigma)).exp());
        let fp = l_pm * jp * (-self.omega_c / 10f32.sqrt() * (r - 1.0)).exp();
        let fm = l_pm * jp * (-0.25 * (k / Self::KM - 1.0).powi(2)).exp();
        let b = 0.5 * self.alpha_p * self.cp / c * fp + 0.5 * self.alpha_m * Self::CM / c * fm;
        b.max(0.0) / (k * k * k)
    }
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

/// The direction the preset's wind blows towards on the water (x, z), a unit vector.
pub fn wind_direction(p: &OceanParams) -> Vec2 {
    towards(p.wind_direction_deg)
}

/// The unit vector (x, z) of a compass direction in degrees clockwise from north (-z).
fn towards(deg: f32) -> Vec2 {
    Vec2::from_angle(deg.to_radians()).rotate(Vec2::new(0.0, -1.0))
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
    unified: Unified,
}

impl<'a> Spectrum<'a> {
    pub fn new(p: &'a OceanParams) -> Spectrum<'a> {
        Spectrum { p, norm_sea: spreading_norm(p.spread), norm_swell: spreading_norm(16.0), unified: Unified::new(p.wind_speed, p.fetch_km * 1000.0) }
    }

    pub fn at(&self, k: Vec2) -> f32 {
        let p = self.p;
        let spreading = |theta: f32, s: f32, norm: f32| (theta * 0.5).cos().abs().powf(2.0 * s) / norm;
        let k_len = k.length();
        if k_len < 1e-6 {
            return 0.0;
        }
        let wind = wind_direction(p);
        let suppress = (-(k_len * p.small_wave_cutoff_m).powi(2)).exp();
        let theta = |dir: Vec2| (k.x * dir.y - k.y * dir.x).atan2(k.dot(dir));
        let omega = (GRAVITY * k_len).sqrt();
        let domega_dk = GRAVITY / (2.0 * omega);
        let fetch = p.fetch_km * 1000.0;
        // Swell: a long-fetch, narrow-spread JONSWAP from afar, scaled by its strength.
        let swell = || {
            if p.swell <= 0.0 {
                return 0.0;
            }
            let swell_dir = towards(p.swell_direction_deg);
            p.swell * jonswap_at_fetch(omega, swell_wind(p.wind_speed), SWELL_FETCH_M, 3.3) * domega_dk * spreading(theta(swell_dir), 16.0, self.norm_swell) / k_len
        };
        // A directional spectrum Psi(k) from an omnidirectional S(k): Psi = S D(theta) / k.
        match p.spectrum {
            SpectrumKind::Phillips => phillips(k, wind, p.wind_speed, p.phillips_amplitude, p.small_wave_cutoff_m),
            SpectrumKind::Jonswap => {
                let sea = jonswap(omega, p.wind_speed, fetch, 3.3) * domega_dk * spreading(theta(wind), p.spread, self.norm_sea) / k_len;
                (sea + swell()) * suppress
            }
            SpectrumKind::Unified => {
                let sea = if p.wind_speed > 0.0 { self.unified.omni(k_len) * spreading(theta(wind), p.spread, self.norm_sea) / k_len } else { 0.0 };
                (sea + swell()) * suppress
            }
        }
    }
}

/// The mean square slope of the whole spectrum, ∫∫ k² Psi(k) d²k, by quadrature on a polar
/// grid from 10⁻⁴ to 2·10⁴ rad/m (Phillips, in the seed's units, has no physical integral: 0).
pub fn spectrum_slope_variance(p: &OceanParams) -> f32 {
    if p.spectrum == SpectrumKind::Phillips {
        return 0.0;
    }
    let spec = Spectrum::new(p);
    let (nk, nphi) = (1200, 72);
    let (lo, hi) = (1e-4f64.ln(), 2e4f64.ln());
    let dl = (hi - lo) / nk as f64;
    let dphi = std::f64::consts::TAU / nphi as f64;
    let mut sum = 0.0f64;
    for i in 0..nk {
        let k = (lo + (i as f64 + 0.5) * dl).exp();
        let mut ring = 0.0f64;
        for j in 0..nphi {
            let phi = (j as f64 + 0.5) * dphi;
            let kv = Vec2::new((k * phi.cos()) as f32, (k * phi.sin()) as f32);
            ring += spec.at(kv) as f64;
        }
        // d²k = k dk dphi, dk = k dl.
        sum += ring * dphi * k * k * k * k * dl;
    }
    sum as f32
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
    /// Expected variance of the height this cascade carries (Σ Ψ Δk², m²).
    pub height_variance: f32,
    /// The part of `slope_variance` that bilinear filtering of the cascade's texels keeps,
    /// averaged over where in a texel the water is sampled: a wave of k Δ per axis keeps
    /// (2 + cos k Δ) / 3 of its variance along it (a third at the Nyquist limit).
    pub filtered_slope_variance: f32,
}

impl Cascade {
    pub fn new(p: &OceanParams, cascade: usize, size: usize) -> Cascade {
        let lengths = patch_lengths(p);
        let length = lengths[cascade];
        let dk = TAU / length;
        let (lo, hi) = band(&lengths, cascade);
        let mut h0 = vec![Complex32::new(0.0, 0.0); size * size];
        let (mut slope_variance, mut height_variance, mut filtered_slope_variance) = (0.0, 0.0, 0.0);
        let texel = length / size as f32;
        let keeps = |k: f32| (2.0 + (k * texel).cos()) / 3.0;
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
                    SpectrumKind::Jonswap | SpectrumKind::Unified => (psi * 0.25).sqrt() * dk,
                };
                // Keyed by the integer wave vector, not the array index: a smaller FFT holds
                // exactly the larger one's waves below its Nyquist limit, so levels converge.
                let (ix, iz) = ((m as i32 - half + 4096) as u32, (n as i32 - half + 4096) as u32);
                let (a, b) = gaussian_pair(p.seed + 7919 * cascade as u32, ix * 8192 + iz);
                h0[n * size + m] = Complex32::new(a, b) * amp;
                // E|h(k)|² = 2 E|h0|² = 4 amp².
                slope_variance += kl * kl * 4.0 * amp * amp;
                height_variance += 4.0 * amp * amp;
                filtered_slope_variance += kl * kl * 4.0 * amp * amp * keeps(k.x) * keeps(k.y);
            }
        }
        Cascade { size, length, h0, slope_variance, height_variance, filtered_slope_variance }
    }

    /// The largest RMS this cascade's heights reach at any time: h(k, t) is h0(k) and the
    /// conjugate of h0(-k), each turning with the wave's frequency, so |h(k, t)| is at most
    /// |h0(k)| + |h0(-k)| (Parseval sums the squares over the grid).
    pub fn height_rms_bound(&self) -> f32 {
        let n = self.size;
        let mut sum = 0.0f64;
        for z in 0..n {
            for x in 0..n {
                let opposite = ((n - z) % n) * n + (n - x) % n;
                let a = (self.h0[z * n + x].norm() + self.h0[opposite].norm()) as f64;
                sum += a * a;
            }
        }
        sum.sqrt() as f32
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

/// Where a sea's slopes are: what each cascade's grid carries (its expected Σ k² E|h|²) and
/// what is left below the finest grid, which the water's shading adds as roughness.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SlopeBudget {
    pub cascades: [f32; 3],
    /// What bilinear filtering of each cascade's texels takes from its slopes where the water
    /// samples it: the shading adds it back as roughness so the surface keeps the whole.
    pub filtered_out: [f32; 3],
    /// The spectrum's slope variance beyond what the grids hold (0 for Phillips).
    pub unresolved: f32,
}

impl SlopeBudget {
    pub fn new(cascades: [f32; 3], p: &OceanParams) -> SlopeBudget {
        let whole = spectrum_slope_variance(p);
        SlopeBudget { cascades, filtered_out: [0.0; 3], unresolved: (whole - cascades.iter().sum::<f32>()).max(0.0) }
    }

    pub fn total(&self) -> f32 {
        self.cascades.iter().sum::<f32>() + self.unresolved
    }

    /// Standard deviation of the Jacobian's first-order part, λ Σ k·h, contributed by all but
    /// cascade `c`: the folding that cascade cannot see (var(∂Dx/∂x + ∂Dz/∂z) = λ² mss).
    pub fn jacobian_sigma_without(&self, c: usize, choppiness: f32) -> f32 {
        choppiness * (self.total() - self.cascades[c]).max(0.0).sqrt()
    }
}

/// The eight real fields of one cascade at time t, each N×N row-major (z rows, x columns):
/// height, displacement x and z (choppiness applied), slopes ∂h/∂x and ∂h/∂z, and the
/// Jacobian terms ∂Dx/∂x, ∂Dz/∂z, ∂Dx/∂z of the linear sea's own displacement (λ = 1).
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
    packed_spectra_of(c, &c.h_at(t), choppiness)
}

/// [`packed_spectra`] from the cascade's spectrum `h` at some time ([`Cascade::h_at`]).
pub fn packed_spectra_of(c: &Cascade, h: &[Complex32], choppiness: f32) -> [Vec<Complex32>; 4] {
    let n = c.size;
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
            // The Jacobian terms are the linear sea's own (λ = 1), as the GPU's: breaking is
            // judged on them; the drawn surface's are λ times these.
            let (dx1, dz1) = (-i * ux * hk, -i * uz * hk);
            let dxdx = i * k.x * dx1;
            let dzdz = i * k.y * dz1;
            let dxdz = i * k.y * dx1;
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
    Transform2d::new(n).inverse(data);
    for z in 0..n {
        for x in 0..n {
            if (x + z) % 2 == 1 {
                data[z * n + x] = -data[z * n + x];
            }
        }
    }
}

/// The 2D inverse DFT of N×N row-major arrays (unnormalised, e^{+i}), planned once: rows, then
/// columns through a transposed copy. Without the (-1)^(x+z) factor, as the GPU's transform
/// leaves its work buffers.
pub struct Transform2d {
    n: usize,
    fft: std::sync::Arc<dyn rustfft::Fft<f32>>,
    columns: Vec<Complex32>,
    scratch: Vec<Complex32>,
}

impl Transform2d {
    pub fn new(n: usize) -> Transform2d {
        let fft = rustfft::FftPlanner::<f32>::new().plan_fft_inverse(n.max(1));
        let scratch = vec![Complex32::new(0.0, 0.0); fft.get_inplace_scratch_len()];
        Transform2d { n, fft, columns: vec![Complex32::new(0.0, 0.0); n * n], scratch }
    }

    pub fn size(&self) -> usize {
        self.n
    }

    /// Transforms `data` (N × N) in place.
    pub fn inverse(&mut self, data: &mut [Complex32]) {
        let n = self.n;
        if data.len() != n * n || n == 0 {
            return;
        }
        self.fft.process_with_scratch(data, &mut self.scratch);
        for z in 0..n {
            for x in 0..n {
                self.columns[x * n + z] = data[z * n + x];
            }
        }
        self.fft.process_with_scratch(&mut self.columns, &mut self.scratch);
        for x in 0..n {
            for z in 0..n {
                data[z * n + x] = self.columns[x * n + z];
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
    /// Bilinear, tiling sample of a field at world (x, z) for a patch of `length` metres (grid
    /// point j is the FFT's value at j length / n, as the GPU's water samples it).
    pub fn sample(&self, field: &[f32], length: f32, x: f32, z: f32) -> f32 {
        let n = self.size as f32;
        let (u, v) = (x / length * n, z / length * n);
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
        let cascades = (0..3)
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
        let wind = wind_direction(&p);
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
    fn the_heights_stay_within_their_rms_bound_at_every_time() {
        for cascade in 0..3 {
            let c = Cascade::new(&params(), cascade, 64);
            let bound = c.height_rms_bound();
            assert!(bound > 0.0 && bound.is_finite());
            let mut largest_rms = 0.0f32;
            for t in [0.0, 0.7, 3.1, 11.9, 47.3] {
                let f = reference_fields(&c, t, 1.0);
                let rms = (f.height.iter().map(|h| h * h).sum::<f32>() / f.height.len() as f32).sqrt();
                assert!(rms <= bound * 1.0001, "cascade {cascade} t {t}: RMS {rms} over the bound {bound}");
                let peak = f.height.iter().map(|h| h.abs()).fold(0.0, f32::max);
                let across = f.dx.iter().zip(&f.dz).map(|(x, z)| x.hypot(*z)).fold(0.0, f32::max);
                assert!(peak <= 6.0 * bound && across <= 6.0 * bound, "cascade {cascade} t {t}: peak {peak}, across {across}, bound {bound}");
                largest_rms = largest_rms.max(rms);
            }
            // Not so loose that it culls nothing: within twice the RMS the heights reach.
            assert!(bound < 2.0 * largest_rms, "cascade {cascade}: bound {bound} against RMS {largest_rms}");
        }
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

    /// ∫ k^power S(k) dk of a unified spectrum, midpoint rule on a log grid 10⁻⁴..2·10⁴ rad/m.
    fn omni_moment(sea: &Unified, power: i32) -> f64 {
        let (lo, hi, n) = (1e-4f64.ln(), 2e4f64.ln(), 20000);
        (0..n)
            .map(|i| (lo + (i as f64 + 0.5) * (hi - lo) / n as f64).exp())
            .map(|k| k.powi(power) * sea.omni(k as f32) as f64 * k * (hi - lo) / n as f64)
            .sum()
    }

    #[test]
    fn the_unified_spectrum_holds_the_observed_heights_and_slopes() {
        for u in [3.0f32, 8.0, 12.0, 20.0] {
            let sea = Unified::new(u, 1e7);
            let (var, mss) = (omni_moment(&sea, 0), omni_moment(&sea, 2));
            let hs = 4.0 * var.sqrt() as f32;
            let u195 = wind_at_height(u, 19.5);
            let pm = 0.0246 * u195 * u195;
            assert!((hs / pm - 1.0).abs() < 0.15, "{u} m/s: Hs {hs} against Pierson–Moskowitz {pm}");
            let cm = 0.003 + 5.12e-3 * wind_at_height(u, 12.5);
            assert!((mss as f32 / cm - 1.0).abs() < 0.3, "{u} m/s: mss {mss} against Cox–Munk {cm}");
        }
        // Stronger wind, rougher friction: u* / U10 rises with the wind (Charnock).
        assert!(friction_velocity(20.0) / 20.0 > friction_velocity(8.0) / 8.0);
    }

    #[test]
    fn the_grids_hold_a_gales_waves() {
        let p = OceanParams { enabled: true, wind_speed: 20.0, fetch_km: 10000.0, swell: 0.0, ..Default::default() };
        let lengths = patch_lengths(&p);
        let peak = TAU / peak_wavenumber(&p);
        assert!(lengths[0] >= 3.0 * peak && lengths[0] < 6.0 * peak, "longest patch {} m for {peak} m waves", lengths[0]);
        assert_eq!(patch_lengths(&OceanParams { wind_speed: 5.0, ..p.clone() }), PATCH_LENGTHS);
        // The cascades' expected height variance is the spectrum's (the band cuts lose nothing).
        let n = 128;
        let held: f32 = (0..3)
            .map(|c| {
                let cascade = Cascade::new(&p, c, n);
                let dk = TAU / cascade.length;
                let (lo, hi) = band(&lengths, c);
                let half = n as i32 / 2;
                let spec = Spectrum::new(&p);
                let mut v = 0.0;
                for j in 0..n {
                    for i in 0..n {
                        let k = Vec2::new((i as i32 - half) as f32, (j as i32 - half) as f32) * dk;
                        if k.length() >= lo && k.length() < hi {
                            v += spec.at(k) * dk * dk;
                        }
                    }
                }
                v
            })
            .sum();
        let var = omni_moment(&Unified::new(20.0, 1e7), 0);
        assert!((held as f64 / var - 1.0).abs() < 0.1, "grids hold {held} m² of {var} m²");
        let budget = SlopeBudget::new([0.01, 0.01, 0.01], &p);
        assert!(budget.unresolved > 0.0 && budget.total() > 0.05, "{budget:?}");
    }
}
