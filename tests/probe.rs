//! The expression probe: a named `let` or `var` of a pass shader over the whole screen, done on
//! naga's IR, checked against the CPU's own values of the same quantities.

mod common;

use glam::Vec3;
use pavilion::render::{Renderer, View};
use pavilion::scene::{self, LoadedPreset, Preset};
use pavilion::shader::probe::ProbeSpec;

const W: u32 = 96;
const H: u32 = 54;

fn spheres() -> LoadedPreset {
    Preset::load(common::repo().join("scenes/tests/spheres_noon.ron")).expect("preset")
}

fn spec(s: &str) -> ProbeSpec {
    s.parse().unwrap_or_else(|e| panic!("{s}: {e}"))
}

/// Renders the preset with `probe` shown; returns the probe tap.
fn probed(r: &mut Renderer, lp: &LoadedPreset, probe: &str) -> pavilion::render::taps::TapImage {
    r.set_probe(Some(spec(probe))).unwrap_or_else(|e| panic!("{probe}: {e}"));
    let s = r.upload_scene(&scene::load_assets(lp).expect("assets"), &lp.preset);
    r.render_frame(&mut View::new(), &s, &lp.preset, W, H);
    r.read_tap("probe").expect("probe tap")
}

/// The G-buffer's normals of the preset (unprobed), per pixel; None where there is no surface.
fn normals(r: &mut Renderer, lp: &LoadedPreset) -> Vec<Option<Vec3>> {
    r.set_probe(None).expect("no probe");
    let s = r.upload_scene(&scene::load_assets(lp).expect("assets"), &lp.preset);
    r.render_frame(&mut View::new(), &s, &lp.preset, W, H);
    let n = r.read_tap("gbuffer.normal").expect("normals");
    n.rgba.chunks(4).map(|c| Vec3::new(c[0], c[1], c[2])).map(|v| (v.length() > 0.5).then(|| v.normalize())).collect()
}

#[test]
fn n_dot_l_matches_the_cpu_from_the_gbuffer_and_the_sun() {
    let lp = spheres();
    let mut r = Renderer::new(common::gpu(), &common::shaders()).expect("renderer");
    let ns = normals(&mut r, &lp);
    let l = pavilion::scene::sun::dir_to_sun(&lp.preset.time);
    let by_name = probed(&mut r, &lp, "passes/lighting.wgsl:n_dot_l");
    assert_eq!((by_name.width, by_name.height), (W, H));
    let mut checked = 0;
    for (i, n) in ns.iter().enumerate() {
        let Some(n) = n else { continue };
        let gpu = &by_name.rgba[i * 4..i * 4 + 4];
        let cpu = n.dot(l);
        assert!((gpu[0] - cpu).abs() < 0.01, "pixel {i}: probe {} against N·L {cpu}", gpu[0]);
        assert!(gpu[0] == gpu[1] && gpu[1] == gpu[2] && gpu[3] == 1.0, "a scalar shows grey: {gpu:?}");
        checked += 1;
    }
    assert!(checked > (W * H / 4) as usize, "only {checked} surface pixels");
    // The line that declares it gives the same image, as does naming its function.
    let src = std::fs::read_to_string(common::shaders().join("passes/lighting.wgsl")).expect("lighting");
    let line = src.lines().position(|l| l.contains("let n_dot_l")).expect("declared") + 1;
    assert_eq!(probed(&mut r, &lp, &format!("passes/lighting.wgsl:{line}")).rgba, by_name.rgba);
    assert_eq!(probed(&mut r, &lp, "passes/lighting.wgsl:shade/n_dot_l").rgba, by_name.rgba);
    // A preset that filters its shadows by variance is lit through the shader's other entry
    // point (`fs_variance`); the probe shows through that one as well.
    let mut vsm = lp.clone();
    vsm.preset.passes.shadows.filter = pavilion::render::passes::ShadowFilter::Vsm;
    assert_eq!(probed(&mut r, &vsm, "passes/lighting.wgsl:n_dot_l").rgba, by_name.rgba);
    // A vector keeps its components: the normal the lighting used.
    let n_tap = probed(&mut r, &lp, "passes/lighting.wgsl:shade/n");
    for (i, n) in ns.iter().enumerate() {
        if let Some(n) = n {
            let g = Vec3::new(n_tap.rgba[i * 4], n_tap.rgba[i * 4 + 1], n_tap.rgba[i * 4 + 2]);
            assert!((g - *n).length() < 0.01, "pixel {i}: {g} against {n}");
        }
    }
    // Switching the probe off gives the frame back.
    r.set_probe(None).expect("off");
    assert!(r.read_tap("probe").is_err());
}

#[test]
fn vars_booleans_and_compute_shaders_are_probed_too() {
    let shaders = common::shader_copy();
    let lighting = shaders.path().join("passes/lighting.wgsl");
    let src = std::fs::read_to_string(&lighting).expect("lighting");
    let src = src.replacen("    let n_dot_l = dot(n, l);\n", "    let n_dot_l = dot(n, l);\n    let lit = n_dot_l > 0.0;\n    var steps = 0u;\n    for (var i = 0; i < 3; i++) { steps += 2u; }\n", 1);
    std::fs::write(&lighting, src).expect("write");
    let lp = spheres();
    let mut r = Renderer::new(common::gpu(), shaders.path()).expect("renderer");
    let ns = normals(&mut r, &lp);
    let l = pavilion::scene::sun::dir_to_sun(&lp.preset.time);
    let lit = probed(&mut r, &lp, "passes/lighting.wgsl:lit");
    let steps = probed(&mut r, &lp, "passes/lighting.wgsl:steps");
    for (i, n) in ns.iter().enumerate() {
        let Some(n) = n else { continue };
        let cpu = n.dot(l);
        if cpu.abs() > 0.01 {
            assert_eq!(lit.rgba[i * 4], if cpu > 0.0 { 1.0 } else { 0.0 }, "pixel {i}: N·L {cpu}");
        }
        // The var's last stored value, after the loop.
        assert_eq!(steps.rgba[i * 4], 6.0, "pixel {i}");
    }
    // A compute shader: the transmittance LUT's texel coordinates, where it stores its texels.
    let uv = probed(&mut r, &lp, "passes/sky_transmittance.wgsl:uv");
    let (w, h) = (uv.width as usize, uv.height as usize);
    for (x, y) in [(0, 0), (w / 2, h / 3), (w - 1, h - 1)] {
        let t = &uv.rgba[(y * w + x) * 4..(y * w + x) * 4 + 4];
        let want = [(x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32, 0.0, 1.0];
        for c in 0..4 {
            assert!((t[c] - want[c]).abs() < 2e-3, "texel ({x}, {y}): {t:?} against {want:?}");
        }
    }
}

#[test]
fn what_cannot_be_probed_is_named() {
    let mut r = Renderer::new(common::gpu(), &common::shaders()).expect("renderer");
    let cases = [
        ("passes/lighting.wgsl:no_such_name", "no `let` or `var` named `no_such_name`"),
        ("passes/lighting.wgsl:no_such_fn/n_dot_l", "no function `no_such_fn` among those `fs_main` runs"),
        // The vertex stage runs it, the fragment shader the probe writes through does not.
        ("passes/water.wgsl:segments", "not in a function that `fs_main` runs"),
        ("passes/lighting.wgsl:1", "declares no `let` or `var`"),
        ("passes/nothing.wgsl:x", "not a pass shader"),
        ("lib/brdf.wgsl:x", "not a pass shader"),
    ];
    for (probe, expected) in cases {
        let e = r.set_probe(Some(spec(probe))).expect_err(probe);
        assert!(e.contains(expected), "{probe}: {e}");
        // The pipelines are as they were.
        assert!(r.pipeline_errors().is_empty(), "{probe}: {:?}", r.pipeline_errors());
    }
    assert!("passes/lighting.wgsl".parse::<ProbeSpec>().is_err());
    assert!("passes/lighting.wgsl:0".parse::<ProbeSpec>().is_err());
}
