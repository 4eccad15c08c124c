//! The workbench: an eframe window on the same wgpu device as the renderer. The viewport shows
//! the final image or any tap (channels, value range, false colour, NaN/Inf highlight, pixel
//! inspector); the passes are listed in frame order with their GPU time; the preset's settings
//! are sliders with their documentation as tooltips; shaders and the preset hot-reload.
//! This is the only module that uses egui.

pub mod files;
mod render_thread;
mod view;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::gpu::Gpu;
use crate::live::{Live, Reload};
use crate::render::passes::{shader_pass, PASSES};
use crate::render::FrameReport;
use crate::scene::LoadedPreset;
use crate::shader::params::{ParamType, ShaderParam};
use crate::settings::preset::{schema, Preset};
use crate::settings::{ControlKind, FieldInfo, Settings, Value};
use crate::shader::watcher::{Change, Watcher};
use render_thread::{Command, MaterialInfo, RenderThread, Reply, Request};
use view::{ViewSettings, ViewState, Viewer};

/// Options of `pavilion open`.
pub struct OpenOptions {
    pub adapter: Option<String>,
    pub shaders: PathBuf,
    pub preset: PathBuf,
    /// Save a screenshot of the window after the first full-resolution frame, then exit.
    pub screenshot: Option<PathBuf>,
    /// Write the responsiveness record here when the window closes or on Ctrl-C / SIGTERM.
    pub stats: Option<PathBuf>,
}

/// What `pavilion open --stats FILE` writes: how responsive the session was, measured from
/// inside it (milliseconds, in the order they happened).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct UiStats {
    /// Wall time of every UI frame: the whole of each `ui` update (the renderer runs on its own
    /// thread and is not waited for).
    pub ui_frame_ms: Vec<f64>,
    /// The whole of every UI frame as eframe measures it: `ui`, tessellation and painting (the
    /// wait for the display's vsync excluded), one frame late.
    pub paint_frame_ms: Vec<f64>,
    /// Wall time of every finished render of the viewport (A and B, with the tap's readback).
    pub render_ms: Vec<f64>,
    /// From the change of a file on disk (shader or preset) to the end of the first render
    /// after its successful reload.
    pub edit_to_pixels_ms: Vec<f64>,
    /// Every loss of the device and how the workbench came back from it.
    pub device_lost: Vec<DeviceLoss>,
}

/// A lost device and the new one after it.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct DeviceLoss {
    /// Why, as the driver said it.
    pub why: String,
    /// Whether the workbench renders again, on a new device.
    pub recovered: bool,
    /// From noticing the loss to the new renderer's pipelines built and scene uploaded (ms).
    pub recovery_ms: f64,
    /// Renders finished before the loss (`render_ms`'s length then): those after it are the
    /// new device's.
    pub renders_before: usize,
    /// What did not come back, when something did not.
    pub error: Option<String>,
}

impl UiStats {
    /// Writes the record atomically as JSON, with medians and 95th percentiles beside it.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        let summary = |v: &[f64]| {
            let mut s = v.to_vec();
            s.sort_by(f64::total_cmp);
            let at = |q: f64| s.get(((s.len() as f64 - 1.0) * q).round() as usize).copied();
            serde_json::json!({ "count": s.len(), "median": at(0.5), "p95": at(0.95) })
        };
        let v = serde_json::json!({
            "ui_frame_ms": self.ui_frame_ms,
            "paint_frame_ms": self.paint_frame_ms,
            "render_ms": self.render_ms,
            "edit_to_pixels_ms": self.edit_to_pixels_ms,
            "device_lost": self.device_lost,
            "summary": {
                "ui_frame_ms": summary(&self.ui_frame_ms),
                "paint_frame_ms": summary(&self.paint_frame_ms),
                "render_ms": summary(&self.render_ms),
                "edit_to_pixels_ms": summary(&self.edit_to_pixels_ms),
            },
        });
        let text = serde_json::to_string_pretty(&v).map_err(std::io::Error::other)?;
        crate::capture::write_atomic(path, text.as_bytes())
    }
}

/// The stats a workbench records and where they go (shared with the signal handler).
type StatsSink = (PathBuf, std::sync::Arc<std::sync::Mutex<UiStats>>);

fn write_stats(sink: &StatsSink) {
    let stats = sink.1.lock().map(|s| s.clone()).unwrap_or_default();
    match stats.write(&sink.0) {
        Ok(()) => println!("wrote {}", sink.0.display()),
        Err(e) => eprintln!("--stats {}: {e}", sink.0.display()),
    }
}

/// Opens the workbench window. Fails with a clear message when there is no display.
pub fn open(opts: OpenOptions) -> anyhow::Result<()> {
    let has_display = std::env::var_os("DISPLAY").is_some() || std::env::var_os("WAYLAND_DISPLAY").is_some();
    if !has_display {
        anyhow::bail!(
            "no display to open the workbench on (DISPLAY and WAYLAND_DISPLAY are unset).\n  Headless: `pavilion render {0}` or `pavilion watch {0}`.\n  Virtual display: `xvfb-run -s '-screen 0 1600x1000x24' pavilion open {0}`.",
            opts.preset.display()
        );
    }
    let gpu = Gpu::headless(opts.adapter.as_deref())?;
    let live = Live::new(&gpu, &opts.shaders, &opts.preset).map_err(|e| anyhow::anyhow!(e))?;
    let watcher = Watcher::new(&opts.shaders, Some(&opts.preset)).map_err(|e| anyhow::anyhow!(e))?;
    let mut app = Workbench::new(live, watcher, opts.preset.clone(), opts.screenshot);
    app.keep_device(gpu, opts.adapter.clone());
    // `lose-device` on standard input destroys the device, as a driver reset would lose it.
    let lose = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let on_lose = lose.clone();
    std::thread::spawn(move || {
        use std::io::BufRead;
        for line in std::io::stdin().lock().lines().map_while(Result::ok) {
            if line.trim() == "lose-device" {
                on_lose.store(true, std::sync::atomic::Ordering::SeqCst);
            }
        }
    });
    app.lose_on = Some(lose);
    if let Some(path) = opts.stats {
        let sink: StatsSink = (path, Default::default());
        let on_signal = sink.clone();
        // Ctrl-C or SIGTERM: the record is written from the handler, whatever the UI is doing.
        ctrlc::set_handler(move || {
            write_stats(&on_signal);
            std::process::exit(0);
        })
        .map_err(|e| anyhow::anyhow!("cannot handle Ctrl-C and SIGTERM for --stats: {e}"))?;
        app.stats = Some(sink);
    }
    // A window paints with the renderer's device, so a lost device takes the window with it:
    // the workbench recovers on a new device and a new window opens on that one, as it was.
    let mut first = true;
    loop {
        let setup = app.wgpu_setup().ok_or_else(|| anyhow::anyhow!("the workbench has no device"))?;
        let options = eframe::NativeOptions {
            viewport: egui::ViewportBuilder::default().with_inner_size([1500.0, 900.0]).with_title("Pavilion"),
            renderer: eframe::Renderer::Wgpu,
            wgpu_options: egui_wgpu::WgpuConfiguration { wgpu_setup: setup, ..Default::default() },
            ..Default::default()
        };
        let restore = std::mem::replace(&mut first, false);
        let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            eframe::run_native(
                "Pavilion",
                options,
                Box::new(|cc| {
                    if let (true, Some(storage)) = (restore, cc.storage) {
                        app.restore(storage);
                    }
                    Ok(Box::new(Window(&mut app)))
                }),
            )
        }));
        match run {
            Ok(result) => result.map_err(|e| anyhow::anyhow!("the window failed: {e}"))?,
            // A device lost between the workbench's frame and egui's paint of it panics in
            // the painter: the window is gone, the workbench is not.
            Err(panic) if app.device_lost().is_some() => {
                eprintln!("the window's painter stopped on the lost device");
                app.needs_new_window = true;
                drop(panic);
            }
            Err(panic) => std::panic::resume_unwind(panic),
        }
        if !(app.needs_new_window && app.recover()) {
            app.shutdown();
            return Ok(());
        }
    }
}

/// The workbench in one window (a lost device closes it; the next window shows the same workbench).
struct Window<'a>(&'a mut Workbench);

impl eframe::App for Window<'_> {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        eframe::App::ui(self.0, ui, frame)
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::App::save(self.0, storage)
    }

    fn on_exit(&mut self) {
        eframe::App::on_exit(self.0)
    }
}

/// The viewport's thread on `live`'s device, with its pipelines' errors as console lines.
fn viewer_on(live: &Live) -> (Viewer, Vec<String>) {
    let (device, queue) = (live.renderer.device.clone(), live.renderer.queue.clone());
    let pass = crate::render::viewport::ViewportPass::new(&device, live.renderer.cache.library().clone());
    let errors = pass.cache.error_lines().into_iter().map(|e| format!("pipeline {e}")).collect();
    (Viewer::spawn(device, queue, pass), errors)
}

/// What the workbench remembers between sessions (eframe's storage; the window's place and
/// size and the panels' sizes are kept by eframe itself).
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Remembered {
    pub view: ViewSettings,
    pub render_scale: f32,
    pub interactive_budget_ms: f32,
    /// The preset edited last.
    pub last_preset: Option<PathBuf>,
    /// Where each panel is docked.
    pub layout: Layout,
}

/// Where a panel is docked in the window.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Dock {
    #[default]
    Left,
    Right,
    Bottom,
    Hidden,
}

impl Dock {
    pub const ALL: [Dock; 4] = [Dock::Left, Dock::Right, Dock::Bottom, Dock::Hidden];
}

/// The workbench's panels around the viewport.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PanelKind {
    /// The view controls and the passes with their taps.
    Passes,
    /// The preset's settings and materials.
    Settings,
    /// The shader console and the GPU time plot.
    Console,
}

impl PanelKind {
    pub const ALL: [PanelKind; 3] = [PanelKind::Passes, PanelKind::Settings, PanelKind::Console];

    fn name(self) -> &'static str {
        match self {
            PanelKind::Passes => "passes",
            PanelKind::Settings => "settings",
            PanelKind::Console => "console",
        }
    }
}

/// Where each panel is docked (menu "Layout"; remembered between sessions).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Layout {
    pub passes: Dock,
    pub settings: Dock,
    pub console: Dock,
}

impl Default for Layout {
    fn default() -> Self {
        Layout { passes: Dock::Left, settings: Dock::Right, console: Dock::Bottom }
    }
}

impl Layout {
    pub fn dock_mut(&mut self, p: PanelKind) -> &mut Dock {
        match p {
            PanelKind::Passes => &mut self.passes,
            PanelKind::Settings => &mut self.settings,
            PanelKind::Console => &mut self.console,
        }
    }
}

const REMEMBERED_KEY: &str = "pavilion";

/// The workbench's state; public so UI tests can drive it in a headless harness.
pub struct Workbench {
    /// The preset as edited; each request carries a copy of it to the render thread.
    preset: LoadedPreset,
    thread: RenderThread,
    /// False once the render thread has stopped (it panicked); the UI stays up to save.
    thread_alive: bool,
    shader_root: PathBuf,
    materials: Vec<MaterialInfo>,
    /// The scene's glTF cameras, to look through from the camera section.
    cameras: Vec<crate::scene::mesh::CameraData>,
    /// Every pipeline's errors, as of the last reload.
    pipeline_errors: Vec<String>,
    /// The viewport's thread, which draws taps for display on the renderer's device.
    viewer: Viewer,
    /// egui's wgpu state (None in a headless test harness: the image is drawn but not shown).
    render_state: Option<egui_wgpu::RenderState>,
    /// The device the workbench renders on, when it was handed one to look after
    /// ([`Workbench::keep_device`]): watched for loss, and replaced by a new one on the
    /// adapter asked for.
    gpu: Option<(crate::gpu::Gpu, Option<String>)>,
    /// The device was lost and the window, which paints with it, must close before a new one
    /// can open ([`Workbench::recover`] then [`open`] opens it again).
    pub needs_new_window: bool,
    /// Set from another thread (`lose-device` on standard input): destroy the device.
    lose_on: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    watcher: Watcher,
    preset_path: PathBuf,
    /// The preset as last loaded or saved: edits are compared against it.
    saved: Preset,
    save_as: String,
    /// The file dialog, while one is open.
    file_dialog: Option<files::FileDialog>,
    /// Where the panels are docked.
    pub layout: Layout,
    view: ViewState,
    settings: ViewSettings,
    selected: Option<&'static str>,
    /// Largest fraction of the viewport's size rendered while you interact (the full size
    /// follows when you stop). 0.1–1, default 0.5.
    render_scale: f32,
    /// `interactive_budget_ms`: the GPU time a preview frame may take (ms, 0 = off: always the
    /// render scale at the preset's own settings). The budget lowers what costs least error per
    /// millisecond saved: the settings by the tradeoff tables, the scale (between 0.1 and the
    /// render scale) by its error measured on the refined frames, with the frames' measured
    /// times on this machine. 0–5000, default 250.
    interactive_budget_ms: f32,
    /// The frames' measured GPU times per pass and setting the budget chooses from (the same
    /// model as `watch --budget`).
    budget: crate::render::budget::FrameBudget,
    /// What each frame in flight was asked with: generation, the preset sent, the scale, and
    /// the budget's choice.
    sent: std::collections::VecDeque<(u64, Preset, f32, crate::render::budget::Choice)>,
    /// What the budget chose for the last preview shown.
    budget_choice: crate::render::budget::Choice,
    /// The generation of the preview `budget_choice` rendered.
    budget_choice_of: u64,
    /// The frame the budget's scale errors were measured on (a later one replaces them).
    scale_errors_of: u64,
    /// FLIP of the last budget preview against the refined frame that followed it.
    budget_flip: Option<f64>,
    /// Whether an autosave is being written (on a thread of its own: it syncs to disk).
    autosave_busy: std::sync::Arc<std::sync::atomic::AtomicBool>,
    autosave_errors: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
    dirty_frame: bool,
    /// When the last frame was asked for (the particles' clock follows the wall time).
    last_render: Option<Instant>,
    last_report: Option<FrameReport>,
    last_frame_ms: f64,
    refine_at: Option<Instant>,
    /// The newest request's number; answers come back in this order.
    generation: u64,
    /// The frame being rendered: its number, when it was asked for, whether it is full size.
    in_flight: Option<(u64, Instant, bool)>,
    /// Whether the frame on screen is the full-resolution one.
    shown_full: bool,
    /// The frame shown is the last refined one with only its display passes run again (after
    /// a tone-map or FXAA edit).
    shown_rerun: bool,
    /// The viewport's size in physical pixels when the last frame was asked for.
    asked_size: (u32, u32),
    /// Shader reloads sent and not answered: when the file changed, the first frame to show
    /// it, and the file (None for a return to its previous version).
    reloads: std::collections::VecDeque<(Instant, u64, Option<String>)>,
    /// The next frame asked for follows a shader reload (see `Request::after_reload`).
    reload_asked: bool,
    /// The shader file whose version before its last good reload can be gone back to.
    previous_shader: Option<String>,
    console: Vec<String>,
    disk_changed: bool,
    screenshot: Option<PathBuf>,
    screenshot_requested: bool,
    frames: u32,
    /// Unsaved edits found from an earlier session, offered back.
    recovered: Option<Preset>,
    last_autosave: Instant,
    /// A/B: show the saved preset beside the current state, split at this fraction.
    ab_split: Option<f32>,
    view_b: ViewState,
    /// The second viewport, beside the first: another tap of the same frame.
    view_side: ViewState,
    /// The second viewport's tap (Some(None): the final image); None: one viewport.
    side_tap: Option<Option<&'static str>>,
    /// The taps the last frame has (asked once per frame, not once per UI update).
    taps: Vec<&'static str>,
    /// Whether the render thread and the watcher have this UI's context to wake it with.
    woken: bool,
    /// `--stats`: the responsiveness record and its file.
    stats: Option<StatsSink>,
    /// When the file behind the oldest reload not yet on screen changed, and the first
    /// request that shows it.
    pending_edit: Option<(Instant, u64)>,
    /// Each shown frame's GPU time per pass (ms), the latest last, for the history plot.
    gpu_history: std::collections::VecDeque<GpuSample>,
    /// Frames shown so far: the plot's x axis.
    frames_shown: u64,
    /// The bottom panel shows the GPU time history instead of the console.
    gpu_plot_shown: bool,
    /// The `override` constants the running pipelines declare (the render thread tells).
    shader_params: Vec<crate::shader::params::ShaderParam>,
    /// The last good shader reload: what it changed, and the frames before and after it.
    edit_diff: Option<crate::capture::diff::FrameDiff>,
    view_before: ViewState,
    view_after: ViewState,
    /// Before | after of the last edit in the viewport, split at this fraction.
    edit_split: Option<f32>,
    /// Undo and redo of every setting, material and camera edit: the presets before them.
    /// Edits within [`UNDO_COALESCE`] of each other (a slider dragged, an orbit) are one step.
    undo: Vec<Preset>,
    redo: Vec<Preset>,
    undo_base: Preset,
    last_change: Instant,
    /// The expression probe: the shader picked, its outline, and the probe shown.
    probe_shader: String,
    probe_outline: Result<Vec<crate::shader::probe::FunctionOutline>, String>,
    probe: Option<crate::shader::probe::ProbeSpec>,
}

/// Where unsaved edits are kept until they are saved (not `.ron`, so `check` ignores it).
pub fn autosave_path(preset: &Path) -> PathBuf {
    let name = preset.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    preset.with_file_name(format!("{name}.autosave"))
}

/// Edits closer together than this are one undo step.
const UNDO_COALESCE: Duration = Duration::from_millis(700);

/// How many undo steps are kept.
const UNDO_DEPTH: usize = 200;

/// How often unsaved edits are written to the autosave file.
const AUTOSAVE_EVERY: Duration = Duration::from_secs(2);

impl Workbench {
    /// The workbench on `live`, which moves to the render thread.
    pub fn new(live: Live, watcher: Watcher, preset_path: PathBuf, screenshot: Option<PathBuf>) -> Self {
        let saved = live.preset.preset.clone();
        let pipeline_errors = render_thread::pipeline_errors(&live.renderer);
        let console = pipeline_errors.iter().map(|e| format!("pipeline {e}")).collect();
        let (preset, materials, cameras) = (live.preset.clone(), render_thread::materials(&live), live.scene.cameras.clone());
        let shader_root = live.renderer.cache.library().root().to_path_buf();
        let shader_params = live.renderer.cache.shader_params();
        let (viewer, viewer_errors) = viewer_on(&live);
        let mut console: Vec<String> = console;
        console.extend(viewer_errors);
        Workbench {
            viewer,
            render_state: None,
            gpu: None,
            needs_new_window: false,
            lose_on: None,
            save_as: preset_path.display().to_string(),
            file_dialog: None,
            layout: Layout::default(),
            preset,
            thread: RenderThread::spawn(live),
            thread_alive: true,
            shader_root,
            materials,
            cameras,
            pipeline_errors,
            watcher,
            view: ViewState::new(0),
            settings: ViewSettings::default(),
            selected: None,
            render_scale: 0.5,
            interactive_budget_ms: 250.0,
            budget: Default::default(),
            sent: std::collections::VecDeque::new(),
            budget_choice: crate::render::budget::Choice::none(),
            budget_choice_of: 0,
            scale_errors_of: 0,
            budget_flip: None,
            autosave_busy: Default::default(),
            autosave_errors: Default::default(),
            dirty_frame: true,
            last_render: None,
            last_report: None,
            last_frame_ms: 0.0,
            refine_at: None,
            generation: 0,
            in_flight: None,
            shown_full: false,
            shown_rerun: false,
            asked_size: (0, 0),
            reloads: Default::default(),
            reload_asked: false,
            previous_shader: None,
            console,
            disk_changed: false,
            preset_path: preset_path.clone(),
            recovered: std::fs::read_to_string(autosave_path(&preset_path))
                .ok()
                .and_then(|t| Preset::parse(&t, "autosave").ok())
                .filter(|p| *p != saved),
            screenshot,
            screenshot_requested: false,
            frames: 0,
            last_autosave: Instant::now(),
            ab_split: None,
            view_b: ViewState::new(1),
            view_side: ViewState::new(4),
            side_tap: None,
            taps: Vec::new(),
            woken: false,
            stats: None,
            pending_edit: None,
            gpu_history: Default::default(),
            frames_shown: 0,
            gpu_plot_shown: false,
            shader_params,
            edit_diff: None,
            view_before: ViewState::new(2),
            view_after: ViewState::new(3),
            edit_split: None,
            undo: Vec::new(),
            redo: Vec::new(),
            undo_base: saved.clone(),
            last_change: Instant::now(),
            probe_shader: String::new(),
            probe_outline: Ok(Vec::new()),
            probe: None,
            saved,
        }
    }

    /// Hands the workbench the device its renderer runs on (made on `adapter`), so it can tell
    /// when the device is lost and make a new one on the same adapter.
    pub fn keep_device(&mut self, gpu: crate::gpu::Gpu, adapter: Option<String>) {
        self.gpu = Some((gpu, adapter));
    }

    /// Destroys the device the workbench renders on, as a driver reset would lose it (the
    /// workbench then comes back on a new one). False when it was not handed one.
    pub fn lose_device(&mut self) -> bool {
        let Some((gpu, _)) = &self.gpu else { return false };
        gpu.device.destroy();
        // Polling runs the device-lost callback.
        let _ = gpu.device.poll(wgpu::PollType::Poll);
        true
    }

    /// Why the device was lost, once it has been.
    pub fn device_lost(&self) -> Option<String> {
        self.gpu.as_ref().and_then(|(g, _)| g.lost())
    }

    /// Once the device is lost: in a window (which paints with the same device) asks it to
    /// close, for [`open`] to recover and open a new one; in a headless harness recovers at once.
    fn watch_device(&mut self, ctx: &egui::Context) {
        if self.lose_on.as_ref().is_some_and(|f| f.swap(false, std::sync::atomic::Ordering::SeqCst)) {
            self.lose_device();
        }
        // The device-lost callback runs when the device is polled after its work is done: with
        // the render thread idle and no window painting, nothing else would poll it.
        if let Some((g, _)) = &self.gpu {
            let _ = g.device.poll(wgpu::PollType::Poll);
        }
        let Some(why) = self.device_lost() else { return };
        if self.needs_new_window {
            return;
        }
        self.console.push(format!("the device was lost ({why}); making a new one"));
        eprintln!("the device was lost ({why}); making a new one");
        if self.render_state.is_some() {
            self.needs_new_window = true;
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        } else {
            self.recover();
        }
    }

    /// Ends the render thread before the process does (its frame in flight at the next pass
    /// boundary): a driver's exit handlers tearing the device down under a thread still in a
    /// frame, or compiling a shader for one, can kill the process as it exits.
    fn shutdown(&mut self) {
        let thread = std::mem::replace(&mut self.thread, RenderThread::stopped());
        // What it carries (the renderer) is dropped here, on this thread, before the exit.
        drop(thread.stop(Duration::from_secs(10)));
    }

    /// After the device was lost: a new device on the same adapter, every pipeline from the
    /// last good shaders (whatever is on disk now), the scene uploaded again; the preset as
    /// edited, its undo history, the views and the panels as they were. A render thread that
    /// does not give its scene back is replaced by a fresh one from the preset as edited.
    pub fn recover(&mut self) -> bool {
        let Some((lost, adapter)) = self.gpu.take() else { return false };
        let why = lost.lost().unwrap_or_else(|| "unknown".into());
        let at = Instant::now();
        let renders_before = self.stats.as_ref().and_then(|(_, s)| s.lock().ok().map(|s| s.render_ms.len())).unwrap_or(0);
        let old = std::mem::replace(&mut self.thread, RenderThread::stopped());
        let carried = old.stop(Duration::from_secs(10));
        let result = crate::gpu::Gpu::headless(adapter.as_deref()).map_err(|e| e.to_string()).and_then(|gpu| {
            let carried = match carried {
                Some(mut c) => {
                    c.live.rebuild(&gpu)?;
                    c
                }
                None => {
                    self.console.push("the renderer did not stop; starting it from the preset as edited and the shaders on disk".into());
                    let live = Live::of(&gpu, &self.shader_root, self.preset.clone(), &self.preset_path)?;
                    render_thread::Carried::new(live)
                }
            };
            Ok((gpu, carried))
        });
        self.needs_new_window = false;
        let (gpu, carried) = match result {
            Ok(x) => x,
            Err(e) => {
                self.console.push(format!("no new device: {e}; save your edits and reopen the workbench"));
                self.thread_alive = false;
                self.record(|s| s.device_lost.push(DeviceLoss { why, recovered: false, recovery_ms: at.elapsed().as_secs_f64() * 1e3, renders_before, error: Some(e) }));
                return false;
            }
        };
        self.pipeline_errors = render_thread::pipeline_errors(&carried.live.renderer);
        self.shader_params = carried.live.renderer.cache.shader_params();
        let (viewer, viewer_errors) = viewer_on(&carried.live);
        self.viewer = viewer;
        self.console.extend(viewer_errors);
        self.thread = RenderThread::resume(carried);
        self.thread_alive = true;
        self.gpu = Some((gpu, adapter));
        // Everything that lived on the old device goes; what the user made stays.
        self.render_state = None;
        for v in [&mut self.view, &mut self.view_b, &mut self.view_side, &mut self.view_before, &mut self.view_after] {
            v.forget_gpu();
        }
        self.edit_split = None;
        self.in_flight = None;
        self.sent.clear();
        // A reload the old renderer had not answered may never have run: the new one reads
        // the file again (one that did run finds its pipelines as they are).
        for (at, _, rel) in std::mem::take(&mut self.reloads) {
            let Some(rel) = rel else { continue };
            if self.thread.send(Command::ReloadShader { rel: rel.clone(), at }) {
                self.console.push(format!("reloading {rel} again: the device was lost before its reload was answered"));
                self.reloads.push_back((at, self.generation + 1, Some(rel)));
                self.reload_asked = true;
            }
        }
        self.refine_at = None;
        self.woken = false;
        self.dirty_frame = true;
        let ms = at.elapsed().as_secs_f64() * 1e3;
        self.console.push(format!("a new device runs the last good shaders ({ms:.0} ms)"));
        eprintln!("recovered on a new device in {ms:.0} ms");
        self.record(|s| s.device_lost.push(DeviceLoss { why, recovered: true, recovery_ms: ms, renders_before, error: None }));
        true
    }

    /// The device the workbench renders on, for a new window to paint with.
    pub fn wgpu_setup(&self) -> Option<egui_wgpu::WgpuSetup> {
        let (gpu, _) = self.gpu.as_ref()?;
        Some(egui_wgpu::WgpuSetup::Existing(egui_wgpu::WgpuSetupExisting {
            instance: gpu.instance.clone(),
            adapter: gpu.adapter.clone(),
            device: gpu.device.clone(),
            queue: gpu.queue.clone(),
        }))
    }

    fn record(&self, what: impl FnOnce(&mut UiStats)) {
        if let Some(mut s) = self.stats.as_ref().and_then(|(_, s)| s.lock().ok()) {
            what(&mut s);
        }
    }

    /// Writes unsaved edits to the autosave file every few seconds; removes it once clean.
    fn autosave(&mut self) {
        if self.last_autosave.elapsed() < AUTOSAVE_EVERY {
            return;
        }
        self.last_autosave = Instant::now();
        let path = autosave_path(&self.preset_path);
        use std::sync::atomic::Ordering;
        if self.dirty() {
            let Ok(text) = self.preset.preset.to_ron() else { return };
            // Written on a thread of its own: a synced write can take a tenth of a second.
            if !self.autosave_busy.swap(true, Ordering::AcqRel) {
                let (busy, errors) = (self.autosave_busy.clone(), self.autosave_errors.clone());
                std::thread::spawn(move || {
                    if let Err(e) = crate::util::write_atomic(&path, text.as_bytes())
                        && let Ok(mut v) = errors.lock()
                    {
                        v.push(format!("autosave {}: {e}", path.display()));
                    }
                    busy.store(false, Ordering::Release);
                });
            }
        } else if self.recovered.is_none() && !self.autosave_busy.load(Ordering::Acquire) && path.exists() {
            let _ = std::fs::remove_file(&path);
        }
    }

    /// Whether the preset has edits that are not saved.
    /// The GPU time history the plot draws: (frame, [(pass, ms)]) per timed frame shown.
    pub fn gpu_history(&self) -> Vec<(u64, Vec<(&'static str, f64)>)> {
        self.gpu_history.iter().map(|s| (s.frame, s.passes.clone())).collect()
    }

    pub fn dirty(&self) -> bool {
        self.preset.preset != self.saved
    }

    /// The preset as currently edited.
    pub fn preset(&self) -> &Preset {
        &self.preset.preset
    }

    /// What the last good shader reload changed in the frame.
    pub fn edit_diff(&self) -> Option<&crate::capture::diff::FrameDiff> {
        self.edit_diff.as_ref()
    }

    /// Whether the frame on screen is the last refined one with only its display passes run
    /// again (a tone-map or FXAA edit's first frame).
    pub fn shown_display_rerun(&self) -> bool {
        self.shown_rerun
    }

    /// Whether the frame on screen is a refined one (not an interactive preview).
    pub fn shown_refined(&self) -> bool {
        self.shown_full
    }

    /// Frames asked of the render thread so far, and frames it answered that were shown.
    pub fn frame_counts(&self) -> (u64, u64) {
        (self.generation, self.frames_shown)
    }

    /// Lines of the shader console, oldest first.
    pub fn console(&self) -> &[String] {
        &self.console
    }

    /// Image B of the A/B split as displayed (RGBA8, read back; empty without A/B).
    pub fn shown_b(&self) -> Vec<u8> {
        self.view_b.pixels(&self.viewer)
    }

    /// Renders a new frame at the next update, as an edit would.
    pub fn request_frame(&mut self) {
        self.dirty_frame = true;
    }

    /// Shader reloads sent to the renderer and not answered yet.
    pub fn reloads_waiting(&self) -> usize {
        self.reloads.len()
    }

    /// True when nothing is waiting: no edit to render, no frame or reload on the render
    /// thread, no refinement due (tests and screenshots wait for this).
    pub fn idle(&self) -> bool {
        let viewport = self.view.waiting() || self.view_b.waiting() || self.view_side.waiting();
        !self.thread_alive || (!self.dirty_frame && self.in_flight.is_none() && self.refine_at.is_none() && self.reloads.is_empty() && !viewport)
    }

    /// The tap in the viewport and its pixels as displayed (RGBA8).
    pub fn shown(&self) -> (Option<&str>, Vec<u8>) {
        (self.view.tap_name(), self.view.pixels(&self.viewer))
    }

    fn log_reload(&mut self, r: &Reload, at: Instant) {
        let ms = at.elapsed().as_secs_f64() * 1e3;
        if r.ok {
            let same = match r.pipelines_unchanged {
                0 => String::new(),
                n => format!(", {n} with their code unchanged kept"),
            };
            self.console.push(format!("reloaded {} ({} pipelines rebuilt{same}) in {ms:.0} ms", r.file, r.pipelines_rebuilt));
        }
        for e in r.errors.iter().chain(&r.preset_errors) {
            self.console.push(format!("{}:{}:{}: {}", e.path, e.line, e.col, e.message));
        }
    }

    /// A preset's `shader_params` checked against what the running shaders declare.
    fn param_errors(&self, next: &crate::scene::LoadedPreset) -> Vec<crate::scene::PresetError> {
        crate::render::pipelines::shader_param_errors(&self.shader_root, &self.shader_params, next)
    }

    fn poll_files(&mut self) {
        let Ok(changes) = self.watcher.poll(Duration::ZERO) else { return };
        for c in changes {
            match c.change {
                Change::Shader(rel) => {
                    // The viewport's own pipelines on its thread, when the file is theirs...
                    self.viewer.reload(&rel);
                    // ... the frame's composed, validated and built on the render thread; answered in `receive`.
                    if self.thread.send(Command::ReloadShader { rel: rel.clone(), at: c.at }) {
                        self.reloads.push_back((c.at, self.generation + 1, Some(rel)));
                        // The edit's first frame is asked for right behind it, not once its answer
                        // has waited for a UI frame (a window's present may block for its refresh).
                        self.dirty_frame = true;
                        self.reload_asked = true;
                    }
                }
                Change::Preset if self.dirty() => self.disk_changed = true,
                Change::Preset => self.reload_preset(c.at),
            }
        }
    }

    /// Re-reads the preset file. A broken one changes nothing; new assets are loaded only
    /// when the asset list changed (material overrides follow with the next frame).
    fn reload_preset(&mut self, at: Instant) {
        let file = self.preset_path.display().to_string();
        let result = crate::live::load_preset(&self.preset_path).and_then(|next| {
            let param_errors = self.param_errors(&next);
            if !param_errors.is_empty() {
                return Err(crate::live::located(param_errors));
            }
            if self.preset.preset.files_differ(&next.preset) {
                let assets = crate::scene::load_assets(&next).map_err(|e| vec![crate::live::ErrorLoc { path: e.path, line: 0, col: 0, message: e.message }])?;
                self.thread.send(Command::Upload(Box::new(assets), Box::new(next.preset.clone())));
            }
            Ok(next)
        });
        let r = match result {
            Ok(next) => {
                self.preset = next;
                self.saved = self.preset.preset.clone();
                self.pending_edit.get_or_insert((at, self.generation + 1));
                self.dirty_frame = true;
                Reload::new(file, true, vec![], 0)
            }
            Err(errors) => Reload::new(file, false, errors, 0),
        };
        self.log_reload(&r, at);
    }

    /// Takes what the render thread has answered since the last UI frame.
    fn receive(&mut self) {
        loop {
            let reply = match self.thread.try_recv() {
                Ok(Some(r)) => r,
                Ok(None) => return,
                Err(()) => {
                    if self.thread_alive {
                        self.thread_alive = false;
                        self.in_flight = None;
                        self.console.push("the renderer stopped (the terminal says why); save your edits and reopen the workbench".into());
                    }
                    return;
                }
            };
            match reply {
                Reply::Frame(f) => self.show(*f),
                Reply::Cancelled { generation } | Reply::Same { generation } => {
                    if self.in_flight.is_some_and(|(g, _, _)| g <= generation) {
                        self.in_flight = None;
                    }
                    // An edit that changed nothing the frame runs: its pixels are on screen.
                    if matches!(reply, Reply::Same { .. })
                        && let Some(ms) = self.edit_shown(generation)
                    {
                        self.record(|s| s.edit_to_pixels_ms.push(ms));
                    }
                    // A preview shown while an edit was waiting (its refinement not scheduled),
                    // then the edit's frame skipped as the same one: the refinement is still due.
                    if !self.shown_full && !self.dirty_frame && self.refine_at.is_none() && self.in_flight.is_none() {
                        self.refine_at = Some(Instant::now() + Duration::from_millis(300));
                    }
                }
                Reply::Reloaded { reload, at, errors, previous } => {
                    let sent = self.reloads.pop_front().map_or(self.generation + 1, |(_, g, _)| g);
                    self.log_reload(&reload, at);
                    if reload.ok {
                        self.pending_edit.get_or_insert((at, sent));
                    }
                    self.pipeline_errors = errors;
                    self.previous_shader = previous;
                    // A frame asked for after the reload was sent shows it already.
                    if self.generation < sent {
                        self.dirty_frame = true;
                    }
                }
                Reply::Finished { file, built, failed, errors, previous } => {
                    match failed.is_empty() {
                        true => self.console.push(format!("built the {built} other pipelines of {file} (no frame had used them)")),
                        false => self.console.push(format!("{file}: of the {built} pipelines no frame had used, some failed (they keep their last good version):")),
                    }
                    for e in &failed {
                        self.console.push(format!("{}:{}:{}: {}", e.path, e.line, e.col, e.message));
                    }
                    self.pipeline_errors = errors;
                    self.previous_shader = previous;
                }
                Reply::Compared { file, diff, compare } => {
                    self.console.push(format!("{} ({file})", describe_diff(&diff)));
                    self.edit_diff = Some(diff);
                    self.view_before.set(compare.before);
                    self.view_after.set(compare.after);
                }
                Reply::Scene { materials, cameras } => {
                    self.materials = materials;
                    self.cameras = cameras;
                }
                Reply::ShaderParams(params) => self.shader_params = params,
                Reply::Probed(Ok(spec)) => {
                    if let Some(s) = &spec {
                        self.console.push(format!("probing {s}: shown as the tap `probe` (the frame ends after its pass)"));
                        self.selected = Some("probe");
                    } else if self.selected == Some("probe") {
                        self.selected = None;
                    }
                    self.probe = spec;
                    self.dirty_frame = true;
                }
                Reply::Probed(Err(e)) => self.console.push(format!("probe: {e}")),
                Reply::Packed(Ok(again)) => self.console.push(format!("wrote a repro pack; render it again with: {again}")),
                Reply::Packed(Err(e)) => self.console.push(format!("repro pack: {e}")),
                Reply::BudgetFlip { generation, flip } => {
                    // The preview shown last came before this refined frame: its choice is the
                    // one the FLIP judges, what it really cost here, which the budget learns.
                    if self.budget_choice_of < generation {
                        self.budget_flip = Some(flip);
                        self.budget.observed_flip(&self.budget_choice, flip);
                    }
                }
                Reply::ScaleErrors { generation, errors } => {
                    if generation >= self.scale_errors_of {
                        self.scale_errors_of = generation;
                        self.budget.set_scale_errors(errors);
                    }
                }
            }
        }
    }

    /// Puts a rendered frame on screen (answers come in the order they were asked for).
    fn show(&mut self, f: render_thread::Rendered) {
        if self.in_flight.is_some_and(|(g, _, _)| g <= f.generation) {
            self.in_flight = None;
        }
        self.last_frame_ms = f.ms;
        self.frames_shown += 1;
        let sample: Vec<(&'static str, f64)> = f.report.passes.iter().filter_map(|p| p.gpu_ms.filter(|_| p.ran).map(|ms| (p.name, ms))).collect();
        if !sample.is_empty() {
            if self.gpu_history.len() == GPU_HISTORY {
                self.gpu_history.pop_front();
            }
            self.gpu_history.push_back(GpuSample { frame: self.frames_shown, full: f.full, passes: sample });
        }
        self.last_report = Some(f.report);
        self.taps = f.taps;
        match f.a {
            Ok(tap) => self.view.set(tap),
            Err(e) => self.console.push(format!("view: {e}")),
        }
        if let Some(b) = f.b {
            self.view_b.set(b);
        }
        match f.side {
            Some(Ok(t)) => self.view_side.set(t),
            Some(Err(e)) => self.console.push(format!("second viewport: {e}")),
            None => {}
        }
        self.shown_full = f.full;
        self.shown_rerun = f.display_rerun;
        // The frame's GPU time per pass (the whole frame's where the adapter has no
        // timestamps): waits behind the window's own painting are not the renderer's to shrink.
        while self.sent.front().is_some_and(|s| s.0 < f.generation) {
            self.sent.pop_front();
        }
        // A display-pass re-run's report holds the last refined frame's times: nothing to learn.
        let measured = self.last_report.as_ref().filter(|_| !f.display_rerun);
        if let (Some((_, preset, scale, choice)), Some(report)) = (self.sent.pop_front(), measured) {
            self.budget.measured(&preset, scale, report);
            if !f.full {
                self.budget_choice = choice;
                self.budget_choice_of = f.generation;
            }
        }
        // Still after the preview: the full resolution follows.
        if !f.full && !self.dirty_frame {
            self.refine_at = Some(Instant::now() + Duration::from_millis(300));
        }
        self.frames += 1;
        let edit = self.edit_shown(f.generation);
        let render_ms = f.ms;
        self.record(|s| {
            s.render_ms.push(render_ms);
            s.edit_to_pixels_ms.extend(edit);
        });
    }

    /// The frame of `generation` is on screen: the time from the edit it is the first to show
    /// to now (ms), once (None when it shows no edit waiting).
    fn edit_shown(&mut self, generation: u64) -> Option<f64> {
        let (at, _) = self.pending_edit.filter(|&(_, g)| generation >= g)?;
        self.pending_edit = None;
        Some(at.elapsed().as_secs_f64() * 1e3)
    }

    /// Saves the preset to `path` (Save, or Save as when `path` is another file, which then
    /// becomes the one edited).
    pub fn save_to(&mut self, path: &Path) {
        match crate::settings::preset::save(path, &self.preset.source, &self.preset.preset) {
            Ok(()) => {
                self.saved = self.preset.preset.clone();
                if let Ok(text) = std::fs::read_to_string(path) {
                    self.preset.source = text;
                }
                let _ = std::fs::remove_file(autosave_path(&self.preset_path));
                self.console.push(format!("saved {}", path.display()));
                if path != self.preset_path {
                    // Save as: the new file is the one edited, reloaded and autosaved from now on.
                    self.follow_preset(path);
                }
            }
            Err(e) => self.console.push(format!("not saved: {e}")),
        }
    }

    /// Makes `path` the preset file: the one saved to, watched and reloaded from.
    fn follow_preset(&mut self, path: &Path) {
        self.preset_path = path.to_path_buf();
        self.save_as = path.display().to_string();
        self.preset.path = path.to_path_buf();
        match Watcher::new(&self.shader_root, Some(path)) {
            Ok(w) => {
                self.watcher = w;
                self.woken = false;
            }
            Err(e) => self.console.push(format!("not watching {}: {e}", path.display())),
        }
    }

    /// Shows the saved preset beside the current state, split at `split` (None: A alone). Both
    /// sides start a new sequence, so they step in lock-step from the same state.
    pub fn set_ab(&mut self, split: Option<f32>) {
        if split.is_some() && self.ab_split.is_none() {
            self.thread.send(Command::RestartViews);
        }
        self.ab_split = split;
        self.dirty_frame = true;
    }

    /// The preset file being edited.
    pub fn preset_path(&self) -> &Path {
        &self.preset_path
    }

    /// Switches to another preset file; a broken one is reported and changes nothing.
    fn open_preset(&mut self, path: &Path) {
        let next = match Preset::load(path) {
            Ok(p) => p,
            Err(errs) => {
                self.console.extend(errs.iter().map(|e| e.to_string()));
                return;
            }
        };
        let param_errors = self.param_errors(&next);
        if !param_errors.is_empty() {
            self.console.extend(param_errors.iter().map(|e| e.to_string()));
            return;
        }
        match crate::scene::load_assets(&next) {
            Ok(assets) => {
                self.thread.send(Command::Upload(Box::new(assets), Box::new(next.preset.clone())));
                self.saved = next.preset.clone();
                self.preset = next;
                self.follow_preset(path);
                self.console.push(format!("opened {}", path.display()));
                self.dirty_frame = true;
            }
            Err(e) => self.console.push(e.to_string()),
        }
    }

    /// Sets `interactive_budget_ms` (0: off).
    pub fn set_interactive_budget(&mut self, ms: f32) {
        self.interactive_budget_ms = ms.max(0.0);
    }

    /// What the next preview renders with: the budget's choice of settings and scale, or the
    /// render scale alone without a budget.
    pub fn preview_choice(&self) -> crate::render::budget::Choice {
        use crate::render::budget::Choice;
        match self.interactive_budget_ms > 0.0 {
            true => self.budget.choose(&self.preset.preset, self.interactive_budget_ms as f64, self.render_scale),
            false => Choice { scale: self.render_scale.clamp(0.1, 1.0), ..Choice::none() },
        }
    }

    /// The fraction of the viewport's size a preview renders at.
    pub fn preview_scale(&self) -> f32 {
        self.preview_choice().scale
    }

    /// What the budget chose for the last preview shown, and its FLIP against the refined
    /// frame after it (once one has followed).
    pub fn budget_shown(&self) -> (&crate::render::budget::Choice, Option<f64>) {
        (&self.budget_choice, self.budget_flip)
    }

    /// Asks for a frame at `size` physical pixels (times the render scale unless `full`).
    fn request(&mut self, size: egui::Vec2, full: bool) {
        let choice = if full { crate::render::budget::Choice::none() } else { self.preview_choice() };
        let full = full || choice.is_full();
        let scale = choice.scale;
        // The same sizes as watch's previews: the output's aspect kept where it can be, so a
        // still camera's shadow maps stay valid from the preview to the refined frame.
        let full_size = ((size.x as u32).max(8), (size.y as u32).max(8));
        let (w, h) = crate::render::budget::scaled(full_size, scale);
        // Particles and flicker run in real time: as many 1/60 s steps as have passed (at most
        // half a second's worth, so a stall does not fast-forward the snow).
        let since = self.last_render.map_or(0.0, |t| t.elapsed().as_secs_f32());
        self.last_render = Some(Instant::now());
        let anim_steps = ((since / crate::render::passes::particles::FRAME_DT).round() as u32).clamp(1, 30);
        // B: the saved preset with the same camera, so the split compares like with like.
        let b = self.ab_split.map(|_| {
            let mut b = self.saved.clone();
            b.camera = self.preset.preset.camera.clone();
            b
        });
        self.generation += 1;
        let side = self.side_tap.filter(|_| b.is_none());
        let preset = choice.apply(&self.preset.preset);
        // A budget's preview is compared with the refined frame that follows it.
        let budget_base = (!full && self.interactive_budget_ms > 0.0).then(|| Box::new(self.preset.preset.clone()));
        // The scale's errors from the refined frames that follow previews (the view changed),
        // and from the first.
        let scale_errors = full && self.interactive_budget_ms > 0.0 && (!self.shown_full || !self.budget.knows_scale_errors());
        let after_reload = std::mem::take(&mut self.reload_asked);
        let request = Request { generation: self.generation, preset: preset.clone(), budget_base, b, width: w, height: h, refined_size: full_size, full, tap: self.selected, side, anim_steps, scale_errors, after_reload };
        if self.thread.send(Command::Render(Box::new(request))) {
            self.sent.push_back((self.generation, preset, w as f32 / full_size.0 as f32, choice));
            self.in_flight = Some((self.generation, Instant::now(), full));
        }
    }
}

impl eframe::App for Workbench {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let started = Instant::now();
        self.watch_device(ui.ctx());
        if self.needs_new_window {
            // Nothing is drawn: egui's painter cannot upload to a lost device.
            return;
        }
        if self.render_state.is_none() {
            self.render_state = frame.wgpu_render_state().cloned();
        }
        self.ui_frame(ui);
        let previous = frame.info().cpu_usage;
        self.record(|s| {
            s.ui_frame_ms.push(started.elapsed().as_secs_f64() * 1e3);
            s.paint_frame_ms.extend(previous.map(|x| x as f64 * 1e3));
        });
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, REMEMBERED_KEY, &self.remembered());
    }

    fn on_exit(&mut self) {
        if self.needs_new_window {
            return;
        }
        if let Some(sink) = &self.stats {
            write_stats(sink);
        }
    }
}

impl Workbench {
    fn ui_frame(&mut self, ui: &mut egui::Ui) {
        if !self.woken {
            // The render thread and the file watcher wake the UI: it need not poll them.
            self.woken = true;
            self.thread.send(Command::Repaint(ui.ctx().clone()));
            self.viewer.wake(ui.ctx().clone());
            let ctx = ui.ctx().clone();
            self.watcher.on_change(move || ctx.request_repaint());
        }
        self.receive();
        self.take_viewer();
        if let Some(mut errors) = self.autosave_errors.lock().ok().filter(|e| !e.is_empty()) {
            self.console.append(&mut errors);
        }
        self.poll_files();
        self.autosave();
        let ctx = ui.ctx().clone();
        egui::Panel::top("menu").show(ui, |ui| self.menu(ui));
        // The panels where they are docked: the side ones first, so they run the window's
        // full height and what is docked below sits under the viewport only.
        let order = |d: Dock| if d == Dock::Bottom { 1 } else { 0 };
        let mut panels = PanelKind::ALL;
        panels.sort_by_key(|&k| order(*self.layout.dock_mut(k)));
        for kind in panels {
            let dock = *self.layout.dock_mut(kind);
            let id = format!("{}_{dock:?}", kind.name());
            let content = |wb: &mut Self, ui: &mut egui::Ui| match kind {
                PanelKind::Passes => wb.passes_panel(ui),
                PanelKind::Settings => {
                    egui::ScrollArea::vertical().id_salt("settings_scroll").show(ui, |ui| wb.settings_panel(ui));
                }
                PanelKind::Console => wb.console_panel(ui),
            };
            let width = match kind {
                PanelKind::Passes => 230.0,
                PanelKind::Settings => 330.0,
                PanelKind::Console => 360.0,
            };
            match dock {
                Dock::Left => {
                    egui::Panel::left(id).default_size(width).show(ui, |ui| content(self, ui));
                }
                Dock::Right => {
                    egui::Panel::right(id).default_size(width).show(ui, |ui| content(self, ui));
                }
                Dock::Bottom => {
                    let height = if kind == PanelKind::Console { 120.0 } else { 220.0 };
                    egui::Panel::bottom(id).default_size(height).show(ui, |ui| content(self, ui));
                }
                Dock::Hidden => {}
            }
        }
        egui::CentralPanel::default_margins().show(ui, |ui| self.viewport(ui));
        self.file_dialog_ui(&ctx);
        self.track_undo();
        self.shortcuts(&ctx);
        self.dropped_files(&ctx);

        if let Some(path) = self.screenshot.clone() {
            if self.frames >= 2 && self.shown_full && self.idle() && !self.screenshot_requested {
                self.screenshot_requested = true;
                let cb_ctx = ctx.clone();
                ctx.request_screenshot(move |img| {
                    let rgba: Vec<u8> = img.pixels.iter().flat_map(|c| c.to_array()).collect();
                    let [w, h] = img.size;
                    match crate::capture::write_png(&path, w as u32, h as u32, &rgba) {
                        Ok(()) => println!("wrote {}", path.display()),
                        Err(e) => eprintln!("screenshot: {e}"),
                    }
                    cb_ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                    cb_ctx.request_repaint();
                });
            }
            ctx.request_repaint();
        }
        if self.dirty_frame && self.in_flight.is_none() {
            ctx.request_repaint();
        } else if let Some(t) = self.refine_at {
            ctx.request_repaint_after(t.saturating_duration_since(Instant::now()));
        } else if self.in_flight.is_some() {
            // The render thread wakes the UI when the frame is ready; this keeps the clock moving,
            // once a second: on a one-queue adapter every paint delays the frame's next pass.
            ctx.request_repaint_after(Duration::from_secs(1));
        } else {
            // Input, the render thread and the file watcher wake the UI; this is for the autosave.
            ctx.request_repaint_after(AUTOSAVE_EVERY);
        }
    }
}

impl Workbench {
    /// What the next session starts from.
    pub fn remembered(&self) -> Remembered {
        Remembered {
            view: self.settings.clone(),
            render_scale: self.render_scale,
            interactive_budget_ms: self.interactive_budget_ms,
            last_preset: Some(self.preset_path.clone()),
            layout: self.layout,
        }
    }

    /// Takes up the view settings, render scale and budget of the last session; the preset
    /// edited then is put in the path field (Ctrl+O opens it) when it is another one.
    pub fn restore(&mut self, storage: &dyn eframe::Storage) {
        let Some(r) = eframe::get_value::<Remembered>(storage, REMEMBERED_KEY) else { return };
        self.settings = r.view;
        self.layout = r.layout;
        if r.render_scale.is_finite() && r.render_scale > 0.0 {
            self.render_scale = r.render_scale.clamp(0.1, 1.0);
        }
        if r.interactive_budget_ms.is_finite() {
            self.interactive_budget_ms = r.interactive_budget_ms.clamp(0.0, 5000.0);
        }
        if let Some(p) = r.last_preset.filter(|p| *p != self.preset_path && p.is_file()) {
            self.save_as = p.display().to_string();
            self.console.push(format!("last session edited {} (Ctrl+O opens it)", p.display()));
        }
    }

    /// Records an undo step when the preset changed after a pause.
    fn track_undo(&mut self) {
        if self.preset.preset == self.undo_base {
            return;
        }
        if self.last_change.elapsed() >= UNDO_COALESCE || self.undo.is_empty() {
            self.undo.push(self.undo_base.clone());
            if self.undo.len() > UNDO_DEPTH {
                self.undo.remove(0);
            }
            self.redo.clear();
        }
        self.undo_base = self.preset.preset.clone();
        self.last_change = Instant::now();
    }

    /// Back to the preset before the last edit (false when there is none).
    pub fn undo(&mut self) -> bool {
        self.track_undo();
        self.step_history(true)
    }

    /// The edit last undone, again (false when there is none).
    pub fn redo(&mut self) -> bool {
        self.step_history(false)
    }

    /// One step back (undo) or forward (redo): the state left goes on the other stack.
    fn step_history(&mut self, back: bool) -> bool {
        let (from, to) = if back { (&mut self.undo, &mut self.redo) } else { (&mut self.redo, &mut self.undo) };
        let Some(state) = from.pop() else { return false };
        let before = std::mem::replace(&mut self.preset.preset, state);
        to.push(before.clone());
        self.sync_assets(&before);
        self.undo_base = self.preset.preset.clone();
        self.dirty_frame = true;
        true
    }

    /// Uploads the scene again when an undo or redo changed its asset list.
    fn sync_assets(&mut self, before: &Preset) {
        if before.files_differ(&self.preset.preset) {
            self.load_scene_files();
        }
    }

    /// Ctrl+S save, Ctrl+Shift+S save as (the path field), Ctrl+O open (the path field),
    /// Ctrl+Z / Ctrl+Shift+Z (or Ctrl+Y) undo and redo; Cmd on macOS.
    fn shortcuts(&mut self, ctx: &egui::Context) {
        use egui::{Key, KeyboardShortcut, Modifiers};
        let shift = Modifiers::COMMAND | Modifiers::SHIFT;
        let take = |m: Modifiers, k: Key| ctx.input_mut(|i| i.consume_shortcut(&KeyboardShortcut::new(m, k)));
        // The shifted ones first: a plain Ctrl+S would also match Ctrl+Shift+S.
        if take(shift, Key::S) {
            self.open_dialog(files::Purpose::SaveAs);
        } else if take(Modifiers::COMMAND, Key::S) {
            let p = self.preset_path.clone();
            self.save_to(&p);
        }
        if take(Modifiers::COMMAND, Key::O) {
            self.open_dialog(files::Purpose::Open);
        }
        // A text field being typed in keeps its own undo.
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        if take(shift, Key::Z) || take(Modifiers::COMMAND, Key::Y) {
            self.redo();
        } else if take(Modifiers::COMMAND, Key::Z) {
            self.undo();
        }
    }

    /// Shows `tap` in a second viewport beside the first (Some(None): the final image), or
    /// goes back to one viewport (None).
    pub fn set_side_tap(&mut self, tap: Option<Option<&'static str>>) {
        self.side_tap = tap;
        self.dirty_frame = true;
    }

    /// The second viewport's image as displayed (RGBA8), and its tap.
    pub fn shown_side(&self) -> (Option<&str>, Vec<u8>) {
        (self.view_side.tap_name(), self.view_side.pixels(&self.viewer))
    }

    /// Opens the file dialog for `purpose`, in the folder of the path field.
    pub fn open_dialog(&mut self, purpose: files::Purpose) {
        let start = PathBuf::from(self.save_as.trim());
        self.file_dialog = Some(files::FileDialog::new(purpose, &start));
    }

    /// The open file dialog, for tests and scripts.
    pub fn file_dialog_mut(&mut self) -> Option<&mut files::FileDialog> {
        self.file_dialog.as_mut()
    }

    /// Shows the file dialog while one is open and acts on what is picked: Open as a dropped
    /// file (a preset opens, a glTF joins the scene, an HDRI lights it), Save as saves there.
    fn file_dialog_ui(&mut self, ctx: &egui::Context) {
        let Some(d) = self.file_dialog.as_mut() else { return };
        let purpose = d.purpose;
        match d.show(ctx) {
            files::Outcome::Open => {}
            files::Outcome::Cancelled => self.file_dialog = None,
            files::Outcome::Picked(p) => {
                self.file_dialog = None;
                match purpose {
                    files::Purpose::Open => self.drop_file(&p),
                    files::Purpose::SaveAs => self.save_to(&p),
                }
            }
        }
    }

    /// Files dropped on the window: a preset opens, a glTF joins the scene.
    fn dropped_files(&mut self, ctx: &egui::Context) {
        let paths: Vec<PathBuf> = ctx.input(|i| i.raw.dropped_files.iter().map(|f| f.path().to_path_buf()).filter(|p| !p.as_os_str().is_empty()).collect());
        for path in paths {
            self.drop_file(&path);
        }
    }

    /// What a file dropped on the window does: a `.ron` preset opens, a `.glb`/`.gltf` is added
    /// to the scene's assets, an `.hdr`/`.exr` becomes the HDRI environment (both undoable
    /// edits); anything else is reported.
    pub fn drop_file(&mut self, path: &Path) {
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        match ext.as_str() {
            "ron" => self.open_preset(path),
            "glb" | "gltf" => {
                let before = self.preset.preset.assets.clone();
                let rel = path.strip_prefix(self.preset.base_dir()).map(Path::to_path_buf).unwrap_or_else(|_| path.to_path_buf());
                self.preset.preset.assets.push(crate::settings::preset::AssetRef { path: rel.to_string_lossy().replace('\\', "/"), ..Default::default() });
                match crate::scene::load_assets(&self.preset) {
                    Ok(assets) => {
                        self.thread.send(Command::Upload(Box::new(assets), Box::new(self.preset.preset.clone())));
                        self.console.push(format!("added {} to the scene (save to keep it)", path.display()));
                        self.dirty_frame = true;
                    }
                    Err(e) => {
                        self.preset.preset.assets = before;
                        self.console.push(format!("{}: {e}", path.display()));
                    }
                }
            }
            "hdr" | "exr" => {
                let before = self.preset.preset.clone();
                let rel = path.strip_prefix(self.preset.base_dir()).map(Path::to_path_buf).unwrap_or_else(|_| path.to_path_buf());
                let rel = rel.to_string_lossy().replace('\\', "/");
                let sky = &mut self.preset.preset.passes.sky;
                match sky.hdri.as_mut() {
                    Some(h) => h.path = rel,
                    None => sky.hdri = Some(crate::settings::passes::HdriParams { path: rel, ..Default::default() }),
                }
                match crate::scene::load_assets(&self.preset) {
                    Ok(assets) => {
                        if let Some(map) = &assets.hdri {
                            let hp = self.preset.preset.passes.sky.hdri.clone().unwrap_or_default();
                            self.console.push(map.describe(&hp));
                        }
                        self.thread.send(Command::Upload(Box::new(assets), Box::new(self.preset.preset.clone())));
                        self.console.push(format!("{} lights the scene now (passes.sky.hdri; save to keep it)", path.display()));
                        self.dirty_frame = true;
                    }
                    Err(e) => {
                        self.preset.preset = before;
                        self.console.push(e.to_string());
                    }
                }
            }
            _ => self.console.push(format!("{}: drop a preset (.ron), a glTF (.glb, .gltf) or an HDRI (.hdr, .exr)", path.display())),
        }
    }

    fn menu(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let dirty = if self.dirty() { " *" } else { "" };
            ui.strong(format!("{}{dirty}", self.preset_path.display()));
            if ui.button("Save").clicked() {
                let p = self.preset_path.clone();
                self.save_to(&p);
            }
            ui.add(egui::TextEdit::singleline(&mut self.save_as).desired_width(260.0)).on_hover_text("A path: where the Save as… and Open… dialogs start.");
            if ui.button("Save as…").on_hover_text("Choose where to save the preset (Ctrl+Shift+S).").clicked() {
                self.open_dialog(files::Purpose::SaveAs);
            }
            if ui.button("Open…").on_hover_text("Open a preset, add a glTF to the scene or light it with an HDRI (Ctrl+O); unsaved edits stay in the autosave file.").clicked() {
                self.open_dialog(files::Purpose::Open);
            }
            if ui.button("Revert").on_hover_text("Back to the preset as saved (Ctrl+Z goes back to the edits).").clicked() {
                let before = std::mem::replace(&mut self.preset.preset, self.saved.clone());
                self.sync_assets(&before);
                self.dirty_frame = true;
            }
            ui.menu_button("Layout", |ui| {
                for kind in PanelKind::ALL {
                    ui.horizontal(|ui| {
                        ui.label(kind.name());
                        let dock = self.layout.dock_mut(kind);
                        for d in Dock::ALL {
                            ui.selectable_value(dock, d, format!("{d:?}").to_lowercase());
                        }
                    });
                }
                if ui.button("reset").clicked() {
                    self.layout = Layout::default();
                }
            })
            .response
            .on_hover_text("Dock the passes, the settings and the console left, right or below the viewport, or hide them.");
            if ui.button("Repro pack").on_hover_text("Write every tap, the image, the preset, the shaders and their composed WGSL, timings, the adapter and the command into captures/packs/ (render --from-pack renders it again).").clicked() {
                self.write_pack();
            }
            let mut two = self.side_tap.is_some();
            if ui.checkbox(&mut two, "two viewports").on_hover_text("A second viewport beside the first, showing another tap of the same frame (the final image to start with).").changed() {
                self.set_side_tap(two.then_some(None));
            }
            if let Some(side) = self.side_tap {
                let mut chosen = side;
                egui::ComboBox::from_id_salt("side_tap").selected_text(side.unwrap_or("final image")).show_ui(ui, |ui| {
                    ui.selectable_value(&mut chosen, None, "final image");
                    for &t in &self.taps {
                        ui.selectable_value(&mut chosen, Some(t), t);
                    }
                });
                if chosen != side {
                    self.set_side_tap(Some(chosen));
                }
            }
            let mut ab = self.ab_split.is_some();
            if ui.checkbox(&mut ab, "A/B vs saved").on_hover_text("Left: the current state. Right: the preset as saved on disk.").changed() {
                self.set_ab(ab.then_some(0.5));
            }
            if let Some(split) = &mut self.ab_split {
                ui.add(egui::Slider::new(split, 0.0..=1.0).show_value(false));
            }
            if let Some(d) = &self.edit_diff {
                let mut on = self.edit_split.is_some();
                let tip = format!("{}\nLeft: the frame before the last shader reload; right: after. Both are rendered alike (frame 0, the same jitter and particle time) at the preview's size.", describe_diff(d));
                if ui.checkbox(&mut on, "before | after").on_hover_text(tip).changed() {
                    self.edit_split = on.then_some(0.5);
                }
                if let Some(split) = &mut self.edit_split {
                    ui.add(egui::Slider::new(split, 0.0..=1.0).show_value(false)).on_hover_text("Slide between the frame before the edit (left) and after it; 0 or 1 flips.");
                }
            }
            ui.separator();
            match self.in_flight {
                Some((_, since, _)) if since.elapsed() > Duration::from_millis(250) => {
                    ui.colored_label(egui::Color32::YELLOW, format!("rendering… {:.0} ms", since.elapsed().as_secs_f64() * 1e3))
                        .on_hover_text("The frame is still on the GPU; the workbench goes on meanwhile. Edits made now are drawn next.");
                }
                _ => {
                    ui.label(format!("frame {:.0} ms", self.last_frame_ms));
                }
            }
            if let Some(h) = self.last_report.as_ref().and_then(|r| r.health.as_ref()) {
                health_ui(ui, h);
            }
        });
        // The interactive controls on a second row: always two rows whatever the texts'
        // widths (a row that wrapped would resize the viewport and ask for a new frame).
        ui.horizontal(|ui| {
            ui.add(egui::Slider::new(&mut self.render_scale, 0.1..=1.0).text("render scale"))
                .on_hover_text("Largest fraction of the viewport's resolution rendered while you interact; the full resolution follows when you stop.");
            ui.add(egui::Slider::new(&mut self.interactive_budget_ms, 0.0..=5000.0).logarithmic(true).suffix(" ms").text("budget"))
                .on_hover_text("interactive_budget_ms: the GPU time a preview frame may take (0: off). Whatever costs least error per ms saved is lowered first: the passes' settings by the tradeoff tables, and the scale (between 0.1 and the render scale) by its error measured on the refined frame; the times are the frames' measured here.");
            if self.interactive_budget_ms > 0.0 {
                let (choice, flip) = self.budget_shown();
                let lowered = if choice.lowered.is_empty() { String::new() } else { format!(", {} lowered", choice.lowered.len()) };
                let flip = flip.map_or(String::new(), |f| format!(", FLIP {f:.3} vs refined"));
                ui.label(format!("preview {:.2}{lowered}{flip}", choice.scale)).on_hover_text(format!(
                    "What the budget chose for the last preview: {}. Settings (by the tradeoff tables) and the scale (by its error measured on the refined frame: {:.3} here) are lowered where they cost least error per ms saved. The FLIP is the preview's, scaled up, against the refined frame that followed it.",
                    choice.describe(),
                    choice.scale_flip
                ));
            }
        });
        if let Some(p) = self.recovered.clone() {
            ui.horizontal(|ui| {
                ui.colored_label(egui::Color32::YELLOW, "Unsaved edits of this preset from an earlier session were kept.");
                if ui.button("Restore them").clicked() {
                    self.preset.preset = p;
                    self.recovered = None;
                    self.dirty_frame = true;
                }
                if ui.button("Discard them").clicked() {
                    let _ = std::fs::remove_file(autosave_path(&self.preset_path));
                    self.recovered = None;
                }
            });
        }
        if self.disk_changed {
            ui.horizontal(|ui| {
                ui.colored_label(egui::Color32::YELLOW, "The preset changed on disk, and you have unsaved edits.");
                if ui.button("Load the file (discard my edits)").clicked() {
                    self.reload_preset(Instant::now());
                    self.disk_changed = false;
                }
                if ui.button("Keep my edits").clicked() {
                    self.disk_changed = false;
                }
            });
        }
    }

    fn passes_panel(&mut self, ui: &mut egui::Ui) {
        // The view controls first, so they stay in reach however long the list of taps is.
        // A changed view setting redraws the viewport's image on the next update, not the frame.
        self.view.settings_ui(ui, &mut self.settings);
        ui.separator();
        ui.heading("Passes");
        egui::ScrollArea::vertical().id_salt("passes_list").show(ui, |ui| {
            if ui.selectable_label(self.selected.is_none(), "final image").clicked() {
                self.selected = None;
                self.dirty_frame = true;
            }
            egui::CollapsingHeader::new("expression probe").id_salt("probe_panel").show(ui, |ui| self.probe_panel(ui))
                .header_response
                .on_hover_text("Any `let` or `var` of a pass shader over the whole screen, as the tap `probe` (render --probe SHADER:NAME).");
            for pass in PASSES {
                let run = self.last_report.as_ref().and_then(|r| r.passes.iter().find(|p| p.name == pass.name));
                let timing = match run {
                    Some(p) if p.ran => p.gpu_ms.map_or("ran".to_owned(), |m| format!("{m:.1} ms")),
                    Some(p) => format!("skipped: {}", p.reason),
                    None => String::new(),
                };
                ui.label(egui::RichText::new(format!("{}  {timing}", pass.name)).strong()).on_hover_text(pass.doc);
                for &tap in pass.taps.iter().filter(|t| self.taps.contains(t)) {
                    if ui.selectable_label(self.selected == Some(tap), format!("   {tap}")).clicked() {
                        self.selected = Some(tap);
                        self.dirty_frame = true;
                    }
                }
            }
        });
    }

    /// Asks the renderer for a repro pack of the current state in captures/packs/.
    pub fn write_pack(&mut self) {
        let stem = self.preset_path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "preset".into());
        let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
        self.write_pack_to(&PathBuf::from("captures/packs").join(format!("{stem}-{secs}")));
    }

    /// Asks the renderer for a repro pack of the current state in `dir`.
    pub fn write_pack_to(&mut self, dir: &Path) {
        self.console.push(format!("writing a repro pack to {}", dir.display()));
        self.thread.send(Command::Pack(dir.to_path_buf()));
    }

    /// Asks for a probe of `spec` (None: stop).
    pub fn set_probe(&mut self, spec: Option<crate::shader::probe::ProbeSpec>) {
        self.thread.send(Command::Probe(spec));
    }

    /// The probe on screen, once the renderer has taken it.
    pub fn probe(&self) -> Option<&crate::shader::probe::ProbeSpec> {
        self.probe.as_ref()
    }

    /// The pass shaders' outline (functions the entry runs and their names) to pick a probe from.
    fn probe_panel(&mut self, ui: &mut egui::Ui) {
        let shaders: Vec<String> = {
            let mut v: Vec<String> = self.pipeline_shaders();
            v.retain(|s| crate::render::passes::probe_tap(s).is_some());
            v
        };
        let before = self.probe_shader.clone();
        egui::ComboBox::from_label("shader")
            .selected_text(if self.probe_shader.is_empty() { "pick a pass shader" } else { self.probe_shader.as_str() })
            .show_ui(ui, |ui| {
                for s in &shaders {
                    ui.selectable_value(&mut self.probe_shader, s.clone(), s.as_str());
                }
            });
        if self.probe_shader != before {
            self.probe_outline = crate::shader::ShaderLibrary::load(&self.shader_root)
                .map_err(|e| e.to_string())
                .and_then(|lib| crate::shader::compose(&lib, &self.probe_shader).map_err(|e| e.to_string()))
                .and_then(|m| crate::shader::probe::outline(&m));
        }
        if let Some(p) = self.probe.clone() {
            ui.horizontal(|ui| {
                if ui.selectable_label(self.selected == Some("probe"), format!("probe: {p}")).on_hover_text("Show the probe in the viewport").clicked() {
                    self.selected = Some("probe");
                    self.dirty_frame = true;
                }
                if ui.button("stop").clicked() {
                    self.set_probe(None);
                }
            });
        }
        let mut pick = None;
        match &self.probe_outline {
            Err(e) => {
                ui.colored_label(egui::Color32::LIGHT_RED, e);
            }
            Ok(outline) => {
                for f in outline {
                    egui::CollapsingHeader::new(&f.function).id_salt(("probe_fn", &f.function)).default_open(outline.len() == 1).show(ui, |ui| {
                        for n in &f.names {
                            let spec = crate::shader::probe::ProbeSpec {
                                shader: self.probe_shader.clone(),
                                target: crate::shader::probe::ProbeTarget::Name { function: Some(f.function.clone()), name: n.clone() },
                            };
                            if ui.selectable_label(self.probe.as_ref() == Some(&spec), n).on_hover_text(format!("Show {spec} over the whole screen")).clicked() {
                                pick = Some(spec);
                            }
                        }
                    });
                }
            }
        }
        if let Some(spec) = pick {
            self.set_probe(Some(spec));
        }
    }

    /// The pass shader files the shader folder has.
    fn pipeline_shaders(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Ok(rd) = std::fs::read_dir(self.shader_root.join("passes")) {
            for e in rd.flatten() {
                if let Some(n) = e.file_name().to_str().filter(|n| n.ends_with(".wgsl")) {
                    out.push(format!("passes/{n}"));
                }
            }
        }
        out.sort();
        out
    }

    fn settings_panel(&mut self, ui: &mut egui::Ui) {
        let mut changed = false;
        let hdri_path = |p: &Preset| p.passes.sky.hdri.as_ref().map(|h| h.path.clone());
        let hdri_before = hdri_path(&self.preset.preset);
        let base_dir = self.preset.base_dir().to_path_buf();
        let preset = &mut self.preset.preset;
        ui.heading("Scene");
        // Every documented setting, its control chosen by its type: the schema is the list.
        for (key, fields) in schema() {
            if key == "materials.*" {
                continue;
            }
            let pass = key.strip_prefix("passes.");
            let doc = pass.and_then(|n| PASSES.iter().find(|p| p.name == n)).map_or("", |p| p.doc);
            if pass.is_some() && key == "passes.sky" {
                ui.heading("Passes");
            }
            let header = egui::CollapsingHeader::new(pass.unwrap_or(key)).id_salt(key).default_open(key == "time" || key == "exposure");
            let declared: Vec<&ShaderParam> = self.shader_params.iter().filter(|sp| pass.is_some_and(|n| shader_pass(&sp.file) == Some(n))).collect();
            let cameras = &self.cameras;
            let console = &mut self.console;
            let shown = header.show(ui, |ui| {
                if key == "camera" && !cameras.is_empty() {
                    changed |= camera_picker(ui, cameras, &mut preset.camera, console);
                }
                let Some(section) = preset.section_mut(key) else { return };
                for f in &fields {
                    changed |= field_control(ui, section, f);
                }
                for sp in &declared {
                    changed |= shader_param_control(ui, &mut preset.shader_params, sp);
                }
            });
            if !doc.is_empty() {
                shown.header_response.on_hover_text(doc);
            }
            // A typed HDRI path that names no file yet says so here (the scene keeps its map).
            if key == "passes.sky"
                && let Some(h) = preset.passes.sky.hdri.as_ref().filter(|h| !base_dir.join(&h.path).is_file())
            {
                ui.colored_label(egui::Color32::from_rgb(230, 90, 80), format!("HDRI: no file {}", base_dir.join(&h.path).display()));
            }
        }
        let library: Vec<&ShaderParam> = self.shader_params.iter().filter(|sp| shader_pass(&sp.file).is_none()).collect();
        if !library.is_empty() {
            ui.heading("Shader library");
            let mut files: Vec<&str> = library.iter().map(|sp| sp.file.as_str()).collect();
            files.dedup();
            for file in files {
                ui.collapsing(file, |ui| {
                    for sp in library.iter().filter(|sp| sp.file == file) {
                        changed |= shader_param_control(ui, &mut preset.shader_params, sp);
                    }
                });
            }
        }
        ui.heading("Materials");
        let mut overrides_changed = false;
        for src in &self.materials {
            let name = &src.name;
            ui.collapsing(name, |ui| {
                let src = Some(src);
                let entry = preset.materials.entry(name.clone()).or_default();
                let mut r = entry.roughness_factor.or(src.as_ref().map(|m| m.roughness)).unwrap_or(1.0);
                let mut m = entry.metalness_factor.or(src.as_ref().map(|m| m.metalness)).unwrap_or(0.0);
                if ui.add(egui::Slider::new(&mut r, 0.0..=1.0).text("roughness")).on_hover_text("glTF roughness factor; multiplies the roughness map.").changed() {
                    entry.roughness_factor = Some(r);
                    overrides_changed = true;
                }
                if ui.add(egui::Slider::new(&mut m, 0.0..=1.0).text("metalness")).on_hover_text("glTF metallic factor; multiplies the metalness map.").changed() {
                    entry.metalness_factor = Some(m);
                    overrides_changed = true;
                }
                let mut tint = entry.albedo_tint.unwrap_or([1.0; 3]);
                if ui.color_edit_button_rgb(&mut tint).on_hover_text("Albedo tint (linear RGB).").changed() {
                    entry.albedo_tint = Some(tint);
                    overrides_changed = true;
                }
            });
        }
        // Opening a material's panel must not count as an edit.
        preset.materials.retain(|_, o| *o != Default::default());
        if changed || overrides_changed {
            self.dirty_frame = true;
        }
        let hdri_now = hdri_path(&self.preset.preset);
        if hdri_now != hdri_before && hdri_now.as_ref().is_none_or(|p| base_dir.join(p).is_file()) {
            self.load_scene_files();
        }
    }

    /// Loads the preset's files (glTF assets, HDRI) again for the render thread; a file that
    /// cannot be read is reported and the scene keeps what it had.
    fn load_scene_files(&mut self) {
        match crate::scene::load_assets(&self.preset) {
            Ok(assets) => {
                self.thread.send(Command::Upload(Box::new(assets), Box::new(self.preset.preset.clone())));
            }
            Err(e) => self.console.push(e.to_string()),
        }
    }

    fn console_panel(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.gpu_plot_shown, false, egui::RichText::new("Shader console").strong());
            ui.selectable_value(&mut self.gpu_plot_shown, true, egui::RichText::new("GPU time").strong())
                .on_hover_text("Each pass's GPU time over the last frames shown (previews and refined frames alike), and their total.");
            ui.separator();
            if ui.button("clear").clicked() {
                self.console.clear();
            }
            if ui.button("copy").on_hover_text("Copy the console to the clipboard.").clicked() {
                ui.ctx().copy_text(self.console.join("\n"));
            }
            if let Some(rel) = self.previous_shader.clone() {
                let tip = "Rebuild its pipelines from the version before the last reload (a slow or wrong edit); the file on disk is not touched.";
                if ui.button(format!("use the previous {rel}")).on_hover_text(tip).clicked() && self.thread.send(Command::PreviousShader { rel }) {
                    self.reloads.push_back((Instant::now(), self.generation + 1, None));
                    self.previous_shader = None;
                }
            }
        });
        if self.gpu_plot_shown {
            gpu_history_plot(ui, &self.gpu_history);
            return;
        }
        egui::ScrollArea::vertical().stick_to_bottom(true).auto_shrink([false, false]).show(ui, |ui| {
            for line in &self.console {
                let colour = if line.contains(": ") && !line.starts_with("reloaded") && !line.starts_with("saved") { egui::Color32::LIGHT_RED } else { egui::Color32::GRAY };
                ui.label(egui::RichText::new(line).monospace().color(colour));
            }
        });
    }

    fn viewport(&mut self, ui: &mut egui::Ui) {
        let full_size = ui.available_size();
        let (whole, response) = ui.allocate_exact_size(full_size, egui::Sense::click_and_drag());
        // Two viewports side by side: the frame is rendered at one half's size and each half
        // shows a tap of it.
        let two = self.side_tap.is_some() && self.ab_split.is_none() && self.edit_split.is_none();
        let (rect, side_rect) = if two {
            let mid = whole.center().x;
            (egui::Rect::from_min_max(whole.min, egui::pos2(mid - 1.0, whole.bottom())), Some(egui::Rect::from_min_max(egui::pos2(mid + 1.0, whole.top()), whole.max)))
        } else {
            (whole, None)
        };
        let size = rect.size();
        // Rendered in physical pixels: on a HiDPI screen a point is several of them.
        let pixels = size * ui.ctx().pixels_per_point();
        // Orbit with the left button, dolly with the wheel.
        let cam = &mut self.preset.preset.camera;
        let mut moved = false;
        if response.dragged() {
            let d = response.drag_delta();
            let target = glam::Vec3::from(cam.target);
            let offset = glam::Vec3::from(cam.position) - target;
            let yaw = glam::Quat::from_rotation_y(-d.x * 0.005);
            let right = offset.cross(glam::Vec3::Y).normalize_or(glam::Vec3::X);
            let pitch = glam::Quat::from_axis_angle(right, d.y * 0.005);
            let next = pitch * yaw * offset;
            if next.normalize_or_zero().y.abs() < 0.98 {
                cam.position = (target + next).to_array();
                moved = true;
            }
        }
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if response.hovered() && scroll != 0.0 {
            let target = glam::Vec3::from(cam.target);
            let offset = (glam::Vec3::from(cam.position) - target) * (1.0 - scroll * 0.002).clamp(0.5, 1.5);
            if offset.length() > 0.5 {
                cam.position = (target + offset).to_array();
                moved = true;
            }
        }
        // Fly with W/A/S/D (forward, left, back, right) and Q/E (down, up) while hovered;
        // Shift is faster. Camera and target move together.
        if response.hovered() {
            let (keys, dt, fast) = ui.input(|i| {
                let k = [egui::Key::W, egui::Key::S, egui::Key::A, egui::Key::D, egui::Key::E, egui::Key::Q].map(|k| i.key_down(k));
                (k, i.stable_dt.min(0.1), i.modifiers.shift)
            });
            if keys.iter().any(|&k| k) {
                let pos = glam::Vec3::from(cam.position);
                let target = glam::Vec3::from(cam.target);
                let fwd = (target - pos).normalize_or(-glam::Vec3::Z);
                let right = fwd.cross(glam::Vec3::Y).normalize_or(glam::Vec3::X);
                let axis = |p: bool, n: bool| (p as i32 - n as i32) as f32;
                let step = fwd * axis(keys[0], keys[1]) + right * axis(keys[3], keys[2]) + glam::Vec3::Y * axis(keys[4], keys[5]);
                // The seed's speed: 10 m/s.
                let d = step * dt * if fast { 40.0 } else { 10.0 };
                cam.position = (pos + d).to_array();
                cam.target = (target + d).to_array();
                moved = true;
            }
        }
        // Snow and flames move: keep rendering (at the interactive scale) while they run —
        // except for a requested screenshot, which waits for a still full-resolution frame.
        if moved || (report_ran(&self.last_report, "particles") && self.screenshot.is_none()) {
            self.dirty_frame = true;
        }
        // A resized viewport is drawn anew at its size.
        let size_px = (pixels.x.round() as u32, pixels.y.round() as u32);
        if size_px != self.asked_size && self.frames > 0 {
            self.dirty_frame = true;
        }
        // A refinement nobody waits for any more (the user moved on, a shader changed) ends at
        // its next pass; a preview is let finish so that something answers a long drag.
        if self.in_flight.is_some_and(|(_, _, full)| full) && (self.dirty_frame || !self.reloads.is_empty()) {
            self.thread.cancel();
        }
        // One frame on the render thread at a time: edits made meanwhile go into the next one.
        if self.in_flight.is_none() && self.thread_alive {
            if self.dirty_frame {
                self.dirty_frame = false;
                self.refine_at = None;
                self.asked_size = size_px;
                self.request(pixels, false);
            } else if self.refine_at.is_some_and(|t| Instant::now() >= t) {
                self.refine_at = None;
                self.asked_size = size_px;
                self.request(pixels, true);
            }
        }
        self.view.refresh_if_needed(&self.viewer, &self.settings);
        if side_rect.is_some() {
            self.view_side.refresh_if_needed(&self.viewer, &self.settings);
        }
        if self.ab_split.is_some() {
            self.view_b.refresh_if_needed(&self.viewer, &self.settings);
        }
        if self.edit_split.is_some() {
            self.view_before.refresh_if_needed(&self.viewer, &self.settings);
            self.view_after.refresh_if_needed(&self.viewer, &self.settings);
        }
        let rs = self.render_state.clone();
        if let Some(r) = side_rect {
            let painter = ui.painter_at(r);
            if let Some(tex) = rs.as_ref().and_then(|rs| self.view_side.texture_id(rs)) {
                painter.image(tex, r, egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)), egui::Color32::WHITE);
            }
            let name = self.view_side.tap_name().unwrap_or("final image").to_owned();
            painter.text(r.left_top() + egui::vec2(8.0, 8.0), egui::Align2::LEFT_TOP, name, egui::FontId::proportional(14.0), egui::Color32::WHITE);
            if let Some(pos) = response.hover_pos().filter(|p| r.contains(*p)) {
                let uv = (pos - r.min) / r.size();
                if let Some(text) = self.view_side.inspect(&self.viewer, uv.x, uv.y) {
                    if response.secondary_clicked() {
                        ui.ctx().copy_text(text.clone());
                        self.console.push(format!("copied {text}"));
                    }
                    painter.text(r.left_bottom() + egui::vec2(8.0, -8.0), egui::Align2::LEFT_BOTTOM, text, egui::FontId::monospace(13.0), egui::Color32::WHITE);
                }
            }
        }
        let painter = ui.painter_at(rect);
        if let Some(tex) = rs.as_ref().and_then(|rs| self.view.texture_id(rs)) {
            painter.image(tex, rect, egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)), egui::Color32::WHITE);
        }
        let b = self.ab_split.and_then(|split| rs.as_ref().and_then(|rs| self.view_b.texture_id(rs)).map(|tex| (split, tex)));
        if let Some((split, tex)) = b {
            let x = rect.left() + rect.width() * split;
            let right = egui::Rect::from_min_max(egui::pos2(x, rect.top()), rect.max);
            painter.image(tex, right, egui::Rect::from_min_max(egui::pos2(split, 0.0), egui::pos2(1.0, 1.0)), egui::Color32::WHITE);
            painter.line_segment([egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())], egui::Stroke::new(2.0, egui::Color32::WHITE));
            painter.text(rect.left_top() + egui::vec2(8.0, 8.0), egui::Align2::LEFT_TOP, "A: current", egui::FontId::proportional(14.0), egui::Color32::WHITE);
            painter.text(egui::pos2(rect.right() - 8.0, rect.top() + 8.0), egui::Align2::RIGHT_TOP, "B: saved", egui::FontId::proportional(14.0), egui::Color32::WHITE);
        }
        // Before | after the last edit, over everything else.
        if let (Some(split), Some(rs)) = (self.edit_split, rs.as_ref()) {
            let full = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
            if let Some(tex) = self.view_after.texture_id(rs) {
                painter.image(tex, rect, full, egui::Color32::WHITE);
            }
            let x = rect.left() + rect.width() * split;
            if let Some(tex) = self.view_before.texture_id(rs) {
                let left = egui::Rect::from_min_max(rect.min, egui::pos2(x, rect.bottom()));
                painter.image(tex, left, egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(split, 1.0)), egui::Color32::WHITE);
            }
            painter.line_segment([egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())], egui::Stroke::new(2.0, egui::Color32::YELLOW));
            painter.text(rect.left_top() + egui::vec2(8.0, 8.0), egui::Align2::LEFT_TOP, "before the edit", egui::FontId::proportional(14.0), egui::Color32::YELLOW);
            painter.text(egui::pos2(rect.right() - 8.0, rect.top() + 8.0), egui::Align2::RIGHT_TOP, "after", egui::FontId::proportional(14.0), egui::Color32::YELLOW);
        }
        if let Some(pos) = response.hover_pos().filter(|p| rect.contains(*p)) {
            let uv = (pos - rect.min) / rect.size();
            if let Some(text) = self.inspect(uv.x, uv.y) {
                // Ctrl+C (with no text field focused) or a right click copies the values shown.
                let copy = response.secondary_clicked() || (ui.memory(|m| m.focused().is_none()) && ui.input(|i| i.events.iter().any(|e| matches!(e, egui::Event::Copy))));
                if copy {
                    ui.ctx().copy_text(text.clone());
                    self.console.push(format!("copied {text}"));
                }
                painter.text(rect.left_bottom() + egui::vec2(8.0, -8.0), egui::Align2::LEFT_BOTTOM, format!("{text}   (Ctrl+C / right click: copy)"), egui::FontId::monospace(13.0), egui::Color32::WHITE);
            }
        }
        // Shader errors over the viewport, as in the console.
        if !self.pipeline_errors.is_empty() {
            painter.text(rect.left_top() + egui::vec2(8.0, 8.0), egui::Align2::LEFT_TOP, self.pipeline_errors.join("\n\n"), egui::FontId::monospace(13.0), egui::Color32::LIGHT_RED);
        }
    }
}

impl Workbench {
    /// The value under the viewport position `u`, `v` (0-1): from image B right of the A/B split.
    /// The texel is read asynchronously: None (or the previous texel's value) until it arrives.
    pub fn inspect(&mut self, u: f32, v: f32) -> Option<String> {
        self.take_viewer();
        match self.ab_split {
            Some(split) if u >= split => self.view_b.inspect(&self.viewer, u, v).map(|t| format!("B  {t}")),
            Some(_) => self.view.inspect(&self.viewer, u, v).map(|t| format!("A  {t}")),
            None => self.view.inspect(&self.viewer, u, v),
        }
    }

    /// Takes what the viewport's thread has finished.
    fn take_viewer(&mut self) {
        for done in self.viewer.finished() {
            let failed = match &done {
                view::Done::Drawn { side: 1, .. } | view::Done::Texel { side: 1, .. } => self.view_b.finish(done),
                view::Done::Drawn { side: 2, .. } | view::Done::Texel { side: 2, .. } => self.view_before.finish(done),
                view::Done::Drawn { side: 4, .. } | view::Done::Texel { side: 4, .. } => self.view_side.finish(done),
                view::Done::Drawn { side: 3, .. } | view::Done::Texel { side: 3, .. } => self.view_after.finish(done),
                view::Done::Reloaded { errors, .. } => {
                    self.console.extend(errors.iter().cloned());
                    self.view.redraw();
                    self.view_b.redraw();
                    self.view_side.redraw();
                    self.view_before.redraw();
                    self.view_after.redraw();
                    None
                }
                _ => self.view.finish(done),
            };
            if let Some(e) = failed.filter(|e| self.console.last() != Some(e)) {
                self.console.push(e);
            }
        }
    }
}

/// The frame's image health in the status bar: NaN/Inf (red when any), clipped and crushed
/// pixels, and the luminance histogram drawn small (its doc and numbers on hover).
fn health_ui(ui: &mut egui::Ui, h: &crate::render::health::ImageHealth) {
    use crate::render::health::{ImageHealth, BINS, EV_MAX, EV_MIN};
    let bad = h.nan + h.inf;
    let text = format!("NaN/Inf {bad} · clipped {:.1}% · crushed {:.1}%", 100.0 * h.clipped as f64 / h.pixels.max(1) as f64, 100.0 * h.crushed as f64 / h.pixels.max(1) as f64);
    let colour = if bad > 0 { egui::Color32::LIGHT_RED } else { ui.visuals().text_color() };
    let tip = format!("{}\nHistogram: HDR luminance from EV {EV_MIN} to {EV_MAX} (0 is the display's white before the tone curve; the ends hold what lies beyond).", h.summary());
    ui.colored_label(colour, text).on_hover_text(tip.clone());
    let (rect, response) = ui.allocate_exact_size(egui::vec2(96.0, 16.0), egui::Sense::hover());
    let peak = h.histogram.iter().copied().max().unwrap_or(0).max(1) as f32;
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 0.0, egui::Color32::from_gray(24));
    let w = rect.width() / BINS as f32;
    for (i, &c) in h.histogram.iter().enumerate() {
        let height = rect.height() * (c as f32 / peak).sqrt();
        let x = rect.left() + i as f32 * w;
        let tint = if ImageHealth::bin_ev(i) > 0.0 { egui::Color32::from_rgb(230, 200, 120) } else { egui::Color32::from_gray(190) };
        painter.rect_filled(egui::Rect::from_min_max(egui::pos2(x, rect.bottom() - height), egui::pos2(x + w, rect.bottom())), 0.0, tint);
    }
    response.on_hover_text(tip);
}

/// One line on what a reload changed: FLIP, changed pixels and the largest GPU time changes.
fn describe_diff(d: &crate::capture::diff::FrameDiff) -> String {
    let mut deltas: Vec<(&String, &f64)> = d.gpu_ms_delta.iter().filter(|(_, ms)| ms.abs() >= 0.05).collect();
    deltas.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    let gpu: Vec<String> = deltas.iter().take(3).map(|(n, ms)| format!("{n} {ms:+.1} ms")).collect();
    let gpu = if gpu.is_empty() { "no GPU time change over 0.05 ms".to_owned() } else { gpu.join(", ") };
    let compiled = match d.compiled.as_slice() {
        [] => String::new(),
        passes => format!(" (not timed: {}, whose new pipelines the driver compiled in the frame)", passes.join(", ")),
    };
    format!("edit: FLIP mean {:.4} (max {:.3}), {:.1}% of pixels changed; {gpu}{compiled}", d.flip_mean, d.flip_max, d.changed_fraction * 100.0)
}

/// The control of one shader-declared parameter: a slider within its `@range`, a drag value
/// without one, a checkbox for a bool. Reset goes back to the shader's own initializer.
fn shader_param_control(ui: &mut egui::Ui, values: &mut crate::settings::preset::ShaderParams, p: &ShaderParam) -> bool {
    use crate::settings::preset::ShaderValue;
    let set = values.get(&p.file).and_then(|m| m.get(&p.name)).copied();
    let mut v = set.map(ShaderValue::as_f64).or(p.default).or(p.range.map(|r| r.0)).unwrap_or(0.0);
    let default = p.default.map_or("none: the preset must set it".to_owned(), |d| format!("{d}"));
    let range = p.range.map_or(String::new(), |(lo, hi)| format!(", range {lo} to {hi}"));
    let tip = format!("{}\n\n`override {}: {}` in {}:{} (default {default}{range})", p.doc, p.name, p.ty.name(), p.file, p.line);
    let before = v;
    let response = ui.horizontal(|ui| {
        let r = match (p.ty, p.range) {
            (ParamType::Bool, _) => {
                let mut b = v != 0.0;
                let r = ui.checkbox(&mut b, &p.name);
                v = b as u8 as f64;
                r
            }
            (ParamType::F32, Some((lo, hi))) => ui.add(egui::Slider::new(&mut v, lo..=hi).text(&p.name)),
            (_, Some((lo, hi))) => ui.add(egui::Slider::new(&mut v, lo..=hi).integer().text(&p.name)),
            (ty, None) => {
                let speed = if ty == ParamType::F32 { 0.01 * v.abs().max(1.0) } else { 1.0 };
                let mut drag = egui::DragValue::new(&mut v).speed(speed);
                if ty == ParamType::U32 {
                    drag = drag.range(0.0..=u32::MAX as f64);
                }
                let r = ui.add(drag);
                ui.label(&p.name);
                r
            }
        };
        if set.is_some() && ui.small_button("reset").on_hover_text("Back to the shader's own value").clicked() {
            if let Some(m) = values.get_mut(&p.file) {
                m.remove(&p.name);
                if m.is_empty() {
                    values.remove(&p.file);
                }
            }
            return (r, true);
        }
        (r, false)
    });
    let (r, reset) = response.inner;
    r.on_hover_text(tip);
    if reset {
        return true;
    }
    if v != before {
        let value = if p.ty == ParamType::Bool { ShaderValue::Bool(v != 0.0) } else { ShaderValue::Number(v) };
        values.entry(p.file.clone()).or_default().insert(p.name.clone(), value);
        return true;
    }
    false
}

/// Frames the GPU time history keeps.
const GPU_HISTORY: usize = 240;

/// One shown frame's GPU time per pass.
struct GpuSample {
    frame: u64,
    /// A refined (full-resolution) frame, not a preview.
    full: bool,
    passes: Vec<(&'static str, f64)>,
}

/// Every pass's GPU time (ms) against the frame number, one line per pass that ran, and the
/// total; a pass that did not run in a frame leaves a gap there.
fn gpu_history_plot(ui: &mut egui::Ui, history: &std::collections::VecDeque<GpuSample>) {
    use egui_plot::{Legend, Line, Plot, PlotPoints};
    if history.is_empty() {
        ui.weak("no timed frames yet (the adapter may lack timestamp queries)");
        return;
    }
    Plot::new("gpu_time_history").height(ui.available_height().max(80.0)).legend(Legend::default()).include_y(0.0).y_axis_label("ms").x_axis_label("frame").allow_scroll(false).show(ui, |plot| {
        let total: PlotPoints = history.iter().map(|s| [s.frame as f64, s.passes.iter().map(|p| p.1).sum::<f64>()]).collect();
        plot.line(Line::new("total", total));
        // The refined (full-resolution) frames among the previews, marked on the total.
        let refined: PlotPoints = history.iter().filter(|s| s.full).map(|s| [s.frame as f64, s.passes.iter().map(|p| p.1).sum::<f64>()]).collect();
        plot.points(egui_plot::Points::new("refined frame", refined).radius(3.0));
        for (i, pass) in PASSES.iter().enumerate() {
            if !history.iter().any(|s| s.passes.iter().any(|p| p.0 == pass.name)) {
                continue;
            }
            // One colour per pass, golden-ratio hues, so its segments read as one line.
            let color = egui::Color32::from(egui::ecolor::Hsva::new((i as f32 * 0.618_034).fract(), 0.75, 0.95, 1.0));
            // Runs of consecutive frames where the pass ran, each its own segment.
            let mut runs: Vec<Vec<[f64; 2]>> = vec![Vec::new()];
            for s in history {
                match s.passes.iter().find(|p| p.0 == pass.name) {
                    Some(p) => runs.last_mut().map_or((), |r| r.push([s.frame as f64, p.1])),
                    None if runs.last().is_some_and(|r| !r.is_empty()) => runs.push(Vec::new()),
                    None => {}
                }
            }
            for run in runs.into_iter().filter(|r| !r.is_empty()) {
                plot.line(Line::new(pass.name, PlotPoints::from(run)).color(color));
            }
        }
    });
}

/// "Look through" a glTF camera of the scene: sets the preset's camera from it (an undoable
/// edit like any other). True when it changed the camera.
fn camera_picker(ui: &mut egui::Ui, cameras: &[crate::scene::mesh::CameraData], camera: &mut crate::settings::preset::CameraParams, console: &mut Vec<String>) -> bool {
    let mut chosen = None;
    egui::ComboBox::from_label("look through").selected_text("a file's camera…").show_ui(ui, |ui| {
        for c in cameras {
            let label = if c.yfov_rad.is_some() { c.name.clone() } else { format!("{} (orthographic)", c.name) };
            if ui.selectable_label(false, label).clicked() {
                chosen = Some(c.name.clone());
            }
        }
    });
    let Some(name) = chosen else { return false };
    let before = camera.clone();
    if let Err(e) = crate::scene::look_through(cameras, &name, camera) {
        console.push(e);
    }
    *camera != before
}

fn report_ran(report: &Option<crate::render::FrameReport>, pass: &str) -> bool {
    report.as_ref().is_some_and(|r| r.passes.iter().any(|p| p.ran && p.name == pass))
}

/// The control of one setting, chosen by its kind, with its documentation as tooltip. True
/// if the user changed the value.
fn field_control(ui: &mut egui::Ui, section: &mut dyn Settings, f: &FieldInfo) -> bool {
    let Some(value) = section.value(f.name) else { return false };
    let tip = f.doc.trim();
    let mut next = value.clone();
    match (&f.kind, &mut next) {
        (ControlKind::Checkbox, Value::Bool(b)) => {
            ui.checkbox(b, f.name).on_hover_text(tip);
        }
        (ControlKind::Combo(variants), Value::Choice(i)) => {
            let current = variants.get(*i).copied().unwrap_or("?");
            egui::ComboBox::from_label(f.name)
                .selected_text(current)
                .show_ui(ui, |ui| {
                    for (j, v) in variants.iter().enumerate() {
                        ui.selectable_value(i, j, *v);
                    }
                })
                .response
                .on_hover_text(tip);
        }
        (ControlKind::Slider { integer, optional, .. }, Value::Numbers(xs)) => {
            let (lo, hi) = f.range.unwrap_or((-1.0e6, 1.0e6));
            if xs.is_empty() {
                // An unset override: one click sets it to the low end of its range.
                if ui.button(format!("set {}", f.name)).on_hover_text(tip).clicked() {
                    let n = match f.kind {
                        ControlKind::Slider { components, .. } => components,
                        _ => 1,
                    };
                    *xs = vec![lo.max(0.0).min(hi); n];
                }
            }
            for (i, x) in xs.iter_mut().enumerate() {
                let label = if i == 0 { f.name.to_owned() } else { format!("{}[{i}]", f.name) };
                let mut slider = egui::Slider::new(x, lo..=hi).text(label);
                if *integer {
                    slider = slider.integer();
                }
                if hi - lo > 1000.0 {
                    slider = slider.logarithmic(lo >= 0.0);
                }
                ui.add(slider).on_hover_text(tip);
            }
            if *optional && !xs.is_empty() && ui.small_button(format!("unset {}", f.name)).clicked() {
                xs.clear();
            }
        }
        (ControlKind::Points, Value::Points(points)) => {
            ui.label(f.name).on_hover_text(tip);
            let mut remove = None;
            for (i, p) in points.iter_mut().enumerate() {
                ui.horizontal(|ui| {
                    for c in p.iter_mut() {
                        ui.add(egui::DragValue::new(c).speed(0.05).suffix(" m"));
                    }
                    if ui.small_button("remove").clicked() {
                        remove = Some(i);
                    }
                });
            }
            if let Some(i) = remove {
                points.remove(i);
            }
            if ui.small_button("add").clicked() {
                points.push(points.last().copied().unwrap_or([0.0; 3]));
            }
        }
        (ControlKind::Text, Value::Text(t)) => {
            ui.horizontal(|ui| {
                ui.label(f.name);
                ui.text_edit_singleline(t).on_hover_text(tip);
            });
        }
        _ => {}
    }
    // A slider clamps in f64: a value at the end of its range that f32 cannot hold exactly
    // (0.01) comes back the same after the round trip, and is no edit.
    next != value && section.set_value(f.name, &next) && section.value(f.name).as_ref() != Some(&value)
}

