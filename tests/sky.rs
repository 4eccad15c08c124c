//! The physical sky: phase functions on the GPU against the CPU, the transmittance LUT against
//! a direct integral, the sky-view LUT path against the per-pixel reference march, LUTs and the
//! environment recomputed only when their inputs change, and the moon lighting the night.

mod common;

use pavilion::render::frame::LightSource;
use pavilion::render::Renderer;
use pavilion::scene::atmosphere::{self, Atmosphere};
use pavilion::scene::{self, Preset, Quality};

fn renderer() -> Renderer {
    Renderer::new(common::gpu(), &common::shaders()).expect("renderer")
}

fn preset(rel: &str) -> scene::LoadedPreset {
    Preset::load(common::repo().join(rel)).unwrap_or_else(|e| panic!("{e:?}"))
}

#[test]
fn gpu_phase_functions_match_the_cpu_and_integrate_to_one() {
    let mut r = renderer();
    let _v = pavilion::render::View::new();
    let gs = [-0.999f32, -0.5, 0.0, 0.3, 0.8, 0.999];
    let n = 4000;
    let mut inputs = Vec::new();
    for &g in &gs {
        for i in 0..n {
            inputs.push((g, -1.0 + (i as f32 + 0.5) * 2.0 / n as f32));
        }
    }
    let out = r.phase_probe(&inputs).expect("probe");
    for (k, &g) in gs.iter().enumerate() {
        let mut integral = [0.0f64; 3];
        for i in 0..n {
            let (_, c) = inputs[k * n + i];
            let gpu = out[k * n + i];
            let cpu = [atmosphere::rayleigh_phase(c), atmosphere::hg_phase(g, c), atmosphere::cornette_shanks_phase(g, c)];
            for j in 0..3 {
                let rel = (gpu[j] - cpu[j]).abs() / cpu[j].abs().max(1e-3);
                assert!(rel < 1e-3, "g={g} cos={c} phase {j}: GPU {} CPU {}", gpu[j], cpu[j]);
                integral[j] += gpu[j] as f64 * 2.0 * std::f64::consts::PI * 2.0 / n as f64;
            }
        }
        // The spikes at g = +-0.999 are narrower than this grid; they are checked on the CPU.
        if g.abs() < 0.99 {
            for (j, v) in integral.iter().enumerate() {
                assert!((v - 1.0).abs() < 2e-3, "g={g}: phase {j} integrates to {v}");
            }
        }
    }
}

#[test]
fn transmittance_lut_matches_the_direct_integral() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/tests/sky_only.ron");
    let s = r.upload_scene(&scene::load_assets(&lp).expect("assets"), &lp.preset);
    r.render_frame(&mut v, &s, &lp.preset, 32, 18);
    let tap = r.read_tap("sky.transmittance").expect("tap");
    let a = Atmosphere::from_params(&lp.preset.passes.sky);
    let mut worst = 0.0f32;
    for y in 0..tap.height {
        for x in 0..tap.width {
            let (radius, mu) = a.transmittance_lut_r_mu(x, y, (tap.width, tap.height));
            // The LUT stores transmittance to the top whether or not the ground is in the way.
            let reference = direct_to_top(&a, radius, mu);
            let i = ((y * tap.width + x) * 4) as usize;
            for c in 0..3 {
                worst = worst.max((tap.rgba[i + c] - reference[c]).abs());
            }
        }
    }
    println!("transmittance LUT: max abs error {worst:.5} against a 2000-step integral");
    assert!(worst < 5e-3, "transmittance LUT error {worst}");
}

/// Transmittance to the top of the atmosphere ignoring the ground (the LUT's definition).
fn direct_to_top(a: &Atmosphere, r: f32, mu: f32) -> [f32; 3] {
    let (r64, mu64) = (r as f64, mu as f64);
    let rt = a.top_radius as f64;
    let len = (-r64 * mu64 + (r64 * r64 * (mu64 * mu64 - 1.0) + rt * rt).max(0.0).sqrt()).max(0.0);
    let steps = 2000;
    let dt = len / steps as f64;
    let mut depth = glam::DVec3::ZERO;
    for i in 0..steps {
        let t = (i as f64 + 0.5) * dt;
        let h = (r64 * r64 + t * t + 2.0 * r64 * mu64 * t).sqrt() - a.ground_radius as f64;
        depth += a.extinction(h as f32).as_dvec3() * dt;
    }
    [(-depth.x).exp() as f32, (-depth.y).exp() as f32, (-depth.z).exp() as f32]
}

/// Mean relative error of the sky pixels of the LUT path against the per-pixel reference.
fn lut_vs_reference(rel: &str, q: Quality) -> f32 {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset(rel);
    let s = r.upload_scene(&scene::load_assets(&lp).expect("assets"), &lp.preset);
    let mut p = lp.preset.clone();
    p.passes.sky.sun_disc = false;
    p.passes.sky.stars = 0.0;
    p.passes.sky.quality = Quality::Reference;
    r.render_frame(&mut v, &s, &p, 96, 54);
    let reference = r.read_tap("lighting.hdr").expect("hdr");
    p.passes.sky.quality = q;
    r.render_frame(&mut v, &s, &p, 96, 54);
    let lut = r.read_tap("lighting.hdr").expect("hdr");
    let lum = |v: &[f32]| 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2];
    let (mut sum, mut n) = (0.0f64, 0usize);
    for (a, b) in lut.rgba.chunks(4).zip(reference.rgba.chunks(4)) {
        let (la, lb) = (lum(a), lum(b));
        if lb > 1e-4 {
            sum += ((la - lb).abs() / lb) as f64;
            n += 1;
        }
    }
    assert!(n > 1000, "{rel}: the reference image is black");
    (sum / n as f64) as f32
}

#[test]
fn sky_view_lut_matches_the_reference_march() {
    for (rel, limit) in [("scenes/tests/sky_only.ron", 0.05f32), ("scenes/tests/sky_dusk.ron", 0.10)] {
        for q in [Quality::High, Quality::Low] {
            let e = lut_vs_reference(rel, q);
            println!("{rel} {q:?}: mean relative luminance error {:.2}% against the reference", e * 100.0);
            let limit = if q == Quality::Low { limit * 2.0 } else { limit };
            assert!(e < limit, "{rel} {q:?}: LUT error {e} exceeds {limit}");
        }
    }
}

#[test]
fn luts_and_environment_recompute_only_when_their_inputs_change() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/tests/sky_only.ron");
    let s = r.upload_scene(&scene::load_assets(&lp).expect("assets"), &lp.preset);
    let mut p = lp.preset.clone();
    r.render_frame(&mut v, &s, &p, 32, 18);
    r.render_frame(&mut v, &s, &p, 32, 18);
    assert_eq!((r.passes.sky.bakes, r.passes.environment.captures), (1, 1), "a still frame reuses the LUTs and the environment");
    p.time.hour += 1.0;
    let report = r.render_frame(&mut v, &s, &p, 32, 18);
    assert_eq!(r.passes.sky.bakes, 1, "the sun moving does not rebake the transmittance and multiple-scattering LUTs");
    assert_eq!(r.passes.environment.captures, 2, "the environment follows the time of day");
    assert!(report.ran().contains(&"environment"));
    p.passes.sky.aerosol_optical_depth *= 4.0;
    r.render_frame(&mut v, &s, &p, 32, 18);
    assert_eq!(r.passes.sky.bakes, 2, "new atmosphere parameters rebake the LUTs");
    // The sky-view and aerial LUTs are kept while what they read of the view holds.
    v.restart();
    r.render_frame(&mut v, &s, &p, 32, 18);
    let views = r.passes.sky.views;
    v.restart();
    r.render_frame(&mut v, &s, &p, 32, 18);
    assert_eq!(r.passes.sky.views, views, "the same frame again reuses the view-dependent LUTs");
    let mut moved = p.clone();
    moved.camera.position[1] += 50.0;
    v.restart();
    r.render_frame(&mut v, &s, &moved, 32, 18);
    assert_eq!(r.passes.sky.views, views + 1, "a camera that moved computes them anew");
    // A reloaded shader the sky does not use keeps both; one of its LUTs' redoes both.
    let read = |rel: &str| std::fs::read_to_string(common::shaders().join(rel)).expect("shader");
    r.render_frame(&mut v, &s, &p, 32, 18);
    let captures = r.passes.environment.captures;
    // (A function no entry point calls is still new code: the pipeline is built again.)
    let edited = |rel: &str| read(rel) + "\nfn edited() -> f32 { return 1.0; }\n";
    let (rebuilt, errors) = r.cache.set_source("passes/tonemap.wgsl", edited("passes/tonemap.wgsl"));
    assert!(rebuilt > 0 && errors.is_empty(), "{errors:?}");
    r.render_frame(&mut v, &s, &p, 32, 18);
    assert_eq!((r.passes.sky.bakes, r.passes.environment.captures), (2, captures), "the tone mapper's reload keeps the LUTs and the capture");
    // A comment in a LUT's shader leaves its code, its pipeline and what it computed as they were.
    let (rebuilt, errors) = r.cache.set_source("passes/sky_transmittance.wgsl", read("passes/sky_transmittance.wgsl") + "\n// a note\n");
    assert!(rebuilt == 0 && r.cache.unchanged() > 0 && errors.is_empty(), "{errors:?}");
    r.render_frame(&mut v, &s, &p, 32, 18);
    assert_eq!((r.passes.sky.bakes, r.passes.environment.captures), (2, captures), "a comment rebakes nothing");
    let (rebuilt, errors) = r.cache.set_source("passes/sky_transmittance.wgsl", edited("passes/sky_transmittance.wgsl"));
    assert!(rebuilt > 0 && errors.is_empty(), "{errors:?}");
    r.render_frame(&mut v, &s, &p, 32, 18);
    assert_eq!((r.passes.sky.bakes, r.passes.environment.captures), (3, captures + 1), "the transmittance LUT's reload rebakes and captures anew");
}

#[test]
fn the_full_moon_lights_the_night_and_casts_shadows() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/night.ron");
    let s = r.upload_scene(&scene::load_assets(&lp).expect("assets"), &lp.preset);
    let report = r.render_frame(&mut v, &s, &lp.preset, 64, 36);
    assert_eq!(report.light, LightSource::Moon, "{report:?}");
    assert!(report.ran().contains(&"shadows"), "the moon casts shadows: {:?}", report.passes);
    // About 1e5 between noon and moonlight: at least 14 stops between the auto exposures.
    let noon = preset("scenes/noon.ron");
    let s2 = r.upload_scene(&scene::load_assets(&noon).expect("assets"), &noon.preset);
    let day = r.render_frame(&mut v, &s2, &noon.preset, 64, 36);
    assert!(day.ev100 - report.ev100 > 14.0, "noon EV {} vs night EV {}", day.ev100, report.ev100);
}

#[test]
fn sunlight_reddens_towards_the_horizon_through_the_atmosphere() {
    // A cloudless sky: the clouds dim the light by their own amount.
    let lp = preset("scenes/tests/sky_only.ron");
    let mut p = lp.preset.clone();
    p.time.hour = 12.0;
    let noon = pavilion::render::frame::FrameSetup::new(&p, 64, 36);
    p.time.hour = 18.9;
    let low = pavilion::render::frame::FrameSetup::new(&p, 64, 36);
    let ratio = |v: glam::Vec3| v.x / v.z.max(1e-9);
    assert!(ratio(low.sun_lux) > 3.0 * ratio(noon.sun_lux), "low sun {} noon {}", low.sun_lux, noon.sun_lux);
    assert!(noon.sun_lux.y > 80_000.0 && noon.sun_lux.y < 120_000.0, "noon sunlight {}", noon.sun_lux);
}

/// Gauss–Legendre nodes and weights on [0, 1].
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            // Newton's iteration on P_n from Chebyshev's guess.
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    (p0, p1) = (p1, p2);
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-15 {
                    break;
                }
            }
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            (0.5 * (1.0 - x), 0.5 * w)
        })
        .collect()
}

/// The split-sum (A, B) of the height-correlated Smith GGX BRDF at `mu` = N·V by a product
/// quadrature: over the GGX measure of half vectors (its CDF variable ξ, composite
/// Gauss–Legendre) and, for each, over the azimuths where the reflected direction is above
/// the horizon (found in closed form, so the integrand is smooth where it is integrated).
fn split_sum_quadrature(mu: f64, alpha: f64, panels: usize, nodes: usize, phi_nodes: usize) -> (f64, f64) {
    let a2 = alpha * alpha;
    let sin_v = (1.0 - mu * mu).max(0.0).sqrt();
    let (gx, gp) = (gauss_legendre(nodes), gauss_legendre(phi_nodes));
    let vis = |nv: f64, nl: f64| 0.5 / (nl * (nv * nv * (1.0 - a2) + a2).sqrt() + nv * (nl * nl * (1.0 - a2) + a2).sqrt());
    let (mut a, mut b) = (0.0, 0.0);
    // Panels graded towards both ends, most of all ξ = 1 (half vectors near the horizon), where
    // grazing views vary fastest.
    let edge = |k: usize| {
        let t = 0.5 - 0.5 * (std::f64::consts::PI * k as f64 / panels as f64).cos();
        1.0 - (1.0 - t).powi(2)
    };
    for panel in 0..panels {
        let (lo, hi) = (edge(panel), edge(panel + 1));
        for &(x, wx) in &gx {
            let xi = lo + (hi - lo) * x;
            let cos_h = ((1.0 - xi) / (1.0 + (a2 - 1.0) * xi)).sqrt();
            let sin_h = (1.0 - cos_h * cos_h).max(0.0).sqrt();
            // N·L = 2 (V·H) cos θh − μ > 0 ⇔ cos φ > c.
            let rhs = mu * (1.0 - 2.0 * cos_h * cos_h);
            let c = if sin_v * sin_h > 0.0 { rhs / (2.0 * sin_v * sin_h * cos_h) } else if rhs < 0.0 { -2.0 } else { 2.0 };
            let phi0 = c.clamp(-1.0, 1.0).acos();
            if phi0 <= 0.0 {
                continue;
            }
            let (mut sa, mut sb) = (0.0, 0.0);
            for &(y, wy) in &gp {
                let phi = y * phi0;
                let v_dot_h = sin_v * sin_h * phi.cos() + mu * cos_h;
                let n_dot_l = 2.0 * v_dot_h * cos_h - mu;
                if n_dot_l <= 0.0 || v_dot_h <= 0.0 {
                    continue;
                }
                // D cos θh dω_h = dξ dφ / 2π and dω_l = 4 (V·H) dω_h.
                let g = vis(mu, n_dot_l) * n_dot_l * 4.0 * v_dot_h / cos_h;
                let fc = (1.0 - v_dot_h).powi(5);
                sa += wy * (1.0 - fc) * g;
                sb += wy * fc * g;
            }
            // Both halves of the azimuth range, φ0 wide each.
            let scale = wx * (hi - lo) * 2.0 * phi0 / (2.0 * std::f64::consts::PI);
            a += sa * scale;
            b += sb * scale;
        }
    }
    (a, b)
}

#[test]
fn the_brdf_quadrature_is_exact_where_the_albedo_is_known_and_converged() {
    // With F = 1 at normal incidence and α = 1, the albedo is 1 − ln 2 exactly.
    let (a, b) = split_sum_quadrature(1.0, 1.0, 32, 8, 48);
    // (The albedo's kink where N·L reaches 0 limits the product rule to about 1e-5 here.)
    assert!((a + b - (1.0 - std::f64::consts::LN_2)).abs() < 5e-5, "A + B = {}", a + b);
    for (mu, alpha) in [(0.0078, 1.0), (0.0078, 0.05), (0.0390625, 0.0269), (0.3, 0.0001), (0.99, 0.5)] {
        let coarse = split_sum_quadrature(mu, alpha, 32, 8, 48);
        let fine = split_sum_quadrature(mu, alpha, 64, 8, 96);
        assert!((coarse.0 - fine.0).abs() < 2e-5 && (coarse.1 - fine.1).abs() < 2e-5, "μ {mu} α {alpha}: {coarse:?} vs {fine:?}");
    }
}

#[test]
fn brdf_table_matches_a_quadrature_over_the_whole_table() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/tests/sky_only.ron");
    let s = r.upload_scene(&scene::load_assets(&lp).expect("assets"), &lp.preset);
    r.render_frame(&mut v, &s, &lp.preset, 16, 9);
    let tap = r.read_tap("lighting.brdf_lut").expect("tap");
    let n = tap.width as usize;
    let mut worst = (0.0f64, 0, 0);
    for y in 0..n {
        let roughness = (y as f32 + 0.5) / n as f32;
        let alpha = pavilion::render::brdf::alpha_from_roughness(roughness) as f64;
        for x in 0..n {
            let mu = (x as f64 + 0.5) / n as f64;
            let (qa, qb) = split_sum_quadrature(mu, alpha, 32, 8, 48);
            let i = (y * n + x) * 4;
            let (a, b) = (tap.rgba[i] as f64, tap.rgba[i + 1] as f64);
            assert!(a >= 0.0 && b >= 0.0 && a + b <= 1.001, "texel ({x},{y}): A {a} B {b}");
            let err = (a - qa).abs().max((b - qb).abs());
            if err > worst.0 {
                worst = (err, x, y);
            }
        }
    }
    println!("split-sum table against the quadrature: worst {:.2e} at N·V texel {}, roughness texel {}", worst.0, worst.1, worst.2);
    assert!(worst.0 <= 1e-3, "worst error {:.2e} at N·V texel {}, roughness texel {}", worst.0, worst.1, worst.2);
}

/// The scene-free renderer and sky of a test preset, for the CIE comparisons.
fn sky_setup(rel: &str) -> (Renderer, pavilion::render::scene_gpu::GpuScene, Preset) {
    let r = renderer();
    let mut lp = preset(rel);
    lp.preset.assets.clear();
    let s = r.upload_scene(&scene::load_assets(&lp).expect("assets"), &lp.preset);
    (r, s, lp.preset)
}

#[test]
fn the_clear_sky_follows_the_cie_standard_clear_skies() {
    use pavilion::measure::cie::{compare, CieSky};
    let (mut r, s, p) = sky_setup("scenes/tests/sky_only.ron");
    // The default turbidity (an average clear day) against type 12.
    for elevation in [20.0, 45.0, 70.0] {
        let c = compare(&mut r, &s, &p, elevation, CieSky::CLEAR).expect("compare");
        println!("{}", c.table());
        assert!(c.mean_abs_log_ratio <= 0.22, "sun {elevation}°: mean |ln| {} against type 12", c.mean_abs_log_ratio);
        if elevation == 45.0 {
            // Krochmann and Kittler's clear-sky zenith luminance, (1.376 T - 1.81) tan(h) + 0.38
            // kcd/m², for Linke turbidity T from 2 to 4 at a sun 45° up: 1.3 to 4.1 kcd/m².
            assert!(c.zenith_cd_m2 > 1300.0 && c.zenith_cd_m2 < 4100.0, "zenith {} cd/m²", c.zenith_cd_m2);
        }
    }
    // A turbid day against type 13, and it is the better fit of the two.
    let mut turbid = p.clone();
    turbid.passes.sky.aerosol_optical_depth = 0.3;
    for elevation in [20.0, 45.0, 70.0] {
        let c = compare(&mut r, &s, &turbid, elevation, CieSky::TURBID).expect("compare");
        println!("{}", c.table());
        assert!(c.mean_abs_log_ratio <= 0.22, "turbid, sun {elevation}°: mean |ln| {} against type 13", c.mean_abs_log_ratio);
    }
    let clean = compare(&mut r, &s, &p, 45.0, CieSky::TURBID).expect("compare").mean_abs_log_ratio;
    let hazy = compare(&mut r, &s, &turbid, 45.0, CieSky::TURBID).expect("compare").mean_abs_log_ratio;
    assert!(hazy < clean, "the turbid sky is nearer type 13 ({hazy}) than the clear one ({clean})");
    // Aerosol-free air is not a clear day: it misses type 12 (the sky before turbidity was a setting).
    let mut rayleigh = p.clone();
    rayleigh.passes.sky.aerosol_optical_depth = 0.0;
    let bare = compare(&mut r, &s, &rayleigh, 45.0, CieSky::CLEAR).expect("compare").mean_abs_log_ratio;
    assert!(bare > 0.22, "a sky without aerosol at {bare} of type 12");
}

#[test]
fn the_overcast_deck_follows_the_cie_overcast_gradation() {
    use pavilion::measure::cie::{compare, CieSky};
    let (mut r, s, p) = sky_setup("scenes/overcast.ron");
    let c = compare(&mut r, &s, &p, 45.0, CieSky::OVERCAST).expect("compare");
    println!("{}", c.table());
    assert!(c.max_deviation_above_15deg <= 0.20, "overcast gradation off by {} above 15°", c.max_deviation_above_15deg);
    // The horizon is darker than the zenith, as (1 + 2 cos Z) / 3 has it (0.45 at 10° up).
    let horizon = c.samples.iter().find(|x| x.elevation_deg == 10.0).expect("10° ring");
    assert!(horizon.rendered < 0.6, "horizon at {} of the zenith", horizon.rendered);
}

#[test]
fn sun_and_sky_give_a_horizontal_surface_daylight_illuminance() {
    use pavilion::measure::cie::horizontal_illuminance;
    let (mut r, s, mut p) = sky_setup("scenes/tests/sky_only.ron");
    let view = &mut pavilion::render::View::new();
    // Near noon on 21 June at 30° N the sun is 83° up: global ~100-130 klx, a clear sky's
    // diffuse part 10-25 % of it (e.g. Kittler and Darula's daylight climate data).
    p.time.hour = 12.0;
    let noon = horizontal_illuminance(&mut r, view, &s, &p).expect("illuminance");
    println!("noon: {noon:?}");
    assert!(noon.global_lux > 95_000.0 && noon.global_lux < 135_000.0, "{noon:?}");
    let diffuse = noon.sky_lux / noon.global_lux;
    assert!(diffuse > 0.08 && diffuse < 0.25, "diffuse fraction {diffuse}");
    // Mid-morning (the sun 40° up): less light, the sky's share larger.
    p.time.hour = 9.0;
    let morning = horizontal_illuminance(&mut r, view, &s, &p).expect("illuminance");
    println!("morning: {morning:?}");
    assert!(morning.global_lux < 0.9 * noon.global_lux && morning.sky_lux / morning.global_lux > diffuse, "{morning:?}");
}
