//! The water's reflection: a board standing in still water is mirrored about the waterline
//! (its image against the board itself, pixel for pixel) as bright as the Fresnel reflectance
//! of water at each angle; the mirror runs only on a calm sea.

mod common;

use pavilion::render::{Renderer, View};
use pavilion::scene::Preset;

const W: u32 = 640;
const H: u32 = 360;

/// Fresnel reflectance of water (n = 1.333), unpolarised, from the dielectric equations.
fn fresnel(cos_i: f64) -> f64 {
    let n = 1.333f64;
    let cos_t = (1.0 - (1.0 - cos_i * cos_i) / (n * n)).sqrt();
    let rs = (cos_i - n * cos_t) / (cos_i + n * cos_t);
    let rp = (n * cos_i - cos_t) / (n * cos_i + cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// The frame's luminance (pre-exposed HDR), and which passes ran.
fn render(r: &mut Renderer, p: &Preset, with_board: bool) -> (Vec<f64>, Vec<&'static str>) {
    let lp = Preset::load(common::repo().join("scenes/tests/mirror_still.ron")).expect("preset");
    let mut lp = lp;
    if !with_board {
        lp.preset.assets.clear();
    }
    let assets = pavilion::scene::load_assets(&lp).expect("assets");
    let s = r.upload_scene(&assets, p);
    let mut v = View::new();
    let report = r.render_frame(&mut v, &s, p, W, H);
    let hdr = r.read_tap("lighting.hdr").expect("hdr");
    let lum = hdr.rgba.chunks(4).map(|c| 0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64).collect();
    (lum, report.ran())
}

#[test]
fn still_water_mirrors_a_board_with_fresnel_strength() {
    let mut r = Renderer::new(common::gpu(), &common::shaders()).expect("renderer");
    let p = Preset::load(common::repo().join("scenes/tests/mirror_still.ron")).expect("preset").preset;
    let (with, ran) = render(&mut r, &p, true);
    assert!(ran.contains(&"reflection"), "the mirror must run on still water: {ran:?}");
    let (without, _) = render(&mut r, &p, false);
    // What the board adds: on itself, and in the water where its image lies.
    let delta: Vec<f64> = with.iter().zip(&without).map(|(a, b)| a - b).collect();
    let at = |x: usize, y: usize| delta[y * W as usize + x];

    // The level camera 1.5 m up, the board's face 19.9 m away, 4 m wide, from the water to 3 m:
    // its image about the waterline is the board flipped about the waterline's row.
    let f = (H as f64 / 2.0) / (p.camera.fov_deg as f64 / 2.0).to_radians().tan();
    let (cx, cy, d, eye) = (W as f64 / 2.0, H as f64 / 2.0, 19.9, 1.5);
    let row_of = |y_m: f64| cy - f * (y_m - eye) / d - 0.5;
    let water_row = row_of(0.0);
    let half_w = f * 2.0 / d;
    let (x0, x1) = ((cx - half_w + 4.0) as usize, (cx + half_w - 4.0) as usize);
    // Mirror offsets j: the board's row waterline - j against the water's waterline + j.
    let (j0, j1) = (4usize, (water_row - row_of(3.0) - 4.0) as usize);
    let w0 = water_row.round() as isize;
    let (mut direct, mut mirrored) = (Vec::new(), Vec::new());
    for j in j0..j1 {
        for x in x0..x1 {
            direct.push(at(x, (w0 - j as isize) as usize));
            mirrored.push(at(x, (w0 + j as isize) as usize));
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (ma, mb) = (mean(&direct), mean(&mirrored));
    let cov: f64 = direct.iter().zip(&mirrored).map(|(a, b)| (a - ma) * (b - mb)).sum();
    let var = |v: &[f64], m: f64| v.iter().map(|a| (a - m) * (a - m)).sum::<f64>();
    let corr = cov / (var(&direct, ma) * var(&mirrored, mb)).sqrt();
    println!("mirror image against the board: correlation {corr:.3} over {} pixels", direct.len());
    assert!(corr >= 0.8, "the reflection is not the board's mirror image: correlation {corr:.3}");

    // Brightness, band by band: the image's contrast over the board's own (white squares
    // against charcoal, inside the squares) is the reflectance at the angle the eye meets the
    // water there. Contrast, not level: the sky behind the board and the light scattered up
    // out of the water add the same to both kinds of square.
    let contrast = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        let q = v.len() / 4;
        mean(&v[v.len() - q..]) - mean(&v[..q])
    };
    let band = 6;
    let mut j = j0;
    while j + band <= j1 {
        let rows = j..j + band;
        let pixels = |sign: isize| rows.clone().flat_map(|k| (x0..x1).map(move |x| (x, (w0 + sign * k as isize) as usize))).map(|(x, y)| with[y * W as usize + x]).collect::<Vec<f64>>();
        let ratio = contrast(pixels(1)) / contrast(pixels(-1));
        // The rows' centre: the ray's depression below the horizon is the incidence's cosine.
        let row = w0 as f64 + (j as f64 + band as f64 / 2.0 - 0.5);
        let depression = ((row + 0.5 - cy) / f).atan();
        let expected = fresnel(depression.sin());
        println!("rows +{j}..+{}: depression {:.2}°, reflected/direct {ratio:.3}, Fresnel {expected:.3}", j + band, depression.to_degrees());
        assert!((ratio / expected - 1.0).abs() <= 0.15, "rows +{j}: the reflection is {ratio:.3} of the board, Fresnel says {expected:.3}");
        j += band;
    }
}

#[test]
fn the_mirror_leaves_out_what_it_cannot_see_without_a_pixel_changing() {
    let mut r = Renderer::new(common::gpu(), &common::shaders()).expect("renderer");
    let p = Preset::load(common::repo().join("scenes/tests/mirror_still.ron")).expect("preset").preset;
    let mirror = |r: &mut Renderer| {
        let (_, ran) = render(r, &p, true);
        assert!(ran.contains(&"reflection"), "{ran:?}");
        (r.read_tap("reflection.color").expect("tap").rgba, r.final_image().expect("final").rgba)
    };
    r.passes.reflection.cull = false;
    let whole = mirror(&mut r);
    r.passes.reflection.cull = true;
    let culled = mirror(&mut r);
    assert!(whole.0.iter().any(|x| *x > 0.0), "the mirror holds the board");
    assert!(whole == culled, "the clusters out of the mirrored view or under the water draw nothing");
}

#[test]
fn the_mirror_runs_only_on_a_calm_sea() {
    let mut r = Renderer::new(common::gpu(), &common::shaders()).expect("renderer");
    let mut p = Preset::load(common::repo().join("scenes/tests/mirror_still.ron")).expect("preset").preset;
    p.passes.ocean.wind_speed = p.passes.reflection.max_wind_m_s + 1.0;
    let (lum, ran) = render(&mut r, &p, true);
    assert!(!ran.contains(&"reflection") && ran.contains(&"water"), "{ran:?}");
    assert!(lum.iter().all(|x| x.is_finite()));
    p.passes.ocean.enabled = false;
    let (_, ran) = render(&mut r, &p, true);
    assert!(!ran.contains(&"reflection"), "no water, no mirror: {ran:?}");
}

#[test]
fn waves_wash_a_foam_line_against_what_stands_in_them() {
    let mut r = Renderer::new(common::gpu(), &common::shaders()).expect("renderer");
    let mut p = Preset::load(common::repo().join("scenes/tests/mirror_still.ron")).expect("preset").preset;
    // Closer, over a lake breeze: the board's foot in the waves.
    (p.camera.position, p.camera.target) = ([0.0, 1.5, 8.0], [0.0, 1.0, 0.0]);
    (p.passes.ocean.wind_speed, p.passes.ocean.fetch_km) = (6.0, 8.0);
    // Over a few moments of the waves: the line moves with them, and one moment may find the
    // water low against the board.
    let water_below_board = |r: &mut Renderer, p: &Preset| {
        (0..4)
            .map(|k| {
                let mut q = p.clone();
                q.time.hour += k as f32 * 0.9 / 3600.0;
                let (lum, _) = render(r, &q, true);
                // The board's columns, from its foot down across the water in front of it.
                let (x0, x1) = (W as usize / 2 - 60, W as usize / 2 + 60);
                let rows = (H as usize * 2 / 3)..(H as usize * 2 / 3 + 40);
                let px: Vec<f64> = rows.flat_map(|y| (x0..x1).map(move |x| (x, y))).map(|(x, y)| lum[y * W as usize + x]).collect();
                px.iter().sum::<f64>() / px.len() as f64
            })
            .sum::<f64>()
            / 4.0
    };
    p.passes.water.foam_line_m = 0.0;
    let without = water_below_board(&mut r, &p);
    p.passes.water.foam_line_m = 1.5;
    let with = water_below_board(&mut r, &p);
    println!("water at the board's foot: {without:.4} without the foam line, {with:.4} with it (Hs {:.2} m)", r.passes.ocean.hs_m);
    assert!(r.passes.ocean.hs_m > 0.1, "a 6 m/s breeze over 8 km raises waves");
    assert!(with > without * 1.05, "the foam line does not show: {without} -> {with}");
}

/// The sun's glitter on the open sea, seen from 3 m up towards the sun 30° up with the wind
/// blowing towards the sun or across: the spread σ of the slopes along the view that the
/// glitter shows (the slope density inverted from its radiance as Cox and Munk did from their
/// photographs), and the simulated sea's total mean square slope.
fn glitter_spread(r: &mut Renderer, wind: f32, across: bool) -> (f64, f64) {
    let lp = Preset::load(common::repo().join("scenes/tests/ocean_breeze.ron")).expect("preset");
    let mut p = lp.preset.clone();
    p.passes.ocean.wind_speed = wind;
    p.passes.ocean.swell = 0.0;
    (p.exposure.mode, p.exposure.ev100) = (pavilion::scene::preset::ExposureMode::Manual, 15.0);
    // The afternoon hour when the sun stands 30° up.
    let elevation = |p: &Preset| pavilion::scene::sun::dir_to_sun(&p.time).y.asin().to_degrees();
    let (mut a, mut b) = (12.0f32, 19.5f32);
    for _ in 0..40 {
        p.time.hour = 0.5 * (a + b);
        if elevation(&p) > 30.0 { a = p.time.hour } else { b = p.time.hour }
    }
    let sun = pavilion::scene::sun::dir_to_sun(&p.time);
    let e = (sun.y as f64).asin();
    // The wind blows towards the sun's bearing (clockwise from north, -Z), or across it.
    p.passes.ocean.wind_direction_deg = sun.x.atan2(-sun.z).to_degrees() + if across { 90.0 } else { 0.0 };
    // Towards the sun's azimuth, pitched 25° down, so the glitter's whole core is in the frame.
    let pitch = 25f64.to_radians();
    let flat = glam::Vec3::new(sun.x, 0.0, sun.z).normalize();
    p.camera.position = [0.0, 3.0, 0.0];
    let look = flat * (pitch.cos() as f32) - glam::Vec3::Y * (pitch.sin() as f32);
    p.camera.target = [look.x * 10.0, 3.0 + look.y * 10.0, look.z * 10.0];
    p.camera.fov_deg = 110.0;
    let (w, h) = (320u32, 320u32);
    let s = r.upload_scene(&pavilion::scene::load_assets(&lp).expect("assets"), &p);
    let f = (h as f64 / 2.0) / (p.camera.fov_deg as f64 / 2.0).to_radians().tan();
    // Each row: the mean over the columns about the sun's azimuth, over eight moments of the sea
    // (one realisation's few glints are a noisy sample of the slope density).
    let band = 48usize;
    let moments = 8;
    let mut rows = vec![0.0f64; h as usize];
    r.set_probe(Some("passes/water.wgsl:glint".parse().expect("probe"))).expect("probe");
    for k in 0..moments {
        let mut q = p.clone();
        q.time.hour += k as f32 * 1.7 / 3600.0;
        let mut v = View::new();
        r.render_frame(&mut v, &s, &q, w, h);
        // The glint alone: the water shader's own term, not the sky it also reflects.
        let hdr = r.read_tap("probe").expect("probe");
        for (y, row) in rows.iter_mut().enumerate() {
            *row += ((w as usize / 2 - band)..(w as usize / 2 + band)).map(|x| {
                let c = &hdr.rgba[(y * w as usize + x) * 4..][..3];
                0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64
            }).sum::<f64>() / (2 * band * moments) as f64;
        }
    }
    r.set_probe(None).expect("no probe");
    // Cox and Munk's inversion: the glitter's radiance is E F(v·h) p(slope) / (4 cos⁴β cos θv),
    // so the slope density at a row is its radiance times cos⁴β cos θv over F; β is half the
    // angle between the eye's and the sun's directions from the vertical, cos θv = sin δ.
    let density: Vec<(f64, f64)> = rows.iter().enumerate().filter_map(|(y, &l)| {
        let d = pitch + ((y as f64 + 0.5 - h as f64 / 2.0) / f).atan();
        (d > 0.02).then(|| {
            let beta = (d - e) / 2.0;
            (beta.tan(), l * beta.cos().powi(4) * d.sin() / fresnel(((d + e) / 2.0).sin()))
        })
    }).collect();
    // The density's spread by its quartiles (robust to the sparkle of the resolved waves): a
    // Gaussian's interquartile range is 1.349 σ.
    let mass: Vec<(f64, f64)> = density.windows(2).map(|p| (0.5 * (p[0].0 + p[1].0), 0.5 * (p[0].1 + p[1].1) * (p[1].0 - p[0].0))).collect();
    let total: f64 = mass.iter().map(|m| m.1).sum();
    let quantile = |q: f64| {
        let mut acc = 0.0;
        mass.iter().find(|m| { acc += m.1; acc >= q * total }).map_or(f64::NAN, |m| m.0)
    };
    if std::env::var("GLITTER_DUMP").is_ok() {
        for r in &density { println!("prof {wind} {:.3} {:.4}", r.0, r.1); }
    }
    let sigma = (quantile(0.75) - quantile(0.25)) / 1.349;
    // What the renderer simulates: the cascades' slopes, those below them, the still surface's.
    let mss = r.passes.ocean.slopes.total() as f64 + (p.passes.water.roughness as f64).powi(2);
    (sigma, mss)
}

#[test]
fn the_glitter_spreads_as_the_slopes_do() {
    let mut r = Renderer::new(common::gpu(), &common::shaders()).expect("renderer");
    let mut spread = Vec::new();
    for wind in [3.0f32, 10.0] {
        let (up, mss) = glitter_spread(&mut r, wind, false);
        let (cross, _) = glitter_spread(&mut r, wind, true);
        // Upwind and crosswind variances add up to the total mean square slope.
        let seen = up * up + cross * cross;
        println!("{wind} m/s: the glitter's slopes spread {up:.3} along the wind, {cross:.3} across; σu² + σc² = {seen:.4}, the simulated sea's mss {mss:.4}");
        assert!((seen / mss - 1.0).abs() <= 0.35, "{wind} m/s: the glitter shows a mean square slope of {seen:.4}, the sea has {mss:.4}");
        assert!(up >= cross * 0.95, "{wind} m/s: the glitter should be longest along the wind ({up:.3} against {cross:.3} across)");
        spread.push((seen, mss));
    }
    let (grown, expected) = (spread[1].0 / spread[0].0, spread[1].1 / spread[0].1);
    assert!((grown / expected - 1.0).abs() <= 0.25, "the glitter's mss grew {grown:.2}× with the wind, the sea's {expected:.2}×");
}
