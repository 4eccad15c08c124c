//! Every shader validates; broken shaders give errors located in the file and line that is
//! wrong, including inside imported modules; `check` catches entry-point and binding drift.

mod common;

use std::path::Path;

use pavilion::check::check_shaders;
use pavilion::shader::ShaderLibrary;

/// Replaces `from` by `to` in `rel` under `root`; returns the 1-based line of the edit.
fn edit(root: &Path, rel: &str, from: &str, to: &str) -> usize {
    let path = root.join(rel);
    let text = std::fs::read_to_string(&path).expect("read shader");
    let at = text.find(from).unwrap_or_else(|| panic!("'{from}' not in {rel}"));
    std::fs::write(&path, text.replacen(from, to, 1)).expect("write shader");
    text[..at].matches('\n').count() + 1
}

fn errors_of(root: &Path) -> Vec<pavilion::shader::ShaderError> {
    check_shaders(root).errors
}

#[test]
fn every_shader_validates_and_matches_its_pipeline_layout() {
    let report = check_shaders(&common::shaders());
    let text: Vec<String> = report.errors.iter().map(|e| e.to_string()).collect();
    assert!(report.errors.is_empty(), "{}", text.join("\n\n"));
    assert!(report.unused.is_empty(), "shaders no pipeline uses: {:?}", report.unused);
    assert!(report.files >= 12);
}

#[test]
fn a_syntax_error_is_located_in_the_pass_file() {
    let dir = common::shader_copy();
    let line = edit(dir.path(), "passes/tonemap.wgsl", "return x / (vec3<f32>(1.0) + x);", "return x / (vec3<f32>(1.0) + x)");
    let errors = errors_of(dir.path());
    let e = errors.iter().find(|e| e.path.ends_with("passes/tonemap.wgsl")).unwrap_or_else(|| panic!("{errors:?}"));
    // The parser notices the missing ';' at the start of the next token, on the next line.
    assert!(e.line == line || e.line == line + 1, "error at line {}, edit at {line}: {e}", e.line);
    assert!(e.col >= 1 && !e.source_line.is_empty());
    assert!(e.to_string().starts_with(&format!("{}:{}:{}: ", e.path, e.line, e.col)));
}

#[test]
fn an_error_inside_an_imported_module_points_at_the_module() {
    let dir = common::shader_copy();
    let line = edit(dir.path(), "lib/brdf.wgsl", "let a2 = alpha * alpha;\n    let d", "let a2 = alpha * alpah;\n    let d");
    let errors = errors_of(dir.path());
    let e = errors.iter().find(|e| e.path.ends_with("lib/brdf.wgsl")).unwrap_or_else(|| panic!("no error in brdf.wgsl: {errors:?}"));
    assert_eq!(e.line, line, "{e}");
    assert!(e.source_line.contains("alpah"), "{e}");
    assert!(e.message.contains("alpah"), "{e}");
}

#[test]
fn a_type_error_is_located() {
    let dir = common::shader_copy();
    let line = edit(dir.path(), "passes/sky.wgsl", "let dir = ray_from_pixel(view, frag.xy);", "let dir: f32 = ray_from_pixel(view, frag.xy);");
    let errors = errors_of(dir.path());
    let e = errors.iter().find(|e| e.path.ends_with("passes/sky.wgsl")).unwrap_or_else(|| panic!("{errors:?}"));
    assert_eq!(e.line, line, "{e}");
}

#[test]
fn a_renamed_entry_point_is_caught() {
    let dir = common::shader_copy();
    edit(dir.path(), "passes/tonemap.wgsl", "fn fs_main(", "fn fs_tonemap(");
    let errors = errors_of(dir.path());
    assert!(
        errors.iter().any(|e| e.path.ends_with("passes/tonemap.wgsl") && e.message.contains("'fs_main'") && e.message.contains("fs_tonemap")),
        "{errors:?}"
    );
}

#[test]
fn a_binding_that_drifts_from_the_rust_layout_is_caught() {
    let dir = common::shader_copy();
    let line = edit(dir.path(), "passes/tonemap.wgsl", "@group(0) @binding(1) var hdr", "@group(0) @binding(7) var hdr");
    let errors = errors_of(dir.path());
    let e = errors.iter().find(|e| e.message.contains("@binding(7)")).unwrap_or_else(|| panic!("{errors:?}"));
    assert_eq!(e.line, line, "{e}");
    assert!(errors.iter().any(|e| e.message.contains("declares @group(0) @binding(1)")), "{errors:?}");

    let dir = common::shader_copy();
    let line = edit(dir.path(), "passes/tonemap.wgsl", "var<uniform> tonemap", "var<storage, read> tonemap");
    let errors = errors_of(dir.path());
    let e = errors.iter().find(|e| e.message.contains("Storage") && e.message.contains("Uniform")).unwrap_or_else(|| panic!("{errors:?}"));
    assert_eq!(e.line, line, "{e}");
}

#[test]
fn a_missing_import_names_the_importing_file() {
    let dir = common::shader_copy();
    let line = edit(dir.path(), "passes/tonemap.wgsl", "#import pavilion::math::fullscreen_position", "#import pavilion::maths::fullscreen_position");
    let errors = errors_of(dir.path());
    let e = errors.iter().find(|e| e.path.ends_with("passes/tonemap.wgsl")).unwrap_or_else(|| panic!("{errors:?}"));
    assert_eq!(e.line, line, "{e}");
    assert!(e.message.contains("pavilion::maths"), "{e}");
}

#[test]
fn a_deleted_pass_shader_is_reported() {
    let dir = common::shader_copy();
    std::fs::remove_file(dir.path().join("passes/sky.wgsl")).expect("rm");
    let errors = errors_of(dir.path());
    assert!(errors.iter().any(|e| e.path.ends_with("passes/sky.wgsl") && e.message.contains("sky::main")), "{errors:?}");
}

#[test]
fn the_reverse_import_graph_finds_exactly_the_dependent_entries() {
    let lib = ShaderLibrary::load(common::shaders()).expect("library");
    let mut brdf = lib.dependents("lib/brdf.wgsl");
    brdf.sort();
    assert_eq!(brdf, vec!["debug/brdf_probe.wgsl", "passes/environment_filter.wgsl", "passes/lanterns_light.wgsl", "passes/lighting.wgsl", "passes/lighting_brdf_lut.wgsl", "passes/reflection.wgsl", "passes/transparent.wgsl", "passes/water.wgsl"]);
    let view = lib.dependents("lib/view.wgsl");
    for p in ["passes/gbuffer.wgsl", "passes/lighting.wgsl", "passes/sky.wgsl"] {
        assert!(view.iter().any(|d| d == p), "{p} imports view: {view:?}");
    }
    assert!(!view.iter().any(|d| d == "passes/tonemap.wgsl"));
    assert_eq!(lib.dependents("passes/tonemap.wgsl"), vec!["passes/tonemap.wgsl"]);
}

#[test]
fn an_import_only_module_is_checked_even_if_nothing_imports_it() {
    let dir = common::shader_copy();
    let line = edit(dir.path(), "lib/color.wgsl", "return dot(", "let unused: u32 = 1.5;\n    return dot(");
    let errors = errors_of(dir.path());
    let e = errors.iter().find(|e| e.path.ends_with("lib/color.wgsl")).unwrap_or_else(|| panic!("{errors:?}"));
    assert_eq!(e.line, line, "{e}");
}

#[test]
fn a_uniform_struct_edited_out_of_step_with_rust_fails_check_at_the_struct() {
    let dir = common::shader_copy();
    // A member inserted in the middle of SsaoParams: the offsets after it no longer match SsaoGpu.
    let line = edit(dir.path(), "passes/ssao.wgsl", "struct SsaoParams {", "struct SsaoParams {\n    extra: f32,");
    let errors = errors_of(dir.path());
    let e = errors.iter().find(|e| e.message.contains("SsaoParams")).unwrap_or_else(|| panic!("{errors:?}"));
    assert!(e.path.ends_with("passes/ssao.wgsl") && e.line == line, "{e}");
    assert!(e.message.contains("SsaoGpu") && e.message.contains("extra @0") && e.message.contains("shape @16"), "both layouts are shown: {e}");
    // A struct in an imported module points at the module: View in lib/view.wgsl.
    let dir = common::shader_copy();
    let line = edit(dir.path(), "lib/view.wgsl", "    sky: vec4<f32>,", "    sky: vec4<f32>,\n    extra: vec4<f32>,");
    let errors = errors_of(dir.path());
    let e = errors.iter().find(|e| e.message.contains("struct View ")).unwrap_or_else(|| panic!("{errors:?}"));
    assert!(e.path.ends_with("lib/view.wgsl"), "{e}");
    assert!(e.line < line, "the error points at the struct's declaration: {e}");
}

#[test]
fn every_uniform_binding_declares_its_rust_struct() {
    use pavilion::shader::layout::BindingKind;
    let mut missing = Vec::new();
    for decl in pavilion::render::passes::pipelines() {
        for (g, group) in decl.groups.iter().enumerate() {
            for b in group.iter() {
                if b.kind == BindingKind::Uniform(None) {
                    missing.push(format!("{} @group({g}) @binding({})", decl.label, b.binding));
                }
            }
        }
    }
    assert!(missing.is_empty(), "uniform bindings without a Rust struct to check: {missing:?}");
}
