//! Repro packs: one folder with everything a frame came from and everything it produced, so
//! that someone else can look at it, and `render --from-pack DIR` can render it again bit for
//! bit on the same adapter.
//!
//! ```text
//! pack.json            manifest: adapter and driver, size, frames, the command, hashes
//! preset.ron           the preset as rendered (overrides applied), its assets under assets/
//! preset.source.ron    the user's preset file as it was
//! assets/              the glTF files it loads (and a .gltf's buffers and images)
//! shaders/             the shader sources the pipelines were built from
//! composed/LABEL.wgsl  each pipeline's composed WGSL (imports resolved) as naga writes it
//! taps/NAME.exr        every tap of the frame, raw values
//! final.png            the displayed image
//! report.json          per-pass GPU times, why passes skipped, the image health
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};

use crate::render::{FrameReport, Renderer};
use crate::scene::{LoadedPreset, Preset};

pub const MANIFEST: &str = "pack.json";

/// The adapter a pack was rendered on.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct AdapterRecord {
    pub name: String,
    pub vendor: u32,
    pub device: u32,
    pub device_type: String,
    pub driver: String,
    pub driver_info: String,
    pub backend: String,
}

impl AdapterRecord {
    pub fn of(i: &wgpu::AdapterInfo) -> AdapterRecord {
        AdapterRecord {
            name: i.name.clone(),
            vendor: i.vendor,
            device: i.device,
            device_type: format!("{:?}", i.device_type),
            driver: i.driver.clone(),
            driver_info: i.driver_info.clone(),
            backend: format!("{:?}", i.backend),
        }
    }
}

#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct PipelineRecord {
    pub label: String,
    pub shader: String,
    /// `composed/<label>.wgsl`, or why it did not compose.
    pub composed: Result<String, String>,
}

/// `pack.json`.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Manifest {
    pub format: u32,
    pub preset_name: String,
    /// The preset file the frame came from, as given.
    pub preset_path: String,
    pub width: u32,
    pub height: u32,
    /// Frames rendered in one view sequence; the pack holds the last.
    pub frames: u32,
    pub adapter: AdapterRecord,
    /// The command that made the frame, and the one that renders the pack again.
    pub command: String,
    pub reproduce: String,
    /// FNV-1a 64 of each shader file (relative path) and of the final image's pixels.
    pub shader_hashes: BTreeMap<String, String>,
    pub final_rgba_hash: String,
    pub pipelines: Vec<PipelineRecord>,
    pub taps: Vec<String>,
}

/// FNV-1a 64 of `bytes` as 16 hex digits.
pub fn fnv1a64(bytes: &[u8]) -> String {
    format!("{:016x}", crate::util::fnv1a64([bytes]))
}

/// A file name made of what is safe everywhere.
fn safe(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '_' { c } else { '_' }).collect()
}

/// Copies an asset (a .glb, or a .gltf with the relative files it names) into `dir`; returns
/// the copy's name relative to the pack.
fn copy_asset(src: &Path, dir: &Path, index: usize) -> Result<String> {
    let file = src.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "asset".into());
    let sub = format!("assets/{index}");
    let to = dir.join(&sub);
    std::fs::create_dir_all(&to)?;
    std::fs::copy(src, to.join(&file)).with_context(|| format!("copying asset {}", src.display()))?;
    if src.extension().is_some_and(|e| e.eq_ignore_ascii_case("gltf")) {
        let json: serde_json::Value = serde_json::from_slice(&std::fs::read(src)?).with_context(|| format!("reading {}", src.display()))?;
        let base = src.parent().unwrap_or(Path::new("."));
        for key in ["buffers", "images"] {
            for item in json[key].as_array().into_iter().flatten() {
                let Some(uri) = item["uri"].as_str().filter(|u| !u.starts_with("data:") && !u.contains("..")) else { continue };
                let target = to.join(uri);
                if let Some(parent) = target.parent() {
                    std::fs::create_dir_all(parent)?;
                }
                std::fs::copy(base.join(uri), &target).with_context(|| format!("copying {uri} of {}", src.display()))?;
            }
        }
    }
    Ok(format!("{sub}/{file}"))
}

/// What a pack is written from: the frame just rendered by `renderer`.
pub struct PackInput<'a> {
    pub renderer: &'a Renderer,
    pub loaded: &'a LoadedPreset,
    /// The preset as rendered (the file's, with the command's overrides).
    pub preset: &'a Preset,
    pub report: &'a FrameReport,
    pub frames: u32,
    pub command: String,
}

/// Writes the pack into `dir` (created; files already there are replaced).
pub fn write(dir: &Path, p: PackInput) -> Result<Manifest> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let r = p.renderer;
    // The preset as rendered, its assets pointing into the pack.
    let mut preset = p.preset.clone();
    for (i, a) in preset.assets.iter_mut().enumerate() {
        a.path = copy_asset(&p.loaded.base_dir().join(&a.path), dir, i)?;
    }
    let text = preset.to_ron().map_err(|e| anyhow!("the preset does not serialise: {e}"))?;
    super::write_atomic(&dir.join("preset.ron"), text.as_bytes())?;
    super::write_atomic(&dir.join("preset.source.ron"), p.loaded.source.as_bytes())?;
    // The shader sources the pipelines were built from (in memory: what is running).
    let mut shader_hashes = BTreeMap::new();
    for f in r.cache.library().files() {
        let path = dir.join("shaders").join(&f.rel);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)?;
        }
        super::write_atomic(&path, f.source.as_bytes())?;
        shader_hashes.insert(f.rel.clone(), fnv1a64(f.source.as_bytes()));
    }
    let mut pipelines = Vec::new();
    std::fs::create_dir_all(dir.join("composed"))?;
    for (label, shader, text) in r.cache.composed_wgsl() {
        let composed = match text {
            Ok(t) => {
                let name = format!("composed/{}.wgsl", safe(label));
                super::write_atomic(&dir.join(&name), t.as_bytes())?;
                Ok(name)
            }
            Err(e) => Err(e),
        };
        pipelines.push(PipelineRecord { label: label.to_owned(), shader: shader.to_owned(), composed });
    }
    // Every tap of the frame, and the image shown.
    let mut taps = Vec::new();
    for name in Renderer::tap_names().into_iter().filter(|t| r.tap_exists(t)) {
        let tap = r.read_tap(name).map_err(|e| anyhow!("tap {name}: {e}"))?;
        super::write_exr(&dir.join("taps").join(format!("{name}.exr")), tap.width, tap.height, &tap.rgba).with_context(|| format!("tap {name}"))?;
        taps.push(name.to_owned());
    }
    let fin = r.final_image().map_err(|e| anyhow!(e))?;
    let rgba = fin.to_rgba8();
    super::write_png(&dir.join("final.png"), fin.width, fin.height, &rgba)?;
    super::write_atomic(&dir.join("report.json"), serde_json::to_string_pretty(p.report)?.as_bytes())?;
    let manifest = Manifest {
        format: 1,
        preset_name: p.preset.name.clone(),
        preset_path: p.loaded.path.display().to_string(),
        width: p.report.width,
        height: p.report.height,
        frames: p.frames,
        adapter: AdapterRecord::of(&r.adapter),
        command: p.command,
        reproduce: format!("pavilion render --from-pack {}", dir.display()),
        shader_hashes,
        final_rgba_hash: fnv1a64(&rgba),
        pipelines,
        taps,
    };
    super::write_atomic(&dir.join(MANIFEST), serde_json::to_string_pretty(&manifest)?.as_bytes())?;
    Ok(manifest)
}

/// A pack read back: its manifest, and where its preset and shaders are.
pub struct Pack {
    pub dir: PathBuf,
    pub manifest: Manifest,
}

impl Pack {
    pub fn open(dir: &Path) -> Result<Pack> {
        let path = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&path).with_context(|| format!("{} is not a repro pack (no {MANIFEST})", dir.display()))?;
        let manifest: Manifest = serde_json::from_str(&text).with_context(|| format!("{}", path.display()))?;
        if manifest.format != 1 {
            anyhow::bail!("{}: pack format {} is not one this pavilion reads (1)", path.display(), manifest.format);
        }
        Ok(Pack { dir: dir.to_path_buf(), manifest })
    }

    pub fn preset(&self) -> PathBuf {
        self.dir.join("preset.ron")
    }

    pub fn shaders(&self) -> PathBuf {
        self.dir.join("shaders")
    }

    /// The pixels the pack's frame displayed.
    pub fn final_rgba(&self) -> Result<(u32, u32, Vec<u8>)> {
        let img = image::open(self.dir.join("final.png")).context("the pack's final.png")?.to_rgba8();
        Ok((img.width(), img.height(), img.into_raw()))
    }

    /// Shader files whose text differs from what the manifest hashed (edited after packing).
    pub fn changed_shaders(&self) -> Vec<String> {
        self.manifest
            .shader_hashes
            .iter()
            .filter(|(rel, h)| std::fs::read(self.shaders().join(rel)).map(|b| fnv1a64(&b)) .ok().as_deref() != Some(h.as_str()))
            .map(|(rel, _)| rel.clone())
            .collect()
    }
}
