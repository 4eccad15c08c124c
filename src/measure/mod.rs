//! Measurement: per-pass timings (`bench`), the speed–accuracy trade of quality levels
//! (`tradeoff`), the sweep of every setting's documented extremes (`extremes`), and the sky
//! against the CIE standard skies (`sky-compare`), and the
//! simulated sea against the observed laws (`ocean-stats`).

pub mod bench;
pub mod cie;
pub mod extremes;
pub mod plot;
pub mod sea;
pub mod tradeoff;

/// Median, minimum, maximum and the 10th/90th percentiles of a sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Stats {
    pub median: f64,
    pub min: f64,
    pub max: f64,
    pub p10: f64,
    pub p90: f64,
}

impl Stats {
    pub fn of(values: &[f64]) -> Option<Stats> {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let q = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
        Some(Stats { median: q(0.5), min: v[0], max: v[v.len() - 1], p10: q(0.1), p90: q(0.9) })
    }
}

/// Peak signal-to-noise ratio (dB) of two RGBA8 images, over RGB. Identical images give +inf
/// capped at 100 dB so reports stay finite.
pub fn psnr(a: &[u8], b: &[u8]) -> f64 {
    let mut se = 0.0f64;
    let mut n = 0usize;
    for (x, y) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        for k in 0..3 {
            let d = x[k] as f64 - y[k] as f64;
            se += d * d;
            n += 1;
        }
    }
    let mse = se / n.max(1) as f64;
    if mse <= 0.0 { 100.0 } else { (10.0 * (255.0f64 * 255.0 / mse).log10()).min(100.0) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_and_psnr() {
        let s = Stats::of(&[5.0, 1.0, 3.0, f64::NAN, 2.0, 4.0]).unwrap_or_default();
        assert_eq!((s.median, s.min, s.max), (3.0, 1.0, 5.0));
        assert!(Stats::of(&[]).is_none());
        let a = [10u8, 20, 30, 255];
        assert_eq!(psnr(&a, &a), 100.0);
        let b = [11u8, 20, 30, 255];
        // MSE = 1/3: 10 log10(255² · 3) = 52.902 dB.
        assert!((psnr(&a, &b) - 52.902).abs() < 0.001);
    }
}
