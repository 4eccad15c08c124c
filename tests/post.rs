//! The post-processing, lantern and particle passes on the GPU: SSAO leaves open ground open
//! and darkens contacts, a pinhole depth of field is the identity, the particle simulation is
//! the same for the same seed, lanterns light the night and reuse their cube shadows, variance
//! shadows shade like PCF, and the flare appears only with a visible source.

mod common;

use pavilion::render::Renderer;
use pavilion::scene::{self, Preset, Quality};

fn renderer() -> Renderer {
    Renderer::new(common::gpu(), &common::shaders()).expect("renderer")
}

fn preset(rel: &str) -> scene::LoadedPreset {
    Preset::load(common::repo().join(rel)).unwrap_or_else(|e| panic!("{e:?}"))
}

fn upload(r: &Renderer, lp: &scene::LoadedPreset) -> pavilion::render::scene_gpu::GpuScene {
    r.upload_scene(&scene::load_assets(lp).unwrap_or_else(|e| panic!("{e}")), &lp.preset)
}

fn channel_mean(t: &pavilion::render::taps::TapImage, c: usize) -> f64 {
    t.rgba.chunks(4).map(|p| p[c] as f64).sum::<f64>() / (t.rgba.len() / 4) as f64
}

/// Open flat water seen at a grazing angle is unoccluded by both methods (GTAO's integral is
/// exactly 1 there; what remains is pixel-centre depth noise), while the pavilion occludes.
#[test]
fn ssao_keeps_open_ground_open_and_darkens_contacts() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/tests/pavilion_afternoon.ron");
    let s = upload(&r, &lp);
    let mut p = lp.preset.clone();
    p.passes.ssao.enabled = true;
    // Only the sea plane, looked at from 2 m above it.
    let mut flat = p.clone();
    flat.camera.position = [90.0, 2.0, 40.0];
    flat.camera.target = [90.0, 0.0, 10.0];
    for q in Quality::ALL {
        flat.passes.ssao.quality = q;
        let report = r.render_frame(&mut v, &s, &flat, 96, 54);
        assert!(report.ran().contains(&"ssao"), "{q:?}: {:?}", report.passes);
        let raw = r.read_tap("ssao.raw").expect("raw");
        let lowest = raw.rgba.chunks(4).map(|c| c[0]).fold(1.0f32, f32::min);
        let mean = channel_mean(&raw, 0);
        // Depths are compared at pixel centres, so grazing water keeps a trace of noise.
        assert!(mean > 0.98 && lowest > 0.85, "{q:?}: open water occluded to a mean of {mean}, down to {lowest}");
    }
    for q in [Quality::Low, Quality::High, Quality::Reference] {
        p.passes.ssao.quality = q;
        r.render_frame(&mut v, &s, &p, 128, 72);
        let ao = r.read_tap("ssao.blurred").expect("blurred");
        let dark = ao.rgba.chunks(4).filter(|c| c[0] < 0.9).count();
        assert!(dark > 20, "{q:?}: only {dark} pixels occluded below 0.9 around the pavilion");
        assert!(ao.first_non_finite().is_none());
    }
    // Off: nothing recorded, and the tap says so.
    p.passes.ssao.enabled = false;
    let report = r.render_frame(&mut v, &s, &p, 64, 36);
    assert!(!report.ran().contains(&"ssao"));
    assert!(r.read_tap("ssao.raw").is_err());
}

/// Traced at half resolution and brought up by the depth-aware upsample, the occlusion stays
/// close to the one traced at every pixel; Reference traces every pixel whatever the setting;
/// the blur's extremes stay finite and within 0-1.
#[test]
fn ssao_at_half_resolution_stays_close_to_every_pixel() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/tests/pavilion_afternoon.ron");
    let s = upload(&r, &lp);
    let mut p = lp.preset.clone();
    (p.passes.ssao.enabled, p.passes.ssao.quality) = (true, Quality::High);
    let (w, h) = (192usize, 108usize);
    // (traced size, the visibility lighting reads)
    let mut ao = |p: &Preset| {
        r.render_frame(&mut v, &s, p, w as u32, h as u32);
        let raw = r.read_tap("ssao.raw").expect("raw");
        let blurred = r.read_tap("ssao.blurred").expect("blurred");
        assert!(blurred.first_non_finite().is_none());
        let r0 = |t: pavilion::render::taps::TapImage| t.rgba.chunks(4).map(|c| c[0]).collect::<Vec<f32>>();
        ((raw.width as usize, raw.height as usize), r0(blurred))
    };
    p.passes.ssao.half_resolution = false;
    let (full_size, full) = ao(&p);
    p.passes.ssao.half_resolution = true;
    let (half_size, half) = ao(&p);
    assert_eq!((full_size, half_size), ((w, h), (w / 2, h / 2)), "the traced texels");
    let mean_diff = full.iter().zip(&half).map(|(a, b)| (a - b).abs() as f64).sum::<f64>() / full.len() as f64;
    assert!(mean_diff < 0.02, "half resolution differs by {mean_diff} on average");
    let dark = |v: &[f32]| v.iter().filter(|&&a| a < 0.9).count() as f64;
    let ratio = dark(&half) / dark(&full).max(1.0);
    assert!(dark(&full) > 20.0 && (0.6..1.6).contains(&ratio), "occluded pixels: {} at full, {} at half", dark(&full), dark(&half));
    for blur in [0, 1, 4] {
        p.passes.ssao.blur_radius_px = blur;
        let (_, v) = ao(&p);
        assert!(v.iter().all(|a| (0.0..=1.0).contains(a)), "blur {blur}: visibility outside 0-1");
    }
    p.passes.ssao.quality = Quality::Reference;
    assert_eq!(ao(&p).0, (w, h), "Reference traces every pixel");
}

/// An aperture shrunk to a pinhole blurs nothing: the frame is bit-identical to one without
/// depth of field. A wide aperture on a long lens focused near does blur.
#[test]
fn dof_with_a_pinhole_is_the_identity() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/tests/pavilion_afternoon.ron");
    let s = upload(&r, &lp);
    let p = lp.preset.clone();
    r.render_frame(&mut v, &s, &p, 96, 54);
    let without = r.final_image().expect("image").rgba;
    for q in Quality::ALL {
        let mut d = p.clone();
        d.passes.dof.enabled = true;
        d.passes.dof.quality = q;
        d.passes.dof.f_stop = 10000.0;
        let report = r.render_frame(&mut v, &s, &d, 96, 54);
        assert!(report.ran().contains(&"dof"));
        assert_eq!(r.final_image().expect("image").rgba, without, "{q:?}: a pinhole changed the image");
        // An 85 mm lens (the view's 45° would be a 29 mm one, too short to blur much here).
        (d.passes.dof.f_stop, d.passes.dof.focus_distance_m, d.passes.dof.focal_length_mm) = (1.4, 3.0, 85.0);
        r.render_frame(&mut v, &s, &d, 96, 54);
        let blurred = r.final_image().expect("image").rgba;
        let changed = blurred.iter().zip(&without).filter(|(a, b)| (*a - *b).abs() > 1e-3).count();
        assert!(changed > without.len() / 20, "{q:?}: f/1.4 focused at 3 m changed only {changed} values");
        let coc = r.read_tap("dof.coc").expect("coc");
        assert!(coc.first_non_finite().is_none());
        assert!(coc.rgba.chunks(4).all(|c| c[0].abs() <= d.passes.dof.max_coc_px + 1e-3));
    }
}

/// The same seed gives the same particles after the same frames; another seed does not.
#[test]
fn particle_simulation_is_deterministic_for_a_seed() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/tests/lanterns_night.ron");
    let s = upload(&r, &lp);
    let mut p = lp.preset.clone();
    p.passes.particles.snow = true;
    p.passes.particles.snow_count = 2000;
    let mut run = |r: &mut Renderer, p: &Preset| {
        v.restart();
        for _ in 0..3 {
            let report = r.render_frame(&mut v, &s, p, 64, 36);
            assert!(report.ran().contains(&"particles"), "{:?}", report.passes);
        }
        r.particle_state().expect("particles")
    };
    let a = run(&mut r, &p);
    let b = run(&mut r, &p);
    assert_eq!(a.len(), (2000 + 4 * p.passes.particles.fire_count as usize) * 12);
    assert!(a == b, "two runs with seed {} differ", p.passes.particles.seed);
    assert!(a.iter().all(|x| x.is_finite()));
    p.passes.particles.seed += 1;
    let c = run(&mut r, &p);
    assert!(a != c, "a different seed gave the same particles");
    // The flakes stay in their box around the camera and above the water.
    let cam = p.camera.position;
    for k in 0..2000 {
        let pos = &a[k * 12..k * 12 + 3];
        assert!((pos[0] - cam[0]).abs() <= p.passes.particles.snow_radius_m + 0.1 && pos[1] > -1.0, "flake {k} at {pos:?}");
    }
}

/// Rain falls at a drop's terminal speed (Gunn and Kinzer's measurements, as Atlas et al. fit
/// them) carried by the wind, and is drawn as rain, not snow.
#[test]
fn rain_falls_at_its_terminal_speed_with_the_wind() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/tests/lanterns_night.ron");
    let s = upload(&r, &lp);
    let mut p = lp.preset.clone();
    let pp = &mut p.passes.particles;
    (pp.enabled, pp.rain, pp.rain_count, pp.drop_diameter_mm, pp.wind, pp.fire) = (true, true, 3000, 2.0, [5.0, 0.0, -3.0], false);
    for _ in 0..3 {
        let report = r.render_frame(&mut v, &s, &p, 64, 36);
        assert!(report.ran().contains(&"particles"), "{:?}", report.passes);
    }
    let state = r.particle_state().expect("particles");
    assert_eq!(state.len(), 3000 * 12);
    // Gunn and Kinzer measured 6.49 m/s for a 2.0 mm drop.
    for (k, d) in state.chunks(12).enumerate() {
        let (vel, kind) = (&d[4..7], d[9].to_bits());
        assert_eq!(kind, 2, "drop {k} is not rain");
        assert!((vel[1] + 6.49).abs() < 0.1 && (vel[0] - 5.0).abs() < 1e-3 && (vel[2] + 3.0).abs() < 1e-3, "drop {k} falls at {vel:?}");
    }
}

/// Spray is torn from the gale's whitecaps: none below the onset wind, more the harder it blows,
/// and what flies is carried along the wind at about the log profile's speed near the water.
#[test]
fn spray_flies_from_the_whitecaps_along_the_wind() {
    let mut r = renderer();
    let lp = preset("scenes/storm.ron");
    let s = upload(&r, &lp);
    let mut airborne = |wind: f32| {
        let mut v = pavilion::render::View::new();
        let mut p = lp.preset.clone();
        p.passes.ocean.wind_speed = wind;
        let pp = &mut p.passes.particles;
        (pp.enabled, pp.rain, pp.snow, pp.fire, pp.spray, pp.spray_count) = (true, false, false, false, true, 4000);
        for _ in 0..2 {
            let report = r.render_frame(&mut v, &s, &p, 64, 36);
            assert!(report.ran().contains(&"particles"), "{:?}", report.passes);
        }
        let state = r.particle_state().expect("particles");
        assert_eq!(state.len(), 4000 * 12);
        let (dir, u10) = r.ocean_fields().expect("ocean").wind;
        let flying: Vec<&[f32]> = state.chunks(12).filter(|d| d[9].to_bits() == 3 && d[11].to_bits() == 1).collect();
        for d in &flying {
            assert!(d[0..7].iter().all(|x| x.is_finite()) && d[1] > -20.0, "a spray drop at {:?}", &d[0..7]);
        }
        (flying.iter().map(|d| [d[4], d[5], d[6]]).collect::<Vec<_>>(), dir, u10)
    };
    let (calm, _, _) = airborne(6.0);
    assert!(calm.is_empty(), "{} drops fly below the 9 m/s onset", calm.len());
    let (fresh, _, _) = airborne(14.0);
    let (gale, dir, u10) = airborne(24.0);
    println!("airborne spray: {} of 4000 at 14 m/s, {} at 24 m/s", fresh.len(), gale.len());
    assert!(gale.len() > 200 && gale.len() > fresh.len(), "spray does not grow with the gale: {} at 14 m/s, {} at 24", fresh.len(), gale.len());
    let n = gale.len() as f32;
    let mean = gale.iter().fold([0.0f32; 2], |m, v| [m[0] + v[0] / n, m[1] + v[2] / n]);
    let speed = (mean[0] * mean[0] + mean[1] * mean[1]).sqrt();
    let along = (mean[0] * dir[0] + mean[1] * dir[1]) / speed.max(1e-6);
    println!("spray moves at {speed:.1} m/s, {along:.3} of it along the wind of {u10} m/s");
    assert!(along > 0.97, "spray does not stream along the wind: cos {along}");
    // Within a few metres of the water the log profile blows at 0.6-0.9 of U10.
    assert!(speed > 0.45 * u10 && speed < u10, "spray moves at {speed} m/s in a {u10} m/s wind");
}

/// At night the lanterns light what is around them; at noon they are out and record nothing.
/// Their cube shadows are rendered once and reused while nothing moves.
#[test]
fn lanterns_light_the_night_and_reuse_their_shadows() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/tests/lanterns_night.ron");
    let s = upload(&r, &lp);
    let mut p = lp.preset.clone();
    p.passes.particles.enabled = false;
    let report = r.render_frame(&mut v, &s, &p, 96, 54);
    assert!(report.ran().contains(&"lanterns"), "{:?}", report.passes);
    let lit = channel_mean(&r.read_tap("lighting.hdr").expect("hdr"), 0);
    let renders = r.passes.lanterns.renders;
    assert_eq!(renders, 6 * p.passes.lanterns.positions.len() as u32);
    r.render_frame(&mut v, &s, &p, 96, 54);
    assert_eq!(r.passes.lanterns.renders, renders, "unchanged lanterns re-rendered their shadows");
    let face = r.read_tap("lanterns.face3").expect("the floor below the first lantern");
    assert!(face.rgba.chunks(4).any(|c| c[0] < 1.0), "the -Y face sees no geometry");
    let mut moved = p.clone();
    moved.passes.lanterns.positions[0][1] += 0.5;
    r.render_frame(&mut v, &s, &moved, 96, 54);
    assert!(r.passes.lanterns.renders > renders, "a moved lantern kept its old shadows");
    let mut off = p.clone();
    off.passes.lanterns.enabled = false;
    r.render_frame(&mut v, &s, &off, 96, 54);
    let dark = channel_mean(&r.read_tap("lighting.hdr").expect("hdr"), 0);
    assert!(lit > dark * 1.5, "lanterns brightened the night only from {dark} to {lit}");
    let mut noon = p.clone();
    noon.time.hour = 12.0;
    let report = r.render_frame(&mut v, &s, &noon, 64, 36);
    assert!(!report.ran().contains(&"lanterns"));
}

/// VSM and EVSM shade the material spheres' ground like PCF does on average (within 15 % of
/// the frame's mean), stay finite, and do not leave the spheres' shadows lit. They are drawn by
/// the lighting's variance pipeline (the PCF one holds no moments' code), so their frames
/// differ from PCF's, and going back to PCF gives its frame again.
#[test]
fn variance_shadows_shade_like_pcf() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/tests/spheres_noon.ron");
    let s = upload(&r, &lp);
    let mut p = lp.preset.clone();
    r.render_frame(&mut v, &s, &p, 128, 72);
    let pcf_hdr = r.read_tap("lighting.hdr").expect("hdr");
    let pcf = channel_mean(&pcf_hdr, 1);
    p.passes.shadows.enabled = false;
    r.render_frame(&mut v, &s, &p, 128, 72);
    let unshadowed = channel_mean(&r.read_tap("lighting.hdr").expect("hdr"), 1);
    p.passes.shadows.enabled = true;
    for filter in [pavilion::render::passes::ShadowFilter::Vsm, pavilion::render::passes::ShadowFilter::Evsm] {
        p.passes.shadows.filter = filter;
        r.render_frame(&mut v, &s, &p, 128, 72);
        let hdr = r.read_tap("lighting.hdr").expect("hdr");
        assert!(hdr.first_non_finite().is_none());
        let m = channel_mean(&hdr, 1);
        assert!((m - pcf).abs() / pcf < 0.15, "{filter:?}: mean {m} vs PCF {pcf}");
        assert!(m < unshadowed * 0.99, "{filter:?}: as bright as without shadows ({m} vs {unshadowed})");
        assert!(hdr.rgba != pcf_hdr.rgba, "{filter:?}: the frame is PCF's");
    }
    p.passes.shadows.filter = pavilion::render::passes::ShadowFilter::Pcf;
    v.restart();
    r.render_frame(&mut v, &s, &p, 128, 72);
    let again = r.read_tap("lighting.hdr").expect("hdr");
    assert!(again.rgba == pcf_hdr.rgba, "PCF after the variance filters differs from PCF before");
}

/// The flare adds light only when its source is visible: with the sun behind the camera, or
/// hidden behind the pavilion's drum, the frame is unchanged; looking at it the frame brightens,
/// and behind a full overcast it adds almost nothing.
#[test]
fn flare_needs_a_visible_source() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/tests/pavilion_afternoon.ron");
    let s = upload(&r, &lp);
    let mut p = lp.preset.clone();
    let sun = pavilion::render::frame::FrameSetup::new(&p, 64, 36).dir_to_sun;
    // Cases: (camera, looking along the sun or away, whether the flare should show).
    let open = glam::Vec3::new(30.0, 3.0, 30.0);
    // 15 m from the drum (1.95 m half-width at 6.7 m) on the far side from the sun.
    let behind = glam::Vec3::new(0.0, 6.7, 0.0) - sun * 15.0;
    for (c, sign, expect_change) in [(open, -1.0, false), (behind, 1.0, false), (open, 1.0, true)] {
        p.camera.position = c.to_array();
        p.camera.target = (c + sun * sign * 10.0).to_array();
        p.passes.flare.enabled = false;
        r.render_frame(&mut v, &s, &p, 96, 54);
        let before = channel_mean(&r.read_tap("lighting.hdr").expect("hdr"), 1);
        p.passes.flare.enabled = true;
        let report = r.render_frame(&mut v, &s, &p, 96, 54);
        assert!(report.ran().contains(&"flare"));
        let after = channel_mean(&r.read_tap("lighting.hdr").expect("hdr"), 1);
        if expect_change {
            // The frame is mostly the bright aureole of a 20° sun through the day's aerosol, so
            // the ghosts' share of the mean is small; where the flare must not show it is exactly 0.
            assert!(after > before * 1.0002, "looking at the sun the flare added nothing ({before} -> {after})");
            // The same view under a thick, full cloud deck: the clouds' transmittance hides the
            // sun. Compared as radiance (cd/m²), not pre-exposed: the dark deck is exposed brighter.
            let radiance = |x: f64, ev100: f32| x / pavilion::render::frame::pre_exposure(ev100) as f64;
            let clear_gain = radiance(after - before, report.ev100);
            let mut overcast = p.clone();
            let c = &mut overcast.passes.clouds;
            (c.enabled, c.coverage, c.density, c.quality) = (true, 1.0, 0.1, Quality::High);
            overcast.passes.flare.enabled = false;
            r.render_frame(&mut v, &s, &overcast, 96, 54);
            let dim = channel_mean(&r.read_tap("lighting.hdr").expect("hdr"), 1);
            overcast.passes.flare.enabled = true;
            let under = r.render_frame(&mut v, &s, &overcast, 96, 54);
            let gain = radiance(channel_mean(&r.read_tap("lighting.hdr").expect("hdr"), 1) - dim, under.ev100);
            assert!(gain < clear_gain * 0.05, "behind the clouds the flare added {gain}, in clear sky {clear_gain}");
        } else {
            assert_eq!(after, before, "the sun out of view or behind the pavilion still flared (camera {c}, sign {sign})");
        }
    }
}

/// The gather keeps a blurred background off what is in focus: with a long lens focused on the
/// spheres, the pixels whose circle of confusion is under a quarter pixel stay (99 % within 2 %,
/// all within 10 %) as they are without depth of field, while the out-of-focus ground changes.
#[test]
fn dof_keeps_the_blurred_background_off_sharp_pixels() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/tests/spheres_noon.ron");
    let s = upload(&r, &lp);
    let mut p = lp.preset.clone();
    r.render_frame(&mut v, &s, &p, 192, 108);
    let sharp = r.read_tap("lighting.hdr").expect("hdr");
    let focus = glam::Vec3::from(p.camera.position).distance(glam::Vec3::new(0.0, 0.5, 0.0));
    (p.passes.dof.enabled, p.passes.dof.f_stop, p.passes.dof.focal_length_mm, p.passes.dof.focus_distance_m) = (true, 1.4, 135.0, focus);
    for q in [Quality::Medium, Quality::High, Quality::Reference] {
        p.passes.dof.quality = q;
        r.render_frame(&mut v, &s, &p, 192, 108);
        let blurred = r.read_tap("lighting.hdr").expect("hdr");
        let coc = r.read_tap("dof.coc").expect("coc");
        let (mut in_focus, mut changed_far, mut moved, mut worst) = (0, 0, 0, 0.0f32);
        for (i, c) in coc.rgba.chunks(4).enumerate() {
            let (a, b) = (&sharp.rgba[i * 4..i * 4 + 3], &blurred.rgba[i * 4..i * 4 + 3]);
            let diff = a.iter().zip(b).map(|(x, y)| (x - y).abs() / x.abs().max(1e-3)).fold(0.0f32, f32::max);
            if c[0].abs() < 0.25 {
                in_focus += 1;
                moved += (diff > 0.02) as usize;
                worst = worst.max(diff);
            } else if c[0].abs() > 1.0 && diff > 0.005 {
                changed_far += 1;
            }
        }
        assert!(in_focus > 200 && changed_far > 200, "{q:?}: {in_focus} pixels in focus, {changed_far} blurred");
        // Where a blurred nearer surface legitimately spreads over the focus plane's edge, a
        // few pixels move a little; a background leak would move many, by far more.
        assert!(moved * 100 <= in_focus && worst < 0.1, "{q:?}: {moved} of {in_focus} in-focus pixels changed by over 2 %, the worst by {:.1} %", worst * 100.0);
    }
}
