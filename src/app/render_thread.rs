//! The workbench's renderer on a thread of its own. The UI sends what it wants drawn and goes on
//! drawing itself; this thread owns the renderer, the scene on the GPU and the views' history,
//! renders pass by pass (so the UI's paint waits behind one pass at most on a one-queue adapter
//! such as lavapipe), copies the shown tap to a texture of its own and answers. Shader reloads and scene uploads run
//! here too, in the order they were asked for, so a frame never mixes old and new state.

use std::collections::{BTreeMap, HashMap};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError, Sender, TryRecvError};
use std::sync::Arc;
use std::time::Instant;

use crate::live::{Live, Reload};
use crate::render::viewport::TapTexture;
use crate::render::{FrameReport, Renderer, View};
use crate::scene::{Preset, SceneAssets};
use crate::settings::preset::MaterialOverride;

/// One frame the UI wants, with everything it is rendered from.
pub struct Request {
    /// Increases with every request: answers come back in this order.
    pub generation: u64,
    pub preset: Preset,
    /// A preview under the interactive budget: the preset before the budget lowered its
    /// settings. The refined frame of that preset that follows is compared with it.
    pub budget_base: Option<Box<Preset>>,
    /// A/B: the right half's preset, rendered in its own view on the same clock.
    pub b: Option<Preset>,
    pub width: u32,
    pub height: u32,
    /// The refined frame's size (`width` × `height` scaled down for a preview).
    pub refined_size: (u32, u32),
    /// The full-resolution refinement (not the interactive preview).
    pub full: bool,
    /// The tap to show; None for the final image.
    pub tap: Option<&'static str>,
    /// The second viewport's tap, beside the first (Some(None): the final image); None: one viewport.
    pub side: Option<Option<&'static str>>,
    /// Particle and flicker steps since the last frame.
    pub anim_steps: u32,
    /// A refined frame under a budget: also measure what showing it at the budget's scales
    /// costs in FLIP (answered later by [`Reply::ScaleErrors`], off this thread).
    pub scale_errors: bool,
    /// Sent right behind a shader reload, for the edit's first frame: answered `Cancelled`
    /// instead when that reload failed and changed no pipeline while the request asks for
    /// what the last frame showed (the same image again).
    pub after_reload: bool,
}

/// What a frame was asked for, beyond its animation: the same again renders the same image.
#[derive(Clone, PartialEq)]
struct Asked {
    preset: Preset,
    b: Option<Preset>,
    size: (u32, u32),
    full: bool,
    tap: Option<&'static str>,
    side: Option<Option<&'static str>>,
}

impl Asked {
    fn of(r: &Request) -> Asked {
        Asked { preset: r.preset.clone(), b: r.b.clone(), size: (r.width, r.height), full: r.full, tap: r.tap, side: r.side }
    }

    /// The refined frame a preview request stands for: the preset before the budget lowered
    /// it, at the refined size.
    fn refined_of(r: &Request) -> Asked {
        let preset = r.budget_base.as_deref().unwrap_or(&r.preset).clone();
        Asked { preset, b: r.b.clone(), size: r.refined_size, full: true, tap: r.tap, side: r.side }
    }

    /// Whether the frame on screen, rendered for `self`, answers `r` (its own frame, or the
    /// refined frame its preview would stand in for).
    fn answers(&self, r: &Request) -> bool {
        *self == Asked::of(r) || (self.full && *self == Asked::refined_of(r))
    }
}

/// A rendered frame: the shown tap of A (and B), copied to textures of their own.
pub struct Rendered {
    pub generation: u64,
    pub full: bool,
    pub report: FrameReport,
    pub a: Result<TapTexture, String>,
    pub b: Option<TapTexture>,
    /// The second viewport's tap of the same frame, when one was asked for.
    pub side: Option<Result<TapTexture, String>>,
    /// The taps this frame has.
    pub taps: Vec<&'static str>,
    /// Wall time of the render and the tap's copy (ms).
    pub ms: f64,
    /// Only the display passes ran again, over the last refined frame (a tone-map or FXAA
    /// edit): the report's other times are that frame's, nothing for the budget to learn.
    pub display_rerun: bool,
}

/// A material's name and the values its file gives (the sliders start from them).
#[derive(Clone, Debug)]
pub struct MaterialInfo {
    pub name: String,
    pub roughness: f32,
    pub metalness: f32,
}

/// The frame before and after a good reload, rendered alike (a restarted view at the refined
/// frame's size, at most [`COMPARE_MAX_SIDE`] a side).
pub struct EditCompare {
    pub before: TapTexture,
    pub after: TapTexture,
}

/// The largest side of the frames a reload is compared on (ms of the CPU rasteriser count).
const COMPARE_MAX_SIDE: u32 = 640;

/// The size a frame of `w`×`h` is compared at (at most [`COMPARE_MAX_SIDE`] a side) and the
/// factor that gives it.
fn compare_size(w: u32, h: u32) -> ((u32, u32), f32) {
    let shrink = (COMPARE_MAX_SIDE as f32 / w.max(h) as f32).min(1.0);
    (((w as f32 * shrink).round().max(1.0) as u32, (h as f32 * shrink).round().max(1.0) as u32), shrink)
}

/// The tap holding a frame's final image: FXAA's output when it ran, else the tone map's.
fn shown_image(report: &FrameReport) -> &'static str {
    if report.passes.iter().any(|p| p.ran && p.name == "fxaa") { "fxaa.ldr" } else { "tonemap.ldr" }
}

/// Measures the scale's errors on a refined frame already shrunk by `shrink` to `size` (as the
/// budget's FLIP is judged), on a thread of its own (about a second of CPU at 640×360) so the
/// next frame need not wait, and sends them as [`Reply::ScaleErrors`].
fn measure_scale_errors(outbox: Sender<Reply>, repaint: Option<egui::Context>, generation: u64, rgba: Vec<u8>, size: (u32, u32), shrink: f32) {
    let spawned = std::thread::Builder::new().name("scale errors".into()).spawn(move || {
        let errors = crate::capture::diff::scale_errors(&rgba, size, shrink);
        if outbox.send(Reply::ScaleErrors { generation, errors }).is_ok()
            && let Some(ctx) = repaint
        {
            ctx.request_repaint();
        }
    });
    // Without a thread the budget keeps the errors it had.
    drop(spawned);
}

pub enum Command {
    Render(Box<Request>),
    /// Re-read a shader file (relative to the shader root) that changed at `at`.
    ReloadShader { rel: String, at: Instant },
    /// Go back to the version of `rel` before its last good reload, in memory only.
    PreviousShader { rel: String },
    /// A new scene: its assets and the preset whose material overrides apply.
    Upload(Box<SceneAssets>, Box<Preset>),
    /// Start both views' history afresh (A/B begins in lock-step).
    RestartViews,
    /// Wake this UI when an answer is ready.
    Repaint(egui::Context),
    /// Show this expression of a pass shader as the tap `probe` (None: stop probing).
    Probe(Option<crate::shader::probe::ProbeSpec>),
    /// Write a repro pack of the current state at the last frame's size into this folder.
    Pack(std::path::PathBuf),
}

pub enum Reply {
    Frame(Box<Rendered>),
    /// The frame was cancelled part way (see [`RenderThread::cancel`]); nothing to show.
    Cancelled { generation: u64 },
    /// The frame asked for right behind a reload is the one on screen: the reload failed
    /// before building anything, or left every pipeline's code as it was (a comment).
    Same { generation: u64 },
    /// A shader reload (or a return to the previous version) and every pipeline's errors after it.
    Reloaded { reload: Reload, at: Instant, errors: Vec<String>, previous: Option<String> },
    /// The pipelines a reload left for after the next frame (no frame had used them) are
    /// built: how many, the reload's file and its errors among them (the reload failed if
    /// any), and then every pipeline's errors.
    Finished { file: String, built: usize, failed: Vec<crate::live::ErrorLoc>, errors: Vec<String>, previous: Option<String> },
    /// A good reload's frame before it against the frame after it, rendered alike once the
    /// first frame with the new pipelines has been answered (so the comparison does not delay
    /// the edit's first pixels).
    Compared { file: String, diff: crate::capture::diff::FrameDiff, compare: Box<EditCompare> },
    /// A new scene is on the GPU: its materials and its files' cameras.
    Scene { materials: Vec<MaterialInfo>, cameras: Vec<crate::scene::mesh::CameraData> },
    /// The `override` constants the pipelines declare changed (after a reload or a rebuild).
    ShaderParams(Vec<crate::shader::params::ShaderParam>),
    /// The probe asked for is shown (Ok) or why it cannot be.
    Probed(Result<Option<crate::shader::probe::ProbeSpec>, String>),
    /// A repro pack was written (the command that renders it again) or why not.
    Packed(Result<String, String>),
    /// What showing the refined frame of `generation` at each of the budget's scales costs in
    /// FLIP ([`crate::capture::diff::scale_errors`]).
    ScaleErrors { generation: u64, errors: Vec<(f32, f64)> },
    /// The FLIP mean of the budget's preview before the refined frame of `generation` against
    /// that frame (both at most 640 pixels a side).
    BudgetFlip { generation: u64, flip: f64 },
}

/// The UI's end of the render thread.
pub struct RenderThread {
    commands: Sender<Command>,
    replies: Receiver<Reply>,
    cancel: Arc<AtomicBool>,
    /// The thread: it gives back its state when its commands end ([`RenderThread::stop`]).
    handle: Option<std::thread::JoinHandle<Carried>>,
}

/// What a render thread's renderer carries to the next one (after the device was lost): the
/// live scene, and per shader file the source its pipelines run and the one before it.
pub struct Carried {
    pub live: Live,
    good: HashMap<String, String>,
    before: HashMap<String, String>,
}

/// Every pipeline's errors, one line each (`label: path:line:col: message`).
pub fn pipeline_errors(renderer: &Renderer) -> Vec<String> {
    renderer.cache.error_lines()
}

pub fn materials(live: &Live) -> Vec<MaterialInfo> {
    live.scene.materials.iter().map(|m| MaterialInfo { name: m.name.clone(), roughness: m.source.roughness, metalness: m.source.metalness }).collect()
}

impl Carried {
    /// A live scene with no shader history.
    pub fn new(live: Live) -> Carried {
        Carried { live, good: HashMap::new(), before: HashMap::new() }
    }
}

impl RenderThread {
    /// Moves the live scene onto a new thread.
    pub fn spawn(live: Live) -> RenderThread {
        RenderThread::resume(Carried::new(live))
    }

    /// A render thread on what an earlier one carried (its live scene rebuilt on a new device).
    pub fn resume(carried: Carried) -> RenderThread {
        let (commands, inbox) = channel();
        let (outbox, replies) = channel();
        let cancel = Arc::new(AtomicBool::new(false));
        let mut live = carried.live;
        live.renderer.cancel = Some(cancel.clone());
        let (good, before) = (carried.good, carried.before);
        let handle = std::thread::Builder::new()
            .name("pavilion-render".into())
            .spawn(move || {
                let mut worker = Worker::new(live, outbox);
                (worker.good, worker.before) = (good, before);
                worker.run(inbox)
            })
            .expect("the operating system refused to start the render thread");
        RenderThread { commands, replies, cancel, handle: Some(handle) }
    }

    /// A render thread that has stopped: sends fail, nothing answers.
    pub fn stopped() -> RenderThread {
        let (commands, _) = channel();
        let (_, replies) = channel();
        RenderThread { commands, replies, cancel: Arc::new(AtomicBool::new(false)), handle: None }
    }

    /// Ends the thread (the frame in flight at its next pass boundary) and takes back what it
    /// carries; None when it panicked or is still busy after `wait`.
    pub fn stop(self, wait: std::time::Duration) -> Option<Carried> {
        self.cancel.store(true, Ordering::Relaxed);
        let RenderThread { commands, handle, .. } = self;
        drop(commands);
        let handle = handle?;
        let start = Instant::now();
        while !handle.is_finished() {
            if start.elapsed() > wait {
                return None;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        handle.join().ok()
    }

    /// Ends the frame being rendered at its next pass boundary (it answers `Cancelled`).
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// Sends a command; false when the thread has stopped.
    pub fn send(&self, c: Command) -> bool {
        self.commands.send(c).is_ok()
    }

    /// The next answer, if one is ready; Err when the thread has stopped.
    pub fn try_recv(&self) -> Result<Option<Reply>, ()> {
        match self.replies.try_recv() {
            Ok(r) => Ok(Some(r)),
            Err(TryRecvError::Empty) => Ok(None),
            Err(TryRecvError::Disconnected) => Err(()),
        }
    }
}

struct Worker {
    live: Live,
    view_b: View,
    /// The material overrides written to the scene's uniforms.
    applied: BTreeMap<String, MaterialOverride>,
    /// Per shader file: the source its running pipelines were built from, and the one before.
    good: HashMap<String, String>,
    before: HashMap<String, String>,
    outbox: Sender<Reply>,
    repaint: Option<egui::Context>,
    /// The parameter list the UI was last told about.
    params_version: u64,
    /// What the last frame asked for: the preset, a size for comparisons and the tap shown.
    last: Option<(Preset, u32, u32, &'static str)>,
    /// The view comparisons render in, restarted for each frame (the UI's views go on).
    compare_view: View,
    /// The size of the last full-resolution frame (a pack is rendered at it).
    full_size: Option<(u32, u32)>,
    /// The last comparison's after frame, the next one's before while nothing changed since.
    compared: Option<(CompareKey, TapTexture, crate::capture::diff::Snapshot)>,
    /// The last budget preview's final image (at most 640 a side) and the preset it stood for.
    preview: Option<(Preset, u32, u32, Vec<u8>)>,
    /// A good reload's file and the frame before it, waiting to be compared with the frame
    /// after it once the next frame is answered.
    compare_due: Option<CompareDue>,
    /// When the renderer's last frame is the refined frame of A at [`Worker::full_size`]: its
    /// preset and report (a display pass's edit is compared on it).
    last_refined: Option<(Preset, FrameReport)>,
    /// The frame answered last ran only the display passes again.
    rerun_answered: bool,
    /// A reload whose pipelines no frame had used wait to be built once the next frame is
    /// answered (or before any other command, or after [`FINISH_WAIT`] without one).
    finish_due: Option<FinishDue>,
    /// What the last frame answered was asked for.
    asked: Option<Asked>,
    /// Nothing that changes a frame has run since that one (at most reloads that failed and
    /// changed no pipeline).
    unchanged: bool,
}

/// A reload with pipelines left to build, and the file's history before it (restored if one
/// of them fails).
struct FinishDue {
    rel: String,
    reload: Reload,
    good: Option<String>,
    before: Option<String>,
}

/// How long a reload's remaining pipelines wait for the frame the UI asks for after it.
const FINISH_WAIT: std::time::Duration = std::time::Duration::from_millis(1000);

/// What a comparison frame shows: the preset, its size and the tap.
type CompareWhat = (Preset, u32, u32, &'static str);

/// A good reload's frame before it, waiting for the frame after it.
struct CompareDue {
    file: String,
    what: CompareWhat,
    before: Before,
    after: After,
}

/// Where the frame before a reload comes from.
enum Before {
    /// Made before the reload: its shown tap and its final image.
    Ready(TapTexture, Box<Shot>),
    /// Rendered once the edit's first frame has been answered, with the pipelines the reload
    /// replaced put back for it ([`crate::render::pipelines::PipelineCache::keep_replaced`]): the reload waits for no
    /// frame.
    Kept,
}

/// A comparison frame's final image: read back, or left on the GPU until the edit's frame has
/// been answered (a copy of the refined frame on screen).
enum Shot {
    Read(crate::capture::diff::Snapshot),
    OnGpu(TapTexture, FrameReport),
}

/// Where the frame after a reload comes from.
enum After {
    /// Rendered alike from a restarted view ([`Worker::compare_frame_of`]).
    Render,
    /// The frame answered, when it ran only the display passes again over the refined frame
    /// that is the before (a tone-map or FXAA edit): the same HDR image, only the edit differs.
    Rerun,
    /// The before itself: no pipeline came out different.
    Same,
}

/// What a comparison frame was rendered from: the request and the pipelines' build count.
type CompareKey = (Preset, u32, u32, &'static str, u64);

impl Worker {
    fn new(mut live: Live, outbox: Sender<Reply>) -> Worker {
        live.renderer.slice_submissions = true;
        let applied = live.preset.preset.materials.clone();
        let params_version = live.renderer.cache.params_version();
        Worker { live, view_b: View::new(), applied, good: HashMap::new(), before: HashMap::new(), outbox, repaint: None, params_version, last: None, compare_view: View::new(), compared: None, full_size: None, preview: None, compare_due: None, finish_due: None, last_refined: None, rerun_answered: false, asked: None, unchanged: false }
    }

    fn run(mut self, inbox: Receiver<Command>) -> Carried {
        self.serve(inbox);
        Carried { live: self.live, good: self.good, before: self.before }
    }

    fn serve(&mut self, inbox: Receiver<Command>) {
        loop {
            let first = match self.finish_due.is_some() {
                false => inbox.recv().map_err(|_| RecvTimeoutError::Disconnected),
                true => inbox.recv_timeout(FINISH_WAIT),
            };
            let first = match first {
                Ok(c) => c,
                Err(RecvTimeoutError::Timeout) => {
                    let finished = self.finish();
                    if !self.send(finished) {
                        return;
                    }
                    continue;
                }
                Err(RecvTimeoutError::Disconnected) => return,
            };
            // Of the frames asked for meanwhile only the newest is drawn; the rest runs in order.
            let batch: Vec<Command> = std::iter::once(first).chain(inbox.try_iter()).collect();
            let newest = batch.iter().rposition(|c| matches!(c, Command::Render(_)));
            for (i, c) in batch.into_iter().enumerate() {
                // Only a frame goes ahead of a reload's remaining pipelines.
                if !matches!(c, Command::Render(_) | Command::Repaint(_) | Command::RestartViews) {
                    let finished = self.finish();
                    if !self.send(finished) {
                        return;
                    }
                }
                if !matches!(c, Command::Render(_) | Command::ReloadShader { .. } | Command::Repaint(_) | Command::Pack(_)) {
                    self.unchanged = false;
                }
                let reply = match c {
                    // A typo's save, or a comment's: its frame would be the one on screen again.
                    Command::Render(r) if Some(i) == newest && r.after_reload && self.unchanged && self.asked.as_ref().is_some_and(|a| a.answers(&r)) => {
                        // Before and after are the same frame (compared once it is answered).
                        if let Some(due) = self.compare_due.as_mut() {
                            due.after = After::Same;
                        }
                        Some(Reply::Same { generation: r.generation })
                    }
                    Command::Render(r) if Some(i) == newest => {
                        let asked = Asked::of(&r);
                        let reply = self.render(*r);
                        self.unchanged = matches!(reply, Reply::Frame(_));
                        self.asked = self.unchanged.then_some(asked);
                        Some(reply)
                    }
                    Command::Render(_) => None,
                    Command::ReloadShader { rel, at } => {
                        let builds = self.live.renderer.cache.builds();
                        let reply = self.reload(&rel, at);
                        // A reload that built nothing (it failed, or every pipeline the last
                        // frame ran kept its code; the others wait, and that frame does not run
                        // them) left that frame as it was.
                        if self.live.renderer.cache.builds() != builds {
                            self.unchanged = false;
                        }
                        Some(reply)
                    }
                    Command::PreviousShader { rel } => self.previous(&rel),
                    Command::Upload(assets, preset) => {
                        self.live.scene = self.live.renderer.upload_scene(&assets, &preset);
                        self.applied = preset.materials.clone();
                        Some(Reply::Scene { materials: materials(&self.live), cameras: self.live.scene.cameras.clone() })
                    }
                    Command::RestartViews => {
                        self.live.view.restart();
                        self.view_b = View::new();
                        None
                    }
                    Command::Repaint(ctx) => {
                        self.repaint = Some(ctx);
                        None
                    }
                    Command::Pack(dir) => Some(Reply::Packed(self.pack(&dir))),
                    Command::Probe(spec) => {
                        // Its rebuilds would mix into the pipelines a comparison kept.
                        self.drop_comparison();
                        let result = self.live.renderer.set_probe(spec.clone()).map(|()| spec);
                        Some(Reply::Probed(result))
                    }
                };
                let version = self.live.renderer.cache.params_version();
                let params = (version != self.params_version).then(|| {
                    self.params_version = version;
                    Reply::ShaderParams(self.live.renderer.cache.shader_params())
                });
                let framed = matches!(reply, Some(Reply::Frame(_) | Reply::Same { .. }));
                if !self.send(params.into_iter().chain(reply)) {
                    return;
                }
                // A comparison waits for the first frame after its reload to be answered, and
                // is rendered once that frame is on its way to the screen, not before it.
                if framed {
                    let finished = self.finish();
                    if !self.send(finished) {
                        return;
                    }
                    let compared = self.compare_due.take().and_then(|due| self.compare_after(due));
                    if !self.send(compared) {
                        return;
                    }
                }
            }
        }
    }

    /// Sends `replies` to the UI and wakes it; false once the UI has gone.
    fn send(&self, replies: impl IntoIterator<Item = Reply>) -> bool {
        for r in replies {
            if self.outbox.send(r).is_err() {
                return false;
            }
            if let Some(ctx) = &self.repaint {
                ctx.request_repaint();
            }
        }
        true
    }

    fn apply(&mut self, materials: &BTreeMap<String, MaterialOverride>) {
        if *materials != self.applied {
            self.live.scene.apply_overrides(&self.live.renderer.queue, materials);
            self.applied = materials.clone();
        }
    }

    fn render(&mut self, r: Request) -> Reply {
        let t = Instant::now();
        if let Some(c) = &self.live.renderer.cancel {
            c.store(false, Ordering::Relaxed);
        }
        if let Some(rerun) = self.display_rerun(&r, t) {
            return rerun;
        }
        self.rerun_answered = false;
        self.last_refined = None;
        self.apply(&r.preset.materials);
        self.live.preset.preset = r.preset.clone();
        self.live.view.anim_steps = r.anim_steps;
        let report = self.live.render(r.width, r.height);
        if report.cancelled {
            return Reply::Cancelled { generation: r.generation };
        }
        if r.full && r.b.is_none() {
            self.last_refined = Some((r.preset.clone(), report.clone()));
        }
        let renderer = &self.live.renderer;
        let taps = Renderer::tap_names().into_iter().filter(|t| renderer.tap_exists(t)).collect();
        let shown = shown_image(&report);
        let name = r.tap.unwrap_or(shown);
        let (small, shrink) = compare_size(r.width, r.height);
        if r.full || self.full_size.is_none() {
            self.full_size = Some((r.width, r.height));
        }
        // Comparisons are at the refined frame's size (at most 640 a side) whatever the
        // preview's: the frame after one edit is then the frame before the next while nothing
        // else changed, and is not rendered again.
        let compared = self.full_size.map_or(small, |(w, h)| compare_size(w, h).0);
        self.last = Some((self.live.preset.preset.clone(), compared.0, compared.1, r.tap.unwrap_or("")));
        // A refined frame is read back once, at the size comparisons judge it, for the
        // preview's FLIP and the scale's errors.
        let refined = (r.full && (r.scale_errors || self.preview.is_some()))
            .then(|| self.live.renderer.final_image().ok().map(|i| crate::capture::diff::scale_rgba8(&i.to_rgba8(), (r.width, r.height), small)))
            .flatten();
        self.budget_compare(&r, refined.as_deref(), small);
        if let (true, Some(rgba)) = (r.scale_errors, refined) {
            measure_scale_errors(self.outbox.clone(), self.repaint.clone(), r.generation, rgba, small, shrink);
        }
        let renderer = &self.live.renderer;
        let a = renderer.tap_texture(name);
        let side = r.side.map(|t| renderer.tap_texture(t.unwrap_or(shown)));
        if r.b.is_some() {
            // B's preset may run what A's frame did not: every pipeline is built first.
            let finished = self.finish();
            self.send(finished);
        }
        let b = r.b.and_then(|b| {
            let a_materials = self.live.preset.preset.materials.clone();
            self.apply(&b.materials);
            self.view_b.anim_steps = r.anim_steps;
            self.live.renderer.render_frame(&mut self.view_b, &self.live.scene, &b, r.width, r.height);
            let tap = self.live.renderer.tap_texture(name).ok();
            self.apply(&a_materials);
            tap
        });
        Reply::Frame(Box::new(Rendered { generation: r.generation, full: r.full, report, a, b, side, taps, ms: t.elapsed().as_secs_f64() * 1e3, display_rerun: false }))
    }

    /// After a tone-map or FXAA edit: the refined frame the request stands for, with only the
    /// display passes run again over the last one ([`Renderer::rerender_display`]), in place of
    /// rendering a preview and then the frame. None when that is not the frame now (anything
    /// else changed, another size, A/B).
    fn display_rerun(&mut self, r: &Request, t: Instant) -> Option<Reply> {
        let preset = if r.full { &r.preset } else { r.budget_base.as_deref()? };
        let (w, h) = r.refined_size;
        if r.b.is_some() || self.full_size != Some((w, h)) {
            return None;
        }
        let report = self.live.renderer.rerender_display(&self.live.scene, preset, w, h)?;
        if report.cancelled {
            return Some(Reply::Cancelled { generation: r.generation });
        }
        let renderer = &self.live.renderer;
        let taps = Renderer::tap_names().into_iter().filter(|t| renderer.tap_exists(t)).collect();
        let shown = shown_image(&report);
        let a = renderer.tap_texture(r.tap.unwrap_or(shown));
        let side = r.side.map(|t| renderer.tap_texture(t.unwrap_or(shown)));
        self.live.preset.preset = preset.clone();
        let ((cw, ch), _) = compare_size(w, h);
        self.last = Some((preset.clone(), cw, ch, r.tap.unwrap_or("")));
        self.last_refined = Some((preset.clone(), report.clone()));
        self.rerun_answered = true;
        // The preview this request would have been is not compared with anything.
        self.preview = None;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        Some(Reply::Frame(Box::new(Rendered { generation: r.generation, full: true, report, a, b: None, side, taps, ms, display_rerun: true })))
    }

    /// Forgets a comparison still waiting, and the pipelines it kept.
    fn drop_comparison(&mut self) {
        if self.compare_due.take().is_some() {
            self.live.renderer.cache.take_replaced();
        }
    }

    /// Builds what a reload left for after the next frame ([`Command::ReloadShader`]); its
    /// answer, when one was waiting. A pipeline that fails makes the reload fail: the file's
    /// history goes back to what it was before it.
    fn finish(&mut self) -> Option<Reply> {
        let FinishDue { rel, mut reload, good, before } = self.finish_due.take()?;
        let (known, was_ok) = (reload.errors.len(), reload.ok);
        self.live.finish_reload(&mut reload);
        let failed = reload.errors.split_off(known.min(reload.errors.len()));
        if was_ok && !failed.is_empty() {
            match good {
                Some(g) => self.good.insert(rel.clone(), g),
                None => self.good.remove(&rel),
            };
            match before {
                Some(b) => self.before.insert(rel.clone(), b),
                None => self.before.remove(&rel),
            };
            // The comparison would show a version that is not the one running everywhere.
            self.drop_comparison();
        }
        let previous = self.before.contains_key(&rel).then(|| rel.clone());
        let built = reload.pipelines_after_preview;
        Some(Reply::Finished { file: reload.file, built, failed, errors: pipeline_errors(&self.live.renderer), previous })
    }

    /// Keeps a budget preview's final image; for the refined frame of the same preset after
    /// it (`refined`, already at the comparison's size `(w, h)`), the preview's FLIP against it.
    /// Keeps a budget's preview; for the refined frame after it, of the same preset, the
    /// preview's FLIP mean against it (the preview scaled up; both at most 640 pixels a side),
    /// sent as [`Reply::BudgetFlip`] from a thread of its own: the refined frame is shown
    /// without waiting for it.
    fn budget_compare(&mut self, r: &Request, refined: Option<&[u8]>, (w, h): (u32, u32)) {
        if !r.full {
            let image = self.live.renderer.final_image().ok().map(|i| i.to_rgba8());
            self.preview = r.budget_base.as_ref().and_then(|base| Some(((**base).clone(), r.width, r.height, image?)));
            return;
        }
        let (Some((base, pw, ph, rgba)), Some(refined)) = (self.preview.take(), refined) else { return };
        if base != r.preset {
            return;
        }
        let (outbox, repaint, generation, refined) = (self.outbox.clone(), self.repaint.clone(), r.generation, refined.to_vec());
        let spawned = std::thread::Builder::new().name("preview flip".into()).spawn(move || {
            let preview = crate::capture::diff::scale_rgba8(&rgba, (pw, ph), (w, h));
            let (cmp, _) = crate::capture::golden::flip_compare(w, h, &refined, &preview, crate::capture::golden::Tolerance::default());
            if outbox.send(Reply::BudgetFlip { generation, flip: cmp.mean as f64 }).is_ok()
                && let Some(ctx) = repaint
            {
                ctx.request_repaint();
            }
        });
        // Without a thread the budget learns nothing from this preview.
        drop(spawned);
    }

    /// The last frame asked for, rendered from a fresh view at its full size, as a repro pack.
    fn pack(&mut self, dir: &std::path::Path) -> Result<String, String> {
        let (w, h) = self.full_size.ok_or("no frame has been rendered yet")?;
        let preset = self.live.preset.preset.clone();
        let mut view = View::new();
        self.last_refined = None;
        let report = self.live.renderer.render_frame(&mut view, &self.live.scene, &preset, w, h);
        let command = format!("pavilion render {} --size {w}x{h}", self.live.preset.path.display());
        let input = crate::capture::pack::PackInput { renderer: &self.live.renderer, loaded: &self.live.preset, preset: &preset, report: &report, frames: 1, command };
        let m = crate::capture::pack::write(dir, input).map_err(|e| format!("{e:#}"))?;
        Ok(m.reproduce)
    }

    fn source(&self, rel: &str) -> Option<String> {
        self.live.renderer.cache.library().file(rel).map(|f| f.source.clone())
    }

    /// The comparison frame of `what` already rendered with the running pipelines, if it was.
    fn compared_frame(&self, (preset, w, h, tap): &CompareWhat) -> Option<(TapTexture, crate::capture::diff::Snapshot)> {
        let (k, texture, snap) = self.compared.as_ref()?;
        let key = (preset.clone(), *w, *h, *tap, self.live.renderer.cache.builds());
        (*k == key).then(|| (texture.clone(), snap.clone()))
    }

    /// The last frame asked for, rendered from a restarted view (or already): its shown tap and
    /// its final image.
    fn compare_frame_of(&mut self, what: CompareWhat) -> Option<(TapTexture, crate::capture::diff::Snapshot)> {
        if let Some(done) = self.compared_frame(&what) {
            return Some(done);
        }
        let key = (what.0.clone(), what.1, what.2, what.3, self.live.renderer.cache.builds());
        let (texture, snap) = self.render_compare(what)?;
        self.compared = Some((key, texture.clone(), snap.clone()));
        Some((texture, snap))
    }

    /// [`Self::compare_frame_of`] rendered with the pipelines running now, and not kept.
    fn render_compare(&mut self, (preset, w, h, tap): CompareWhat) -> Option<(TapTexture, crate::capture::diff::Snapshot)> {
        self.compare_view.restart();
        self.last_refined = None;
        let report = self.live.renderer.render_frame(&mut self.compare_view, &self.live.scene, &preset, w, h);
        if report.cancelled {
            return None;
        }
        let snap = crate::capture::diff::Snapshot::of(&self.live.renderer, &report).ok()?;
        let name = if tap.is_empty() { shown_image(&report) } else { tap };
        let texture = self.live.renderer.tap_texture(name).ok()?;
        Some((texture, snap))
    }

    fn reload(&mut self, rel: &str, at: Instant) -> Reply {
        if let Some(running) = self.source(rel) {
            self.good.entry(rel.to_owned()).or_insert(running);
        }
        // No frame is rendered before the reload for its comparison. A display pass's edit is
        // compared on the refined frame on screen, and the display passes run again over it
        // after the edit; another edit on the comparison frame already rendered, or on one
        // rendered after the edit's first frame with the replaced pipelines put back.
        let what = self.last.clone();
        let on_screen = self.live.renderer.display_only(rel) && self.last_refined.is_some();
        // A comparison still waiting keeps what it replaced no longer.
        self.drop_comparison();
        let before = match &what {
            Some(w) if on_screen => self.shown_frame(w.3).map(|(t, shot)| Before::Ready(t, Box::new(shot))),
            Some(w) => match self.compared_frame(w) {
                Some((t, snap)) => Some(Before::Ready(t, Box::new(Shot::Read(snap)))),
                None => {
                    self.live.renderer.cache.keep_replaced();
                    Some(Before::Kept)
                }
            },
            None => None,
        };
        let history = (self.good.get(rel).cloned(), self.before.get(rel).cloned());
        // The pipelines the last frame used are built now; the others after the next frame.
        let reload = self.live.reload_shader_needed_first(rel);
        // The frame after it is rendered once the next frame is answered (`Reply::Compared`).
        let after = match (reload.pipelines_rebuilt, on_screen) {
            (0, _) => After::Same,
            (_, true) => After::Rerun,
            (_, false) => After::Render,
        };
        self.compare_due = match (reload.ok, what, before) {
            (true, Some(what), Some(before)) => Some(CompareDue { file: reload.file.clone(), what, before, after }),
            _ => None,
        };
        if self.compare_due.is_none() {
            self.live.renderer.cache.take_replaced();
        }
        if let (true, Some(old), Some(new)) = (reload.ok, self.good.get(rel).cloned(), self.source(rel)) {
            if old != new {
                self.before.insert(rel.to_owned(), old);
            }
            self.good.insert(rel.to_owned(), new);
        }
        if self.live.renderer.cache.has_pending() {
            self.finish_due = Some(FinishDue { rel: rel.to_owned(), reload: reload.clone(), good: history.0, before: history.1 });
        }
        let previous = self.before.contains_key(rel).then(|| rel.to_owned());
        Reply::Reloaded { reload, at, errors: pipeline_errors(&self.live.renderer), previous }
    }

    /// The frame after a reload, made as the one before it was, and the two compared.
    fn compare_after(&mut self, due: CompareDue) -> Option<Reply> {
        let CompareDue { file, what, before, after } = due;
        let (before, a) = match (before, &after) {
            (Before::Ready(texture, shot), _) => (texture, self.read_shot(*shot)?),
            // Nothing was replaced: the frame is the same on both sides.
            (Before::Kept, After::Same) => {
                self.live.renderer.cache.take_replaced();
                self.compare_frame_of(what.clone())?
            }
            (Before::Kept, _) => {
                let mut replaced = self.live.renderer.cache.take_replaced();
                if replaced.is_empty() {
                    return None;
                }
                self.live.renderer.cache.swap(&mut replaced);
                let old = self.render_compare(what.clone());
                self.live.renderer.cache.swap(&mut replaced);
                old?
            }
        };
        let (after, b) = match after {
            After::Render => self.compare_frame_of(what)?,
            After::Rerun if self.rerun_answered => {
                let (texture, shot) = self.shown_frame(what.3)?;
                (texture, self.read_shot(shot)?)
            }
            // The frame after it was rendered otherwise: not alike.
            After::Rerun => return None,
            After::Same => (before.clone(), a.clone()),
        };
        let diff = crate::capture::diff::diff(&a, &b)?;
        Some(Reply::Compared { file, diff, compare: Box::new(EditCompare { before, after }) })
    }

    /// The refined frame the renderer rendered last, as a comparison frame: the tap `tap` (""
    /// for the final image) and its final image, both copied on the GPU (nothing read back).
    fn shown_frame(&self, tap: &'static str) -> Option<(TapTexture, Shot)> {
        let (_, report) = self.last_refined.as_ref()?;
        let renderer = &self.live.renderer;
        let image = renderer.tap_texture(shown_image(report)).ok()?;
        let shown = if tap.is_empty() { image.clone() } else { renderer.tap_texture(tap).ok()? };
        Some((shown, Shot::OnGpu(image, report.clone())))
    }

    /// A comparison frame's final image read back, at the comparison size.
    fn read_shot(&self, shot: Shot) -> Option<crate::capture::diff::Snapshot> {
        let (image, report) = match shot {
            Shot::Read(snap) => return Some(snap),
            Shot::OnGpu(image, report) => (image, report),
        };
        let image = self.live.renderer.read_tap_texture(&image).ok()?;
        let mut snap = crate::capture::diff::Snapshot::of_image(&image, &report);
        let (size, _) = compare_size(snap.width, snap.height);
        if size != (snap.width, snap.height) {
            snap.rgba = crate::capture::diff::scale_rgba8(&snap.rgba, (snap.width, snap.height), size);
            (snap.width, snap.height) = size;
        }
        Some(snap)
    }

    fn previous(&mut self, rel: &str) -> Option<Reply> {
        let at = Instant::now();
        let source = self.before.remove(rel)?;
        // A comparison still waiting would show this version as the edit's.
        self.drop_comparison();
        let (rebuilt, errors) = self.live.set_shader_source(rel, source.clone());
        let ok = errors.is_empty();
        if ok {
            self.good.insert(rel.to_owned(), source);
        }
        let errors_loc = errors.into_iter().map(|e| crate::live::ErrorLoc { path: e.path, line: e.line, col: e.col, message: e.message }).collect();
        let file = format!("{rel} (the version before the last reload; the file on disk is unchanged)");
        let reload = Reload::new(file, ok, errors_loc, rebuilt);
        Some(Reply::Reloaded { reload, at, errors: pipeline_errors(&self.live.renderer), previous: None })
    }
}
