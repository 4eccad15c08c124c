//! A live scene: a renderer, a preset and its assets on the GPU, with hot reload of shaders
//! and of the preset. Each reload keeps the last good state when the new one is broken.
//! `pavilion watch` drives it headless; the workbench drives it from the UI.

use std::path::{Path, PathBuf};

use crate::gpu::Gpu;
use crate::render::scene_gpu::GpuScene;
use crate::render::{FrameReport, Renderer, View};
use crate::scene::{self, LoadedPreset, Preset};

/// One located error, as `watch` prints it.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct ErrorLoc {
    pub path: String,
    pub line: usize,
    pub col: usize,
    pub message: String,
}

/// The outcome of one reload, one JSON line of `pavilion watch`.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Reload {
    pub file: String,
    pub ok: bool,
    pub errors: Vec<ErrorLoc>,
    pub pipelines_rebuilt: usize,
    /// The pipelines that depend on the file but whose code came out the same (a comment
    /// edited, a function they do not call): composed and validated, and kept running, with
    /// what was computed with them.
    #[serde(skip_serializing_if = "is_zero")]
    pub pipelines_unchanged: usize,
    /// From the file event to the first new pixels written (or to the error being known): the
    /// budget's preview where one was rendered, else the full-size frame.
    pub latency_ms: f64,
    /// From the file event to the full-size frame written, after a preview.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub refined_latency_ms: Option<f64>,
    /// The preview's size as a fraction of the output's, each way.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub preview_scale: Option<f32>,
    /// Of `pipelines_rebuilt`, those no frame had used lately, built after the preview.
    #[serde(skip_serializing_if = "is_zero")]
    pub pipelines_after_preview: usize,
    /// The settings the budget lowered for the preview.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub preview_lowered: Vec<crate::render::budget::Lowered>,
    /// The preview's FLIP (mean) against the full-size frame after it, the preview scaled up
    /// as written: what the budget learns its settings' error on this scene from.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub preview_flip: Option<f64>,
    /// After a good shader reload: what the preset sets that the shaders no longer declare
    /// (or no longer accept). The preset keeps the values; they are not applied.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub preset_errors: Vec<ErrorLoc>,
    /// After a good reload: the new frame against the last good one, both rendered alike.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diff: Option<crate::capture::diff::FrameDiff>,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

impl Reload {
    pub fn new(file: String, ok: bool, errors: Vec<ErrorLoc>, pipelines_rebuilt: usize) -> Reload {
        Reload { file, ok, errors, pipelines_rebuilt, pipelines_unchanged: 0, pipelines_after_preview: 0, latency_ms: 0.0, refined_latency_ms: None, preview_scale: None, preview_lowered: Vec::new(), preview_flip: None, preset_errors: Vec::new(), diff: None }
    }
}

pub fn located(errors: Vec<crate::scene::PresetError>) -> Vec<ErrorLoc> {
    errors
        .into_iter()
        .map(|e| ErrorLoc {
            path: e.path,
            line: e.line,
            col: e.col,
            message: match e.field {
                Some(f) => format!("field `{f}`: {}", e.message),
                None => e.message,
            },
        })
        .collect()
}

/// Parses a preset file, its errors located as `watch` and the workbench report them.
pub fn load_preset(path: &Path) -> Result<LoadedPreset, Vec<ErrorLoc>> {
    Preset::load(path).map_err(located)
}

pub struct Live {
    pub renderer: Renderer,
    pub preset: LoadedPreset,
    pub scene: GpuScene,
    /// The view the preset is rendered in: its history carries from frame to frame.
    pub view: View,
    preset_path: PathBuf,
    /// Per shader file reloaded: the source its running pipelines were last built from (a
    /// broken edit leaves them on the one before), for a new device's pipelines.
    good: std::collections::HashMap<String, String>,
    /// The file whose reload left pipelines waiting, and its last good source before it: what
    /// `good` goes back to if one of them fails.
    unconfirmed: Option<(String, Option<String>)>,
    /// The waiting pipelines' errors and how many kept their code, when a frame needed one of
    /// them before [`Live::finish_reload`] and they were built then.
    settled: Option<(Vec<crate::shader::ShaderError>, usize)>,
}

impl Live {
    pub fn new(gpu: &Gpu, shaders: &Path, preset_path: &Path) -> Result<Live, String> {
        let preset = Preset::load(preset_path).map_err(|e| e.iter().map(|x| x.to_string()).collect::<Vec<_>>().join("\n"))?;
        Live::of(gpu, shaders, preset, preset_path)
    }

    /// The live scene of a preset already loaded (and perhaps edited since), read from `preset_path`.
    pub fn of(gpu: &Gpu, shaders: &Path, preset: LoadedPreset, preset_path: &Path) -> Result<Live, String> {
        let renderer = Renderer::new(gpu, shaders).map_err(|e| e.to_string())?;
        let param_errors = renderer.shader_param_errors(&preset);
        if !param_errors.is_empty() {
            return Err(param_errors.iter().map(|x| x.to_string()).collect::<Vec<_>>().join("\n"));
        }
        let assets = scene::load_assets(&preset).map_err(|e| e.to_string())?;
        let scene = renderer.upload_scene(&assets, &preset.preset);
        Ok(Live { renderer, preset, scene, view: View::new(), preset_path: preset_path.to_path_buf(), good: Default::default(), unconfirmed: None, settled: None })
    }

    /// The file preset reloads read from (after the workbench opened another one).
    pub fn set_preset_path(&mut self, path: &Path) {
        self.preset_path = path.to_path_buf();
    }

    /// Renders the preset in its view (its history goes on). A frame that ran a pipeline still
    /// waiting after [`Live::reload_shader_needed_first`] showed the version before the edit:
    /// the waiting ones are built and the frame rendered again (the view steps twice).
    pub fn render(&mut self, width: u32, height: u32) -> FrameReport {
        let report = self.renderer.render_frame(&mut self.view, &self.scene, &self.preset.preset, width, height);
        match self.settle_pending() {
            true => self.renderer.render_frame(&mut self.view, &self.scene, &self.preset.preset, width, height),
            false => report,
        }
    }

    /// Builds the pipelines a needed-first reload left waiting if the frame just rendered ran
    /// one of them; true when it did (render the frame again).
    fn settle_pending(&mut self) -> bool {
        if !self.renderer.cache.used_pending() {
            return false;
        }
        let errors = self.renderer.cache.build_pending();
        self.settled = Some((errors, self.renderer.cache.unchanged()));
        true
    }

    /// Renders the frame from a restarted view (frame 0: the same jitter, particle time and
    /// history whatever came before) and keeps it to compare the next one with.
    pub fn render_snapshot(&mut self, width: u32, height: u32) -> Result<(FrameReport, crate::capture::diff::Snapshot), String> {
        let preset = self.preset.preset.clone();
        self.render_snapshot_of(&preset, width, height)
    }

    /// [`Live::render_snapshot`] of another preset on the same scene (the budget's lowered one).
    pub fn render_snapshot_of(&mut self, preset: &Preset, width: u32, height: u32) -> Result<(FrameReport, crate::capture::diff::Snapshot), String> {
        self.view.restart();
        let mut report = self.renderer.render_frame(&mut self.view, &self.scene, preset, width, height);
        if self.settle_pending() {
            self.view.restart();
            report = self.renderer.render_frame(&mut self.view, &self.scene, preset, width, height);
        }
        let snap = crate::capture::diff::Snapshot::of(&self.renderer, &report)?;
        Ok((report, snap))
    }

    /// The last frame with only its display passes run again, when that is the frame
    /// [`Live::render_snapshot`] would render now (a tone-map edit: see
    /// [`Renderer::rerender_display`]), kept to compare the next one with. None: render it.
    pub fn rerender_display_snapshot(&mut self, width: u32, height: u32) -> Option<Result<(FrameReport, crate::capture::diff::Snapshot), String>> {
        let report = self.renderer.rerender_display(&self.scene, &self.preset.preset, width, height)?;
        Some(crate::capture::diff::Snapshot::of(&self.renderer, &report).map(|snap| (report, snap)))
    }

    /// Re-reads one shader file and rebuilds the pipelines that depend on it.
    pub fn reload_shader(&mut self, rel: &str) -> Reload {
        self.reload_with(rel, |cache| cache.reload(rel))
    }

    fn reload_with(&mut self, rel: &str, reload: impl FnOnce(&mut crate::render::pipelines::PipelineCache) -> (usize, Vec<crate::shader::ShaderError>)) -> Reload {
        let source = |r: &Renderer| r.cache.library().file(rel).map(|f| f.source.clone());
        if let Some(running) = source(&self.renderer) {
            self.good.entry(rel.to_owned()).or_insert(running);
        }
        let (rebuilt, errors) = reload(&mut self.renderer.cache);
        if errors.is_empty()
            && let Some(new) = source(&self.renderer)
        {
            self.good.insert(rel.to_owned(), new);
        }
        let file = self.renderer.cache.library().root().join(rel).display().to_string();
        let errors: Vec<ErrorLoc> =
            errors.into_iter().map(|e| ErrorLoc { path: e.path, line: e.line, col: e.col, message: e.message }).collect();
        let mut r = Reload::new(file, errors.is_empty(), errors, rebuilt);
        r.pipelines_unchanged = self.renderer.cache.unchanged();
        r.preset_errors = located(self.renderer.shader_param_errors(&self.preset));
        r
    }

    /// [`Live::reload_shader`], building first only the pipelines the last frame used: a frame
    /// can follow at once, and [`Live::finish_reload`] builds the others after it.
    pub fn reload_shader_needed_first(&mut self, rel: &str) -> Reload {
        let previous_good = self.good.get(rel).cloned();
        self.settled = None;
        let mut r = self.reload_with(rel, |cache| cache.reload_needed_first(rel));
        r.pipelines_after_preview = self.renderer.cache.pending();
        if self.renderer.cache.has_pending() {
            self.unconfirmed = Some((rel.to_owned(), previous_good));
        }
        r
    }

    /// Builds the pipelines [`Live::reload_shader_needed_first`] left waiting; their errors
    /// make `report` fail (the file's last good version is then the one before the edit).
    pub fn finish_reload(&mut self, report: &mut Reload) {
        let (errors, unchanged) = match self.settled.take() {
            Some(settled) => settled,
            None if self.renderer.cache.has_pending() => (self.renderer.cache.build_pending(), self.renderer.cache.unchanged()),
            None => return,
        };
        report.pipelines_rebuilt -= unchanged.min(report.pipelines_rebuilt);
        report.pipelines_unchanged += unchanged;
        let unconfirmed = self.unconfirmed.take();
        if errors.is_empty() {
            return;
        }
        if let Some((rel, previous)) = unconfirmed {
            match previous {
                Some(p) => self.good.insert(rel, p),
                None => self.good.remove(&rel),
            };
        }
        report.ok = false;
        report.errors.extend(errors.into_iter().map(|e| ErrorLoc { path: e.path, line: e.line, col: e.col, message: e.message }));
    }

    /// Runs `source` for shader file `rel` (in memory; the file is not touched): the version
    /// before a reload, gone back to. A good one is what a new device's pipelines are built from.
    pub fn set_shader_source(&mut self, rel: &str, source: String) -> (usize, Vec<crate::shader::ShaderError>) {
        let (rebuilt, errors) = self.renderer.cache.set_source(rel, source.clone());
        if errors.is_empty() {
            self.good.insert(rel.to_owned(), source);
        }
        (rebuilt, errors)
    }

    /// After the device was lost: a renderer on `gpu` with every pipeline built from the
    /// shaders the lost one ran (the last good version of each file, whatever is on disk now),
    /// the scene uploaded again and the view restarted. The preset is kept as it is.
    pub fn rebuild(&mut self, gpu: &Gpu) -> Result<(), String> {
        let mut library = self.renderer.cache.library().clone();
        for (rel, source) in &self.good {
            let display = library.root().join(rel).display().to_string();
            library.insert(rel, display, source.clone());
        }
        let mut renderer = Renderer::with_library(gpu, library);
        renderer.measure_health = self.renderer.measure_health;
        let assets = scene::load_assets(&self.preset).map_err(|e| e.to_string())?;
        self.scene = renderer.upload_scene(&assets, &self.preset.preset);
        self.renderer = renderer;
        self.view = View::new();
        self.unconfirmed = None;
        self.settled = None;
        Ok(())
    }

    /// Re-reads the preset. A broken preset changes nothing; new assets are loaded only when
    /// the asset list changed, otherwise only the material overrides are rewritten.
    pub fn reload_preset(&mut self) -> Reload {
        let file = self.preset_path.display().to_string();
        let fail = |errors: Vec<ErrorLoc>| Reload::new(file.clone(), false, errors, 0);
        let next = match load_preset(&self.preset_path) {
            Ok(p) => p,
            Err(errors) => return fail(errors),
        };
        let param_errors = self.renderer.shader_param_errors(&next);
        if !param_errors.is_empty() {
            return fail(located(param_errors));
        }
        if self.preset.preset.files_differ(&next.preset) {
            match scene::load_assets(&next) {
                Ok(a) => self.scene = self.renderer.upload_scene(&a, &next.preset),
                Err(e) => return fail(vec![ErrorLoc { path: e.path, line: 0, col: 0, message: e.message }]),
            }
        } else if next.preset.materials != self.preset.preset.materials {
            self.scene.apply_overrides(&self.renderer.queue, &next.preset.materials);
        }
        self.preset = next;
        Reload::new(file, true, vec![], 0)
    }
}
