//! HDRI environments: the third-party maps Blender ships (DWAB-compressed OpenEXR) decoded as
//! OpenEXR's own tools decode them, the map's frame the same on the CPU and the GPU, the
//! light extracted from a map, `bake sky` read back as the sun and sky it was baked from, a
//! scene lit by that bake as by the sky itself, bad maps refused with the file named, and
//! every HDRI setting at its extremes finite.

mod common;

use std::path::{Path, PathBuf};

use glam::Vec3;
use pavilion::render::frame::FrameSetup;
use pavilion::render::{Renderer, View};
use pavilion::scene::hdri::{self, HdriMap};
use pavilion::scene::{self, Preset};
use pavilion::settings::passes::{HdriLight, HdriParams};

const BLENDER_WORLDS: &str = "/usr/share/blender/datafiles/studiolights/world";

fn renderer() -> Renderer {
    Renderer::new(common::gpu(), &common::shaders()).expect("renderer")
}

fn blender_maps() -> Vec<PathBuf> {
    let mut maps: Vec<PathBuf> = std::fs::read_dir(BLENDER_WORLDS)
        .unwrap_or_else(|e| panic!("{BLENDER_WORLDS}: {e} (the HDRI tests read the CC0 maps of Debian's blender-data; `.ci/run` installs it)"))
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "exr"))
        .collect();
    maps.sort();
    assert!(maps.len() >= 6, "expected Blender's world HDRIs in {BLENDER_WORLDS}");
    maps
}

/// A map with a sky gradient, a ground, and a small hot sun at `sun` (map frame).
fn synthetic(w: u32, h: u32, sun: Vec3, sun_value: f32) -> Vec<[f32; 3]> {
    let mut px = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let d = hdri::texel_dir(x as f32, y as f32, w, h);
            let mut c = if d.y > 0.0 { Vec3::new(0.3, 0.5, 1.0) * (0.5 + d.y) } else { Vec3::splat(0.2) };
            if d.dot(sun) > 2.0f32.to_radians().cos() {
                c += Vec3::new(1.0, 0.9, 0.7) * sun_value;
            }
            px.push(c.into());
        }
    }
    px
}

fn angle_deg(a: Vec3, b: Vec3) -> f32 {
    a.normalize().dot(b.normalize()).clamp(-1.0, 1.0).acos().to_degrees()
}

#[test]
fn blenders_dwab_maps_decode_as_openexr_decodes_them() {
    let dir = tempfile::tempdir().expect("temp dir");
    for map in blender_maps() {
        let ours = HdriMap::load(&map).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((ours.width, ours.height), (1024, 512), "{}", map.display());
        // OpenEXR's own decoder: exrmaketiled reads the DWAB file and writes it losslessly (ZIP).
        let zip = dir.path().join(map.file_name().expect("name"));
        let status = std::process::Command::new("exrmaketiled").arg("-z").arg("zip").arg(&map).arg(&zip).status().expect("exrmaketiled (Debian's openexr)");
        assert!(status.success(), "exrmaketiled failed on {}", map.display());
        let theirs = HdriMap::load(&zip).unwrap_or_else(|e| panic!("{e}"));
        let mut worst = (0.0f32, [0.0f32; 3], [0.0f32; 3], 0usize);
        let mut differ = 0usize;
        for (k, (a, b)) in ours.pixels.iter().zip(&theirs.pixels).enumerate() {
            for i in 0..3 {
                let d = (a[i] - b[i]).abs() / b[i].abs().max(1e-3);
                if d > 0.0 {
                    differ += 1;
                }
                if d > worst.0 {
                    worst = (d, *a, *b, k);
                }
            }
        }
        // The exr crate's DWA port rounds a few values a half-float step or two away from
        // OpenEXR's (city.exr: 389 of 1.6 million, by at most 0.3%); the rest are identical.
        let total = ours.pixels.len() * 3;
        assert!(differ * 1000 < total, "{}: {differ} of {total} values differ from OpenEXR's decode", map.display());
        assert!(worst.0 < 0.01, "{}: the DWAB decode differs from OpenEXR's by {worst:?} (relative, our value, theirs, pixel)", map.display());
        assert!(ours.horizontal_irradiance.is_finite() && ours.horizontal_irradiance > 0.0, "{}", map.display());
    }
}

#[test]
fn the_maps_frame_is_the_same_on_the_cpu_and_the_gpu() {
    // Red towards +X in the map, blue towards -X, green up: a camera looking along +X sees
    // red unrotated and blue with the map turned 180 degrees; one looking along -Z sees what
    // a 90-degree turn brings there.
    let (w, h) = (256, 128);
    let mut px = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let d = hdri::texel_dir(x as f32, y as f32, w, h);
            px.push(if d.x > 0.7 { [1.0, 0.0, 0.0] } else if d.x < -0.7 { [0.0, 0.0, 1.0] } else { [0.0, 0.2, 0.0] });
        }
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("axes.exr");
    hdri::write_exr(&file, w, h, &px, &[]).expect("write");
    let mut r = renderer();
    let centre = |r: &mut Renderer, look: Vec3, rotation: f32| -> [f32; 3] {
        let mut p = Preset::default();
        p.assets.clear();
        p.camera.position = [0.0, 2.0, 0.0];
        p.camera.target = (Vec3::new(0.0, 2.0, 0.0) + look).into();
        p.camera.fov_deg = 20.0;
        p.exposure.mode = pavilion::settings::preset::ExposureMode::Manual;
        p.passes.sky.hdri = Some(HdriParams { path: file.display().to_string(), rotation_deg: rotation, light: HdriLight::None, ..Default::default() });
        let lp = scene::LoadedPreset { preset: p.clone(), path: dir.path().join("axes.ron"), source: String::new() };
        let s = r.upload_scene(&scene::load_assets(&lp).expect("assets"), &p);
        r.render_frame(&mut View::new(), &s, &p, 32, 32);
        let hdr = r.read_tap("lighting.hdr").expect("tap");
        let i = (16 * 32 + 16) * 4;
        [hdr.rgba[i], hdr.rgba[i + 1], hdr.rgba[i + 2]]
    };
    let red = centre(&mut r, Vec3::X, 0.0);
    assert!(red[0] > 10.0 * red[2] && red[0] > 0.0, "+X unrotated should be red: {red:?}");
    let blue = centre(&mut r, Vec3::X, 180.0);
    assert!(blue[2] > 10.0 * blue[0] && blue[2] > 0.0, "+X turned 180 should be blue: {blue:?}");
    // Turned +90 (counter-clockwise from above) the map's +X comes to world -Z.
    let turned = centre(&mut r, Vec3::NEG_Z, 90.0);
    assert!(turned[0] > 10.0 * turned[2], "-Z with the map turned 90 should be red: {turned:?}");
    // The CPU's rotation agrees.
    assert!(angle_deg(hdri::to_world(Vec3::X, 90.0), Vec3::NEG_Z) < 1e-3);
    let (u, v) = hdri::uv_of_dir(Vec3::NEG_Z);
    assert!((u - 0.5).abs() < 1e-6 && (v - 0.5).abs() < 1e-6);
}

#[test]
fn the_light_is_found_where_the_sun_is_and_carries_its_energy() {
    let (w, h) = (512, 256);
    let el = 35f32.to_radians();
    let sun = Vec3::new(el.cos() * 0.6, el.sin(), -el.cos() * 0.8).normalize();
    let px = synthetic(w, h, sun, 5000.0);
    let map = HdriMap::from_pixels(Path::new("synthetic.exr"), w, h, px.clone()).expect("map");
    let light = map.light.expect("a distinct sun is extracted");
    assert!(angle_deg(light.dir, sun) < 0.3, "light at {:?}, sun at {sun:?}", light.dir);
    // The disc's excess over the sky, integrated: what was painted in.
    let mut painted = Vec3::ZERO;
    for y in 0..h {
        for x in 0..w {
            let d = hdri::texel_dir(x as f32, y as f32, w, h);
            if d.dot(sun) > 2.0f32.to_radians().cos() {
                painted += Vec3::new(1.0, 0.9, 0.7) * 5000.0 * hdri::texel_solid_angle(y, w, h);
            }
        }
    }
    let ratio = light.rgb_sr.x / painted.x;
    assert!((ratio - 1.0).abs() < 0.03, "extracted {:?} of painted {painted:?}", light.rgb_sr);
    // The map without the light keeps the sky there and loses the sun's irradiance.
    let without = map.without_light.as_ref().expect("filled map");
    assert!(without.iter().flatten().all(|v| *v < 10.0), "the sun is taken out of the image-based light");
    let sun_e = luminance(light.rgb_sr) * sun.y;
    let rel = (map.horizontal_irradiance - map.horizontal_irradiance_without_light - sun_e).abs() / sun_e;
    assert!(rel < 0.05, "irradiance with and without the light differs by the light's: {rel}");
    // An overcast map (no sun) has no light.
    let flat = HdriMap::from_pixels(Path::new("overcast.exr"), w, h, synthetic(w, h, sun, 0.0)).expect("map");
    assert!(flat.light.is_none());
}

fn luminance(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}

#[test]
fn the_frame_is_lit_by_the_maps_light_turned_with_the_map() {
    let (w, h) = (512, 256);
    let sun = Vec3::new(0.0, 0.5, -0.866).normalize();
    let map = HdriMap::from_pixels(Path::new("s.exr"), w, h, synthetic(w, h, sun, 5000.0)).expect("map");
    let mut p = Preset::default();
    p.passes.sky.hdri = Some(HdriParams { path: "s.exr".into(), rotation_deg: 90.0, intensity: 2.0, ..Default::default() });
    let f = FrameSetup::lit_by(&p, 64, 36, Some(&map));
    assert!(angle_deg(f.light_dir, hdri::to_world(sun, 90.0)) < 0.3, "light {:?}", f.light_dir);
    let l = map.light.expect("light");
    assert!((f.light_lux - l.rgb_sr * 2.0).length() < 1e-3 * f.light_lux.length());
    // Manual: the light where it is set, in the map's frame, turned with the map.
    let hp = p.passes.sky.hdri.as_mut().expect("hdri");
    (hp.light, hp.light_azimuth_deg, hp.light_elevation_deg, hp.light_illuminance_lux) = (HdriLight::Manual, 90.0, 0.0, 1000.0);
    let f = FrameSetup::lit_by(&p, 64, 36, Some(&map));
    assert!(angle_deg(f.light_dir, hdri::to_world(Vec3::X, 90.0)) < 0.01, "manual light {:?}", f.light_dir);
    assert!((f.light_lux.x - 1000.0).abs() < 1e-2);
    // None: no directional light; Sky: the preset's sun.
    p.passes.sky.hdri.as_mut().expect("hdri").light = HdriLight::None;
    assert_eq!(FrameSetup::lit_by(&p, 64, 36, Some(&map)).light, pavilion::render::frame::LightSource::None);
    p.passes.sky.hdri.as_mut().expect("hdri").light = HdriLight::Sky;
    assert!(angle_deg(FrameSetup::lit_by(&p, 64, 36, Some(&map)).light_dir, FrameSetup::new(&p, 64, 36).light_dir) < 1e-4);
}

/// `bake sky` of a preset, written and read back as a file.
fn baked(r: &mut Renderer, p: &Preset, dir: &Path, w: u32, h: u32) -> (pavilion::capture::sky_bake::BakedSky, PathBuf) {
    let sky = pavilion::capture::sky_bake::bake(r, p, w, h, 1).expect("bake");
    let file = dir.join("baked.exr");
    hdri::write_exr(&file, sky.width, sky.height, &sky.pixels, &[("preset", p.name.clone())]).expect("write");
    (sky, file)
}

#[test]
fn a_baked_sky_reads_back_as_its_sun_and_lights_the_scene_as_the_sky_does() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut r = renderer();
    let lp = Preset::load(common::repo().join("scenes/tests/spheres_noon.ron")).unwrap_or_else(|e| panic!("{e:?}"));
    let mut p = lp.preset.clone();
    p.time.hour = 15.0;
    p.passes.clouds.enabled = false;
    (p.exposure.mode, p.exposure.ev100) = (pavilion::settings::preset::ExposureMode::Manual, 14.5);
    let (sky, file) = baked(&mut r, &p, dir.path(), 512, 256);
    let map = HdriMap::load(&file).unwrap_or_else(|e| panic!("{e}"));
    assert!(map.pixels.iter().flatten().all(|v| v.is_finite()));
    let light = map.light.expect("the baked sun is found");
    assert!(angle_deg(light.dir, sky.dir_to_sun) < 0.5, "sun baked at {:?}, found at {:?}", sky.dir_to_sun, light.dir);
    let ratio = luminance(light.rgb_sr) / luminance(sky.sun_lux);
    assert!((ratio - 1.0).abs() < 0.05, "the found sun has {ratio} of the baked sun's illuminance");
    // The sky without its sun lights the ground as the renderer's own sky capture does: the
    // baked map's irradiance against the environment's irradiance map straight up.
    let setup = FrameSetup::new(&p, 16, 16);
    let sky_e = map.horizontal_irradiance_without_light;
    let est = std::f32::consts::PI * setup.sky_luminance;
    assert!(sky_e > 0.3 * est && sky_e < 3.0 * est, "baked sky gives {sky_e} lux on the ground; the renderer's estimate is {est}");

    // The spheres lit by the bake look like the spheres lit by the sky.
    let render = |r: &mut Renderer, p: &Preset| {
        let lp = scene::LoadedPreset { preset: p.clone(), path: lp.path.clone(), source: String::new() };
        let s = r.upload_scene(&scene::load_assets(&lp).expect("assets"), p);
        let report = r.render_frame(&mut View::new(), &s, p, 160, 90);
        let hdr = r.read_tap("lighting.hdr").expect("hdr");
        let depth = r.read_tap("gbuffer.depth").expect("depth");
        (report, hdr, depth)
    };
    let (_, physical, depth) = render(&mut r, &p);
    let mut lit = p.clone();
    lit.passes.sky.hdri = Some(HdriParams { path: file.display().to_string(), ..Default::default() });
    let (report, hdri_lit, _) = render(&mut r, &lit);
    assert!(report.passes.iter().any(|x| x.name == "sky" && x.ran && x.reason.contains("HDRI")), "{:?}", report.passes);
    let mean = |img: &pavilion::render::taps::TapImage| {
        let (mut s, mut n) = (0.0f64, 0usize);
        for (i, c) in img.rgba.chunks(4).enumerate() {
            if depth.rgba[i * 4] > 0.0 {
                s += luminance(Vec3::new(c[0], c[1], c[2])) as f64;
                n += 1;
            }
        }
        s / n.max(1) as f64
    };
    let (a, b) = (mean(&physical), mean(&hdri_lit));
    assert!(b > 0.0 && (b / a - 1.0).abs() < 0.15, "geometry under the bake: {b}, under the sky: {a}");
}

#[test]
fn only_what_an_hdri_needs_runs() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (w, h) = (128, 64);
    let file = dir.path().join("s.exr");
    hdri::write_exr(&file, w, h, &synthetic(w, h, Vec3::new(0.0, 0.6, -0.8).normalize(), 5000.0), &[]).expect("write");
    let mut p = Preset::load(common::repo().join("scenes/tests/spheres_noon.ron")).unwrap_or_else(|e| panic!("{e:?}")).preset;
    p.passes.clouds.enabled = true;
    p.passes.sky.hdri = Some(HdriParams { path: file.display().to_string(), ..Default::default() });
    let lp = scene::LoadedPreset { preset: p.clone(), path: common::repo().join("scenes/tests/spheres_noon.ron"), source: String::new() };
    let mut r = renderer();
    let s = r.upload_scene(&scene::load_assets(&lp).expect("assets"), &p);
    let report = r.render_frame(&mut View::new(), &s, &p, 64, 36);
    let ran = report.ran();
    assert!(!ran.contains(&"clouds"), "clouds are off under an HDRI unless asked for: {ran:?}");
    assert_eq!(r.passes.sky.bakes, 0, "the atmosphere's LUTs are not computed for an HDRI with nothing physical in it");
    assert!(ran.contains(&"environment") && ran.contains(&"shadows"), "{ran:?}");
    // Asked for, the clouds come back (and with them the atmosphere's LUTs).
    p.passes.sky.hdri.as_mut().expect("hdri").clouds = true;
    let report = r.render_frame(&mut View::new(), &s, &p, 64, 36);
    assert!(report.ran().contains(&"clouds"));
    assert_eq!(r.passes.sky.bakes, 1);
}

#[test]
fn bad_maps_are_refused_with_the_file_named_and_bad_pixels_repaired() {
    let dir = tempfile::tempdir().expect("temp dir");
    let garbage = dir.path().join("garbage.exr");
    std::fs::write(&garbage, b"not an exr at all").expect("write");
    let png = dir.path().join("photo.png");
    std::fs::write(&png, b"x").expect("write");
    let bad_hdr = dir.path().join("bad.hdr");
    std::fs::write(&bad_hdr, b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X 8\n").expect("write");
    for (file, needle) in [(&garbage, "OpenEXR"), (&png, ".hdr or an OpenEXR"), (&bad_hdr, "Radiance"), (&dir.path().join("missing.exr"), "")] {
        let e = HdriMap::load(file).expect_err("refused");
        assert!(e.path.contains(file.file_name().and_then(|n| n.to_str()).expect("name")), "{e}");
        assert!(e.message.contains(needle), "{e}");
    }
    // A preset naming a missing map: the assets fail to load, naming it.
    let mut p = Preset::default();
    p.passes.sky.hdri = Some(HdriParams { path: "nowhere.hdr".into(), ..Default::default() });
    let lp = scene::LoadedPreset { preset: p, path: dir.path().join("p.ron"), source: String::new() };
    let e = scene::load_assets(&lp).err().expect("missing map refused");
    assert!(e.path.contains("nowhere.hdr"), "{e}");
    // NaN, Inf and negative pixels are read as finite values and counted.
    let (w, h) = (64, 32);
    let mut px = synthetic(w, h, Vec3::Y, 0.0);
    px[5] = [f32::NAN, 1.0, 1.0];
    px[6] = [f32::INFINITY, 1.0, 1.0];
    px[7] = [-3.0, 1.0, 1.0];
    let map = HdriMap::from_pixels(Path::new("nan.exr"), w, h, px).expect("map");
    assert_eq!(map.repaired, 3);
    assert!(map.pixels.iter().flatten().all(|v| v.is_finite() && *v >= 0.0));
}

#[test]
fn hdri_settings_are_checked_and_located_in_the_preset() {
    let text = "(\n  passes: (\n    sky: (\n      hdri: Some((path: \"a.exr\",\n        rotation_deg: 400.0)),\n    ),\n  ),\n)\n";
    let errs = Preset::parse(text, "p.ron").expect_err("out of range");
    assert_eq!(errs[0].field.as_deref(), Some("passes.sky.hdri.rotation_deg"), "{errs:?}");
    assert_eq!(errs[0].line, 5, "{errs:?}");
    let errs = Preset::parse("(passes: (sky: (hdri: Some((path: \"\")))))", "p.ron").expect_err("empty path");
    assert!(errs[0].message.contains("path"), "{errs:?}");
    let errs = Preset::parse("(passes: (sky: (hdri: Some((path: \"a.exr\", spin: 3.0)))))", "p.ron").expect_err("unknown field");
    assert!(errs[0].message.contains("spin"), "{errs:?}");
    let ok = Preset::parse("(passes: (sky: (hdri: Some((path: \"hdri/forest.exr\", rotation_deg: 0.0, intensity: 1.0)))))", "p.ron").expect("the documented form");
    assert_eq!(ok.passes.sky.hdri.as_ref().map(|h| h.path.as_str()), Some("hdri/forest.exr"));
}

#[test]
fn every_hdri_setting_at_its_extremes_stays_finite() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (w, h) = (128, 64);
    // A brutal map: a sun at the clamp, NaN and Inf pixels.
    let mut px = synthetic(w, h, Vec3::new(0.3, 0.7, -0.6).normalize(), hdri::MAX_VALUE);
    px[10] = [f32::NAN; 3];
    px[11] = [f32::INFINITY; 3];
    let file = dir.path().join("brutal.exr");
    hdri::write_exr(&file, w, h, &px, &[]).expect("write");
    let mut base = Preset::load(common::repo().join("scenes/tests/spheres_noon.ron")).unwrap_or_else(|e| panic!("{e:?}")).preset;
    base.passes.sky.hdri = Some(HdriParams { path: file.display().to_string(), ..Default::default() });
    let lp = scene::LoadedPreset { preset: base.clone(), path: common::repo().join("scenes/tests/spheres_noon.ron"), source: String::new() };
    let assets = scene::load_assets(&lp).expect("assets");
    let mut cases: Vec<(String, Preset)> = pavilion::measure::extremes::cases(&base).into_iter().filter(|(what, _)| what.starts_with("passes.sky.hdri")).collect();
    assert!(cases.len() >= 10, "the sweep reaches the HDRI's settings: {}", cases.len());
    for (light, background, clouds) in [(HdriLight::Manual, true, true), (HdriLight::Sky, false, false), (HdriLight::None, true, false)] {
        let mut p = base.clone();
        let hp = p.passes.sky.hdri.as_mut().expect("hdri");
        (hp.light, hp.background, hp.clouds, hp.intensity) = (light, background, clouds, 1.0e6);
        cases.push((format!("light {light:?}, background {background}, clouds {clouds}, intensity 1e6"), p));
    }
    let mut r = renderer();
    let failures: Vec<String> = cases.iter().filter_map(|(what, p)| pavilion::measure::extremes::check(&mut r, &assets, p, (48, 27)).err().map(|e| format!("{what}: {e}"))).collect();
    assert!(failures.is_empty(), "{failures:#?}");
}
