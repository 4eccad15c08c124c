//! Image health: the GPU's counts of NaN/Inf, clipped and crushed pixels and its luminance
//! histogram agree with the same counts made on the CPU from the frame's own images.

mod common;

use pavilion::render::health::{ImageHealth, BINS, EV_MAX, EV_MIN};
use pavilion::render::{Renderer, View};
use pavilion::scene::{self, Preset};

fn render(r: &mut Renderer, preset: &Preset, lp: &scene::LoadedPreset) -> ImageHealth {
    let s = r.upload_scene(&scene::load_assets(lp).expect("assets"), preset);
    let report = r.render_frame(&mut View::new(), &s, preset, 160, 90);
    report.health.expect("every frame measures its health")
}

#[test]
fn the_gpu_counts_what_the_cpu_counts() {
    let lp = Preset::load(common::repo().join("scenes/tests/pavilion_afternoon.ron")).expect("preset");
    let mut r = Renderer::new(common::gpu(), &common::shaders()).expect("renderer");
    for ev in [0.0f32, 4.0, -6.0] {
        let mut p = lp.preset.clone();
        p.exposure.compensation_ev = ev;
        let h = render(&mut r, &p, &lp);
        let shown = r.final_image().expect("final").to_rgba8();
        let max = |c: &[u8]| c[0].max(c[1]).max(c[2]);
        let clipped = shown.chunks(4).filter(|c| max(c) == 255).count() as u32;
        let crushed = shown.chunks(4).filter(|c| max(c) == 0).count() as u32;
        assert_eq!((h.clipped, h.crushed), (clipped, crushed), "compensation {ev} EV");
        assert_eq!((h.nan, h.inf, h.pixels), (0, 0, 160 * 90));
        // The histogram from the HDR tap, binned the same way.
        let hdr = r.read_tap("lighting.hdr").expect("hdr");
        let mut cpu = vec![0u32; BINS];
        for c in hdr.rgba.chunks(4) {
            let l = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
            let t = ((l.max(1e-30).log2() - EV_MIN) / (EV_MAX - EV_MIN)).clamp(0.0, 0.999999);
            cpu[(t * BINS as f32) as usize] += 1;
        }
        let off: u32 = cpu.iter().zip(&h.histogram).map(|(a, b)| a.abs_diff(*b)).sum();
        assert!(off <= h.pixels / 100, "compensation {ev} EV: histograms differ by {off} pixels\n{cpu:?}\n{:?}", h.histogram);
        assert_eq!(h.histogram.iter().sum::<u32>(), h.pixels);
    }
    // More exposure clips more.
    let mut p = lp.preset.clone();
    p.exposure.compensation_ev = 4.0;
    let bright = render(&mut r, &p, &lp);
    p.exposure.compensation_ev = 0.0;
    let plain = render(&mut r, &p, &lp);
    assert!(bright.clipped > plain.clipped * 2 && bright.quantile_ev(0.5) > plain.quantile_ev(0.5), "{bright:?} {plain:?}");
}

#[test]
fn nan_and_inf_pixels_are_counted() {
    let shaders = common::shader_copy();
    let lighting = shaders.path().join("passes/lighting.wgsl");
    let src = std::fs::read_to_string(&lighting).expect("lighting");
    // The left ten columns NaN, the next ten infinite, wherever there is a surface.
    let broken = src.replacen(
        "return vec4<f32>(finite_rgb(color), 1.0);",
        "var out = finite_rgb(color);\n    if frag.x < 10.0 { out = vec3<f32>(bitcast<f32>(0x7fc00000u)); } else if frag.x < 20.0 { out = vec3<f32>(bitcast<f32>(0x7f800000u)); }\n    return vec4<f32>(out, 1.0);",
        1,
    );
    assert_ne!(broken, src);
    std::fs::write(&lighting, broken).expect("write");
    let lp = Preset::load(common::repo().join("scenes/tests/spheres_noon.ron")).expect("preset");
    let mut r = Renderer::new(common::gpu(), shaders.path()).expect("renderer");
    assert!(r.pipeline_errors().is_empty(), "{:?}", r.pipeline_errors());
    let h = render(&mut r, &lp.preset, &lp);
    let hdr = r.read_tap("lighting.hdr").expect("hdr");
    let nan = hdr.rgba.chunks(4).filter(|c| c[..3].iter().any(|v| v.is_nan())).count() as u32;
    let inf = hdr.rgba.chunks(4).filter(|c| !c[..3].iter().any(|v| v.is_nan()) && c[..3].iter().any(|v| v.is_infinite())).count() as u32;
    assert!(nan > 0 && inf > 0, "the test shader wrote {nan} NaN and {inf} Inf pixels");
    assert_eq!((h.nan, h.inf), (nan, inf));
    assert!(h.summary().starts_with(&format!("{nan} NaN, {inf} Inf")), "{}", h.summary());
}
