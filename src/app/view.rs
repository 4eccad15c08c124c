//! The viewport's image: a tap shown with a channel choice, a value range (auto or manual),
//! optional false colour and NaN/Inf highlighting, and the raw value under the cursor.

use crate::render::taps::{TapImage, TapKind};

/// How a tap is displayed.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewSettings {
    /// 0 = RGB, 1..4 = R, G, B, A alone.
    pub channel: usize,
    /// Map [lo, hi] to black..white instead of the tap's natural display encoding.
    pub remap: bool,
    /// Take [lo, hi] from the image's finite minimum and maximum.
    pub auto_range: bool,
    pub lo: f32,
    pub hi: f32,
    pub false_colour: bool,
    /// Paint NaN magenta and ±Inf cyan.
    pub highlight_non_finite: bool,
}

impl Default for ViewSettings {
    fn default() -> Self {
        ViewSettings { channel: 0, remap: false, auto_range: true, lo: 0.0, hi: 1.0, false_colour: false, highlight_non_finite: true }
    }
}

#[derive(Default)]
pub struct ViewState {
    tap: Option<TapImage>,
    rgba: Vec<u8>,
    texture: Option<egui::TextureHandle>,
    stale: bool,
    shown: Option<ViewSettings>,
    /// Finite minimum and maximum of the shown channel(s).
    pub range: (f32, f32),
    pub non_finite: usize,
}

/// A perceptually ordered ramp (dark blue, teal, green, yellow) for false colour.
fn ramp(t: f32) -> [u8; 3] {
    let stops = [[0.05, 0.03, 0.35], [0.1, 0.45, 0.6], [0.3, 0.75, 0.35], [0.98, 0.9, 0.15]];
    let t = t.clamp(0.0, 1.0) * 3.0;
    let i = (t.floor() as usize).min(2);
    let f = t - i as f32;
    let c: Vec<u8> = (0..3).map(|k| ((stops[i][k] + (stops[i + 1][k] - stops[i][k]) * f) * 255.0) as u8).collect();
    [c[0], c[1], c[2]]
}

impl ViewState {
    pub fn tap_name(&self) -> Option<&str> {
        self.tap.as_ref().map(|t| t.name.as_str())
    }

    pub fn pixels(&self) -> &[u8] {
        &self.rgba
    }

    pub fn set(&mut self, tap: TapImage) {
        self.tap = Some(tap);
        self.stale = true;
    }

    pub fn refresh_if_needed(&mut self, s: &ViewSettings) {
        if self.stale || self.shown.as_ref() != Some(s) {
            self.refresh(s);
        }
    }

    /// Rebuilds the displayed pixels from the raw tap.
    pub fn refresh(&mut self, s: &ViewSettings) {
        self.stale = false;
        self.shown = Some(s.clone());
        let Some(tap) = &self.tap else { return };
        let pick = |c: &[f32]| -> [f32; 3] {
            match s.channel {
                0 => [c[0], c[1], c[2]],
                k => [c[k - 1]; 3],
            }
        };
        let (mut lo, mut hi, mut bad) = (f32::INFINITY, f32::NEG_INFINITY, 0usize);
        for c in tap.rgba.chunks_exact(4) {
            for v in pick(c) {
                if v.is_finite() {
                    lo = lo.min(v);
                    hi = hi.max(v);
                } else {
                    bad += 1;
                }
            }
        }
        self.range = if lo <= hi { (lo, hi) } else { (0.0, 0.0) };
        self.non_finite = bad;
        let (a, b) = if s.auto_range { self.range } else { (s.lo, s.hi) };
        let span = (b - a).max(1e-12);
        let natural = (!s.remap && !s.false_colour && s.channel == 0).then(|| tap.to_rgba8());
        self.rgba = tap
            .rgba
            .chunks_exact(4)
            .enumerate()
            .flat_map(|(i, c)| {
                let v = pick(c);
                if s.highlight_non_finite && v.iter().any(|x| !x.is_finite()) {
                    return if v.iter().any(|x| x.is_nan()) { [255, 0, 255, 255] } else { [0, 255, 255, 255] };
                }
                if let Some(n) = &natural {
                    return [n[4 * i], n[4 * i + 1], n[4 * i + 2], 255];
                }
                if s.false_colour {
                    let [r, g, b] = ramp((v[0] - a) / span);
                    return [r, g, b, 255];
                }
                let m = |x: f32| (((x - a) / span).clamp(0.0, 1.0) * 255.0) as u8;
                let raw = matches!(tap.kind, TapKind::Data | TapKind::ShadowDepth | TapKind::Depth { .. });
                if raw || s.remap {
                    [m(v[0]), m(v[1]), m(v[2]), 255]
                } else {
                    let e = |x: f32| (crate::util::linear_to_srgb((x - a) / span) * 255.0) as u8;
                    [e(v[0]), e(v[1]), e(v[2]), 255]
                }
            })
            .collect();
        if let Some(t) = &mut self.texture {
            t.set(egui::ColorImage::from_rgba_unmultiplied([tap.width as usize, tap.height as usize], &self.rgba), egui::TextureOptions::LINEAR);
        }
    }

    pub fn texture(&mut self, ctx: &egui::Context) -> Option<&egui::TextureHandle> {
        let tap = self.tap.as_ref()?;
        if self.texture.is_none() && !self.rgba.is_empty() {
            let img = egui::ColorImage::from_rgba_unmultiplied([tap.width as usize, tap.height as usize], &self.rgba);
            self.texture = Some(ctx.load_texture("viewport", img, egui::TextureOptions::LINEAR));
        }
        self.texture.as_ref()
    }

    /// The raw value at (u, v) in [0, 1]², as text.
    pub fn inspect(&self, u: f32, v: f32) -> Option<String> {
        let tap = self.tap.as_ref()?;
        if !(0.0..1.0).contains(&u) || !(0.0..1.0).contains(&v) {
            return None;
        }
        let (x, y) = ((u * tap.width as f32) as usize, (v * tap.height as f32) as usize);
        let i = (y * tap.width as usize + x) * 4;
        let c = tap.rgba.get(i..i + 4)?;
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
        ui.label(format!("range {:.4} .. {:.4}", self.range.0, self.range.1));
        if self.non_finite > 0 {
            ui.colored_label(egui::Color32::from_rgb(255, 0, 255), format!("{} non-finite values", self.non_finite));
        }
        *s != before
    }
}
