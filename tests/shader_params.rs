//! Shader-declared parameters: `override` constants found by naga reflection, documented by
//! their doc comments, set from presets (strictly checked), applied as pipeline constants and
//! kept across hot reload.

mod common;

use std::path::Path;

use pavilion::render::Renderer;
use pavilion::scene::{self, Preset};
use pavilion::shader::params::{library_params, ParamType};
use pavilion::shader::ShaderLibrary;

/// A shader folder whose tone mapper and colour module declare parameters of their own.
fn lab_shaders() -> tempfile::TempDir {
    let dir = common::shader_copy();
    let tonemap = dir.path().join("passes/tonemap.wgsl");
    let src = std::fs::read_to_string(&tonemap).expect("tonemap");
    let src = src.replacen(
        "@fragment",
        "/// Output gain of the test.\n/// @range(0, 2)\noverride test_gain: f32 = 1.0;\n/// Turns the image black.\noverride test_black: bool = false;\n@id(7) override test_steps: u32 = 3u;\n\n@fragment",
        1,
    );
    let src = src.replacen("return vec4<f32>(m, 1.0);", "return vec4<f32>(m * test_gain * select(1.0, 0.0, test_black) * f32(test_steps) / 3.0, 1.0);", 1);
    std::fs::write(&tonemap, src).expect("write tonemap");
    let color = dir.path().join("lib/color.wgsl");
    let src = std::fs::read_to_string(&color).expect("color");
    let src = src.replacen("fn luminance(", "/// Scales luminance. @range(0.5, 2)\noverride luminance_scale: f32 = 1.0;\n\nfn luminance_scaled(c: vec3<f32>) -> f32 { return luminance(c) * luminance_scale; }\n\nfn luminance(", 1);
    std::fs::write(&color, src).expect("write color");
    let bloom = dir.path().join("passes/bloom.wgsl");
    let src = std::fs::read_to_string(&bloom).expect("bloom");
    if !src.contains("luminance_scaled") {
        // Reach the module's parameter from one pipeline so it is part of a composed shader.
        let src = src.replacen("#import pavilion::color::luminance", "#import pavilion::color::{luminance, luminance_scaled}", 1);
        let src = src.replacen("luminance(", "luminance_scaled(", 1);
        std::fs::write(&bloom, src).expect("write bloom");
    }
    dir
}

fn preset_with(dir: &Path, params: &str) -> std::path::PathBuf {
    let src = std::fs::read_to_string(common::repo().join("scenes/tests/spheres_noon.ron")).expect("preset");
    let src = src.replace("../assets/spheres.glb", &common::repo().join("scenes/assets/spheres.glb").display().to_string());
    let at = src.rfind(')').expect("closing paren");
    let text = format!("{}    shader_params: {params},\n)\n", &src[..at]);
    let path = dir.join("lab.ron");
    std::fs::write(&path, text).expect("write preset");
    path
}

#[test]
fn overrides_are_found_with_their_docs_ranges_and_files() {
    let dir = lab_shaders();
    let lib = ShaderLibrary::load(dir.path()).expect("library");
    let (params, errors) = library_params(&lib);
    assert!(errors.is_empty(), "{errors:?}");
    let find = |file: &str, name: &str| params.iter().find(|p| p.file == file && p.name == name).unwrap_or_else(|| panic!("{file} {name} in {params:#?}"));
    let gain = find("passes/tonemap.wgsl", "test_gain");
    assert_eq!((gain.ty, gain.default, gain.range), (ParamType::F32, Some(1.0), Some((0.0, 2.0))));
    assert_eq!(gain.doc, "Output gain of the test.");
    let black = find("passes/tonemap.wgsl", "test_black");
    assert_eq!((black.ty, black.default), (ParamType::Bool, Some(0.0)));
    let steps = find("passes/tonemap.wgsl", "test_steps");
    assert_eq!((steps.ty, steps.default, steps.key.as_str()), (ParamType::U32, Some(3.0), "7"));
    // A module's constant belongs to the module's file, whichever pipeline reaches it.
    let scale = find("lib/color.wgsl", "luminance_scale");
    assert_eq!((scale.range, scale.doc.as_str()), (Some((0.5, 2.0)), "Scales luminance."));
    assert!(scale.line > 0);
    // The shipped water declares its patch size.
    let (shipped, _) = library_params(&ShaderLibrary::load(common::shaders()).expect("library"));
    assert!(shipped.iter().any(|p| p.file == "passes/water.wgsl" && p.name == "foam_patch_m" && p.range == Some((0.25, 8.0))));
}

#[test]
fn bad_shader_params_are_located_errors() {
    let dir = lab_shaders();
    let tmp = tempfile::tempdir().expect("tmp");
    let lib = ShaderLibrary::load(dir.path()).expect("library");
    let (known, _) = library_params(&lib);
    let cases = [
        (r#"{ "passes/nope.wgsl": { "x": 1.0 } }"#, "no shader file 'passes/nope.wgsl'"),
        (r#"{ "passes/tonemap.wgsl": { "test_gian": 1.0 } }"#, "has no `override test_gian`"),
        (r#"{ "passes/tonemap.wgsl": { "test_gain": 3.5 } }"#, "outside the range 0 to 2"),
        (r#"{ "passes/tonemap.wgsl": { "test_gain": true } }"#, "give a number"),
        (r#"{ "passes/tonemap.wgsl": { "test_black": 1.0 } }"#, "is a bool"),
        (r#"{ "passes/tonemap.wgsl": { "test_steps": 2.5 } }"#, "not a whole number"),
        (r#"{ "passes/tonemap.wgsl": { "test_steps": -1 } }"#, "not a whole number"),
        (r#"{ "lib/math.wgsl": { "x": 1.0 } }"#, "declares no `override`"),
    ];
    for (params, expected) in cases {
        let path = preset_with(tmp.path(), params);
        let lp = Preset::load(&path).unwrap_or_else(|e| panic!("{params}: {e:?}"));
        let errors = pavilion::render::pipelines::shader_param_errors(dir.path(), &known, &lp);
        assert_eq!(errors.len(), 1, "{params}: {errors:?}");
        let e = &errors[0];
        assert!(e.message.contains(expected), "{params}: {}", e.message);
        // Located at the key in the file.
        let line = lp.source.lines().nth(e.line - 1).unwrap_or("");
        assert!(line.contains("shader_params"), "{params}: line {} is {line:?}", e.line);
        assert!(e.col > line.find("shader_params").unwrap_or(0), "{params}: column {}", e.col);
    }
    // A value of the wrong kind for the schema is a parse error like any other.
    let path = preset_with(tmp.path(), r#"{ "passes/tonemap.wgsl": { "test_gain": "high" } }"#);
    assert!(Preset::load(&path).is_err());
    // `check` reports them with the shader folder.
    let path = preset_with(tmp.path(), r#"{ "passes/tonemap.wgsl": { "test_gian": 1.0 } }"#);
    let report = pavilion::check::check_presets_against(tmp.path(), Some(dir.path()));
    assert!(report.errors.iter().any(|e| e.path == path.display().to_string() && e.message.contains("test_gian")), "{:?}", report.errors);
}

fn mean_of(r: &Renderer) -> f64 {
    let img = r.final_image().expect("final image");
    img.rgba.chunks(4).map(|p| (p[0] + p[1] + p[2]) as f64).sum::<f64>() / (img.rgba.len() / 4) as f64
}

#[test]
fn values_reach_the_gpu_and_survive_a_reload() {
    let dir = lab_shaders();
    let tmp = tempfile::tempdir().expect("tmp");
    let mut r = Renderer::new(common::gpu(), dir.path()).expect("renderer");
    assert!(r.pipeline_errors().is_empty(), "{:?}", r.pipeline_errors());
    let base = Preset::load(preset_with(tmp.path(), "{}")).expect("preset");
    let s = r.upload_scene(&scene::load_assets(&base).expect("assets"), &base.preset);
    let frame = |r: &mut Renderer, p: &Preset| {
        let mut view = pavilion::render::View::new();
        r.render_frame(&mut view, &s, p, 64, 48);
        mean_of(r)
    };
    let plain = frame(&mut r, &base.preset);
    assert!(plain > 0.05, "the test frame is not black: {plain}");
    let half = Preset::load(preset_with(tmp.path(), r#"{ "passes/tonemap.wgsl": { "test_gain": 0.5 } }"#)).expect("preset");
    assert!(r.shader_param_errors(&half).is_empty());
    let dimmed = frame(&mut r, &half.preset);
    assert!((dimmed / plain - 0.5).abs() < 0.02, "gain 0.5: {dimmed} against {plain}");
    let black = Preset::load(preset_with(tmp.path(), r#"{ "passes/tonemap.wgsl": { "test_black": true, "test_steps": 6 } }"#)).expect("preset");
    assert_eq!(frame(&mut r, &black.preset), 0.0);
    let steps = Preset::load(preset_with(tmp.path(), r#"{ "passes/tonemap.wgsl": { "test_steps": 6 } }"#)).expect("preset");
    let doubled = frame(&mut r, &steps.preset);
    assert!(doubled > 1.3 * plain, "steps 6 doubles the output before it clips: {doubled} against {plain}");
    // Back to no value: the shader's own initializer.
    assert_eq!(frame(&mut r, &base.preset), plain);
    // A reload of the shader keeps the preset's value applied.
    frame(&mut r, &half.preset);
    let tonemap = dir.path().join("passes/tonemap.wgsl");
    let src = std::fs::read_to_string(&tonemap).expect("tonemap");
    std::fs::write(&tonemap, format!("{src}\nfn edited() -> f32 {{ return 1.0; }}\n")).expect("write");
    let (rebuilt, errors) = r.cache.reload("passes/tonemap.wgsl");
    assert!(rebuilt >= 1 && errors.is_empty(), "{errors:?}");
    assert_eq!(frame(&mut r, &half.preset), dimmed);
    // A constant removed while the preset still sets it is reported, not dropped quietly.
    std::fs::write(&tonemap, src.replace("override test_gain: f32 = 1.0;", "const test_gain: f32 = 1.0;")).expect("write");
    r.cache.reload("passes/tonemap.wgsl");
    let errors = r.shader_param_errors(&half);
    assert!(errors.iter().any(|e| e.message.contains("test_gain")), "{errors:?}");
}

#[test]
fn an_override_without_initializer_must_be_set() {
    let dir = lab_shaders();
    let tonemap = dir.path().join("passes/tonemap.wgsl");
    let src = std::fs::read_to_string(&tonemap).expect("tonemap");
    std::fs::write(&tonemap, src.replace("override test_gain: f32 = 1.0;", "override test_gain: f32;")).expect("write");
    let r = Renderer::new(common::gpu(), dir.path()).expect("renderer");
    let lines = r.cache.error_lines().join("\n");
    assert!(lines.contains("tonemap.wgsl") && lines.contains("`override test_gain` has no initializer"), "{lines}");
}

#[test]
fn a_saved_preset_keeps_its_shader_params() {
    let tmp = tempfile::tempdir().expect("tmp");
    let path = preset_with(tmp.path(), r#"{ "passes/water.wgsl": { "foam_patch_m": 2.0 } }"#);
    let lp = Preset::load(&path).expect("preset");
    let mut next = lp.preset.clone();
    next.shader_params.entry("passes/water.wgsl".into()).or_default().insert("foam_patch_m".into(), scene::preset::ShaderValue::Number(3.0));
    next.shader_params.entry("passes/tonemap.wgsl".into()).or_default().insert("flag".into(), scene::preset::ShaderValue::Bool(true));
    scene::preset::save(&path, &lp.source, &next).expect("save");
    let back = Preset::load(&path).expect("reload");
    assert_eq!(back.preset, next);
    assert!(back.source.contains("// The BRDF's roughness response"), "the file's comment survives:\n{}", back.source);
    // A preset without any keeps its text free of the section.
    let plain = Preset::load(common::repo().join("scenes/tests/spheres_noon.ron")).expect("preset");
    assert!(!plain.preset.to_ron().expect("ron").contains("shader_params"));
}

#[test]
fn importing_a_modules_override_by_name_says_how_to_reach_it() {
    let dir = lab_shaders();
    let bloom = dir.path().join("passes/bloom.wgsl");
    let src = std::fs::read_to_string(&bloom).expect("bloom");
    let src = src.replacen("#import pavilion::color::{luminance, luminance_scaled}", "#import pavilion::color::{luminance, luminance_scaled, luminance_scale}", 1);
    let src = src.replacen("luminance_scaled(", "luminance_scale * luminance(", 1);
    std::fs::write(&bloom, src).expect("write");
    let lib = ShaderLibrary::load(dir.path()).expect("library");
    let e = pavilion::shader::compose(&lib, "passes/bloom.wgsl").expect_err("an override cannot be imported by name");
    assert!(e.message.contains("is an `override` of pavilion::color") && e.message.contains("through a function"), "{e}");
}
