//! Rendering on the GPU (lavapipe in CI): golden images of the test presets, finite values in
//! every tap, the passes each preset runs, maps that reach the lighting, and pipelines that
//! survive broken shaders.

mod common;

use pavilion::capture::golden;
use pavilion::render::Renderer;
use pavilion::scene::{self, Preset};

fn renderer() -> Renderer {
    Renderer::new(common::gpu(), &common::shaders()).expect("renderer")
}

fn preset(rel: &str) -> scene::LoadedPreset {
    Preset::load(common::repo().join(rel)).unwrap_or_else(|e| panic!("{e:?}"))
}

fn assets_of(lp: &scene::LoadedPreset) -> scene::SceneAssets {
    scene::load_assets(lp).unwrap_or_else(|e| panic!("{e}"))
}

fn test_presets() -> Vec<std::path::PathBuf> {
    presets_in("scenes/tests")
}

/// Every tap the last frame has must read back, and be finite; every pass that ran and has
/// taps has at least one. Taps of passes that did not run (or cascades and mips beyond those
/// used) do not exist and are skipped.
fn finite_taps(r: &Renderer, report: &pavilion::render::FrameReport, context: &str) {
    let mut read = Vec::new();
    for name in Renderer::tap_names() {
        if !r.tap_exists(name) {
            continue;
        }
        let tap = r.read_tap(name).unwrap_or_else(|e| panic!("{context}: tap {name} exists but does not read: {e}"));
        if let Some((i, v)) = tap.first_non_finite() {
            let px = i / 4;
            panic!("{context}: tap {name} has {v} at pixel ({}, {})", px % tap.width as usize, px / tap.width as usize);
        }
        read.push(name);
    }
    for pass in pavilion::render::passes::PASSES.iter().filter(|p| report.ran().contains(&p.name) && !p.taps.is_empty()) {
        assert!(pass.taps.iter().any(|t| read.contains(t)), "{context}: {} ran but none of its taps could be read", pass.name);
    }
}

fn presets_in(dir: &str) -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(common::repo().join(dir))
        .expect("preset folder")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    v.sort();
    v
}

#[test]
fn test_presets_match_their_goldens() {
    let mut r = renderer();
    let out = common::repo().join("captures/out");
    let mut failures = Vec::new();
    for p in test_presets() {
        let name = p.file_stem().and_then(|s| s.to_str()).unwrap_or_default().to_owned();
        match golden::render_and_compare(&mut r, &p, &name, &common::repo().join("captures/golden"), &out) {
            Ok(c) => println!("{name}: FLIP mean {:.5}, failing {:.4}%", c.mean, c.failing_fraction * 100.0),
            Err(e) => failures.push(format!("{name}: {e}")),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_tap_of_every_test_preset_is_finite() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    for p in test_presets() {
        let lp = Preset::load(&p).expect("preset");
        let assets = scene::load_assets(&lp).expect("assets");
        let s = r.upload_scene(&assets, &lp.preset);
        let report = r.render_frame(&mut v, &s, &lp.preset, 96, 54);
        finite_taps(&r, &report, &p.display().to_string());
    }
    assert!(common::gpu().uncaptured_errors().is_empty(), "{:?}", common::gpu().uncaptured_errors());
}

/// The presets users open (`scenes/*.ron`), not only the golden ones: each renders, every tap
/// of its frame is finite, and every pass it skips says why.
#[test]
fn every_user_preset_renders_with_finite_taps() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let presets = presets_in("scenes");
    assert!(presets.len() >= 10, "scenes/ has {} presets", presets.len());
    for p in presets {
        v.restart();
        let lp = Preset::load(&p).unwrap_or_else(|e| panic!("{}: {e:?}", p.display()));
        let s = r.upload_scene(&assets_of(&lp), &lp.preset);
        let report = r.render_frame(&mut v, &s, &lp.preset, 64, 36);
        for skipped in report.passes.iter().filter(|x| !x.ran) {
            assert!(!skipped.reason.is_empty(), "{}: {} skipped without a reason", p.display(), skipped.name);
        }
        finite_taps(&r, &report, &p.display().to_string());
    }
    assert!(common::gpu().uncaptured_errors().is_empty(), "{:?}", common::gpu().uncaptured_errors());
}

#[test]
fn each_preset_runs_only_the_passes_it_needs() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let expect = [
        ("scenes/tests/sky_only.ron", vec!["environment", "gbuffer", "lighting", "sky", "tonemap"]),
        ("scenes/tests/night_still.ron", vec!["environment", "gbuffer", "lighting", "sky", "tonemap"]),
        ("scenes/tests/pavilion_afternoon.ron", vec!["environment", "shadows", "gbuffer", "lighting", "sky", "tonemap"]),
        ("scenes/tests/clouds_only.ron", vec!["environment", "gbuffer", "lighting", "sky", "clouds", "tonemap"]),
        // A 2 m/s dawn breeze is calm enough for the mirror.
        ("scenes/dawn.ron", vec!["environment", "ocean", "shadows", "gbuffer", "lighting", "reflection", "water", "sky", "clouds", "volumetrics", "tonemap"]),
        ("scenes/tests/ocean_breeze.ron", vec!["environment", "ocean", "gbuffer", "lighting", "water", "sky", "tonemap"]),
        ("scenes/tests/mirror_still.ron", vec!["environment", "ocean", "shadows", "gbuffer", "lighting", "reflection", "water", "sky", "tonemap"]),
    ];
    for (rel, want) in expect {
        let lp = preset(rel);
        let s = r.upload_scene(&assets_of(&lp), &lp.preset);
        let report = r.render_frame(&mut v, &s, &lp.preset, 64, 36);
        assert_eq!(report.ran(), want, "{rel}: {:?}", report.passes);
        for p in report.passes.iter().filter(|p| !p.ran) {
            assert!(!p.reason.is_empty(), "{rel}: {} skipped without a reason", p.name);
        }
    }
    let lp = preset("scenes/tests/sky_only.ron");
    let s = r.upload_scene(&assets_of(&lp), &lp.preset);
    r.render_frame(&mut v, &s, &lp.preset, 64, 36);
    assert!(r.read_tap("shadows.cascade0").is_err(), "a skipped pass has no taps");
    assert!(!r.tap_exists("shadows.cascade0") && r.tap_exists("gbuffer.normal"));
    let lp = preset("scenes/tests/pavilion_afternoon.ron");
    let s = r.upload_scene(&assets_of(&lp), &lp.preset);
    r.render_frame(&mut v, &s, &lp.preset, 64, 36);
    assert!(r.tap_exists("shadows.cascade2") && !r.tap_exists("shadows.cascade3"), "three cascades by default");
}

fn stddev(v: &[f32]) -> f32 {
    let n = v.len().max(1) as f32;
    let mean = v.iter().sum::<f32>() / n;
    (v.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / n).sqrt()
}

#[test]
fn the_lakeside_renders_a_varied_image() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/lakeside.ron");
    let s = r.upload_scene(&assets_of(&lp), &lp.preset);
    let report = r.render_frame(&mut v, &s, &lp.preset, 160, 90);
    // By day the torches are out: neither the lanterns nor their flames record anything.
    assert_eq!(report.ran(), vec!["environment", "ocean", "shadows", "gbuffer", "ssao", "lighting", "water", "sky", "clouds", "tonemap"]);
    let img = r.final_image().expect("final");
    let luma: Vec<f32> = img.rgba.chunks_exact(4).map(|c| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]).collect();
    let mean = luma.iter().sum::<f32>() / luma.len() as f32;
    assert!(mean > 0.02 && mean < 0.9, "mean luminance {mean}: black or blown out");
    assert!(stddev(&luma) > 0.03, "flat image");
    // Colour: the red columns and the blue sky make the channels differ.
    let sat: f32 = img.rgba.chunks_exact(4).map(|c| c[0].max(c[1]).max(c[2]) - c[0].min(c[1]).min(c[2])).sum::<f32>() / luma.len() as f32;
    assert!(sat > 0.02, "grey image (mean saturation {sat})");
    finite_taps(&r, &report, "lakeside");
    // At 21:00 the torches burn: the lanterns and their flames run, and the frame is neither
    // black nor exposed for starlight.
    let mut night = lp.preset.clone();
    night.time.hour = 21.0;
    let report = r.render_frame(&mut v, &s, &night, 160, 90);
    assert!(report.ran().contains(&"lanterns") && report.ran().contains(&"particles"), "{:?}", report.ran());
    assert!(report.ev100 > -3.0, "the torch-lit night metered EV {}", report.ev100);
    finite_taps(&r, &report, "lakeside at night");
}

#[test]
fn the_meshes_levels_of_detail_stay_close_and_culling_changes_no_pixel() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let mut lp = preset("scenes/lakeside.ron");
    (lp.preset.passes.gbuffer.lod_error_px, lp.preset.passes.shadows.lod_error_texels) = (0.0, 0.0);
    let s = r.upload_scene(&assets_of(&lp), &lp.preset);
    assert!(!s.lods.is_empty(), "the island's terrain has levels of detail");
    let (w, h) = (160, 90);
    r.passes.shadows.reuse = false;
    let cascades = |r: &Renderer| (0..3).map(|i| r.read_tap(&format!("shadows.cascade{i}")).expect("cascade").rgba).collect::<Vec<_>>();
    (r.passes.shadows.cull, r.passes.gbuffer.cull) = (false, false);
    r.render_frame(&mut v, &s, &lp.preset, w, h);
    let whole = cascades(&r);
    let whole_frame = r.final_image().expect("final").to_rgba8();
    (r.passes.shadows.cull, r.passes.gbuffer.cull) = (true, true);
    v.restart();
    r.render_frame(&mut v, &s, &lp.preset, w, h);
    let full = r.final_image().expect("final").to_rgba8();
    assert!(whole == cascades(&r), "a cascade's culled casters change nothing in its map");
    assert!(whole_frame == full, "the meshes' clusters out of view, left out, change no pixel");
    let depth_full = r.read_tap("gbuffer.depth").expect("depth").rgba;
    // Simplified levels within a pixel (and a shadow-map texel) stay close to the full frame.
    let mut p = lp.preset.clone();
    (p.passes.gbuffer.lod_error_px, p.passes.shadows.lod_error_texels) = (1.0, 1.0);
    v.restart();
    let report = r.render_frame(&mut v, &s, &p, w, h);
    finite_taps(&r, &report, "levels of detail within a pixel");
    let near = r.final_image().expect("final").to_rgba8();
    let (cmp, _) = pavilion::capture::golden::flip_compare(w, h, &full, &near, golden::Tolerance::default());
    assert!(cmp.mean < 0.03, "FLIP {} at one pixel of error", cmp.mean);
    // At the range's end the geometry is coarse, but it is still there and finite.
    (p.passes.gbuffer.lod_error_px, p.passes.shadows.lod_error_texels) = (64.0, 64.0);
    v.restart();
    let report = r.render_frame(&mut v, &s, &p, w, h);
    finite_taps(&r, &report, "the coarsest levels");
    let depth_coarse = r.read_tap("gbuffer.depth").expect("depth").rgba;
    assert!(depth_coarse != depth_full, "coarser levels change the surface");
    let covered = |d: &[f32]| d.chunks_exact(4).filter(|c| c[0] > 0.0).count();
    assert!(covered(&depth_coarse) * 10 > covered(&depth_full) * 9, "the coarse meshes still cover the view");
}

#[test]
fn roughness_and_normal_maps_reach_the_lighting() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let mut lp = preset("scenes/tests/pavilion_afternoon.ron");
    let s = r.upload_scene(&assets_of(&lp), &lp.preset);
    r.render_frame(&mut v, &s, &lp.preset, 128, 72);
    let rough_on = r.read_tap("gbuffer.roughness").expect("tap").rgba;
    let final_on = r.final_image().expect("final").rgba;
    let geometry: Vec<f32> = r.read_tap("gbuffer.depth").expect("tap").rgba.chunks_exact(4).map(|c| c[0]).collect();
    let on_geometry = |v: &[f32]| -> Vec<f32> { v.chunks_exact(4).zip(&geometry).filter(|(_, d)| **d > 0.0).map(|(c, _)| c[0]).collect() };
    assert!(stddev(&on_geometry(&rough_on)) > 0.05, "roughness varies across materials and within them");

    lp.preset.passes.gbuffer.roughness_maps = false;
    lp.preset.passes.gbuffer.normal_maps = false;
    r.render_frame(&mut v, &s, &lp.preset, 128, 72);
    let rough_off = r.read_tap("gbuffer.roughness").expect("tap").rgba;
    let final_off = r.final_image().expect("final").rgba;
    let diff = |a: &[f32], b: &[f32]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f32>() / a.len() as f32;
    assert!(diff(&rough_on, &rough_off) > 0.01, "the maps change the G-buffer roughness");
    assert!(diff(&final_on, &final_off) > 0.002, "the maps change the lit image");

    // A material override reaches the G-buffer.
    lp.preset.passes.gbuffer.roughness_maps = true;
    lp.preset.materials.insert("white_marble".into(), scene::preset::MaterialOverride { roughness_factor: Some(0.0), ..Default::default() });
    let s2 = r.upload_scene(&assets_of(&lp), &lp.preset);
    r.render_frame(&mut v, &s2, &lp.preset, 128, 72);
    let rough_override = r.read_tap("gbuffer.roughness").expect("tap").rgba;
    assert!(diff(&rough_on, &rough_override) > 0.001, "override changes roughness");
}

#[test]
fn a_zero_sized_frame_renders_as_one_pixel() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/tests/sky_only.ron");
    let s = r.upload_scene(&assets_of(&lp), &lp.preset);
    let report = r.render_frame(&mut v, &s, &lp.preset, 0, 0);
    assert_eq!((report.width, report.height), (1, 1));
    assert_eq!(r.final_image().expect("final").rgba.len(), 4);
}

/// A renderer on a copy of the shaders (to edit), the sky-only test preset's scene and view,
/// and the image of its first frame at 64 × 36.
fn sky_only_on_a_shader_copy() -> (tempfile::TempDir, Renderer, pavilion::render::View, scene::LoadedPreset, pavilion::render::scene_gpu::GpuScene, Vec<f32>) {
    let dir = common::shader_copy();
    let mut r = Renderer::new(common::gpu(), dir.path()).expect("renderer");
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/tests/sky_only.ron");
    let s = r.upload_scene(&assets_of(&lp), &lp.preset);
    r.render_frame(&mut v, &s, &lp.preset, 64, 36);
    let before = r.final_image().expect("final").rgba;
    (dir, r, v, lp, s, before)
}

#[test]
fn a_broken_shader_keeps_the_last_good_pipeline() {
    let (dir, mut r, mut v, lp, s, before) = sky_only_on_a_shader_copy();

    let path = dir.path().join("passes/tonemap.wgsl");
    let good = std::fs::read_to_string(&path).expect("read");
    std::fs::write(&path, good.replace("fn agx(c: vec3<f32>) -> vec3<f32> {", "fn agx(c: vec3<f32>) -> vec3<f32> { let broken: u32 = 1.5;")).expect("write");
    let (rebuilt, errors) = r.cache.reload("passes/tonemap.wgsl");
    assert_eq!(rebuilt, 1, "only the tonemap pipeline depends on its file");
    assert!(errors.iter().any(|e| e.path.ends_with("passes/tonemap.wgsl") && e.line > 0), "{errors:?}");
    let report = r.render_frame(&mut v, &s, &lp.preset, 64, 36);
    assert!(report.ran().contains(&"tonemap"), "the last good tonemap pipeline still runs");
    assert_eq!(r.final_image().expect("final").rgba, before, "same image with the last good pipeline");

    // Editing a shared module composes exactly its dependents, and rebuilds those whose code
    // changed. (Counted per built pipeline: a shader can be built with two states, as the
    // G-buffer's double- and single-sided pipelines are.)
    let dependents = r.cache.library().dependents("lib/view.wgsl");
    let importers = r.cache.composed_wgsl().iter().filter(|(_, shader, _)| dependents.iter().any(|x| x == shader)).count();
    assert!(importers >= 8, "gbuffer, lighting, the sky's LUTs and main pass, environment, clouds, volumetrics: {importers}");
    let view_path = dir.path().join("lib/view.wgsl");
    let view = std::fs::read_to_string(&view_path).expect("read");
    // A comment changes no pipeline's code: each keeps its pipeline.
    std::fs::write(&view_path, format!("// a note\n{view}")).expect("write");
    let builds = r.cache.builds();
    let (rebuilt, errors) = r.cache.reload("lib/view.wgsl");
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!((rebuilt, r.cache.unchanged(), r.cache.builds()), (0, importers, builds), "view.wgsl feeds exactly the pipelines whose shaders import it");
    // A function changed: the pipelines that call it are rebuilt, the others keep theirs.
    let changed = view.replace("return normalize(world_from_pixel(view, pixel, 0.5)", "return normalize(world_from_pixel(view, pixel, 0.25)");
    assert_ne!(changed, view);
    std::fs::write(&view_path, &changed).expect("write");
    let (rebuilt, errors) = r.cache.reload("lib/view.wgsl");
    assert!(errors.is_empty(), "{errors:?}");
    let composed = r.cache.composed_wgsl();
    let callers = composed.iter().filter(|(_, shader, text)| dependents.iter().any(|x| x == shader) && text.as_ref().is_ok_and(|t| t.contains("ray_from_pixel"))).count();
    assert!(callers >= 2 && callers < importers, "the sky and the clouds call ray_from_pixel, the G-buffer does not: {callers} of {importers}");
    assert_eq!((rebuilt, r.cache.unchanged()), (callers, importers - callers));
    assert_eq!(r.cache.builds(), builds + callers as u64);
    std::fs::write(&view_path, &view).expect("restore");
    let (rebuilt, errors) = r.cache.reload("lib/view.wgsl");
    assert!(errors.is_empty() && rebuilt == callers, "{errors:?}");

    // A uniform struct edited out of step with the Rust struct is refused the same way.
    std::fs::write(&path, good.replace("struct TonemapParams {", "struct TonemapParams {\n    extra: vec4<f32>,")).expect("write");
    let (_, errors) = r.cache.reload("passes/tonemap.wgsl");
    assert!(errors.iter().any(|e| e.message.contains("TonemapGpu") && e.path.ends_with("passes/tonemap.wgsl")), "{errors:?}");
    let report = r.render_frame(&mut v, &s, &lp.preset, 64, 36);
    assert!(report.ran().contains(&"tonemap"), "the last good tone mapper keeps running");
    assert_eq!(r.final_image().expect("final").rgba, before);
    std::fs::write(&path, good).expect("restore");
    let (_, errors) = r.cache.reload("passes/tonemap.wgsl");
    assert!(errors.is_empty());
    assert!(r.pipeline_errors().is_empty());
}

#[test]
fn a_module_edit_builds_what_the_frame_ran_first_and_the_rest_after() {
    let (dir, mut r, mut v, lp, s, before) = sky_only_on_a_shader_copy();

    // A harmless edit of a module every pass imports: what the frame ran is rebuilt at once,
    // the rest (the water, the particles, ... which this preset does not run) waits.
    let path = dir.path().join("lib/view.wgsl");
    let good = std::fs::read_to_string(&path).expect("read");
    std::fs::write(&path, format!("{good}\n// an edit\n")).expect("write");
    let (rebuilt, errors) = r.cache.reload_needed_first("lib/view.wgsl");
    assert!(errors.is_empty(), "{errors:?}");
    // Those composed at once have the code they had (a comment), so they keep their pipelines.
    let (now, waiting) = (r.cache.unchanged(), r.cache.pending());
    assert!(now > 0 && waiting > 0 && rebuilt == waiting, "{now} composed now and kept, {waiting} of {rebuilt} wait");
    let report = r.render_frame(&mut v, &s, &lp.preset, 64, 36);
    assert!(report.ran().contains(&"sky") && report.ran().contains(&"tonemap"), "{:?}", report.ran());
    assert_eq!(r.final_image().expect("final").rgba, before, "a comment changes no pixel");
    assert!(r.cache.build_pending().is_empty());
    assert!(!r.cache.has_pending());
    assert_eq!(r.cache.unchanged(), waiting, "nor the code of those that waited");

    // A module only unused passes import: nothing is built before the frame, and its error
    // comes from the build after it, the last good pipeline kept.
    let path = dir.path().join("lib/particles.wgsl");
    let good = std::fs::read_to_string(&path).expect("read");
    std::fs::write(&path, good.replace("fn particle_random(", "fn particle_random_renamed(")).expect("write");
    let (rebuilt, errors) = r.cache.reload_needed_first("lib/particles.wgsl");
    assert!(rebuilt >= 1 && errors.is_empty(), "{rebuilt} {errors:?}");
    assert_eq!(r.cache.pending(), rebuilt, "the particles do not run in this preset");
    r.render_frame(&mut v, &s, &lp.preset, 64, 36);
    assert_eq!(r.final_image().expect("final").rgba, before);
    let errors = r.cache.build_pending();
    assert!(errors.iter().any(|e| e.message.contains("particle_random")), "{errors:?}");
    assert!(!r.pipeline_errors().is_empty(), "recorded on the pipelines, which keep their last good build");
    // A full reload of the fixed file clears both.
    std::fs::write(&path, good).expect("restore");
    let (_, errors) = r.cache.reload("lib/particles.wgsl");
    assert!(errors.is_empty() && r.pipeline_errors().is_empty(), "{errors:?}");
}

/// Every numeric setting at both ends of its documented range (and the special points of the
/// sun's path) gives finite values in every tap.
#[test]
fn every_setting_at_its_extremes_stays_finite() {
    let mut r = renderer();
    let mut base = preset("scenes/tests/pavilion_afternoon.ron");
    base.preset.materials.insert("gold".into(), Default::default());
    let assets = scene::load_assets(&base).expect("assets");
    let mut cases = pavilion::measure::extremes::cases(&base.preset);
    cases.extend(pavilion::measure::extremes::shader_param_cases(&base.preset, &r.cache.shader_params()));
    assert!(cases.len() > 40, "the sweep covers the schema ({} cases)", cases.len());
    assert!(cases.iter().any(|(what, _)| what.starts_with("shader_params.passes/water.wgsl.foam_patch_m")), "shader parameters are swept");
    for key in ["camera.fov_deg", "time.latitude_deg", "passes.shadows.resolution", "passes.shadows.pcf_radius_texels", "materials.*.roughness_factor", "exposure.ev100"] {
        assert!(cases.iter().any(|(what, _)| what.starts_with(key)), "{key} is swept");
    }
    let failures: Vec<String> = cases
        .iter()
        .filter_map(|(what, p)| pavilion::measure::extremes::check(&mut r, &assets, p, (48, 27)).err().map(|e| format!("{what}: {e}")))
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(common::gpu().uncaptured_errors().is_empty(), "{:?}", common::gpu().uncaptured_errors());
}

#[test]
fn an_unknown_adapter_gives_an_error_that_says_what_to_install() {
    let Err(e) = pavilion::gpu::Gpu::headless(Some("no-such-adapter-anywhere")) else {
        panic!("an adapter matched a made-up name");
    };
    let text = e.to_string();
    assert!(text.contains("mesa-vulkan-drivers") && text.contains("no-such-adapter-anywhere") && text.contains("Adapters seen"), "{text}");
}

/// The mip chain's blend is energy-conserving: the levels, summed and divided by their count,
/// carry the same mean radiance as the frame they came from, so lerp(hdr, bloom, i) neither
/// brightens nor darkens the image on average. (The Karis firefly filter deliberately
/// down-weights the brightest pixels, so it is off here.)
#[test]
fn bloom_conserves_energy_in_its_blend() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/tests/pavilion_afternoon.ron");
    let s = r.upload_scene(&assets_of(&lp), &lp.preset);
    let mut p = lp.preset.clone();
    p.passes.bloom.enabled = true;
    p.passes.bloom.firefly_filter = false;
    for q in [pavilion::scene::Quality::Low, pavilion::scene::Quality::Reference] {
        p.passes.bloom.quality = q;
        let report = r.render_frame(&mut v, &s, &p, 128, 72);
        assert!(report.ran().contains(&"bloom"));
        let mean = |t: &pavilion::render::taps::TapImage| t.rgba.chunks(4).map(|c| c[1] as f64).sum::<f64>() / (t.rgba.len() / 4) as f64;
        let hdr = mean(&r.read_tap("lighting.hdr").expect("hdr"));
        let bloom = mean(&r.read_tap("bloom.mip0").expect("bloom")) / pavilion::render::passes::bloom::levels(&p.passes.bloom) as f64;
        // Within 5 %: the filters clamp at the image's edges and odd mip sizes drop a row.
        assert!((bloom - hdr).abs() / hdr < 0.05, "{q:?}: bloom mean {bloom} vs frame mean {hdr}");
    }
    p.passes.bloom.method = pavilion::render::passes::bloom::BloomMethod::Gaussian;
    let report = r.render_frame(&mut v, &s, &p, 128, 72);
    finite_taps(&r, &report, "Gaussian bloom");
}

/// FXAA leaves a flat image exactly as it was (its local contrast is below the thresholds)
/// and smooths the edges of a real one.
#[test]
fn fxaa_leaves_flat_images_unchanged_and_softens_edges() {
    let mut r = renderer();
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/tests/sky_only.ron");
    let s = r.upload_scene(&assets_of(&lp), &lp.preset);
    let mut p = lp.preset.clone();
    p.passes.fxaa.enabled = true;
    p.passes.sky.enabled = false;
    for q in pavilion::scene::Quality::ALL {
        p.passes.fxaa.quality = q;
        let report = r.render_frame(&mut v, &s, &p, 64, 36);
        assert!(report.ran().contains(&"fxaa"));
        let before = r.read_tap("tonemap.ldr").expect("ldr").rgba;
        let after = r.final_image().expect("final").rgba;
        assert_eq!(before, after, "{q:?}: FXAA changed a flat image");
    }
    let lp = preset("scenes/tests/pavilion_afternoon.ron");
    let s = r.upload_scene(&assets_of(&lp), &lp.preset);
    let mut p = lp.preset.clone();
    p.passes.fxaa.enabled = true;
    r.render_frame(&mut v, &s, &p, 160, 90);
    let before = r.read_tap("tonemap.ldr").expect("ldr").rgba;
    let after = r.final_image().expect("final").rgba;
    let changed = before.chunks(4).zip(after.chunks(4)).filter(|(a, b)| a != b).count();
    let total = before.len() / 4;
    assert!(changed > 0 && changed < total / 3, "FXAA touched {changed} of {total} pixels");
}

/// Every skip says why, as a value the pass or the recipe gave: a pass whose shader never
/// compiled says so, the rest of the frame still renders, and the report explains each pass.
#[test]
fn a_pass_that_never_compiled_is_skipped_with_its_reason() {
    let dir = common::shader_copy();
    let path = dir.path().join("passes/ssao.wgsl");
    let good = std::fs::read_to_string(&path).expect("read");
    std::fs::write(&path, good.replacen("fn fs_main(", "fn fs_main_broken(", 1)).expect("write");
    let mut r = Renderer::new(common::gpu(), dir.path()).expect("renderer");
    let mut v = pavilion::render::View::new();
    let lp = preset("scenes/tests/pavilion_afternoon.ron");
    let s = r.upload_scene(&assets_of(&lp), &lp.preset);
    let mut p = lp.preset.clone();
    p.passes.ssao.enabled = true;
    let report = r.render_frame(&mut v, &s, &p, 64, 36);
    let ssao = report.passes.iter().find(|x| x.name == "ssao").expect("ssao is in the report");
    assert!(!ssao.ran && ssao.reason == "its pipeline has not compiled", "{ssao:?}");
    assert!(report.ran().contains(&"lighting") && report.ran().contains(&"tonemap"), "{:?}", report.passes);
    let bloom = report.passes.iter().find(|x| x.name == "bloom").expect("bloom");
    assert_eq!(bloom.reason, "passes.bloom.enabled is false");
    let names: Vec<&str> = report.passes.iter().map(|x| x.name).collect();
    let registry: Vec<&str> = pavilion::render::passes::PASSES.iter().map(|x| x.name).collect();
    let mut sorted = names.clone();
    sorted.sort_unstable();
    let mut all = registry.clone();
    all.sort_unstable();
    assert_eq!(sorted, all, "the report lists every registered pass exactly once");
    assert!(r.final_image().is_ok());
}

/// What a pass computes once and keeps (the BRDF table, the clouds' noise) is computed again
/// when its shader is reloaded: the next frame is the one a renderer that started with the
/// edit gives.
#[test]
fn a_reloaded_table_shader_computes_its_table_again() {
    let cases = [
        ("scenes/tests/spheres_noon.ron", "passes/lighting_brdf_lut.wgsl", "vec4<f32>(a / f32(SAMPLES), b / f32(SAMPLES), 0.0, 1.0)", "vec4<f32>(0.5 * a / f32(SAMPLES), b / f32(SAMPLES), 0.0, 1.0)"),
        ("scenes/tests/clouds_only.ron", "passes/clouds_noise.wgsl", "vec4<f32>(coverage, kind, streaks, 1.0)", "vec4<f32>(coverage * 0.5, kind, streaks, 1.0)"),
    ];
    for (preset_rel, rel, from, to) in cases {
        let dir = common::shader_copy();
        let lp = preset(preset_rel);
        let frame = |r: &mut Renderer, s: &pavilion::render::scene_gpu::GpuScene| {
            let mut v = pavilion::render::View::new();
            r.render_frame(&mut v, s, &lp.preset, 64, 36);
            r.final_image().expect("final").rgba
        };
        let mut r = Renderer::new(common::gpu(), dir.path()).expect("renderer");
        let s = r.upload_scene(&assets_of(&lp), &lp.preset);
        let before = frame(&mut r, &s);
        let path = dir.path().join(rel);
        let src = std::fs::read_to_string(&path).expect("read");
        assert!(src.contains(from), "{rel} holds {from}");
        std::fs::write(&path, src.replace(from, to)).expect("write");
        let (rebuilt, errors) = r.cache.reload(rel);
        assert!(errors.is_empty() && rebuilt > 0, "{errors:?}");
        let after = frame(&mut r, &s);
        assert!(after != before, "{rel}: the edit shows");
        let mut fresh = Renderer::new(common::gpu(), dir.path()).expect("renderer");
        let fs = fresh.upload_scene(&assets_of(&lp), &lp.preset);
        assert!(frame(&mut fresh, &fs) == after, "{rel}: the frame of a renderer that started with the edit");
    }
}
