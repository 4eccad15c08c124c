//! The FFT ocean: the GPU transform against rustfft at every size, the CPU height query
//! against the GPU's surface, flat water without wind, finite fields at the extremes, and the
//! simulated sea (heights, slopes, whitecaps) against the observed laws.

mod common;

use pavilion::render::passes::ocean::{fft_size, OceanParams, CASCADES};
use pavilion::render::Renderer;
use pavilion::scene::ocean::{self, Cascade, OceanState};
use pavilion::scene::Quality;

fn renderer() -> Renderer {
    Renderer::new(common::gpu(), &common::shaders()).expect("renderer")
}

fn params() -> OceanParams {
    OceanParams { enabled: true, wind_speed: 9.0, ..Default::default() }
}

/// Largest difference of each packed field between the GPU and rustfft, relative to the
/// field's largest magnitude.
fn gpu_vs_cpu(r: &mut Renderer, p: &OceanParams, t: f32) -> f32 {
    // The compute passes' transform, whatever this adapter defaults to.
    r.passes.ocean.transform_on_cpu = false;
    r.ocean_step(&mut pavilion::render::View::new(), p, t).expect("ocean");
    let (a, b) = r.passes.ocean.read_work(&r.device, &r.queue).expect("read");
    let n = fft_size(p.quality);
    let mut worst = 0.0f32;
    for c in 0..CASCADES {
        let cascade = Cascade::new(p, c, n);
        let mut spectra = ocean::packed_spectra(&cascade, t, p.choppiness);
        for s in spectra.iter_mut() {
            ocean::inverse_fft_2d(s, n);
        }
        // The GPU's raw output lacks the (-1)^(x+z) factor the resolve pass applies.
        for (field, (buf, half)) in [(0usize, (&a, 0usize)), (1, (&a, 1)), (2, (&b, 0)), (3, (&b, 1))] {
            let cpu = &spectra[field];
            let scale = cpu.iter().map(|v| v.norm()).fold(0.0f32, f32::max).max(1e-12);
            for z in 0..n {
                for x in 0..n {
                    let g = buf[c * n * n + z * n + x];
                    let sign = if (x + z) % 2 == 1 { -1.0 } else { 1.0 };
                    let (re, im) = (g[2 * half] * sign, g[2 * half + 1] * sign);
                    let v = cpu[z * n + x];
                    worst = worst.max(((re - v.re).powi(2) + (im - v.im).powi(2)).sqrt() / scale);
                }
            }
        }
    }
    worst
}

#[test]
fn gpu_fft_matches_rustfft_at_every_size() {
    let mut r = renderer();
    for q in Quality::ALL {
        let p = OceanParams { quality: q, ..params() };
        let e = gpu_vs_cpu(&mut r, &p, 2.5);
        println!("N = {}: max relative error {e:.2e}", fft_size(q));
        // f32 butterflies: measured 4e-7 (N = 64) to 6e-7 (N = 512) on lavapipe.
        assert!(e < 1e-5, "N = {}: GPU differs from rustfft by {e}", fft_size(q));
    }
}

/// The ocean transformed on the CPU (the default on a CPU adapter) gives the compute passes'
/// fields: the work buffers to f32 rounding, and the resolved displacement, slopes, Jacobian
/// and foam (half floats) over steps that carry the foam on, at every size.
#[test]
fn the_cpu_transform_gives_the_gpu_fields() {
    let mut r = renderer();
    for q in Quality::ALL {
        let p = OceanParams { quality: q, choppiness: 1.2, wind_speed: 14.0, ..params() };
        let mut runs = Vec::new();
        for on_cpu in [false, true] {
            r.passes.ocean.transform_on_cpu = on_cpu;
            let mut v = pavilion::render::View::new();
            for t in [2.0, 2.05, 2.1] {
                r.ocean_step(&mut v, &p, t).expect("ocean");
            }
            let work = r.passes.ocean.read_work(&r.device, &r.queue).expect("read");
            let taps: Vec<Vec<f32>> = (0..CASCADES)
                .flat_map(|c| ["displacement", "slope"].map(|k| format!("ocean.cascade{c}.{k}")))
                .map(|name| r.ocean_tap(&name).expect("tap").rgba)
                .collect();
            runs.push((work, taps));
        }
        let n = fft_size(q);
        let ((gpu_work, gpu_taps), (cpu_work, cpu_taps)) = (&runs[0], &runs[1]);
        for (g, c) in [(&gpu_work.0, &cpu_work.0), (&gpu_work.1, &cpu_work.1)] {
            let scale = g.iter().flatten().fold(0.0f32, |m, x| m.max(x.abs())).max(1e-12);
            let worst = g.iter().flatten().zip(c.iter().flatten()).fold(0.0f32, |m, (a, b)| m.max((a - b).abs())) / scale;
            println!("N = {n}: work buffers differ by {worst:.2e} of their largest value");
            assert!(worst < 1e-5, "N = {n}: the CPU transform differs from the GPU's by {worst}");
        }
        for (i, (g, c)) in gpu_taps.iter().zip(cpu_taps).enumerate() {
            assert_eq!(g.len(), c.len());
            let scale = g.iter().fold(0.0f32, |m, x| m.max(x.abs())).max(1.0);
            let worst = g.iter().zip(c).fold(0.0f32, |m, (a, b)| m.max((a - b).abs())) / scale;
            println!("N = {n}: field {i} (cascade {}, {}) differs by {worst:.2e}", i / 2, ["displacement", "slopes, Jacobian, foam"][i % 2]);
            // Half floats: a rounding step is 1e-3 of the value.
            assert!(worst < 4e-3, "N = {n}: resolved field {i} differs by {worst}");
        }
    }
}

#[test]
fn cpu_height_query_agrees_with_the_gpu_surface() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let p = OceanParams { quality: Quality::Low, choppiness: 1.0, ..params() };
    let t = 4.0;
    r.ocean_step(&mut v, &p, t).expect("ocean");
    // The GPU's displacement textures (half floats) as fields the CPU query can read.
    let disp = &r.ocean_fields().expect("ocean fields").displacement;
    let t = t + 36_000.0; // a morning's time of day: the loop keeps the phase precise
    let n = fft_size(p.quality);
    let cpu = OceanState::new(&p, n, t);
    // The same patches, every field then replaced by the GPU's.
    let mut gpu = OceanState::new(&p, n, t);
    let _ = disp;
    for c in 0..CASCADES {
        let img = r.ocean_tap(&format!("ocean.cascade{c}.displacement")).expect("tap").rgba;
        let f = &mut gpu.cascades[c].1;
        for i in 0..n * n {
            f.dx[i] = img[4 * i];
            f.height[i] = img[4 * i + 1];
            f.dz[i] = img[4 * i + 2];
        }
    }
    let amplitude = cpu.cascades.iter().map(|(_, f)| f.height.iter().fold(0.0f32, |m, h| m.max(h.abs()))).sum::<f32>();
    assert!(amplitude > 0.05, "waves at 9 m/s: {amplitude}");
    for (x, z) in [(0.0f32, 0.0f32), (3.3, -7.1), (-12.5, 4.25), (40.0, 40.0), (101.7, -55.2)] {
        let (hc, hg) = (cpu.height_at(x, z), gpu.height_at(x, z));
        assert!((hc - hg).abs() < 2e-3 * amplitude + 1e-3, "({x}, {z}): CPU {hc} GPU {hg}");
    }
}

#[test]
fn the_sea_is_flat_without_wind_and_finite_at_extremes() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let calm = OceanParams { wind_speed: 0.0, swell: 0.0, quality: Quality::Low, ..params() };
    r.ocean_step(&mut v, &calm, 3.0).expect("ocean");
    let (a, b) = r.passes.ocean.read_work(&r.device, &r.queue).expect("read");
    assert!(a.iter().chain(b.iter()).all(|v| v.iter().all(|x| *x == 0.0)), "no wind, no waves");
    for (what, p) in [
        ("wind 0.01", OceanParams { wind_speed: 0.01, ..params() }),
        ("wind 50", OceanParams { wind_speed: 50.0, ..params() }),
        ("wind 50 Phillips", OceanParams { wind_speed: 50.0, spectrum: pavilion::render::passes::ocean::SpectrumKind::Phillips, phillips_amplitude: 1.0, ..params() }),
        ("choppiness 2", OceanParams { choppiness: 2.0, wind_speed: 30.0, ..params() }),
        ("choppiness 0", OceanParams { choppiness: 0.0, ..params() }),
        ("fetch 0.1 km", OceanParams { fetch_km: 0.1, ..params() }),
        ("fetch 10000 km", OceanParams { fetch_km: 10000.0, wind_speed: 50.0, ..params() }),
        ("no small-wave cut", OceanParams { small_wave_cutoff_m: 0.0, ..params() }),
        ("huge small-wave cut", OceanParams { small_wave_cutoff_m: 10.0, ..params() }),
        ("Jonswap at 50", OceanParams { spectrum: pavilion::render::passes::ocean::SpectrumKind::Jonswap, wind_speed: 50.0, fetch_km: 10000.0, ..params() }),
        ("foam at its extremes", OceanParams { foam_threshold: 2.0, foam_gain: 100.0, foam_decay_s: 60.0, foam_plume_m: 0.1, wind_speed: 50.0, ..params() }),
        ("no foam", OceanParams { foam_threshold: -2.0, foam_gain: 0.0, foam_decay_s: 0.01, foam_plume_m: 1000.0, ..params() }),
    ] {
        let p = OceanParams { quality: Quality::Low, ..p };
        // Both transforms, in the compute passes and on the CPU.
        for on_cpu in [false, true] {
            r.passes.ocean.transform_on_cpu = on_cpu;
            let how = if on_cpu { "CPU" } else { "GPU" };
            r.ocean_step(&mut v, &p, 7.0).expect("ocean");
            let (a, b) = r.passes.ocean.read_work(&r.device, &r.queue).expect("read");
            assert!(a.iter().chain(b.iter()).all(|v| v.iter().all(|x| x.is_finite())), "{what} ({how}): non-finite ocean");
            r.ocean_step(&mut v, &p, 7.1).expect("ocean");
            for c in 0..CASCADES {
                let d = r.ocean_tap(&format!("ocean.cascade{c}.slope")).expect("tap").rgba;
                assert!(d.iter().all(|x| x.is_finite()), "{what} ({how}): non-finite slopes, Jacobian or foam in cascade {c}");
                assert!(d.iter().skip(3).step_by(4).all(|f| (0.0..=1.0).contains(f)), "{what} ({how}): foam outside 0-1 in cascade {c}");
            }
        }
    }
}

/// The sea as simulated, measured as `ocean-stats` does, against the observed laws: fully developed heights (Pierson–Moskowitz) and fetch-limited ones (JONSWAP)
/// within 35 %, slopes within 35 % of Cox–Munk, whitecaps within a factor of 2 of Monahan from
/// a light wind to a gale, whatever the surface's drawn choppiness.
#[test]
fn the_simulated_sea_follows_the_observed_laws() {
    use pavilion::measure::sea::{measure, Run};
    let mut r = renderer();
    // Shorter than the command's minute: the law is checked, not the last per cent.
    let run = Run { seconds: 12.0, settle_s: 12.0, dt: 1.0 / 20.0 };
    let open = OceanParams { wind_speed: 8.0, fetch_km: 10000.0, swell: 0.0, quality: Quality::Medium, ..params() };
    let mut whitecaps = Vec::new();
    for u in [4.0, 8.0, 16.0, 24.0] {
        let s = measure(&mut r, &OceanParams { wind_speed: u, ..open.clone() }, 0.04, run).expect("measure");
        let (rh, rm, rw) = s.ratios();
        println!("{}\n{}", pavilion::measure::sea::SeaStats::table_header(), s.table_row());
        assert!((s.laws.jonswap_hs_m - s.laws.pierson_moskowitz_hs_m).abs() < 1e-3 * s.laws.pierson_moskowitz_hs_m, "10000 km is fully developed");
        assert!((0.65..=1.35).contains(&rh), "{u} m/s: Hs {} m against Pierson–Moskowitz {} m", s.hs_m, s.laws.pierson_moskowitz_hs_m);
        assert!((0.65..=1.35).contains(&rm), "{u} m/s: mss {} against Cox–Munk {}", s.mss, s.laws.cox_munk_mss);
        assert!((0.5..=2.0).contains(&rw), "{u} m/s: whitecaps {} against Monahan {}", s.whitecap_fraction, s.laws.monahan_whitecap_fraction);
        // In a gale most of the slope is in the gravity–capillary range below the finest grid.
        if u <= 16.0 {
            assert!(s.mss_resolved > 0.3 * s.mss, "{u} m/s: most of the slope is simulated, not added ({} of {})", s.mss_resolved, s.mss);
        }
        whitecaps.push(s.whitecap_fraction);
    }
    assert!(whitecaps[2] > 4.0 * whitecaps[1], "whitecaps grow steeply with the wind: {whitecaps:?}");
    // How choppy the surface is drawn is a look: the sea breaks alike.
    let choppier = measure(&mut r, &OceanParams { choppiness: 1.3, ..open.clone() }, 0.04, run).expect("measure");
    let ratio = choppier.whitecap_fraction / whitecaps[1];
    assert!((0.98..=1.02).contains(&ratio), "choppiness 1.3 against 0.8 changed the whitecaps by {ratio}");
    // The lake: 8 km of fetch keeps a 12 m/s sea young and low.
    let lake = measure(&mut r, &OceanParams { wind_speed: 12.0, fetch_km: 8.0, ..open.clone() }, 0.04, Run { seconds: 4.0, settle_s: 0.0, ..run }).expect("measure");
    let (rh, _, _) = lake.ratios();
    assert!(lake.hs_m < 0.5 * lake.laws.pierson_moskowitz_hs_m, "fetch-limited: {} m", lake.hs_m);
    assert!((0.65..=1.35).contains(&rh), "fetch 8 km: Hs {} m against JONSWAP {} m", lake.hs_m, lake.laws.jonswap_hs_m);
}

/// The Frostbite translucency parameters change the water as documented: more scale, more glow
/// looking towards the light; zero thickness, none.
#[test]
fn subsurface_parameters_brighten_the_water_towards_the_light() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = pavilion::scene::Preset::load(common::repo().join("scenes/tests/ocean_breeze.ron")).expect("preset");
    let assets = pavilion::scene::load_assets(&lp).expect("assets");
    let s = r.upload_scene(&assets, &lp.preset);
    let mut p = lp.preset.clone();
    // Look towards the low sun, so the view term of the translucency is large.
    p.time.hour = 17.5;
    p.exposure.mode = pavilion::scene::preset::ExposureMode::Manual;
    p.exposure.ev100 = 13.0;
    let sun = pavilion::scene::sun::dir_to_sun(&p.time);
    p.camera.target = [sun.x * 10.0, 1.0, sun.z * 10.0];
    let mut mean_water = |r: &mut Renderer, p: &pavilion::scene::Preset| {
        v.restart();
        r.render_frame(&mut v, &s, p, 96, 54);
        let hdr = r.read_tap("lighting.hdr").expect("hdr");
        // The lower half of the frame is water.
        let half = hdr.rgba.len() / 2;
        let px = &hdr.rgba[half..];
        px.chunks(4).map(|c| c[1] as f64).sum::<f64>() / (px.len() / 4) as f64
    };
    p.passes.water.sss_thickness = 0.0;
    let none = mean_water(&mut r, &p);
    p.passes.water.sss_thickness = 2.0;
    p.passes.water.sss_scale = 2.0;
    let some = mean_water(&mut r, &p);
    p.passes.water.sss_scale = 10.0;
    let more = mean_water(&mut r, &p);
    println!("water green: thickness 0 {none:.4}, scale 2 {some:.4}, scale 10 {more:.4}");
    assert!(some > none && more > some * 1.02, "none {none} some {some} more {more}");
}
