//! `pavilion ocean-stats`: the sea the renderer simulates, measured from its GPU fields, against
//! the observed laws. The ocean pass is stepped at a frame rate over simulated time (its foam
//! carried from step to step as in the workbench) and every second the three cascades'
//! displacement and derivative textures are read back:
//!
//! - `hs_m`: significant wave height, 4 × the standard deviation of the height field (the
//!   cascades hold disjoint bands, so their variances add);
//! - `mss`: total mean square slope, the cascades' resolved slopes plus what the water's shading
//!   adds below every grid (the spectrum's unresolved slopes and the still surface's roughness²);
//! - `whitecap_fraction`: the mean of the foam the water shades with (each cascade's foam is the
//!   breaking probability as that cascade sees it; the shading averages the three).
//!
//! The laws: Pierson–Moskowitz (1964) for fully developed seas, Hs = 0.0246 U19.5²; JONSWAP
//! (Hasselmann et al. 1973) for fetch-limited ones, g Hs / U10² = 1.6·10⁻³ (g F / U10²)^½ up to
//! full development; Cox and Munk (1954), clean surface, mss = 0.003 + 5.12·10⁻³ U12.5; Monahan
//! and O'Muircheartaigh (1980), W = 3.84·10⁻⁶ U10^3.41.

use serde::Serialize;

use crate::render::passes::ocean::{fft_size_of, CASCADES};
use crate::render::passes::OceanParams;
use crate::render::{Renderer, View};
use crate::scene::ocean::{wind_at_height, GRAVITY};

/// Pierson–Moskowitz significant wave height (m) for a wind `u10` (m/s) at 10 m, with the law's
/// 19.5 m wind from the same log profile the spectrum uses.
pub fn pierson_moskowitz_hs(u10: f32) -> f32 {
    let u = wind_at_height(u10, 19.5);
    0.0246 * u * u
}

/// JONSWAP's fetch-limited significant wave height (m) for wind `u10` over `fetch_m`: the
/// growth law up to where it meets the fully developed sea's.
pub fn jonswap_hs(u10: f32, fetch_m: f32) -> f32 {
    let x = GRAVITY * fetch_m / (u10 * u10).max(1e-6);
    (1.6e-3 * x.sqrt() * u10 * u10 / GRAVITY).min(pierson_moskowitz_hs(u10))
}

/// Cox and Munk's clean-surface total mean square slope for wind `u10` (their anemometer stood
/// at 12.5 m).
pub fn cox_munk_mss(u10: f32) -> f32 {
    0.003 + 5.12e-3 * wind_at_height(u10, 12.5)
}

/// Monahan and O'Muircheartaigh's whitecap coverage (fraction of the surface).
pub fn monahan_whitecap(u10: f32) -> f32 {
    3.84e-6 * u10.max(0.0).powf(3.41)
}

/// The laws at one wind and fetch.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Laws {
    pub pierson_moskowitz_hs_m: f32,
    pub jonswap_hs_m: f32,
    pub cox_munk_mss: f32,
    pub monahan_whitecap_fraction: f32,
}

impl Laws {
    pub fn at(u10: f32, fetch_m: f32) -> Laws {
        Laws {
            pierson_moskowitz_hs_m: pierson_moskowitz_hs(u10),
            jonswap_hs_m: jonswap_hs(u10, fetch_m),
            cox_munk_mss: cox_munk_mss(u10),
            monahan_whitecap_fraction: monahan_whitecap(u10),
        }
    }
}

/// How a measurement runs.
#[derive(Clone, Copy, Debug)]
pub struct Run {
    /// Simulated seconds averaged over.
    pub seconds: f32,
    /// Seconds simulated first so the foam has come to its balance of birth and decay.
    pub settle_s: f32,
    /// Time step of the simulation (s): the foam's decay is applied per step, as per frame.
    pub dt: f32,
}

impl Default for Run {
    fn default() -> Self {
        Run { seconds: 60.0, settle_s: 20.0, dt: 1.0 / 30.0 }
    }
}

/// A measured sea.
#[derive(Clone, Debug, Serialize)]
pub struct SeaStats {
    pub wind_speed_m_s: f32,
    pub fetch_km: f32,
    pub swell: f32,
    pub fft_size: usize,
    pub patch_lengths_m: [f32; CASCADES],
    pub seconds: f32,
    pub samples: usize,
    pub hs_m: f32,
    pub mss: f32,
    /// The cascades' slopes as simulated.
    pub mss_resolved: f32,
    /// The spectrum's slopes below the finest grid, added as roughness.
    pub mss_unresolved: f32,
    /// The still surface's own roughness², added as roughness.
    pub mss_micro: f32,
    pub whitecap_fraction: f32,
    pub laws: Laws,
}

impl SeaStats {
    /// Ratios to the laws: Hs to JONSWAP's (Pierson–Moskowitz's when fully developed), mss to
    /// Cox–Munk's, whitecaps to Monahan's.
    pub fn ratios(&self) -> (f32, f32, f32) {
        (self.hs_m / self.laws.jonswap_hs_m.max(1e-6), self.mss / self.laws.cox_munk_mss, self.whitecap_fraction / self.laws.monahan_whitecap_fraction.max(1e-9))
    }

    pub fn table_header() -> String {
        format!(
            "{:>6} {:>9} {:>8} {:>9} {:>7} {:>8} {:>8} {:>7} {:>9} {:>9} {:>7}",
            "U10", "fetch km", "Hs m", "law Hs m", "ratio", "mss", "Cox-Munk", "ratio", "whitecap", "Monahan", "ratio"
        )
    }

    pub fn table_row(&self) -> String {
        let (rh, rm, rw) = self.ratios();
        format!(
            "{:>6.1} {:>9.1} {:>8.3} {:>9.3} {:>7.2} {:>8.4} {:>8.4} {:>7.2} {:>8.3}% {:>8.3}% {:>7.2}",
            self.wind_speed_m_s,
            self.fetch_km,
            self.hs_m,
            self.laws.jonswap_hs_m,
            rh,
            self.mss,
            self.laws.cox_munk_mss,
            rm,
            self.whitecap_fraction * 100.0,
            self.laws.monahan_whitecap_fraction * 100.0,
            rw
        )
    }
}

/// Mean and variance of one channel of an RGBA32F image.
fn moments(rgba: &[f32], ch: usize) -> (f64, f64) {
    let n = (rgba.len() / 4).max(1) as f64;
    let mean = rgba.iter().skip(ch).step_by(4).map(|&v| v as f64).sum::<f64>() / n;
    let var = rgba.iter().skip(ch).step_by(4).map(|&v| (v as f64 - mean).powi(2)).sum::<f64>() / n;
    (mean, var)
}

/// Steps the ocean of `p` and measures it (`micro_roughness`: the water's still-surface
/// roughness, `passes.water.roughness`).
pub fn measure(renderer: &mut Renderer, p: &OceanParams, micro_roughness: f32, run: Run) -> Result<SeaStats, String> {
    let p = OceanParams { enabled: true, ..p.clone() };
    let dt = run.dt.clamp(1e-3, 1.0);
    let mut view = View::new();
    let settle = (run.settle_s.max(0.0) / dt).round() as usize;
    let steps = (run.seconds.max(dt) / dt).round() as usize;
    let every = (1.0 / dt).round().max(1.0) as usize;
    let (mut height_var, mut slope_var, mut foam) = (0.0f64, 0.0f64, 0.0f64);
    let mut samples = 0usize;
    for i in 0..settle + steps {
        renderer.ocean_step(&mut view, &p, i as f32 * dt)?;
        if i < settle || !(i - settle).is_multiple_of(every) {
            continue;
        }
        for c in 0..CASCADES {
            let disp = renderer.ocean_tap(&format!("ocean.cascade{c}.displacement"))?.rgba;
            let deriv = renderer.ocean_tap(&format!("ocean.cascade{c}.slope"))?.rgba;
            height_var += moments(&disp, 1).1;
            slope_var += moments(&deriv, 0).1 + moments(&deriv, 1).1;
            // The water averages the three cascades' foam.
            foam += moments(&deriv, 3).0 / CASCADES as f64;
        }
        samples += 1;
    }
    let fields = renderer.ocean_fields().ok_or("the ocean did not run")?;
    let n = samples.max(1) as f64;
    let mss_resolved = (slope_var / n) as f32;
    let mss_unresolved = fields.slopes.unresolved;
    let mss_micro = micro_roughness * micro_roughness;
    Ok(SeaStats {
        wind_speed_m_s: p.wind_speed,
        fetch_km: p.fetch_km,
        swell: p.swell,
        fft_size: fft_size_of(&p),
        patch_lengths_m: fields.lengths,
        seconds: steps as f32 * dt,
        samples,
        hs_m: 4.0 * (height_var / n).sqrt() as f32,
        mss: mss_resolved + mss_unresolved + mss_micro,
        mss_resolved,
        mss_unresolved,
        mss_micro,
        whitecap_fraction: (foam / n) as f32,
        laws: Laws::at(p.wind_speed, p.fetch_km * 1000.0),
    })
}
