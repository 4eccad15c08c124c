//! The pipeline cache: a pipeline description maps to a stable [`PipelineId`]; building
//! composes and validates the shader on the CPU, checks it against the Rust-declared layout,
//! creates it inside a wgpu error scope, and swaps it in only on success. A pipeline that
//! fails keeps its last good version.

use std::collections::BTreeMap;

use crate::shader::params::{self, ShaderParam};
use crate::shader::probe::ProbeSpec;
use crate::shader::{compose, PipelineDecl, ShaderError, ShaderLibrary};

/// A build's outcome: the parameters its module declares, the constants it was given, the
/// fingerprint of its code and the new pipeline (None: the code is the running pipeline's).
struct Built {
    pipeline: Option<Pipeline>,
    params: Vec<ShaderParam>,
    constants: Vec<(String, f64)>,
    code: u64,
}

/// Values of shader parameters: shader file to `override` name to value.
pub type ParamValues = BTreeMap<String, BTreeMap<String, f64>>;

/// Stable handle of a cached pipeline; what passes hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PipelineId(usize);

/// Fixed-function state of a render pipeline (the shader and layouts come from the decl).
#[derive(Clone, Debug)]
pub struct RenderState {
    /// Whether the pipeline reads the scene's interleaved vertex buffer.
    pub scene_vertices: bool,
    /// Vertex-buffer attributes to read when `scene_vertices` (position only for shadows).
    pub position_only: bool,
    pub targets: Vec<Option<wgpu::ColorTargetState>>,
    pub depth: Option<wgpu::DepthStencilState>,
    pub cull: Option<wgpu::Face>,
}

#[derive(Clone, Debug)]
pub enum PipelineKind {
    Render(RenderState),
    Compute,
}

#[derive(Clone, Debug)]
pub enum Pipeline {
    Render(wgpu::RenderPipeline),
    Compute(wgpu::ComputePipeline),
}

struct Entry {
    decl: &'static PipelineDecl,
    kind: PipelineKind,
    layouts: Vec<wgpu::BindGroupLayout>,
    pipeline: Option<Pipeline>,
    error: Option<Vec<ShaderError>>,
    /// The `override` constants of the last module that composed, and the values the running
    /// pipeline was built with.
    params: Vec<ShaderParam>,
    constants: Vec<(String, f64)>,
    /// The cache's build count when this pipeline was last built (0: never).
    built: u64,
    /// The fingerprint of the running pipeline's code (see [`code_fingerprint`]).
    code: Option<u64>,
    /// Asked for (`get_render`/`get_compute`) since the frame began, and in the frame before.
    used: std::sync::atomic::AtomicBool,
    used_last: bool,
    /// Built since a frame last used it: its next frame is its first, which on drivers that
    /// compile on first use (lavapipe) times the compiler too.
    fresh: bool,
    /// How long its last build that created a pipeline took (composing to the driver's
    /// pipeline), seconds; 0 before the first. The slowest go first when several build at once.
    build_s: f32,
}

/// One build's outcome and why the probe could not be applied to it.
type Attempt = (Result<Built, Vec<ShaderError>>, Option<String>);

pub struct PipelineCache {
    device: wgpu::Device,
    library: ShaderLibrary,
    entries: Vec<Entry>,
    values: ParamValues,
    /// Changes whenever the set of declared parameters may have changed.
    params_version: u64,
    /// Successful builds so far: what was rendered with older pipelines may be stale.
    builds: u64,
    /// The expression probe, applied to the pipelines of its shader, and why it failed at each
    /// one's last build (by pipeline, in the order they were registered).
    probe: Option<ProbeSpec>,
    probe_errors: std::collections::BTreeMap<usize, String>,
    /// Registered pipelines wait for [`Self::build_deferred`] instead of building one by one.
    deferred: bool,
    /// Pipelines whose shader changed while no frame used them, waiting for
    /// [`Self::build_pending`] (see [`Self::reload_needed_first`]).
    pending: Vec<PipelineId>,
    /// Of the pipelines the last [`Self::build_all`] built, those whose code came out the same
    /// as the running pipeline's, which they kept.
    unchanged: usize,
    /// While [`Self::keep_replaced`] is on: the pipelines builds replaced, the first
    /// replacement of each (see [`Replaced`]).
    kept: Option<Vec<(usize, Pipeline, Option<u64>)>>,
}

/// Pipelines a reload replaced, with their code: [`PipelineCache::swap`] puts them back in
/// place (and the new ones here), so a frame before the edit can be rendered after it.
pub struct Replaced(Vec<(usize, Pipeline, Option<u64>)>);

impl Replaced {
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

/// The stride and attributes of [`crate::scene::mesh::Vertex`].
pub const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 5] = wgpu::vertex_attr_array![
    0 => Float32x3, 1 => Float32x3, 2 => Float32x4, 3 => Float32x2, 4 => Float32x4
];

/// The per-instance attributes of the objects' vertex buffer ([`crate::render::scene_gpu::ObjectGpu`],
/// `PlacementIn` and `OrientationIn` in shaders/lib/scene.wgsl): the world matrix's columns, the normal matrix's, the
/// flags. Position-only pipelines read the first four (`PlacementIn`).
pub const OBJECT_ATTRIBUTES: [wgpu::VertexAttribute; 9] = wgpu::vertex_attr_array![
    5 => Float32x4, 6 => Float32x4, 7 => Float32x4, 8 => Float32x4, 9 => Float32x4, 10 => Float32x4, 11 => Float32x4, 12 => Float32x4, 13 => Float32x4
];

impl PipelineCache {
    pub fn new(device: wgpu::Device, library: ShaderLibrary) -> Self {
        PipelineCache { device, library, entries: Vec::new(), values: ParamValues::new(), params_version: 0, builds: 0, probe: None, probe_errors: Default::default(), deferred: false, pending: Vec::new(), unchanged: 0, kept: None }
    }

    pub fn library(&self) -> &ShaderLibrary {
        &self.library
    }

    /// Registers a pipeline and tries to build it. The ID is valid even if the build failed.
    pub fn register(&mut self, decl: &'static PipelineDecl, kind: PipelineKind) -> PipelineId {
        let layouts = decl.bind_group_layouts(&self.device);
        self.entries.push(Entry {
            decl,
            kind,
            layouts,
            pipeline: None,
            error: None,
            params: Vec::new(),
            constants: Vec::new(),
            built: 0,
            code: None,
            used: Default::default(),
            used_last: false,
            fresh: false,
            build_s: 0.0,
        });
        let id = PipelineId(self.entries.len() - 1);
        // A failed build is recorded on the entry; the ID stays valid.
        if !self.deferred {
            let _ = self.build(id);
        }
        id
    }

    /// Pipelines registered from now on are built together by [`Self::build_deferred`].
    pub fn defer_builds(&mut self) {
        self.deferred = true;
    }

    /// Builds every pipeline registered since [`Self::defer_builds`], in parallel; later
    /// registrations build at once again.
    pub fn build_deferred(&mut self) {
        self.deferred = false;
        let waiting: Vec<PipelineId> = (0..self.entries.len()).filter(|&i| self.entries[i].built == 0 && self.entries[i].error.is_none()).map(PipelineId).collect();
        self.build_all(&waiting);
    }

    pub fn get_render(&self, id: PipelineId) -> Option<&wgpu::RenderPipeline> {
        match self.used(id)?.pipeline.as_ref()? {
            Pipeline::Render(p) => Some(p),
            Pipeline::Compute(_) => None,
        }
    }

    pub fn get_compute(&self, id: PipelineId) -> Option<&wgpu::ComputePipeline> {
        match self.used(id)?.pipeline.as_ref()? {
            Pipeline::Compute(p) => Some(p),
            Pipeline::Render(_) => None,
        }
    }

    /// The entry of `id`, noted as used by the frame being recorded.
    fn used(&self, id: PipelineId) -> Option<&Entry> {
        let e = self.entries.get(id.0)?;
        e.used.store(true, std::sync::atomic::Ordering::Relaxed);
        Some(e)
    }

    /// A frame begins: what the one before it used is what [`Self::reload_needed_first`]
    /// builds first.
    pub fn begin_frame(&mut self) {
        for e in &mut self.entries {
            e.used_last = std::mem::take(e.used.get_mut());
            e.fresh &= !e.used_last;
        }
    }

    /// The passes (a pipeline's label up to `::`) whose pipelines the frame being recorded is
    /// the first to use since they were built: their times include compiling them where the
    /// driver compiles on first use, so the frame budget does not learn from them.
    pub fn first_used(&self) -> Vec<&'static str> {
        let mut passes: Vec<&'static str> = self
            .entries
            .iter()
            .filter(|e| e.fresh && e.used.load(std::sync::atomic::Ordering::Relaxed))
            .map(|e| e.decl.label.split("::").next().unwrap_or(e.decl.label))
            .collect();
        passes.sort_unstable();
        passes.dedup();
        passes
    }

    /// Bind-group layout `group` of a pipeline (from the Rust declaration, stable across builds).
    pub fn layout(&self, id: PipelineId, group: usize) -> &wgpu::BindGroupLayout {
        &self.entries[id.0].layouts[group]
    }

    /// The errors of the last failed build, if the pipeline's last build failed.
    pub fn errors(&self, id: PipelineId) -> Option<&[ShaderError]> {
        self.entries.get(id.0)?.error.as_deref()
    }

    /// Every pipeline's label and its errors, for reports.
    pub fn all_errors(&self) -> Vec<(&'static str, &[ShaderError])> {
        self.entries.iter().filter_map(|e| e.error.as_deref().map(|er| (e.decl.label, er))).collect()
    }

    /// Every error, one line each (`label: path:line:col: message`), for consoles.
    pub fn error_lines(&self) -> Vec<String> {
        self.all_errors().iter().flat_map(|(l, es)| es.iter().map(move |e| format!("{l}: {e}"))).collect()
    }

    /// Re-reads `rel` from disk and rebuilds the pipelines whose shaders depend on it.
    /// Returns (rebuilt, errors of those that failed): a pipeline whose code comes out the same
    /// (a comment edited, a function it does not call) is composed and validated but keeps
    /// its running pipeline, and is counted in [`Self::unchanged`] instead.
    pub fn reload(&mut self, rel: &str) -> (usize, Vec<ShaderError>) {
        if let Err(e) = self.library.reload(rel) {
            return (0, vec![e]);
        }
        self.rebuild_dependents(rel)
    }

    /// [`Self::reload`], building first only the pipelines the last frame used (a module many
    /// pipelines import is often imported by passes the scene does not run): the others wait
    /// for [`Self::build_pending`], keeping their last pipeline until then (a frame that runs
    /// one before that runs its previous version). Returns (rebuilt now and pending, errors of
    /// those built now); those built now whose code is unchanged are counted in
    /// [`Self::unchanged`] instead.
    pub fn reload_needed_first(&mut self, rel: &str) -> (usize, Vec<ShaderError>) {
        if let Err(e) = self.library.reload(rel) {
            return (0, vec![e]);
        }
        let ids = self.dependents(rel);
        let (now, later): (Vec<PipelineId>, Vec<PipelineId>) = ids.iter().partition(|id| {
            let e = &self.entries[id.0];
            e.used_last || e.used.load(std::sync::atomic::Ordering::Relaxed)
        });
        let errors = self.build_all(&now);
        for id in later {
            if !self.pending.contains(&id) {
                self.pending.push(id);
            }
        }
        (ids.len() - self.unchanged, errors)
    }

    /// Builds the pipelines [`Self::reload_needed_first`] left waiting; their errors (and in
    /// [`Self::unchanged`], how many of them kept their running pipeline).
    pub fn build_pending(&mut self) -> Vec<ShaderError> {
        let ids = std::mem::take(&mut self.pending);
        self.build_all(&ids)
    }

    /// From now on, every pipeline a build replaces is kept, until [`Self::take_replaced`].
    pub fn keep_replaced(&mut self) {
        self.kept = Some(Vec::new());
    }

    /// The pipelines replaced since [`Self::keep_replaced`]; keeping them stops.
    pub fn take_replaced(&mut self) -> Replaced {
        Replaced(self.kept.take().unwrap_or_default())
    }

    /// Swaps the pipelines in `r` with those running: once to run the versions from before a
    /// reload, again to go back. Each swapped pipeline counts as built anew, so what was
    /// computed with the other version is computed again ([`Self::built`]).
    pub fn swap(&mut self, r: &mut Replaced) {
        for (i, pipeline, code) in &mut r.0 {
            let Some(entry) = self.entries.get_mut(*i) else { continue };
            let Some(running) = entry.pipeline.as_mut() else { continue };
            std::mem::swap(running, pipeline);
            std::mem::swap(&mut entry.code, code);
            self.builds += 1;
            entry.built = self.builds;
        }
    }

    /// Whether pipelines wait for [`Self::build_pending`].
    pub fn has_pending(&self) -> bool {
        !self.pending.is_empty()
    }

    /// How many pipelines wait for [`Self::build_pending`].
    pub fn pending(&self) -> usize {
        self.pending.len()
    }

    /// Whether the frame just recorded ran a pipeline waiting for [`Self::build_pending`], that
    /// is, its version from before the edit (a frame that needs what the last one did not).
    pub fn used_pending(&self) -> bool {
        self.pending.iter().any(|id| self.entries[id.0].used.load(std::sync::atomic::Ordering::Relaxed))
    }

    /// Of the pipelines the last reload, rebuild or [`Self::build_pending`] built, how many
    /// came out with the running pipeline's code and kept it.
    pub fn unchanged(&self) -> usize {
        self.unchanged
    }

    /// Probes `spec` (None: no probe): the pipelines of its shader are rebuilt to write the
    /// probed value in place of their colour. A probe that cannot be applied leaves the
    /// pipelines as they are and is the error returned (and [`Self::probe_error`]).
    pub fn set_probe(&mut self, spec: Option<ProbeSpec>) -> Result<(), String> {
        if spec == self.probe {
            return self.probe_error().map_or(Ok(()), |e| Err(e.to_owned()));
        }
        let shaders: Vec<String> = self.probe.iter().chain(spec.iter()).map(|p| p.shader.clone()).collect();
        if let Some(p) = &spec
            && !self.entries.iter().any(|e| e.decl.shader == p.shader)
        {
            let known: Vec<&str> = self.entries.iter().map(|e| e.decl.shader).filter(|s| s.starts_with("passes/")).collect();
            return Err(format!("no pipeline runs '{}' (pass shaders: {})", p.shader, known.join(", ")));
        }
        self.probe = spec;
        self.probe_errors.clear();
        for i in 0..self.entries.len() {
            if shaders.iter().any(|s| s == self.entries[i].decl.shader) {
                let _ = self.build(PipelineId(i));
            }
        }
        self.probe_error().map_or(Ok(()), |e| Err(e.to_owned()))
    }

    /// The probe being shown, if any.
    pub fn probe(&self) -> Option<&ProbeSpec> {
        self.probe.as_ref()
    }

    /// Why the probe could not be applied at its pipelines' last build.
    /// (The first of its shader's pipelines to fail: a shader with several entry points, as the
    /// lighting's PCF and variance ones, fails alike at each.)
    pub fn probe_error(&self) -> Option<&str> {
        self.probe_errors.values().next().map(String::as_str)
    }

    /// Each pipeline's label, shader and composed WGSL as naga writes it back (what the
    /// device was given, with imports resolved), or why it does not compose.
    pub fn composed_wgsl(&self) -> Vec<(&'static str, &'static str, Result<String, String>)> {
        self.entries
            .iter()
            .map(|e| {
                let text = compose(&self.library, e.decl.shader).map_err(|err| err.to_string()).and_then(|m| {
                    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
                        .validate(&m)
                        .map_err(|err| err.into_inner().to_string())?;
                    naga::back::wgsl::write_string(&m, &info, naga::back::wgsl::WriterFlags::EXPLICIT_TYPES).map_err(|err| err.to_string())
                });
                (e.decl.label, e.decl.shader, text)
            })
            .collect()
    }

    /// Puts `source` in place of `rel` in memory (the file on disk is left as it is) and
    /// rebuilds the pipelines that depend on it: going back to an earlier version of a shader.
    pub fn set_source(&mut self, rel: &str, source: String) -> (usize, Vec<ShaderError>) {
        let display = self.library.root().join(rel).display().to_string();
        self.library.insert(rel, display, source);
        self.rebuild_dependents(rel)
    }

    fn rebuild_dependents(&mut self, rel: &str) -> (usize, Vec<ShaderError>) {
        let ids = self.dependents(rel);
        let errors = self.build_all(&ids);
        (ids.len() - self.unchanged, errors)
    }

    /// The labels of the pipelines whose shaders depend on `rel`.
    pub fn dependent_labels(&self, rel: &str) -> Vec<&'static str> {
        self.dependents(rel).into_iter().map(|id| self.entries[id.0].decl.label).collect()
    }

    /// The pipelines whose shaders depend on `rel`.
    fn dependents(&self, rel: &str) -> Vec<PipelineId> {
        let affected = self.library.dependents(rel);
        (0..self.entries.len()).filter(|&i| affected.iter().any(|a| a == self.entries[i].decl.shader)).map(PipelineId).collect()
    }

    /// Builds each of `ids`; the errors of those that failed (they keep their last good one).
    /// Each is composed, validated and compiled on its own (a software adapter compiles every
    /// pipeline with LLVM), so they are built on every core at once.
    fn build_all(&mut self, ids: &[PipelineId]) -> Vec<ShaderError> {
        self.pending.retain(|p| !ids.contains(p));
        self.unchanged = 0;
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(ids.len());
        let timed = |id: PipelineId| {
            let start = std::time::Instant::now();
            let attempt = self.try_build(id);
            (id, attempt, start.elapsed().as_secs_f32())
        };
        let built: Vec<(PipelineId, Attempt, f32)> = if threads <= 1 {
            ids.iter().map(|&id| timed(id)).collect()
        } else {
            // The slowest last time first: one long build started last would be the
            // reload's tail while the other cores sit idle.
            let mut order = ids.to_vec();
            order.sort_by(|a, b| self.entries[b.0].build_s.total_cmp(&self.entries[a.0].build_s));
            let next = std::sync::atomic::AtomicUsize::new(0);
            std::thread::scope(|s| {
                let workers: Vec<_> = (0..threads)
                    .map(|_| {
                        s.spawn(|| {
                            let mut done = Vec::new();
                            while let Some(&id) = order.get(next.fetch_add(1, std::sync::atomic::Ordering::Relaxed)) {
                                done.push(timed(id));
                            }
                            done
                        })
                    })
                    .collect();
                workers.into_iter().flat_map(|w| w.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic))).collect()
            })
        };
        // In the order asked, so the build counts follow it whatever thread finished first.
        let mut built = built;
        built.sort_by_key(|(id, ..)| ids.iter().position(|i| i == id));
        let mut errors = Vec::new();
        for (id, attempt, took) in built {
            // What creating its pipeline costs (a composed module with the same code is quicker).
            if matches!(&attempt.0, Ok(b) if b.pipeline.is_some()) {
                self.entries[id.0].build_s = took;
            }
            if let Err(e) = self.finish(id, attempt) {
                errors.extend(e);
            }
        }
        errors
    }

    /// Every parameter the registered pipelines' shaders declare, once per (file, name).
    pub fn shader_params(&self) -> Vec<ShaderParam> {
        let mut seen: BTreeMap<(&str, &str), &ShaderParam> = BTreeMap::new();
        for p in self.entries.iter().flat_map(|e| &e.params) {
            seen.entry((&p.file, &p.name)).or_insert(p);
        }
        seen.into_values().cloned().collect()
    }

    /// The labels of the pipelines built after the cache's build count was `stamp`
    /// ([`Self::builds`]).
    pub fn built_since(&self, stamp: u64) -> Vec<&'static str> {
        self.entries.iter().filter(|e| e.built > stamp).map(|e| e.decl.label).collect()
    }

    /// Successful builds so far; a cache of GPU results keyed on it is redone after a reload.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// The latest build among `ids`: a cache of what those pipelines computed is redone when
    /// it changes, and kept while other shaders are reloaded.
    pub fn built(&self, ids: &[PipelineId]) -> u64 {
        ids.iter().filter_map(|id| self.entries.get(id.0)).map(|e| e.built).max().unwrap_or(0)
    }

    /// Changes whenever a build may have changed [`Self::shader_params`].
    pub fn params_version(&self) -> u64 {
        self.params_version
    }

    /// Sets the shader parameters' values and rebuilds the pipelines whose constants change.
    /// Returns (rebuilt, errors of those that failed; they keep their last good pipeline).
    pub fn set_param_values(&mut self, values: &ParamValues) -> (usize, Vec<ShaderError>) {
        if *values == self.values {
            return (0, Vec::new());
        }
        self.values = values.clone();
        let stale: Vec<PipelineId> = (0..self.entries.len())
            .filter(|&i| {
                let e = &self.entries[i];
                params::constants(&e.params, &self.values, &self.library).map_or(true, |c| c != e.constants)
            })
            .map(PipelineId)
            .collect();
        let errors = self.build_all(&stale);
        (stale.len() - self.unchanged, errors)
    }

    /// Builds (or rebuilds) one pipeline; on failure the previous pipeline stays in place.
    pub fn build(&mut self, id: PipelineId) -> Result<(), Vec<ShaderError>> {
        self.unchanged = 0;
        let attempt = self.try_build(id);
        self.finish(id, attempt)
    }

    /// Puts a build's result in place (or keeps the last good pipeline and records why not).
    fn finish(&mut self, id: PipelineId, (result, probe_error): Attempt) -> Result<(), Vec<ShaderError>> {
        if self.probe.as_ref().is_some_and(|p| p.shader == self.entries[id.0].decl.shader) {
            match probe_error {
                Some(e) => self.probe_errors.insert(id.0, e),
                None => self.probe_errors.remove(&id.0),
            };
        }
        let entry = &mut self.entries[id.0];
        self.params_version += 1;
        match result {
            Ok(built) => {
                // Code the same as the running pipeline's keeps it, and what was computed
                // with it (`built` unchanged): nothing for the driver to compile again.
                if let Some(p) = built.pipeline {
                    self.builds += 1;
                    entry.built = self.builds;
                    // Its first use is still to come: the frame that last used the old build
                    // does not count (it would clear `fresh` at the next frame's beginning).
                    entry.fresh = true;
                    *entry.used.get_mut() = false;
                    if let (Some(kept), Some(old)) = (self.kept.as_mut(), entry.pipeline.take())
                        && !kept.iter().any(|(i, ..)| *i == id.0)
                    {
                        kept.push((id.0, old, entry.code));
                    }
                    entry.pipeline = Some(p);
                    entry.code = Some(built.code);
                } else {
                    self.unchanged += 1;
                }
                entry.error = None;
                entry.params = built.params;
                entry.constants = built.constants;
                Ok(())
            }
            Err(e) => {
                entry.error = Some(e.clone());
                Err(e)
            }
        }
    }

    /// The pipeline (or its errors), and why the probe could not be applied to it.
    fn try_build(&self, id: PipelineId) -> Attempt {
        let mut probe_error = None;
        let result = self.try_build_probed(id, &mut probe_error);
        (result, probe_error)
    }

    fn try_build_probed(&self, id: PipelineId, probe_error: &mut Option<String>) -> Result<Built, Vec<ShaderError>> {
        let entry = &self.entries[id.0];
        let decl = entry.decl;
        let mut module = compose(&self.library, decl.shader).map_err(|e| vec![e])?;
        let layout_errors = decl.check(&module, &self.library);
        if !layout_errors.is_empty() {
            return Err(layout_errors);
        }
        let reflected = params::reflect(&module, &self.library, decl.shader);
        let constants = params::constants(&reflected, &self.values, &self.library)?;
        let entry_of = |stage: crate::shader::Stage| decl.entries.iter().find(|e| e.stage == stage).map(|e| e.name);
        if let Some(spec) = self.probe.as_ref().filter(|p| p.shader == decl.shader) {
            let mut probed = module.clone();
            // Through this pipeline's own entry point: a shader may hold several.
            let drawn = entry_of(crate::shader::Stage::Fragment).or_else(|| entry_of(crate::shader::Stage::Compute));
            match crate::shader::probe::apply(&mut probed, &self.library, spec, drawn).and_then(|()| {
                naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
                    .validate(&probed)
                    .map(|_| ())
                    .map_err(|e| format!("the probed shader did not validate: {}", e.into_inner()))
            }) {
                Ok(()) => module = probed,
                Err(e) => *probe_error = Some(format!("probe {spec}: {e}")),
            }
        }
        let code = code_fingerprint(&module, &constants);
        if entry.pipeline.is_some() && code.is_some() && entry.code == code {
            return Ok(Built { pipeline: None, params: reflected, constants, code: code.unwrap_or_default() });
        }
        let constant_refs: Vec<(&str, f64)> = constants.iter().map(|(k, v)| (k.as_str(), *v)).collect();
        let options = || wgpu::PipelineCompilationOptions { constants: &constant_refs, ..Default::default() };
        let device = &self.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(decl.label),
            source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(module)),
        });
        let layout_refs: Vec<Option<&wgpu::BindGroupLayout>> = entry.layouts.iter().map(Some).collect();
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(decl.label),
            bind_group_layouts: &layout_refs,
            immediate_size: 0,
        });
        let pipeline = match &entry.kind {
            PipelineKind::Render(state) => {
                let attrs: &[wgpu::VertexAttribute] = if state.position_only { &VERTEX_ATTRIBUTES[..1] } else { &VERTEX_ATTRIBUTES };
                let objects: &[wgpu::VertexAttribute] = if state.position_only { &OBJECT_ATTRIBUTES[..4] } else { &OBJECT_ATTRIBUTES };
                let buffers = [
                    Some(wgpu::VertexBufferLayout { array_stride: std::mem::size_of::<crate::scene::mesh::Vertex>() as u64, step_mode: wgpu::VertexStepMode::Vertex, attributes: attrs }),
                    Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<crate::render::scene_gpu::ObjectGpu>() as u64,
                        step_mode: wgpu::VertexStepMode::Instance,
                        attributes: objects,
                    }),
                ];
                let fragment = entry_of(crate::shader::Stage::Fragment).map(|name| wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(name),
                    compilation_options: options(),
                    targets: &state.targets,
                });
                Pipeline::Render(device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(decl.label),
                    layout: Some(&layout),
                    vertex: wgpu::VertexState {
                        module: &shader,
                        entry_point: entry_of(crate::shader::Stage::Vertex),
                        compilation_options: options(),
                        buffers: if state.scene_vertices { &buffers } else { &[] },
                    },
                    primitive: wgpu::PrimitiveState { cull_mode: state.cull, ..Default::default() },
                    depth_stencil: state.depth.clone(),
                    multisample: Default::default(),
                    fragment,
                    multiview_mask: None,
                    cache: None,
                }))
            }
            PipelineKind::Compute => Pipeline::Compute(device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(decl.label),
                layout: Some(&layout),
                module: &shader,
                entry_point: entry_of(crate::shader::Stage::Compute),
                compilation_options: options(),
                cache: None,
            })),
        };
        if let Some(err) = pollster::block_on(scope.pop()) {
            let path = self.library.file(decl.shader).map_or_else(|| decl.shader.to_owned(), |f| f.display.clone());
            return Err(vec![ShaderError::unlocated(path, format!("wgpu rejected pipeline '{}': {err}", decl.label))]);
        }
        Ok(Built { pipeline: Some(pipeline), params: reflected, constants, code: code.unwrap_or_default() })
    }
}

/// A fingerprint of what the driver is given for a module with these constants: the module
/// written back as WGSL (no comments, spans or line numbers; SPIR-V would need the overrides
/// resolved first) and the constants' values. None where the module cannot be written (it is
/// then always built).
fn code_fingerprint(module: &naga::Module, constants: &[(String, f64)]) -> Option<u64> {
    use std::hash::{Hash, Hasher};
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all()).validate(module).ok()?;
    let text = naga::back::wgsl::write_string(module, &info, naga::back::wgsl::WriterFlags::EXPLICIT_TYPES).ok()?;
    let mut h = std::collections::hash_map::DefaultHasher::new();
    text.hash(&mut h);
    for (name, value) in constants {
        name.hash(&mut h);
        value.to_bits().hash(&mut h);
    }
    Some(h.finish())
}

/// A preset's shader parameter values as the pipeline cache takes them.
pub fn param_values(preset: &crate::settings::preset::Preset) -> ParamValues {
    preset.shader_params.iter().map(|(f, m)| (f.clone(), m.iter().map(|(n, v)| (n.clone(), v.as_f64())).collect())).collect()
}

/// Each value a preset's `shader_params` sets that the shaders do not declare, or of the wrong
/// type, or outside the declared range: an error located at its key in the preset file.
pub fn shader_param_errors(
    root: &std::path::Path,
    known: &[ShaderParam],
    loaded: &crate::settings::preset::LoadedPreset,
) -> Vec<crate::settings::preset::PresetError> {
    use crate::settings::preset::ShaderValue;
    let given = loaded
        .preset
        .shader_params
        .iter()
        .map(|(f, m)| {
            let m = m.iter().map(|(n, v)| (n.clone(), params::GivenValue { value: v.as_f64(), is_bool: matches!(v, ShaderValue::Bool(_)) }));
            (f.clone(), m.collect())
        })
        .collect();
    params::check_values(root, known, &given)
        .into_iter()
        .map(|p| {
            let file = crate::settings::ron_locate::key_segment(&p.file);
            let field = match &p.name {
                Some(n) => format!("shader_params.{file}.{n}"),
                None => format!("shader_params.{file}"),
            };
            loaded.error_at(&field, p.message)
        })
        .collect()
}
