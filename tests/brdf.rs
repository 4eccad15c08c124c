//! The BRDF: the CPU mirror satisfies the identities in REFERENCE.md (GGX normalisation,
//! Heitz's weak white furnace, the exact Smith G1, energy bounds), and the GPU shader that the
//! lighting pass uses agrees with the CPU mirror on sampled inputs.

mod common;

use std::f64::consts::PI;

use glam::Vec3;
use pavilion::render::brdf::{self, d_ggx, g1_smith_ggx, v_smith_ggx_correlated, ProbeGpu, Surface};

/// Midpoint quadrature over the upper hemisphere in (cos θ, φ); `f(dir)` returns the integrand
/// without the solid-angle measure. `n_mu` steps concentrate near the pole for peaked lobes.
fn hemisphere(n_mu: usize, n_phi: usize, f: impl Fn(Vec3) -> f64) -> f64 {
    let mut sum = 0.0;
    for i in 0..n_mu {
        // μ = 1 − t², dμ = 2t dt: denser sampling near μ = 1 where GGX peaks.
        let t = (i as f64 + 0.5) / n_mu as f64;
        let mu = 1.0 - t * t;
        let dmu = 2.0 * t / n_mu as f64;
        let s = (1.0 - mu * mu).max(0.0).sqrt();
        for j in 0..n_phi {
            let phi = (j as f64 + 0.5) / n_phi as f64 * 2.0 * PI;
            let d = Vec3::new((s * phi.cos()) as f32, mu as f32, (s * phi.sin()) as f32);
            sum += f(d) * dmu * (2.0 * PI / n_phi as f64);
        }
    }
    sum
}

#[test]
fn ggx_ndf_is_normalised_for_every_roughness() {
    for alpha in [0.05f32, 0.1, 0.3, 0.6, 1.0] {
        let integral = hemisphere(4000, 1, |h| d_ggx(h.y, alpha) as f64 * h.y as f64);
        assert!((integral - 1.0).abs() < 2e-3, "alpha {alpha}: ∫ D cos = {integral}");
    }
}

#[test]
fn weak_white_furnace_holds() {
    for alpha in [0.2f32, 0.5, 1.0] {
        for theta_o in [0.0f32, 0.6, 1.2, 1.5] {
            let o = Vec3::new(theta_o.sin(), theta_o.cos(), 0.0);
            let g1 = g1_smith_ggx(o.y, alpha) as f64;
            let integral = hemisphere(1500, 400, |m| g1 * d_ggx(m.y, alpha) as f64 * o.dot(m).max(0.0) as f64);
            assert!((integral - o.y as f64).abs() < 3e-3, "alpha {alpha} theta {theta_o}: {integral} vs {}", o.y);
        }
    }
}

#[test]
fn correlated_visibility_is_the_smith_g2_over_the_cosines() {
    let lambda = |mu: f32, a: f32| ((a * a + (1.0 - a * a) * mu * mu).sqrt() / mu - 1.0) * 0.5;
    for alpha in [0.05f32, 0.3, 0.7, 1.0] {
        for (nv, nl) in [(0.9f32, 0.2f32), (0.5, 0.5), (0.1, 0.95), (1.0, 1.0)] {
            let g2 = 1.0 / (1.0 + lambda(nv, alpha) + lambda(nl, alpha));
            let v = v_smith_ggx_correlated(nv, nl, alpha);
            assert!((v * 4.0 * nv * nl - g2).abs() < 1e-5, "alpha {alpha} nv {nv} nl {nl}");
            // G1 is G2 with one direction at normal incidence (Λ(1) = 0).
            assert!((g1_smith_ggx(nl, alpha) - 1.0 / (1.0 + lambda(nl, alpha))).abs() < 1e-5);
        }
    }
}

/// Directional albedo of the specular lobe with F = 1.
fn specular_albedo(mu_o: f32, alpha: f32) -> f64 {
    let o = Vec3::new((1.0 - mu_o * mu_o).max(0.0).sqrt(), mu_o, 0.0);
    hemisphere(1500, 300, |l| {
        let h = (o + l).normalize();
        (d_ggx(h.y, alpha) * v_smith_ggx_correlated(mu_o, l.y, alpha) * l.y) as f64
    })
}

#[test]
fn specular_albedo_never_exceeds_one_and_matches_the_closed_form() {
    // α = 1 at normal incidence: ∫ μ/(1+μ) dμ · 2π / 2π = 1 − ln 2.
    let a = specular_albedo(1.0, 1.0);
    assert!((a - (1.0 - 2f64.ln())).abs() < 2e-3, "albedo {a}, expected 0.306853");
    for alpha in [0.1f32, 0.4, 0.8, 1.0] {
        for mu in [0.1f32, 0.5, 0.9, 1.0] {
            let a = specular_albedo(mu, alpha);
            assert!(a <= 1.0 + 2e-3 && a > 0.0, "alpha {alpha} mu {mu}: albedo {a}");
        }
    }
}

/// Deterministic inputs: random unit vectors in the upper hemisphere around a random normal.
fn probes(n: usize) -> Vec<ProbeGpu> {
    let mut seed = 0x2545_f491u32;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 17;
        seed ^= seed << 5;
        seed as f32 / u32::MAX as f32
    };
    let dir = |rnd: &mut dyn FnMut() -> f32| {
        let z = rnd() * 2.0 - 1.0;
        let a = rnd() * std::f32::consts::TAU;
        let r = (1.0 - z * z).sqrt();
        Vec3::new(r * a.cos(), z, r * a.sin())
    };
    (0..n)
        .map(|i| {
            let nrm = dir(&mut rnd);
            let mut v = dir(&mut rnd);
            let mut l = dir(&mut rnd);
            if v.dot(nrm) < 0.0 {
                v = -v;
            }
            if i % 8 != 0 && l.dot(nrm) < 0.0 {
                l = -l; // every 8th light may come from below: the BRDF must return 0
            }
            let rough = match i % 5 {
                0 => 0.0,
                1 => 1.0,
                _ => rnd(),
            };
            ProbeGpu {
                n: [nrm.x, nrm.y, nrm.z, 0.0],
                v: [v.x, v.y, v.z, 0.0],
                l: [l.x, l.y, l.z, 0.0],
                base_rough: [rnd(), rnd(), rnd(), rough],
                metal: [if i % 3 == 0 { 1.0 } else { rnd() }, 0.0, 0.0, 0.0],
            }
        })
        .collect()
}

#[test]
fn gpu_lighting_brdf_agrees_with_the_cpu_mirror() {
    let gpu = common::gpu();
    let mut r = pavilion::render::Renderer::new(gpu, &common::shaders()).expect("renderer");
    let input = probes(1024);
    let out = r.brdf_probe(&input).expect("gpu probe");
    assert_eq!(out.len(), input.len());
    let mut worst = 0.0f32;
    for (p, g) in input.iter().zip(&out) {
        let s = Surface { base_color: Vec3::new(p.base_rough[0], p.base_rough[1], p.base_rough[2]), roughness: p.base_rough[3], metalness: p.metal[0] };
        let c = brdf::brdf_cos(&s, Vec3::from_slice(&p.n[..3]), Vec3::from_slice(&p.v[..3]), Vec3::from_slice(&p.l[..3]));
        for k in 0..3 {
            assert!(g[k].is_finite(), "GPU BRDF not finite for {p:?}");
            let err = (g[k] - c[k]).abs() / (1e-3 + c[k].abs());
            worst = worst.max(err);
            assert!(err < 2e-3, "GPU {} vs CPU {} (channel {k}) for {p:?}", g[k], c[k]);
        }
    }
    println!("worst relative GPU/CPU BRDF difference: {worst:.2e}");
    assert!(gpu.uncaptured_errors().is_empty(), "{:?}", gpu.uncaptured_errors());
}
