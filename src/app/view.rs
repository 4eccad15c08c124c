//! The viewport's image on screen: the tap drawn on the GPU (`render::viewport`: channel, value
//! range, false colour, NaN/Inf highlight) and registered with egui as a native texture, so no
//! frame is read back to the CPU. The drawing, the range's 16 bytes and the texel under the
//! cursor are done by a thread of their own: on a one-queue adapter a submission waits behind
//! the pass the renderer is running, and the window's thread must not wait with it.

use std::sync::mpsc::{channel, Receiver, Sender};

pub use crate::render::viewport::ViewSettings;
use crate::render::targets::Target;
use crate::render::viewport::{RangeStats, TapTexture, ViewportPass};

enum Job {
    Draw { side: usize, id: u64, tap: TapTexture, settings: ViewSettings },
    Texel { side: usize, id: u64, tap: TapTexture, at: (u32, u32) },
    /// A shader file changed: the viewport's pipelines rebuild if they use it.
    Reload(String),
    Repaint(egui::Context),
}

pub enum Done {
    Drawn { side: usize, id: u64, result: Result<(Target, RangeStats), String> },
    Texel { side: usize, id: u64, at: (u32, u32), value: Result<[f32; 4], String> },
    /// The viewport's pipelines were rebuilt; with their errors.
    Reloaded { errors: Vec<String> },
}

/// The viewport's thread: draws taps for display and reads texels back.
pub struct Viewer {
    jobs: Sender<Job>,
    done: Receiver<Done>,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
}

impl Viewer {
    pub fn spawn(device: wgpu::Device, queue: wgpu::Queue, pass: ViewportPass) -> Viewer {
        let (jobs, inbox) = channel::<Job>();
        let (outbox, done) = channel();
        let (d, q) = (device.clone(), queue.clone());
        std::thread::Builder::new()
            .name("pavilion-viewport".into())
            .spawn(move || {
                let mut pass = pass;
                let mut repaint: Option<egui::Context> = None;
                while let Ok(first) = inbox.recv() {
                    // Only the newest drawing and texel of each side are worth doing.
                    let mut batch: Vec<Job> = std::iter::once(first).chain(inbox.try_iter()).collect();
                    let newest = |batch: &[Job], i: usize| match &batch[i] {
                        Job::Draw { side, .. } => !batch[i + 1..].iter().any(|j| matches!(j, Job::Draw { side: s, .. } if s == side)),
                        Job::Texel { side, .. } => !batch[i + 1..].iter().any(|j| matches!(j, Job::Texel { side: s, .. } if s == side)),
                        _ => true,
                    };
                    let keep: Vec<bool> = (0..batch.len()).map(|i| newest(&batch, i)).collect();
                    for (job, keep) in batch.drain(..).zip(keep) {
                        let reply = match job {
                            _ if !keep => None,
                            Job::Draw { side, id, tap, settings } => Some(Done::Drawn { side, id, result: pass.draw(&d, &q, &tap, &settings) }),
                            Job::Texel { side, id, tap, at } => Some(Done::Texel { side, id, at, value: crate::render::viewport::read_texel(&d, &q, &tap, at) }),
                            Job::Reload(rel) => {
                                let (rebuilt, errors) = pass.cache.reload(&rel);
                                (rebuilt > 0).then(|| Done::Reloaded { errors: errors.iter().map(|e| e.to_string()).collect() })
                            }
                            Job::Repaint(ctx) => {
                                repaint = Some(ctx);
                                None
                            }
                        };
                        if let Some(r) = reply {
                            if outbox.send(r).is_err() {
                                return;
                            }
                            if let Some(ctx) = &repaint {
                                ctx.request_repaint();
                            }
                        }
                    }
                }
            })
            .expect("the operating system refused to start the viewport thread");
        Viewer { jobs, done, device, queue }
    }

    pub fn reload(&self, rel: &str) {
        let _ = self.jobs.send(Job::Reload(rel.to_owned()));
    }

    pub fn wake(&self, ctx: egui::Context) {
        let _ = self.jobs.send(Job::Repaint(ctx));
    }

    /// What the thread has finished since the last call.
    pub fn finished(&self) -> Vec<Done> {
        self.done.try_iter().collect()
    }
}

/// One side's image (A, or B of the A/B split).
#[derive(Default)]
pub struct ViewState {
    side: usize,
    tap: Option<TapTexture>,
    /// Numbers each tap received; a drawing or texel answers for one of them.
    tap_id: u64,
    /// What was last asked to be drawn, and whether its answer is still out.
    asked: Option<(u64, ViewSettings)>,
    drawing: bool,
    display: Option<Target>,
    /// Bumped with every new display texture (egui is pointed at it).
    display_version: u64,
    egui: Option<(egui::TextureId, u64)>,
    stats: RangeStats,
    texel_asked: Option<(u32, u32)>,
    texel_out: bool,
    texel: Option<((u32, u32), [f32; 4])>,
}

impl ViewState {
    pub fn new(side: usize) -> ViewState {
        ViewState { side, ..Default::default() }
    }

    /// Forgets the textures and egui's handles of a device that is gone: the next frame's
    /// tap is drawn afresh (the side and what it shows are kept).
    pub fn forget_gpu(&mut self) {
        *self = ViewState { side: self.side, tap_id: self.tap_id, ..Default::default() };
    }

    pub fn tap_name(&self) -> Option<&str> {
        self.tap.as_ref().map(|t| t.name.as_str())
    }

    pub fn set(&mut self, tap: TapTexture) {
        self.tap = Some(tap);
        self.tap_id += 1;
        self.texel_asked = None;
    }

    /// Draws the image again (its view pipeline changed).
    pub fn redraw(&mut self) {
        self.asked = None;
    }

    /// Whether a drawing or a texel is still on its way.
    pub fn waiting(&self) -> bool {
        self.drawing || self.texel_out
    }

    /// Asks for a drawing when the tap or the settings changed since the last one.
    pub fn refresh_if_needed(&mut self, viewer: &Viewer, s: &ViewSettings) {
        let Some(tap) = &self.tap else { return };
        if self.asked.as_ref().is_some_and(|(id, a)| *id == self.tap_id && a == s) {
            return;
        }
        let job = Job::Draw { side: self.side, id: self.tap_id, tap: tap.clone(), settings: s.clone() };
        if viewer.jobs.send(job).is_ok() {
            self.asked = Some((self.tap_id, s.clone()));
            self.drawing = true;
        }
    }

    /// Takes a finished job of this side; errors are returned for the console.
    pub fn finish(&mut self, done: Done) -> Option<String> {
        match done {
            Done::Drawn { id, result, .. } => {
                self.drawing = self.asked.as_ref().is_some_and(|(asked, _)| *asked != id);
                match result {
                    // An older tap's drawing is shown until the newer one's arrives.
                    Ok((display, stats)) => {
                        self.display = Some(display);
                        self.display_version += 1;
                        self.stats = stats;
                        None
                    }
                    Err(e) => Some(e),
                }
            }
            Done::Texel { id, at, value, .. } => {
                self.texel_out = false;
                match value {
                    Ok(v) if id == self.tap_id => {
                        self.texel = Some((at, v));
                        None
                    }
                    Ok(_) => None,
                    Err(e) => Some(e),
                }
            }
            Done::Reloaded { .. } => None,
        }
    }

    /// The display texture as egui knows it (registered on first use, re-pointed when new).
    pub fn texture_id(&mut self, rs: &egui_wgpu::RenderState) -> Option<egui::TextureId> {
        let display = self.display.as_ref()?;
        let version = self.display_version;
        let id = match self.egui {
            Some((id, v)) if v == version => id,
            Some((id, _)) => {
                rs.renderer.write().update_egui_texture_from_wgpu_texture(&rs.device, &display.view, wgpu::FilterMode::Linear, id);
                id
            }
            None => rs.renderer.write().register_native_texture(&rs.device, &display.view, wgpu::FilterMode::Linear),
        };
        self.egui = Some((id, version));
        Some(id)
    }

    /// The image as displayed, RGBA8 (read back and waited for: for tests).
    pub fn pixels(&self, viewer: &Viewer) -> Vec<u8> {
        self.display.as_ref().and_then(|d| crate::gpu::read_texture_rgba8(&viewer.device, &viewer.queue, &d.texture).ok()).unwrap_or_default()
    }

    /// The raw value at (u, v) in [0, 1]² as text: the last texel read (it names which), and
    /// a read of this one asked for.
    pub fn inspect(&mut self, viewer: &Viewer, u: f32, v: f32) -> Option<String> {
        let tap = self.tap.as_ref()?;
        if !(0.0..1.0).contains(&u) || !(0.0..1.0).contains(&v) {
            return None;
        }
        let at = ((u * tap.texture.width() as f32) as u32, (v * tap.texture.height() as f32) as u32);
        if !self.texel_out && self.texel_asked != Some(at) {
            let job = Job::Texel { side: self.side, id: self.tap_id, tap: tap.clone(), at };
            if viewer.jobs.send(job).is_ok() {
                self.texel_asked = Some(at);
                self.texel_out = true;
            }
        }
        let ((x, y), c) = self.texel?;
        Some(format!("{} ({x}, {y}): {:.5} {:.5} {:.5} {:.5}", tap.name, c[0], c[1], c[2], c[3]))
    }

    /// The view controls; true when a setting changed.
    pub fn settings_ui(&self, ui: &mut egui::Ui, s: &mut ViewSettings) -> bool {
        let before = s.clone();
        ui.heading("View");
        ui.horizontal(|ui| {
            for (k, name) in ["RGB", "R", "G", "B", "A"].iter().enumerate() {
                ui.selectable_value(&mut s.channel, k, *name);
            }
        });
        ui.checkbox(&mut s.remap, "remap range").on_hover_text("Map the value range to black..white instead of the tap's display encoding.");
        ui.checkbox(&mut s.auto_range, "auto range");
        if !s.auto_range {
            ui.add(egui::DragValue::new(&mut s.lo).speed(0.01).prefix("lo "));
            ui.add(egui::DragValue::new(&mut s.hi).speed(0.01).prefix("hi "));
        }
        ui.checkbox(&mut s.false_colour, "false colour");
        ui.checkbox(&mut s.highlight_non_finite, "highlight NaN / Inf");
        ui.label(format!("range {:.4} .. {:.4}", self.stats.range.0, self.stats.range.1));
        if self.stats.non_finite > 0 {
            ui.colored_label(egui::Color32::from_rgb(255, 0, 255), format!("{} non-finite values", self.stats.non_finite));
        }
        *s != before
    }
}
