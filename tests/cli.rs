//! The command line as a user runs it: `check`, `render` (PNG + EXR + taps), `bake`.

mod common;

use common::{output as run, pavilion};

#[test]
fn check_passes_on_the_repository() {
    let (ok, text) = run(pavilion().arg("check"));
    assert!(ok, "{text}");
    assert!(text.contains("(0 errors)"), "{text}");
}

#[test]
fn check_fails_with_located_errors_on_broken_input() {
    let shaders = common::shader_copy();
    let path = shaders.path().join("lib/color.wgsl");
    let text = std::fs::read_to_string(&path).expect("read");
    std::fs::write(&path, text.replace("0.0722));", "0.0722))")).expect("write");
    let scenes = tempfile::tempdir().expect("tmp");
    std::fs::write(scenes.path().join("bad.ron"), "(\n  sun: (illuminance_lux: -3.0),\n)\n").expect("write");
    let (ok, out) = run(pavilion().arg("check").arg("--shaders").arg(shaders.path()).arg("--scenes").arg(scenes.path()));
    assert!(!ok, "check must fail:\n{out}");
    assert!(out.contains("lib/color.wgsl:"), "shader error located in the module:\n{out}");
    assert!(out.contains("bad.ron:2:9: field `sun.illuminance_lux`"), "preset error located:\n{out}");
}

#[test]
fn render_writes_png_exr_and_taps() {
    let out = tempfile::tempdir().expect("tmp");
    let (ok, text) = run(pavilion()
        .args(["render", "scenes/tests/pavilion_afternoon.ron", "--size", "96x54", "--time", "16:45"])
        .args(["--tap", "gbuffer.normal", "--tap", "shadows.cascade0", "--explain", "--out"])
        .arg(out.path()));
    assert!(ok, "{text}");
    for f in ["pavilion_afternoon.png", "pavilion_afternoon.exr", "pavilion_afternoon.gbuffer.normal.png", "pavilion_afternoon.shadows.cascade0.exr"] {
        assert!(out.path().join(f).exists(), "{f} missing:\n{text}");
    }
    let img = image::open(out.path().join("pavilion_afternoon.png")).expect("png").to_rgba8();
    assert_eq!((img.width(), img.height()), (96, 54));
    let (w, h, hdr) = pavilion::capture::read_exr(&out.path().join("pavilion_afternoon.exr")).expect("exr");
    assert_eq!((w, h), (96, 54));
    assert!(hdr.iter().all(|v| v.is_finite()) && hdr.iter().any(|&v| v > 0.0));
    for pass in ["shadows", "gbuffer", "lighting", "sky", "tonemap"] {
        assert!(text.lines().any(|l| l.starts_with(pass) && l.contains("ran")), "{pass} in the timing table:\n{text}");
    }
}

#[test]
fn render_rejects_bad_arguments_clearly() {
    let (ok, text) = run(pavilion().args(["render", "scenes/tests/sky_only.ron", "--size", "96x54", "--tap", "gbuffer.nothing", "--out"]).arg(std::env::temp_dir()));
    assert!(!ok && text.contains("unknown tap 'gbuffer.nothing'") && text.contains("gbuffer.normal"), "{text}");
    let (ok, text) = run(pavilion().args(["render", "scenes/tests/sky_only.ron", "--time", "25:00"]));
    assert!(!ok && text.contains("--time"), "{text}");
    let (ok, text) = run(pavilion().args(["render", "scenes/tests/sky_only.ron", "--size", "0x10"]));
    assert!(!ok && text.contains("--size"), "{text}");
    let (ok, text) = run(pavilion().args(["render", "scenes/nowhere.ron"]));
    assert!(!ok && text.contains("nowhere.ron") && text.contains("cannot read"), "{text}");
}

#[test]
fn bake_normals_and_roughness_from_a_height_map() {
    let dir = tempfile::tempdir().expect("tmp");
    let height = dir.path().join("height.png");
    // A flat left half and a ramp rising to the right on the right half.
    let img = image::GrayImage::from_fn(64, 64, |x, _| image::Luma([if x < 32 { 0 } else { ((x - 32) * 8) as u8 }]));
    img.save(&height).expect("save");
    let normal = dir.path().join("normal.png");
    let (ok, text) = run(pavilion().arg("bake").arg("normals").arg(&height).arg("-o").arg(&normal));
    assert!(ok, "{text}");
    let n = image::open(&normal).expect("normal").to_rgba8();
    let flat = n.get_pixel(10, 32).0;
    assert!(flat[0].abs_diff(128) <= 1 && flat[1].abs_diff(128) <= 1 && flat[2] == 255, "flat is +Z: {flat:?}");
    let slope = n.get_pixel(48, 32).0;
    assert!(slope[0] < 120, "height rising to +X tilts the normal to -X: {slope:?}");
    let orm = dir.path().join("orm.png");
    let (ok, text) = run(pavilion().arg("bake").arg("roughness").arg(&height).arg("-o").arg(&orm).args(["--base", "0.4"]));
    assert!(ok, "{text}");
    assert!(image::open(&orm).is_ok());
    let (ok, text) = run(pavilion().arg("bake").arg("normals").arg(dir.path().join("none.png")).arg("-o").arg(&normal));
    assert!(!ok && text.contains("none.png"), "{text}");
}

#[test]
fn render_timelapse_writes_a_day_of_frames_and_a_contact_sheet() {
    let out = tempfile::tempdir().expect("tmp");
    let (ok, text) = run(pavilion().args(["render", "scenes/tests/sky_only.ron", "--size", "32x18", "--timelapse", "4", "--out"]).arg(out.path()));
    assert!(ok, "{text}");
    let mut means = Vec::new();
    for i in 0..4 {
        let img = image::open(out.path().join(format!("sky_only.timelapse.{i:03}.png"))).expect("frame").to_rgb8();
        means.push(img.pixels().map(|p| p.0.iter().map(|&c| c as u32).sum::<u32>()).sum::<u32>() as f32 / img.pixels().len() as f32);
    }
    // 00:00, 06:00, 12:00, 18:00: noon is brighter than midnight (the exposure cannot hide a day).
    assert!(means[2] > means[0], "{means:?}");
    assert!(text.contains("12:00") && text.contains("light Sun"), "{text}");
    let sheet = image::open(out.path().join("sky_only.timelapse.png")).expect("sheet");
    assert_eq!((sheet.width(), sheet.height()), (64, 36), "2x2 contact sheet");
    let (bad, text) = run(pavilion().args(["render", "scenes/tests/sky_only.ron", "--timelapse", "0"]));
    assert!(!bad && text.contains("--timelapse"), "{text}");
}

/// The README's one set-up line installs every package `.ci/run` installs, so its two
/// commands are enough on a fresh machine.
#[test]
fn the_readme_setup_line_names_every_package_ci_installs() {
    let ci = std::fs::read_to_string(common::repo().join(".ci/run")).expect(".ci/run");
    let list = ci.lines().find_map(|l| l.trim().strip_prefix("packages=(")).expect("packages=( in .ci/run");
    let packages: Vec<&str> = list.trim_end_matches(')').split_whitespace().collect();
    assert!(packages.contains(&"mesa-vulkan-drivers") && packages.len() >= 4, "{packages:?}");
    let readme = std::fs::read_to_string(common::repo().join("README.md")).expect("README");
    let setup = readme.lines().find(|l| l.contains("apt-get install")).expect("a set-up line in the README");
    for p in packages {
        assert!(setup.split_whitespace().any(|w| w == p), "the README's set-up line lacks {p}: {setup}");
    }
}

/// Workbench autosaves sit beside the user's preset; git ignores them.
#[test]
fn autosaves_are_ignored_by_git() {
    let path = pavilion::app::autosave_path(std::path::Path::new("scenes/lakeside.ron"));
    let name = path.file_name().and_then(|n| n.to_str()).expect("name").to_owned();
    let ignore = std::fs::read_to_string(common::repo().join(".gitignore")).expect(".gitignore");
    let ignored = ignore.lines().filter_map(|l| l.trim().strip_prefix('*')).any(|suffix| name.ends_with(suffix));
    assert!(ignored, "{name} is not ignored by .gitignore:\n{ignore}");
}

#[test]
fn sky_compare_prints_the_rendered_sky_against_the_cie_standard() {
    let (ok, out) = common::output(common::pavilion().args(["sky-compare", "scenes/tests/sky_only.ron", "--elevations", "45", "--cie", "12"]));
    assert!(ok, "{out}");
    assert!(out.contains("against CIE type 12") && out.contains("mean |ln(ratio)|"), "{out}");
    let rows: Vec<Vec<f64>> = out.lines().filter_map(|l| l.split_whitespace().map(|w| w.parse::<f64>().ok()).collect::<Option<Vec<f64>>>()).filter(|r| r.len() == 6).collect();
    assert_eq!(rows.len(), 15, "{out}");
    for r in &rows {
        assert!(r.iter().all(|x| x.is_finite()) && r[3] > 0.0 && r[4] > 0.0, "{r:?}");
    }
    let (ok, out) = common::output(common::pavilion().args(["sky-compare", "--cie", "7"]));
    assert!(!ok && out.contains("12, 13 and 0"), "{out}");
}

#[test]
fn ocean_stats_measures_the_sea_and_writes_json() {
    let dir = tempfile::tempdir().expect("tmp");
    let json = dir.path().join("sea.json");
    let args = ["ocean-stats", "scenes/breeze.ron", "--wind", "10", "--fetch", "10000", "--swell", "0", "--quality", "low", "--seconds", "2", "--settle", "0", "--json"];
    let (ok, out) = common::output(common::pavilion().args(args).arg(&json));
    assert!(ok, "{out}");
    assert!(out.contains("Cox-Munk") && out.contains("Monahan"), "{out}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).expect("json")).expect("parse");
    for key in ["hs_m", "mss", "whitecap_fraction", "mss_resolved", "mss_unresolved"] {
        let x = v[key].as_f64().unwrap_or(f64::NAN);
        assert!(x.is_finite() && x >= 0.0, "{key}: {x} in {v}");
    }
    assert!(v["hs_m"].as_f64().unwrap_or(0.0) > 0.5, "a 10 m/s sea has waves: {v}");
    assert_eq!(v["wind_speed_m_s"].as_f64(), Some(10.0));
    assert!(v["laws"]["cox_munk_mss"].as_f64().is_some_and(|m| m > 0.05), "{v}");
    let (ok, out) = common::output(common::pavilion().args(["ocean-stats", "--wind", "80"]));
    assert!(!ok && out.contains("--wind 80") && out.contains("0 to 50"), "{out}");
    let (ok, out) = common::output(common::pavilion().args(["ocean-stats", "--quality", "ultra"]));
    assert!(!ok && out.contains("--quality ultra"), "{out}");
}

#[test]
fn a_repro_pack_renders_again_bit_for_bit() {
    let dir = tempfile::tempdir().expect("tmp");
    let pack = dir.path().join("pack");
    let (ok, text) = common::output(
        common::pavilion()
            .args(["render", "scenes/tests/pavilion_afternoon.ron", "--size", "96x54", "--time", "15:00", "--frames", "2", "--out"])
            .arg(dir.path())
            .arg("--pack")
            .arg(&pack),
    );
    assert!(ok, "{text}");
    let manifest: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(pack.join("pack.json")).expect("manifest")).expect("json");
    assert_eq!((manifest["width"].as_u64(), manifest["height"].as_u64(), manifest["frames"].as_u64()), (Some(96), Some(54), Some(2)));
    assert!(manifest["command"].as_str().is_some_and(|c| c.contains("--time 15:00")), "{manifest}");
    assert!(manifest["adapter"]["name"].as_str().is_some_and(|n| !n.is_empty()));
    assert!(manifest["shader_hashes"]["passes/lighting.wgsl"].as_str().is_some_and(|h| h.len() == 16));
    for tap in ["lighting.hdr", "gbuffer.normal", "tonemap.ldr"] {
        assert!(pack.join("taps").join(format!("{tap}.exr")).is_file(), "{tap}");
    }
    let lighting = manifest["pipelines"].as_array().and_then(|p| p.iter().find(|x| x["shader"] == "passes/lighting.wgsl")).expect("lighting pipeline");
    let composed = std::fs::read_to_string(pack.join(lighting["composed"]["Ok"].as_str().expect("composed"))).expect("composed wgsl");
    assert!(composed.contains("fn fs_main") && !composed.contains("#import"), "imports resolved");
    for f in ["final.png", "preset.ron", "preset.source.ron", "report.json", "shaders/passes/lighting.wgsl"] {
        assert!(pack.join(f).is_file(), "{f}");
    }
    assert!(std::fs::read_to_string(pack.join("preset.ron")).expect("preset").contains("hour: 15.0"), "the override is in the pack's preset");
    // Again from the pack alone, elsewhere: the same pixels.
    let again = dir.path().join("again");
    let (ok, text) = common::output(common::pavilion().arg("render").arg("--from-pack").arg(&pack).arg("--out").arg(&again));
    assert!(ok && text.contains("bit for bit"), "{text}");
    // A pack whose preset was edited does not reproduce, and says so.
    let preset = std::fs::read_to_string(pack.join("preset.ron")).expect("preset");
    std::fs::write(pack.join("preset.ron"), preset.replace("hour: 15.0", "hour: 15.5")).expect("write");
    let (ok, text) = common::output(common::pavilion().arg("render").arg("--from-pack").arg(&pack).arg("--out").arg(&again));
    assert!(!ok && text.contains("differs from the pack's image"), "{text}");
    let (ok, text) = common::output(common::pavilion().args(["render", "--from-pack"]).arg(&pack).args(["--size", "8x8"]));
    assert!(!ok && text.contains("cannot be used with"), "{text}");
}

/// Runs a command; (exit code, stdout + stderr).
fn code(c: &mut std::process::Command) -> (i32, String) {
    let out = c.output().expect("run pavilion");
    (out.status.code().unwrap_or(-1), format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr)))
}

#[test]
fn the_command_line_keeps_its_conventions() {
    let scene = "scenes/tests/sky_only.ron";
    // Malformed values and flags that cannot go together are usage errors (2), with the form.
    let (c, text) = code(pavilion().args(["render", scene, "--size", "12x"]));
    assert!(c == 2 && text.contains("expected WIDTHxHEIGHT"), "{c}: {text}");
    let (c, text) = code(pavilion().args(["render", scene, "--time", "7h30"]));
    assert!(c == 2 && text.contains("expected HH:MM"), "{c}: {text}");
    for extra in [&["--time", "10:00"][..], &["--tap", "sky.view"], &["--frames", "3"], &["--explain"]] {
        let (c, text) = code(pavilion().args(["render", scene, "--timelapse", "4"]).args(extra));
        assert!(c == 2 && text.contains("cannot be used with"), "{extra:?}: {c}: {text}");
    }
    // A render failure is 1; no adapter is 3.
    let (c, _) = code(pavilion().args(["render", "scenes/nowhere.ron"]));
    assert_eq!(c, 1);
    if cfg!(target_os = "linux") {
        let (c, text) = code(pavilion().args(["render", scene, "--size", "8x8"]).env("WGPU_BACKEND", "dx12"));
        assert!(c == 3 && text.contains("Adapters seen"), "{c}: {text}");
    }
    // check --json: one document with every error located.
    let dir = tempfile::tempdir().expect("tmp");
    std::fs::write(dir.path().join("bad.ron"), "(\n    time: (hour: 30.0),\n)\n").expect("write");
    let (c, text) = code(pavilion().args(["check", "--json", "--scenes"]).arg(dir.path()));
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}: {text}"));
    assert_eq!(c, 1);
    let e = &doc["errors"][0];
    assert!(e["path"].as_str().is_some_and(|p| p.ends_with("bad.ron")) && e["line"] == 2 && e["col"].as_u64() > Some(0) && e["message"].as_str().is_some_and(|m| m.contains("time.hour")), "{doc}");
    // golden --junit: one test case per preset.
    let scenes = tempfile::tempdir().expect("tmp");
    std::fs::copy(common::repo().join(scene), scenes.path().join("sky_only.ron")).expect("copy");
    let junit = dir.path().join("golden.xml");
    let (c, text) = code(pavilion().args(["golden", "--scenes"]).arg(scenes.path()).arg("--junit").arg(&junit));
    assert_eq!(c, 0, "{text}");
    let xml = std::fs::read_to_string(&junit).expect("junit");
    assert!(xml.contains("<testsuite name=\"golden\" tests=\"1\" failures=\"0\"") && xml.contains("name=\"sky_only\""), "{xml}");
    // Away from the sources, the built-in shaders serve.
    let away = tempfile::tempdir().expect("tmp");
    let (c, text) = code(pavilion().current_dir(away.path()).env("XDG_CACHE_HOME", away.path()).args(["check", "--scenes"]).arg(common::repo().join("scenes/tests")));
    assert!(c == 0 && text.contains("built into pavilion"), "{c}: {text}");
}

#[test]
fn render_layers_writes_one_exr_with_named_layers_depth_and_header() {
    let dir = tempfile::tempdir().expect("tmp");
    let (ok, text) = run(pavilion()
        .args(["render", "scenes/tests/pavilion_afternoon.ron", "--size", "96x54", "--layers", "--tap", "gbuffer.normal", "--tap", "gbuffer.depth", "--out"])
        .arg(dir.path()));
    assert!(ok, "{text}");
    let path = dir.path().join("pavilion_afternoon.layers.exr");
    let image = exr::prelude::read_all_flat_layers_from_file(&path).expect("a readable EXR");
    let layer = &image.layer_data[0];
    let names: Vec<String> = layer.channel_data.list.iter().map(|c| c.name.to_string()).collect();
    for n in ["R", "G", "B", "A", "Z", "gbuffer.normal.R", "gbuffer.normal.G", "gbuffer.normal.B", "gbuffer.depth.R"] {
        assert!(names.iter().any(|x| x == n), "{n} in {names:?}");
    }
    let channel = |n: &str| layer.channel_data.list.iter().find(|c| c.name.to_string() == n).expect("channel");
    assert!(matches!(channel("R").sample_data, exr::prelude::FlatSamples::F16(_)), "HDR colour fits half floats");
    assert!(matches!(channel("Z").sample_data, exr::prelude::FlatSamples::F32(_)), "depth keeps full floats");
    assert_eq!(layer.encoding.compression, exr::prelude::Compression::ZIP16);
    // Z is metres along the view axis: within the camera's range on the pavilion, "nothing" on the sky.
    let z: Vec<f32> = (0..96 * 54).map(|i| channel("Z").sample_data.value_by_flat_index(i).to_f32()).collect();
    let d: Vec<f32> = (0..96 * 54).map(|i| channel("gbuffer.depth.R").sample_data.value_by_flat_index(i).to_f32()).collect();
    let surface: Vec<f32> = z.iter().zip(&d).filter(|(_, d)| **d > 0.0).map(|(z, _)| *z).collect();
    assert!(surface.len() > 500 && surface.iter().all(|z| (0.1..=4000.0).contains(z)), "{} surface pixels", surface.len());
    assert!(z.iter().zip(&d).filter(|(_, d)| **d <= 0.0).all(|(z, _)| *z == pavilion::capture::layers::Z_NOTHING));
    // The camera looks at the pavilion about 22 m away: the median surface is near that.
    let mut sorted = surface.clone();
    sorted.sort_by(f32::total_cmp);
    let median = sorted[sorted.len() / 2];
    assert!((5.0..80.0).contains(&median), "median Z {median} m");
    // The header carries the exposure, the camera and the preset.
    // (A reader may file a single part's attributes under the image or under its layer.)
    let get = |k: &str| {
        let key = exr::prelude::Text::from(k);
        image.attributes.other.get(&key).or_else(|| layer.attributes.other.get(&key)).unwrap_or_else(|| panic!("{k} in the header"))
    };
    assert!(matches!(get("ev100"), exr::meta::attribute::AttributeValue::F32(v) if *v > 10.0));
    assert!(matches!(get("preset"), exr::meta::attribute::AttributeValue::Text(t) if t.to_string() == "Pavilion afternoon"));
    assert!(matches!(get("cameraPosition"), exr::meta::attribute::AttributeValue::FloatVec3(_)));
    // OpenEXR's own tool reads it (installed by .ci/run).
    let header = std::process::Command::new("exrheader").arg(&path).output().expect("exrheader (Debian's openexr)");
    let header = String::from_utf8_lossy(&header.stdout);
    assert!(header.contains("gbuffer.normal.R, 16-bit floating-point") && header.contains("Z, 32-bit floating-point") && header.contains("compression (type compression): zip"), "{header}");
}
