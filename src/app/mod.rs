//! The workbench: an eframe window on the same wgpu device as the renderer. The viewport shows
//! the final image or any tap (channels, value range, false colour, NaN/Inf highlight, pixel
//! inspector); the passes are listed in frame order with their GPU time; the preset's settings
//! are sliders with their documentation as tooltips; shaders and the preset hot-reload.
//! This is the only module that uses egui.

mod view;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::gpu::Gpu;
use crate::live::{Live, Reload};
use crate::render::passes::{ToneMapper, PASSES};
use crate::render::FrameReport;
use crate::scene::preset::{schema, ExposureMode, Preset};
use crate::scene::Quality;
use crate::shader::watcher::{Change, Watcher};
use view::{ViewSettings, ViewState};

/// Options of `pavilion open`.
pub struct OpenOptions {
    pub adapter: Option<String>,
    pub shaders: PathBuf,
    pub preset: PathBuf,
    /// Save a screenshot of the window after the first full-resolution frame, then exit.
    pub screenshot: Option<PathBuf>,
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
    let setup = egui_wgpu::WgpuSetup::Existing(egui_wgpu::WgpuSetupExisting {
        instance: gpu.instance.clone(),
        adapter: gpu.adapter.clone(),
        device: gpu.device.clone(),
        queue: gpu.queue.clone(),
    });
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size([1500.0, 900.0]).with_title("Pavilion"),
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: egui_wgpu::WgpuConfiguration { wgpu_setup: setup, ..Default::default() },
        ..Default::default()
    };
    let app = Workbench::new(live, watcher, opts.preset.clone(), opts.screenshot);
    eframe::run_native("Pavilion", options, Box::new(|_cc| Ok(Box::new(app)))).map_err(|e| anyhow::anyhow!("the window failed: {e}"))
}

/// The workbench's state; public so UI tests can drive it in a headless harness.
pub struct Workbench {
    live: Live,
    watcher: Watcher,
    preset_path: PathBuf,
    /// The preset as last loaded or saved: edits are compared against it.
    saved: Preset,
    save_as: String,
    view: ViewState,
    settings: ViewSettings,
    selected: Option<&'static str>,
    /// Fraction of the viewport's size rendered (lavapipe is slow: render small, then refine).
    render_scale: f32,
    dirty_frame: bool,
    /// When the last frame was rendered (the particles' clock follows the wall time).
    last_render: Option<Instant>,
    last_report: Option<FrameReport>,
    last_frame_ms: f64,
    refine_at: Option<Instant>,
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
}

/// Where unsaved edits are kept until they are saved (not `.ron`, so `check` ignores it).
pub fn autosave_path(preset: &Path) -> PathBuf {
    let name = preset.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    preset.with_file_name(format!("{name}.autosave"))
}

/// How often unsaved edits are written to the autosave file.
const AUTOSAVE_EVERY: Duration = Duration::from_secs(2);

impl Workbench {
    pub fn new(live: Live, watcher: Watcher, preset_path: PathBuf, screenshot: Option<PathBuf>) -> Self {
        let saved = live.preset.preset.clone();
        let mut console = Vec::new();
        for (label, errs) in live.renderer.pipeline_errors() {
            for e in errs {
                console.push(format!("pipeline {label}: {e}"));
            }
        }
        Workbench {
            save_as: preset_path.display().to_string(),
            live,
            watcher,
            view: ViewState::default(),
            settings: ViewSettings::default(),
            selected: None,
            render_scale: 0.5,
            dirty_frame: true,
            last_render: None,
            last_report: None,
            last_frame_ms: 0.0,
            refine_at: None,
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
            view_b: ViewState::default(),
            saved,
        }
    }

    /// Writes unsaved edits to the autosave file every few seconds; removes it once clean.
    fn autosave(&mut self) {
        if self.last_autosave.elapsed() < AUTOSAVE_EVERY {
            return;
        }
        self.last_autosave = Instant::now();
        let path = autosave_path(&self.preset_path);
        if self.dirty() {
            if let Ok(text) = self.live.preset.preset.to_ron() {
                if let Err(e) = crate::capture::write_atomic(&path, text.as_bytes()) {
                    self.console.push(format!("autosave {}: {e}", path.display()));
                }
            }
        } else if self.recovered.is_none() && path.exists() {
            let _ = std::fs::remove_file(&path);
        }
    }

    /// Whether the preset has edits that are not saved.
    pub fn dirty(&self) -> bool {
        self.live.preset.preset != self.saved
    }

    /// The preset as currently edited.
    pub fn preset(&self) -> &Preset {
        &self.live.preset.preset
    }

    /// Lines of the shader console, oldest first.
    pub fn console(&self) -> &[String] {
        &self.console
    }

    /// The tap in the viewport and its pixels as displayed (RGBA8).
    pub fn shown(&self) -> (Option<&str>, &[u8]) {
        (self.view.tap_name(), self.view.pixels())
    }

    fn log_reload(&mut self, r: &Reload, at: Instant) {
        let ms = at.elapsed().as_secs_f64() * 1e3;
        if r.ok {
            self.console.push(format!("reloaded {} ({} pipelines) in {ms:.0} ms", r.file, r.pipelines_rebuilt));
        } else {
            for e in &r.errors {
                self.console.push(format!("{}:{}:{}: {}", e.path, e.line, e.col, e.message));
            }
        }
    }

    fn poll_files(&mut self) {
        let Ok(changes) = self.watcher.poll(Duration::ZERO) else { return };
        for c in changes {
            match c.change {
                Change::Shader(rel) => {
                    let r = self.live.reload_shader(&rel);
                    self.log_reload(&r, c.at);
                    self.dirty_frame = true;
                }
                Change::Preset if self.dirty() => self.disk_changed = true,
                Change::Preset => {
                    let r = self.live.reload_preset();
                    if r.ok {
                        self.saved = self.live.preset.preset.clone();
                    }
                    self.log_reload(&r, c.at);
                    self.dirty_frame = true;
                }
            }
        }
    }

    fn save(&mut self, path: &Path) {
        match crate::scene::preset::save(path, &self.live.preset.source, &self.live.preset.preset) {
            Ok(()) => {
                self.saved = self.live.preset.preset.clone();
                if let Ok(text) = std::fs::read_to_string(path) {
                    self.live.preset.source = text;
                }
                let _ = std::fs::remove_file(autosave_path(&self.preset_path));
                self.console.push(format!("saved {}", path.display()));
                if path != self.preset_path {
                    self.preset_path = path.to_path_buf();
                }
            }
            Err(e) => self.console.push(format!("not saved: {e}")),
        }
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
        match crate::scene::load_assets(&next) {
            Ok(assets) => {
                self.live.scene = self.live.renderer.upload_scene(&assets, &next.preset);
                self.saved = next.preset.clone();
                self.live.preset = next;
                self.preset_path = path.to_path_buf();
                self.live.set_preset_path(path);
                match Watcher::new(self.live.renderer.cache.library().root(), Some(path)) {
                    Ok(w) => self.watcher = w,
                    Err(e) => self.console.push(format!("not watching {}: {e}", path.display())),
                }
                self.console.push(format!("opened {}", path.display()));
                self.dirty_frame = true;
            }
            Err(e) => self.console.push(e.to_string()),
        }
    }

    fn render(&mut self, size: egui::Vec2, full: bool) {
        let scale = if full { 1.0 } else { self.render_scale };
        let w = ((size.x * scale) as u32).max(8);
        let h = ((size.y * scale) as u32).max(8);
        // Particles and flicker run in real time: as many 1/60 s steps as have passed (at most
        // half a second's worth, so a stall does not fast-forward the snow).
        let since = self.last_render.map_or(0.0, |t| t.elapsed().as_secs_f32());
        self.last_render = Some(Instant::now());
        self.live.renderer.anim_steps = ((since / crate::render::passes::particles::FRAME_DT).round() as u32).clamp(1, 30);
        let t = Instant::now();
        let report = self.live.render(w, h);
        self.last_frame_ms = t.elapsed().as_secs_f64() * 1e3;
        self.last_report = Some(report);
        let final_name = if report_ran(&self.last_report, "fxaa") { "fxaa.ldr" } else { "tonemap.ldr" };
        let name = self.selected.unwrap_or(final_name);
        match self.live.renderer.read_tap(name) {
            Ok(tap) => self.view.set(tap),
            Err(e) => self.console.push(format!("view {name}: {e}")),
        }
        if self.ab_split.is_some() {
            // The saved preset with the same camera, so the split compares like with like.
            let mut b = self.saved.clone();
            b.camera = self.live.preset.preset.camera.clone();
            let queue = self.live.renderer.queue.clone();
            self.live.scene.apply_overrides(&queue, &b.materials);
            // The same instant as A: the particles do not step again.
            self.live.renderer.anim_steps = 0;
            self.live.renderer.render_frame(&self.live.scene, &b, w, h);
            if let Ok(tap) = self.live.renderer.read_tap(name) {
                self.view_b.set(tap);
            }
            self.live.scene.apply_overrides(&queue, &self.live.preset.preset.materials);
        }
        self.frames += 1;
    }
}

impl eframe::App for Workbench {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.poll_files();
        self.autosave();
        let ctx = ui.ctx().clone();
        egui::Panel::top("menu").show(ui, |ui| self.menu(ui));
        egui::Panel::left("passes").default_size(230.0).show(ui, |ui| self.passes_panel(ui));
        egui::Panel::right("settings").default_size(330.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| self.settings_panel(ui));
        });
        egui::Panel::bottom("console").default_size(120.0).show(ui, |ui| self.console_panel(ui));
        egui::CentralPanel::default_margins().show(ui, |ui| self.viewport(ui));

        if let Some(path) = self.screenshot.clone() {
            if self.frames >= 2 && self.refine_at.is_none() && !self.screenshot_requested {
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
        if self.refine_at.is_some() || self.dirty_frame {
            ctx.request_repaint();
        } else {
            ctx.request_repaint_after(Duration::from_millis(100));
        }
    }
}

impl Workbench {
    fn menu(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let dirty = if self.dirty() { " *" } else { "" };
            ui.strong(format!("{}{dirty}", self.preset_path.display()));
            if ui.button("Save").clicked() {
                let p = self.preset_path.clone();
                self.save(&p);
            }
            ui.add(egui::TextEdit::singleline(&mut self.save_as).desired_width(260.0)).on_hover_text("Path for Open and Save as.");
            if ui.button("Save as").clicked() {
                let p = PathBuf::from(self.save_as.trim());
                self.save(&p);
            }
            if ui.button("Open").on_hover_text("Open the preset at the path (unsaved edits stay in the autosave file).").clicked() {
                let p = PathBuf::from(self.save_as.trim());
                self.open_preset(&p);
            }
            if ui.button("Revert").clicked() {
                self.live.preset.preset = self.saved.clone();
                self.live.scene.apply_overrides(&self.live.renderer.queue, &self.saved.materials);
                self.dirty_frame = true;
            }
            let mut ab = self.ab_split.is_some();
            if ui.checkbox(&mut ab, "A/B vs saved").on_hover_text("Left: the current state. Right: the preset as saved on disk.").changed() {
                self.ab_split = ab.then_some(0.5);
                self.dirty_frame = true;
            }
            if let Some(split) = &mut self.ab_split {
                ui.add(egui::Slider::new(split, 0.0..=1.0).show_value(false));
            }
            ui.separator();
            ui.label(format!("frame {:.0} ms", self.last_frame_ms));
            ui.add(egui::Slider::new(&mut self.render_scale, 0.1..=1.0).text("render scale"))
                .on_hover_text("Fraction of the viewport's resolution rendered while you interact; the full resolution follows when you stop.");
        });
        if let Some(p) = self.recovered.clone() {
            ui.horizontal(|ui| {
                ui.colored_label(egui::Color32::YELLOW, "Unsaved edits of this preset from an earlier session were kept.");
                if ui.button("Restore them").clicked() {
                    self.live.preset.preset = p;
                    self.live.scene.apply_overrides(&self.live.renderer.queue, &self.live.preset.preset.materials);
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
                    let r = self.live.reload_preset();
                    if r.ok {
                        self.saved = self.live.preset.preset.clone();
                    }
                    self.log_reload(&r, Instant::now());
                    self.disk_changed = false;
                    self.dirty_frame = true;
                }
                if ui.button("Keep my edits").clicked() {
                    self.disk_changed = false;
                }
            });
        }
    }

    fn passes_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("Passes");
        if ui.selectable_label(self.selected.is_none(), "final image").clicked() {
            self.selected = None;
            self.dirty_frame = true;
        }
        for pass in PASSES {
            let run = self.last_report.as_ref().and_then(|r| r.passes.iter().find(|p| p.name == pass.name));
            let timing = match run {
                Some(p) if p.ran => p.gpu_ms.map_or("ran".to_owned(), |m| format!("{m:.1} ms")),
                Some(p) => format!("skipped: {}", p.reason),
                None => String::new(),
            };
            ui.label(egui::RichText::new(format!("{}  {timing}", pass.name)).strong()).on_hover_text(pass.doc);
            for &tap in pass.taps.iter().filter(|t| self.live.renderer.tap_exists(t)) {
                if ui.selectable_label(self.selected == Some(tap), format!("   {tap}")).clicked() {
                    self.selected = Some(tap);
                    self.dirty_frame = true;
                }
            }
        }
        ui.separator();
        if self.view.settings_ui(ui, &mut self.settings) {
            self.view.refresh(&self.settings);
        }
    }

    fn settings_panel(&mut self, ui: &mut egui::Ui) {
        let mut changed = false;
        let preset = &mut self.live.preset.preset;
        ui.heading("Scene");
        egui::ComboBox::from_label("tone mapper").selected_text(format!("{:?}", preset.passes.tonemap.operator)).show_ui(ui, |ui| {
            for op in [ToneMapper::Reinhard, ToneMapper::Aces, ToneMapper::Agx, ToneMapper::Clamp] {
                changed |= ui.selectable_value(&mut preset.passes.tonemap.operator, op, format!("{op:?}")).changed();
            }
        });
        egui::ComboBox::from_label("exposure").selected_text(format!("{:?}", preset.exposure.mode)).show_ui(ui, |ui| {
            for m in [ExposureMode::Auto, ExposureMode::Manual] {
                changed |= ui.selectable_value(&mut preset.exposure.mode, m, format!("{m:?}")).changed();
            }
        });
        let passes = &mut preset.passes;
        for (label, q) in [
            ("shadow quality", &mut passes.shadows.quality),
            ("sky quality", &mut passes.sky.quality),
            ("ocean FFT size", &mut passes.ocean.quality),
            ("cloud quality", &mut passes.clouds.quality),
            ("volumetrics quality", &mut passes.volumetrics.quality),
            ("SSAO quality", &mut passes.ssao.quality),
            ("depth of field quality", &mut passes.dof.quality),
            ("lantern shadow quality", &mut passes.lanterns.quality),
        ] {
            egui::ComboBox::from_label(label).selected_text(format!("{q:?}")).show_ui(ui, |ui| {
                for level in Quality::ALL {
                    changed |= ui.selectable_value(q, level, format!("{level:?}")).changed();
                }
            });
        }
        changed |= ui.checkbox(&mut passes.shadows.enabled, "shadows").changed();
        changed |= ui.checkbox(&mut passes.sky.enabled, "sky").changed();
        changed |= ui.checkbox(&mut passes.sky.sun_disc, "sun disc").changed();
        changed |= ui.checkbox(&mut passes.sky.moon_disc, "moon").changed();
        changed |= ui.checkbox(&mut passes.environment.enabled, "sky lighting (environment)").changed();
        changed |= ui.checkbox(&mut passes.ocean.enabled, "ocean (FFT water)").changed();
        changed |= ui.checkbox(&mut passes.clouds.enabled, "clouds").changed();
        changed |= ui.checkbox(&mut passes.volumetrics.enabled, "volumetrics").changed();
        egui::ComboBox::from_label("shadow filter").selected_text(format!("{:?}", passes.shadows.filter)).show_ui(ui, |ui| {
            use crate::render::passes::ShadowFilter;
            for f in [ShadowFilter::Pcf, ShadowFilter::Vsm, ShadowFilter::Evsm] {
                changed |= ui.selectable_value(&mut passes.shadows.filter, f, format!("{f:?}")).changed();
            }
        });
        changed |= ui.checkbox(&mut passes.ssao.enabled, "SSAO").changed();
        changed |= ui.checkbox(&mut passes.lanterns.enabled, "lanterns (point lights)").changed();
        changed |= ui.checkbox(&mut passes.particles.enabled, "particles").changed();
        changed |= ui.checkbox(&mut passes.particles.snow, "snow").changed();
        changed |= ui.checkbox(&mut passes.particles.fire, "fire").changed();
        changed |= ui.checkbox(&mut passes.dof.enabled, "depth of field").changed();
        changed |= ui.checkbox(&mut passes.bloom.enabled, "bloom").changed();
        changed |= ui.checkbox(&mut passes.flare.enabled, "lens flare").changed();
        changed |= ui.checkbox(&mut passes.fxaa.enabled, "FXAA").changed();
        changed |= ui.checkbox(&mut preset.passes.gbuffer.normal_maps, "normal maps").changed();
        changed |= ui.checkbox(&mut preset.passes.gbuffer.roughness_maps, "roughness maps").changed();
        for (key, fields) in schema() {
            if key == "materials.*" {
                continue;
            }
            egui::CollapsingHeader::new(key).default_open(key == "time" || key == "exposure").show(ui, |ui| {
                let Some(section) = preset.section_mut(key) else { return };
                for f in fields {
                    let (Some((lo, hi)), Some(values)) = (f.range, section.get_numbers(f.name)) else { continue };
                    for (i, v) in values.into_iter().enumerate() {
                        let mut x = v;
                        let label = if i == 0 { f.name.to_owned() } else { format!("{}[{i}]", f.name) };
                        let slider = egui::Slider::new(&mut x, lo..=hi).text(label);
                        let slider = if hi - lo > 1000.0 { slider.logarithmic(lo >= 0.0) } else { slider };
                        if ui.add(slider).on_hover_text(f.doc.trim()).changed() {
                            section.set_component(f.name, i, x);
                            changed = true;
                        }
                    }
                }
            });
        }
        ui.heading("Materials");
        let names: Vec<String> = self.live.scene.materials.iter().map(|m| m.name.clone()).collect();
        let mut overrides_changed = false;
        for name in names {
            ui.collapsing(&name, |ui| {
                let src = self.live.scene.materials.iter().find(|m| m.name == name).map(|m| m.source.clone());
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
        if overrides_changed {
            self.live.scene.apply_overrides(&self.live.renderer.queue, &preset.materials);
        }
        if changed || overrides_changed {
            self.dirty_frame = true;
        }
    }

    fn console_panel(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.strong("Shader console");
            if ui.button("clear").clicked() {
                self.console.clear();
            }
        });
        egui::ScrollArea::vertical().stick_to_bottom(true).show(ui, |ui| {
            for line in &self.console {
                let colour = if line.contains(": ") && !line.starts_with("reloaded") && !line.starts_with("saved") { egui::Color32::LIGHT_RED } else { egui::Color32::GRAY };
                ui.label(egui::RichText::new(line).monospace().color(colour));
            }
        });
    }

    fn viewport(&mut self, ui: &mut egui::Ui) {
        let size = ui.available_size();
        let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
        // Orbit with the left button, dolly with the wheel.
        let cam = &mut self.live.preset.preset.camera;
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
        if self.dirty_frame {
            self.dirty_frame = false;
            self.render(size, false);
            self.refine_at = Some(Instant::now() + Duration::from_millis(300));
        } else if self.refine_at.is_some_and(|t| Instant::now() >= t) {
            self.refine_at = None;
            self.render(size, true);
        }
        self.view.refresh_if_needed(&self.settings);
        let painter = ui.painter_at(rect);
        if let Some(tex) = self.view.texture(ui.ctx()) {
            painter.image(tex.id(), rect, egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)), egui::Color32::WHITE);
        }
        if let Some(split) = self.ab_split {
            self.view_b.refresh_if_needed(&self.settings);
            if let Some(tex) = self.view_b.texture(ui.ctx()) {
                let x = rect.left() + rect.width() * split;
                let right = egui::Rect::from_min_max(egui::pos2(x, rect.top()), rect.max);
                painter.image(tex.id(), right, egui::Rect::from_min_max(egui::pos2(split, 0.0), egui::pos2(1.0, 1.0)), egui::Color32::WHITE);
                painter.line_segment([egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())], egui::Stroke::new(2.0, egui::Color32::WHITE));
                painter.text(rect.left_top() + egui::vec2(8.0, 8.0), egui::Align2::LEFT_TOP, "A: current", egui::FontId::proportional(14.0), egui::Color32::WHITE);
                painter.text(egui::pos2(rect.right() - 8.0, rect.top() + 8.0), egui::Align2::RIGHT_TOP, "B: saved", egui::FontId::proportional(14.0), egui::Color32::WHITE);
            }
        }
        if let Some(pos) = response.hover_pos() {
            let uv = (pos - rect.min) / rect.size();
            if let Some(text) = self.view.inspect(uv.x, uv.y) {
                painter.text(rect.left_bottom() + egui::vec2(8.0, -8.0), egui::Align2::LEFT_BOTTOM, text, egui::FontId::monospace(13.0), egui::Color32::WHITE);
            }
        }
        // Shader errors over the viewport, as in the console.
        let errors: Vec<String> = self.live.renderer.pipeline_errors().iter().flat_map(|(l, es)| es.iter().map(move |e| format!("{l}: {e}"))).collect();
        if !errors.is_empty() {
            painter.text(rect.left_top() + egui::vec2(8.0, 8.0), egui::Align2::LEFT_TOP, errors.join("\n\n"), egui::FontId::monospace(13.0), egui::Color32::LIGHT_RED);
        }
    }
}

fn report_ran(report: &Option<crate::render::FrameReport>, pass: &str) -> bool {
    report.as_ref().is_some_and(|r| r.passes.iter().any(|p| p.ran && p.name == pass))
}
