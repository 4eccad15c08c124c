//! `pavilion check`: every shader composed and validated, every pipeline's entry points and
//! bindings compared with the Rust declaration, every preset parsed strictly and its assets
//! loaded. Errors are located (`path:line:col`) and nothing stops at the first one.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::render::passes::pipelines;
use crate::scene::{gltf_load, Preset, PresetError};
use crate::shader::{compose, ShaderError, ShaderLibrary};

/// The outcome of checking a shader folder.
#[derive(Debug, Default)]
pub struct ShaderReport {
    pub files: usize,
    pub errors: Vec<ShaderError>,
    /// Entry files that no pipeline uses (not an error, but usually a leftover).
    pub unused: Vec<String>,
}

pub fn check_shaders(root: &Path) -> ShaderReport {
    let lib = match ShaderLibrary::load(root) {
        Ok(l) => l,
        Err(e) => return ShaderReport { files: 0, errors: vec![e], unused: vec![] },
    };
    let mut report = ShaderReport { files: lib.files().count(), ..Default::default() };
    let mut composed = BTreeMap::new();
    for f in lib.files() {
        match compose(&lib, &f.rel) {
            Ok(m) => {
                composed.insert(f.rel.clone(), m);
            }
            Err(e) => {
                if !report.errors.contains(&e) {
                    report.errors.push(e);
                }
            }
        }
    }
    let all = pipelines();
    for decl in &all {
        match (lib.file(decl.shader), composed.get(decl.shader)) {
            (None, _) => report.errors.push(ShaderError::unlocated(
                root.join(decl.shader).display().to_string(),
                format!("pipeline '{}' needs this shader file, which does not exist", decl.label),
            )),
            (Some(_), Some(m)) => report.errors.extend(decl.check(m, &lib)),
            (Some(_), None) => {}
        }
    }
    for f in lib.entry_files() {
        if !all.iter().any(|d| d.shader == f.rel) {
            report.unused.push(f.display.clone());
        }
    }
    report
}

/// The outcome of checking a preset folder.
#[derive(Debug, Default)]
pub struct PresetReport {
    pub files: usize,
    pub errors: Vec<PresetError>,
}

/// Parses every `.ron` under `dir` (recursively) and loads every asset it names.
pub fn check_presets(dir: &Path) -> PresetReport {
    check_presets_against(dir, None)
}

/// As [`check_presets`], and with a shader folder: every preset's `shader_params` checked
/// against the `override` constants its shaders declare.
pub fn check_presets_against(dir: &Path, shaders: Option<&Path>) -> PresetReport {
    let declared = shaders.and_then(|root| ShaderLibrary::load(root).ok().map(|lib| (root, crate::shader::params::library_params(&lib).0)));
    let mut report = PresetReport::default();
    let mut files = Vec::new();
    collect(dir, "ron", &mut files);
    files.sort();
    let mut loaded_assets: BTreeMap<PathBuf, Option<String>> = BTreeMap::new();
    for path in files {
        report.files += 1;
        match Preset::load(&path) {
            Err(errs) => report.errors.extend(errs),
            Ok(lp) => {
                if let Some((root, params)) = &declared {
                    report.errors.extend(crate::render::pipelines::shader_param_errors(root, params, &lp));
                }
                // Every file the preset names: its glTF assets and its HDRI.
                let mut named: Vec<(String, PathBuf, bool)> = lp.preset.assets.iter().enumerate().map(|(i, a)| (format!("assets[{i}].path"), lp.base_dir().join(&a.path), true)).collect();
                if let Some(h) = &lp.preset.passes.sky.hdri {
                    named.push(("passes.sky.hdri.path".into(), lp.base_dir().join(&h.path), false));
                }
                for (field, asset_path, gltf) in named {
                    let err = loaded_assets
                        .entry(asset_path.clone())
                        .or_insert_with(|| match gltf {
                            true => gltf_load::load_gltf(&asset_path).err().map(|e| e.message),
                            false => crate::scene::hdri::HdriMap::load(&asset_path).err().map(|e| e.message),
                        })
                        .clone();
                    if let Some(message) = err {
                        let off = crate::settings::ron_locate::find_key(&lp.source, &field).unwrap_or(0);
                        let (line, col, _) = crate::shader::diagnostics::line_col(&lp.source, off);
                        report.errors.push(PresetError {
                            path: path.display().to_string(),
                            line,
                            col,
                            field: Some(field),
                            message: format!("asset {}: {message}", asset_path.display()),
                        });
                    }
                }
            }
        }
    }
    report
}

pub(crate) fn collect(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            collect(&p, ext, out);
        } else if p.extension().is_some_and(|x| x == ext) {
            out.push(p);
        }
    }
}
