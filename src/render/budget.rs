//! The frame budget: the cheaper settings and render scale that bring a frame under a
//! GPU-time budget while the user interacts (the workbench's `interactive_budget_ms`,
//! `watch --budget`, `bench --budget`).
//!
//! What each pass costs is measured on this machine as frames run: per pass and setting, and
//! the part of it that does not shrink with the frame's size (a full frame and a smaller one
//! give it). What a setting costs in error, and its time relative to the pass's other settings
//! until it has run here, come from the tradeoff tables measured by `pavilion tradeoff`
//! (`docs/tradeoff-<pass>.csv`: FLIP against the pass's reference for each value of each knob,
//! and the time of each pass the knob changes: the shadows' kernel is the lighting's time).
//! The knobs are a pass's `quality` and its numeric knobs that name a setting (the shadows'
//! `cascades`, `resolution` and `lod_error_texels`, the G-buffer's `lod_error_px`, the water
//! grid's `rings` and `segments`, its reflection's `ssr_steps`). Settings are lowered one step at a time, the step that adds
//! least error per millisecond saved first, until the frame fits. The render scale is one more
//! such knob once its error has been measured on the scene itself
//! (`capture::diff::scale_errors`: the refined frame shown at each step of [`SCALE_STEPS`]);
//! until then it shrinks last, for what the settings leave.

use std::collections::HashMap;

use crate::render::FrameReport;
use crate::settings::preset::Preset;
use crate::settings::{Quality, Value};

/// The tradeoff tables the budget reads its errors from, as `pavilion tradeoff` wrote them.
const TABLES: &[&str] = &[
    include_str!("../../docs/tradeoff-bloom.csv"),
    include_str!("../../docs/tradeoff-clouds.csv"),
    include_str!("../../docs/tradeoff-dof.csv"),
    include_str!("../../docs/tradeoff-flare.csv"),
    include_str!("../../docs/tradeoff-fxaa.csv"),
    include_str!("../../docs/tradeoff-gbuffer.csv"),
    include_str!("../../docs/tradeoff-lanterns.csv"),
    include_str!("../../docs/tradeoff-ocean.csv"),
    include_str!("../../docs/tradeoff-reflection.csv"),
    include_str!("../../docs/tradeoff-shadows.csv"),
    include_str!("../../docs/tradeoff-sky.csv"),
    include_str!("../../docs/tradeoff-ssao.csv"),
    include_str!("../../docs/tradeoff-volumetrics.csv"),
    include_str!("../../docs/tradeoff-water.csv"),
];

/// One value of one knob as `tradeoff` measured it: its time there (ms, the passes the knob
/// changes) and its FLIP mean against the pass's reference.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    pub ms: f64,
    pub flip: f64,
    /// Each of those passes' own time (ms), where the table gives them (`cost_gpu_ms`); empty
    /// in older tables, whose `ms` is then all the budget knows.
    pub passes: Vec<(String, f64)>,
}

/// Per pass, per knob (`quality`, or a numeric setting's name), its values from the least
/// accurate to the most: quality levels in their order, numbers ascending (descending for an
/// error bound such as `lod_error_px`).
pub type Table = HashMap<String, HashMap<String, Vec<(f64, Measured)>>>;

/// Whether a larger value of `knob` is less accurate (an error bound, `lod_error_px`), where
/// for other numeric knobs (cascades, rings) a larger one is more.
fn larger_is_coarser(knob: &str) -> bool {
    knob.contains("error")
}

/// A knob's value as a number: a quality level's index in [`Quality::ALL`], else the value.
fn knob_number(knob: &str, value: &str) -> Option<f64> {
    if knob == "quality" { Quality::ALL.iter().position(|q| format!("{q:?}") == value).map(|i| i as f64) } else { value.parse().ok() }
}

/// Reads tradeoff CSVs (`pass,knob,value,pass_gpu_ms,frame_gpu_ms,flip_mean,psnr_db,pareto`
/// and, where present, `cost_gpu_ms`): the rows of
/// `quality` (also written `quality (what it sets)`) and of knobs named as a setting with a
/// numeric value; rows it cannot read, and knobs qualified otherwise, are left out.
pub fn parse_tables(csvs: &[&str]) -> Table {
    let mut table = Table::new();
    for line in csvs.iter().flat_map(|c| c.lines().skip(1)) {
        let cols: Vec<&str> = line.split(',').collect();
        let (Some(pass), Some(knob), Some(value), Some(ms), Some(flip)) = (cols.first(), cols.get(1), cols.get(2), cols.get(3), cols.get(5)) else { continue };
        let knob = if knob.starts_with("quality") { "quality" } else { knob };
        if !knob.chars().all(|c| c.is_ascii_lowercase() || c == '_') {
            continue;
        }
        let (Some(v), Ok(ms), Ok(flip)) = (knob_number(knob, value), ms.parse::<f64>(), flip.parse::<f64>()) else { continue };
        if v.is_finite() && ms.is_finite() && flip.is_finite() {
            let passes = cols.get(8).map_or_else(Vec::new, |c| cost_passes(c));
            let values = table.entry(pass.to_string()).or_default().entry(knob.to_string()).or_default();
            values.retain(|(x, _)| *x != v);
            values.push((v, Measured { ms, flip, passes }));
            if larger_is_coarser(knob) {
                values.sort_by(|a, b| b.0.total_cmp(&a.0));
            } else {
                values.sort_by(|a, b| a.0.total_cmp(&b.0));
            }
        }
    }
    table
}

/// `cost_gpu_ms` (`shadows=23.1;lighting=25.4`) as (pass, ms); entries it cannot read are
/// left out.
fn cost_passes(column: &str) -> Vec<(String, f64)> {
    column
        .split(';')
        .filter_map(|e| {
            let (name, ms) = e.split_once('=')?;
            let ms: f64 = ms.trim().parse().ok()?;
            let name = name.trim();
            (ms.is_finite() && ms >= 0.0 && !name.is_empty()).then(|| (name.to_string(), ms))
        })
        .collect()
}

/// Knob `knob` of `passes.<pass>` in `preset` as a number (see [`knob_number`]).
pub fn get_knob(preset: &Preset, pass: &str, knob: &str) -> Option<f64> {
    let s = preset.passes.section(pass)?;
    match s.value(knob)? {
        Value::Choice(i) if knob == "quality" => Some(i as f64),
        Value::Numbers(v) if v.len() == 1 => v.first().copied(),
        _ => None,
    }
}

/// Sets knob `knob` of `passes.<pass>` (unchanged where the pass has no such knob).
pub fn set_knob(preset: &mut Preset, pass: &str, knob: &str, v: f64) {
    if let Some(s) = preset.passes.section_mut(pass) {
        if knob == "quality" {
            s.set_value(knob, &Value::Choice(v as usize));
        } else {
            s.set_number(knob, v);
        }
    }
}

/// A knob's value as the tables and the reports write it.
fn show(knob: &str, v: f64) -> String {
    if knob == "quality" { Quality::ALL.get(v as usize).map_or_else(|| v.to_string(), |q| format!("{q:?}")) } else { format!("{v}") }
}

/// The size of a frame at `scale` of `size` (at least 8 pixels a side). Where the size's
/// aspect can be kept exactly (a multiple of its reduced ratio, not larger than asked) it is:
/// the sun's cascades are fitted to the camera's frustum, so a preview of another aspect would
/// redraw shadow maps a still camera keeps, and the full frame after it redraw them again.
pub fn scaled(size: (u32, u32), scale: f32) -> (u32, u32) {
    if scale >= 1.0 {
        return size;
    }
    let gcd = |mut a: u32, mut b: u32| {
        while b != 0 {
            (a, b) = (b, a % b);
        }
        a.max(1)
    };
    let g = gcd(size.0, size.1);
    let (rw, rh) = (size.0 / g, size.1 / g);
    let k = (scale.max(0.0) * g as f32).floor() as u32;
    if k >= 1 && rw * k >= 8 && rh * k >= 8 && (k as f32) >= 0.75 * scale * g as f32 {
        return (rw * k, rh * k);
    }
    let s = |v: u32| ((v as f32 * scale).round() as u32).clamp(8, v.max(8));
    (s(size.0), s(size.1))
}

/// One setting lowered by the budget.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Lowered {
    pub pass: String,
    pub knob: String,
    pub from: String,
    pub to: String,
    #[serde(skip)]
    to_value: f64,
    /// The preset's own value.
    #[serde(skip)]
    from_value: f64,
    /// What the tables give its steps down, summed (before what this scene taught the budget).
    #[serde(skip)]
    table_flip: f64,
}

/// What the budget chose for the next interactive frame.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Choice {
    /// The settings lowered, in the order they were chosen (a knob lowered twice once).
    pub lowered: Vec<Lowered>,
    /// The frame's size as a fraction of the full size, each way (1: full size).
    pub scale: f32,
    /// The GPU time the measurements predict for it (ms).
    pub predicted_ms: f64,
    /// The FLIP the lowered settings are expected to add, summed: the tradeoff tables' figures,
    /// each times what measured frames of this scene showed of that knob (see
    /// [`FrameBudget::observed_flip`]).
    pub table_flip: f64,
    /// The FLIP the scale costs by its measured error (`capture::diff::scale_errors`; 0 before
    /// it is known).
    pub scale_flip: f64,
}

impl Choice {
    /// The full frame: nothing lowered.
    pub fn none() -> Choice {
        Choice { lowered: Vec::new(), scale: 1.0, predicted_ms: 0.0, table_flip: 0.0, scale_flip: 0.0 }
    }

    /// Whether the frame is the preset's own (nothing lowered, full size).
    pub fn is_full(&self) -> bool {
        self.lowered.is_empty() && self.scale >= 1.0
    }

    /// `preset` with the chosen settings.
    pub fn apply(&self, preset: &Preset) -> Preset {
        let mut p = preset.clone();
        for c in &self.lowered {
            set_knob(&mut p, &c.pass, &c.knob, c.to_value);
        }
        p
    }

    /// "shadows cascades 3 → 1, ocean quality Medium → Low, scale 0.45".
    pub fn describe(&self) -> String {
        let mut parts: Vec<String> = self.lowered.iter().map(|c| format!("{} {} {} → {}", c.pass, c.knob, c.from, c.to)).collect();
        if self.scale < 1.0 {
            parts.push(format!("scale {:.2}", self.scale));
        }
        if parts.is_empty() { "the preset's own settings, full size".into() } else { parts.join(", ") }
    }
}

/// A pass's settings the tables know, (`owner.knob`, value), sorted: what its cost is keyed
/// by. The owner is the pass whose table has the knob: the pass itself, or another (that ran)
/// whose table times this pass too (the shadows' `quality` is filtered in `lighting`).
type Setting = Vec<(String, f64)>;

fn setting_key(owner: &str, knob: &str) -> String {
    format!("{owner}.{knob}")
}

/// (owner, knob) of a [`Setting`]'s key.
fn split_key(key: &str) -> (&str, &str) {
    key.split_once('.').unwrap_or((key, ""))
}

/// `settings` with every pass's `key` at `v`: a knob of one pass's table can set another's time.
fn with_value(settings: &[(&'static str, Setting)], key: &str, v: f64) -> Vec<(&'static str, Setting)> {
    let mut next = settings.to_vec();
    for (_, s) in &mut next {
        for (k, x) in s.iter_mut() {
            if k == key {
                *x = v;
            }
        }
    }
    next
}

/// What one pass cost, per setting: its last full-size frame, and its last smaller frame with
/// that frame's scale.
#[derive(Clone, Debug, Default)]
struct PassCosts {
    full: Vec<(Setting, f64)>,
    small: Vec<(Setting, (f32, f64))>,
    /// A time far above the one kept for the same setting and size, not yet seen twice in a
    /// row (see [`SPIKE`]).
    spike: Option<(Setting, f32)>,
}

/// A pass's time this many times the last one at the same setting and size is taken for a
/// one-off (a driver that compiles a shader again for a new texture size or state, inside
/// the pass's time) until the next frame shows it too.
const SPIKE: f64 = 3.0;

impl PassCosts {
    /// Whether `ms` at `key` and `scale` is to be learned: not a first spike.
    fn believe(&mut self, key: &Setting, scale: f32, ms: f64) -> bool {
        let last = if scale >= 1.0 {
            self.full.iter().find(|(k, _)| k == key).map(|(_, m)| *m)
        } else {
            self.small.iter().find(|(k, (s, _))| k == key && (s - scale).abs() < 0.02).map(|(_, (_, m))| *m)
        };
        let spiked = last.is_some_and(|last| ms > SPIKE * last);
        let again = self.spike.as_ref().is_some_and(|(k, s)| k == key && (s - scale).abs() < 0.02);
        self.spike = (spiked && !again).then(|| (key.clone(), scale));
        !spiked || again
    }
}

fn put<K: PartialEq, T>(list: &mut Vec<(K, T)>, key: K, v: T) {
    match list.iter_mut().find(|(k, _)| *k == key) {
        Some(e) => e.1 = v,
        None => list.push((key, v)),
    }
}

/// The measured costs the budget chooses from, and the tables its errors come from.
pub struct FrameBudget {
    costs: HashMap<&'static str, PassCosts>,
    /// The passes the last full-size frame ran, in frame order.
    ran: Vec<&'static str>,
    table: Table,
    /// The FLIP of the refined frame shown at each scale, largest scale first
    /// (`capture::diff::scale_errors`);
    /// empty until measured.
    scale_errors: Vec<(f32, f64)>,
    /// Per pass and knob, how many times the tables' FLIP its steps down were seen to add here
    /// (1 until a measured frame says otherwise).
    flip_factors: Vec<((String, String), f64)>,
    /// How many times the scale's measured error the frames rendered smaller were seen to
    /// cost (1 until a measured frame says otherwise): sampling the refined frame at a smaller
    /// frame's pixel centres misses what a smaller render aliases differently.
    scale_factor: f64,
}

/// The most a measured frame moves a knob's table error, either way: one frame's FLIP says
/// what a combination costs, not how the blame divides.
const FLIP_FACTOR_RANGE: (f64, f64) = (0.5, 8.0);

/// The same for the scale's error, whose measurement on the scene is closer to the mark.
const SCALE_FACTOR_RANGE: (f64, f64) = (0.5, 2.0);

/// Below this share of the expected error the settings' part is too small to learn from: the
/// frame's error teaches the scale's instead.
const SETTINGS_SHARE: f64 = 0.1;

/// The render scales the budget steps the size through (each way; it ends at the largest that
/// fits, between steps).
pub const SCALE_STEPS: [f32; 10] = [1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1];

impl Default for FrameBudget {
    fn default() -> Self {
        FrameBudget::with_table(parse_tables(TABLES))
    }
}

impl FrameBudget {
    pub fn with_table(table: Table) -> FrameBudget {
        FrameBudget { costs: HashMap::new(), ran: Vec::new(), table, scale_errors: Vec::new(), flip_factors: Vec::new(), scale_factor: 1.0 }
    }

    /// Takes the scale's error from now on (`capture::diff::scale_errors` of a refined frame);
    /// empty: the scale shrinks last again.
    pub fn set_scale_errors(&mut self, errors: Vec<(f32, f64)>) {
        self.scale_errors = errors;
    }

    /// Whether the scale's error has been measured.
    pub fn knows_scale_errors(&self) -> bool {
        !self.scale_errors.is_empty()
    }

    /// How many times its table's FLIP lowering `pass`'s `knob` was seen to add on this scene.
    fn flip_factor(&self, pass: &str, knob: &str) -> f64 {
        self.flip_factors.iter().find(|((p, k), _)| *p == pass && k == knob).map_or(1.0, |(_, f)| *f)
    }

    /// Learns from the FLIP `flip` that a frame of `choice` really showed against the refined
    /// frame. Where the settings' expected share is next to nothing, the frame tells how far
    /// the scale's measured error is off; else what the scale's error does not explain is the
    /// lowered settings', shared out in proportion to the tables' figures for them. So a knob
    /// whose table, measured on another scene or at another size, underrates what it costs
    /// here is lowered later, and the expected error comes to match what frames show.
    pub fn observed_flip(&mut self, choice: &Choice, flip: f64) {
        let table: f64 = choice.lowered.iter().map(|l| l.table_flip).sum();
        // Not `flip < 0.0`: a NaN teaches nothing either.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(flip >= 0.0) || !self.knows_scale_errors() {
            return;
        }
        if choice.table_flip < SETTINGS_SHARE * choice.scale_flip {
            if choice.scale_flip > 1e-4 {
                let (lo, hi) = SCALE_FACTOR_RANGE;
                self.scale_factor = (self.scale_factor * (flip - choice.table_flip) / choice.scale_flip).clamp(lo, hi);
            }
            return;
        }
        if table < 1e-5 {
            return;
        }
        let (lo, hi) = FLIP_FACTOR_RANGE;
        let factor = ((flip - choice.scale_flip) / table).clamp(lo, hi);
        for l in &choice.lowered {
            put(&mut self.flip_factors, (l.pass.clone(), l.knob.clone()), factor);
        }
    }

    /// The scale's error at `s`, linear between the measured scales, times what frames showed
    /// of it ([`Self::observed_flip`]).
    fn scale_error(&self, s: f32) -> f64 {
        self.scale_factor * self.measured_scale_error(s)
    }

    fn measured_scale_error(&self, s: f32) -> f64 {
        let e = &self.scale_errors;
        for w in e.windows(2) {
            let ((a, ea), (b, eb)) = (w[0], w[1]);
            if s <= a && s >= b {
                let t = ((a - s) / (a - b).max(1e-6)) as f64;
                return ea + (eb - ea) * t;
            }
        }
        e.iter().find(|(x, _)| *x <= s).or(e.last()).map_or(0.0, |(_, v)| *v)
    }

    /// The settings in `preset` that the tables say `pass`'s time depends on: its own table's
    /// knobs, and those of the other passes that ran whose tables time `pass` as well.
    fn setting(&self, preset: &Preset, pass: &str) -> Setting {
        let mut s: Setting = Vec::new();
        for (owner, knobs) in &self.table {
            let own = owner == pass;
            if !own && !self.ran.iter().any(|r| r == owner) {
                continue;
            }
            for (knob, values) in knobs {
                if !own && !values.iter().any(|(_, m)| m.passes.iter().any(|(p, _)| p == pass)) {
                    continue;
                }
                if let Some(v) = get_knob(preset, owner, knob) {
                    s.push((setting_key(owner, knob), v));
                }
            }
        }
        s.sort_by(|a, b| a.0.cmp(&b.0));
        s
    }

    /// Learns from a finished frame of `preset` rendered at `scale` (1: full size). Passes that
    /// recorded nothing (reused shadow maps), and passes that ran a pipeline for the first time
    /// (a reloaded shader, whose time then includes compiling it on lavapipe), keep their last
    /// cost; without timestamps the whole frame's CPU time counts as one pass.
    pub fn measured(&mut self, preset: &Preset, scale: f32, report: &FrameReport) {
        if report.cancelled {
            return;
        }
        let timed: Vec<(&'static str, f64)> = report.passes.iter().filter(|p| p.ran).filter_map(|p| p.gpu_ms.map(|ms| (p.name, ms))).collect();
        let samples = if timed.iter().any(|(_, ms)| *ms > 0.0) { timed } else { vec![("frame", report.cpu_ms)] };
        if scale >= 1.0 {
            self.ran = report.passes.iter().filter(|p| p.ran).map(|p| p.name).collect();
            if !samples.iter().any(|(n, _)| self.ran.contains(n)) {
                self.ran = samples.iter().map(|(n, _)| *n).collect();
            }
        }
        for (name, ms) in samples {
            // The whole frame's time (no timestamps) holds any pass's compiling.
            let compiling = if name == "frame" { !report.first_use.is_empty() } else { report.first_use.contains(&name) };
            // Not `ms <= 0.0`: a NaN time is not learned either.
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            let unusable = !(ms > 0.0);
            if unusable || compiling {
                continue;
            }
            let key = self.setting(preset, name);
            let c = self.costs.entry(name).or_default();
            if !c.believe(&key, scale, ms) {
                continue;
            }
            if scale >= 1.0 {
                put(&mut c.full, key, ms);
            } else {
                put(&mut c.small, key, (scale, ms));
            }
        }
    }

    /// The table's time of `pass` with setting `key` at `v`: the pass's own column where the
    /// table has one, else (the knob being the pass's own) the time of every pass it changes.
    fn table_ms(&self, pass: &str, key: &str, v: f64) -> Option<f64> {
        let (owner, knob) = split_key(key);
        let m = &self.table.get(owner)?.get(knob)?.iter().find(|(x, _)| *x == v)?.1;
        let ms = if m.passes.is_empty() { (owner == pass).then_some(m.ms)? } else { m.passes.iter().find(|(p, _)| p == pass)?.1 };
        Some(ms.max(1e-6))
    }

    /// Pass `pass`'s full-size time at `setting`: measured, or else a setting measured at full
    /// size (the one differing in fewest knobs) times the table's ratio for each knob changed.
    fn full_at(&self, pass: &'static str, setting: &Setting) -> Option<f64> {
        let c = self.costs.get(pass)?;
        let differs = |k: &Setting| k.iter().zip(setting).filter(|(a, b)| a != b).count() + k.len().abs_diff(setting.len());
        let (known, ms) = c.full.iter().min_by_key(|(k, _)| differs(k))?;
        if known.len() != setting.len() {
            return None;
        }
        known.iter().zip(setting).try_fold(*ms, |ms, ((knob, from), (_, to))| {
            if from == to { Some(ms) } else { Some(ms * self.table_ms(pass, knob, *to)? / self.table_ms(pass, knob, *from)?) }
        })
    }

    /// The part of pass `pass`'s time that does not shrink with the frame, as a fraction of it
    /// (taken to be the same at every setting): from a setting measured at both sizes first,
    /// else from a smaller frame against the full time the tables give its setting, else 0.
    fn fixed_fraction(&self, pass: &'static str) -> f64 {
        let Some(c) = self.costs.get(pass) else { return 0.0 };
        let mut smalls: Vec<&(Setting, (f32, f64))> = c.small.iter().collect();
        smalls.sort_by_key(|(k, _)| !c.full.iter().any(|(f, _)| f == k));
        smalls
            .into_iter()
            .filter_map(|(k, (s, ms))| {
                let full = self.full_at(pass, k)?;
                let s2 = (s * s) as f64;
                Some(((ms / full - s2) / (1.0 - s2).max(1e-3)).clamp(0.0, 1.0))
            })
            .next()
            .unwrap_or(0.0)
    }

    /// Pass `pass` at `setting`: (fixed, per pixel at full size) ms.
    fn parts(&self, pass: &'static str, setting: &Setting) -> Option<(f64, f64)> {
        let f = self.fixed_fraction(pass);
        let full = self.full_at(pass, setting).or_else(|| {
            let (_, (s, ms)) = self.costs.get(pass)?.small.iter().find(|(k, _)| k == setting)?;
            Some(ms / (f + (1.0 - f) * (s * s) as f64).max(1e-4))
        })?;
        Some((full * f, full * (1.0 - f)))
    }

    /// The frame's predicted (fixed, per pixel) ms with each pass at its setting.
    fn frame_parts(&self, settings: &[(&'static str, Setting)]) -> (f64, f64) {
        settings.iter().filter_map(|(p, s)| self.parts(p, s)).fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1))
    }

    /// Each pass's predicted GPU time (ms) for a frame of `lowered` (a choice applied) at
    /// `scale`, in frame order: what [`Self::choose`] added up.
    pub fn predicted_passes(&self, lowered: &Preset, scale: f32) -> Vec<(&'static str, f64)> {
        let s2 = (scale * scale) as f64;
        self.ran.iter().filter_map(|&p| self.parts(p, &self.setting(lowered, p)).map(|(fixed, pixels)| (p, fixed + pixels * s2))).collect()
    }

    /// Raises settings `choice` lowered back a step at a time, the last lowered first, wherever
    /// the largest scale that then fits adds less error than the step took away. Lowering one
    /// step at a time can leave settings down that the scale it ended at made unnecessary: the
    /// scale's first step (any resampling at all) costs most of its error, so settings go down
    /// before it, and once it is taken they may no longer be needed.
    fn raise_back(&self, choice: &mut Choice, settings: &mut Vec<(&'static str, Setting)>, budget_ms: f64, max_scale: f32) {
        loop {
            let mut raised = false;
            for i in (0..choice.lowered.len()).rev() {
                let l = &choice.lowered[i];
                let Some(values) = self.table.get(&l.pass).and_then(|knobs| knobs.get(&l.knob)) else { continue };
                let Some(at) = values.iter().position(|(x, _)| *x == l.to_value) else { continue };
                let Some((up, m)) = values.get(at + 1) else { continue };
                let raw = (values[at].1.flip - m.flip).max(1e-5);
                let step = raw * self.flip_factor(&l.pass, &l.knob);
                let key = setting_key(&l.pass, &l.knob);
                let next = with_value(settings, &key, *up);
                let (fixed, pixels) = self.frame_parts(&next);
                if pixels <= 0.0 || fixed >= budget_ms {
                    continue;
                }
                let s = (((budget_ms - fixed) / pixels).sqrt() as f32).clamp(0.1, max_scale);
                if fixed + pixels * (s * s) as f64 > budget_ms * (1.0 + 1e-6) {
                    continue;
                }
                if step <= self.scale_error(s) - self.scale_error(choice.scale) + 1e-9 {
                    continue;
                }
                let l = &mut choice.lowered[i];
                if *up == l.from_value {
                    choice.lowered.remove(i);
                } else {
                    (l.to, l.to_value, l.table_flip) = (show(&l.knob, *up), *up, l.table_flip - raw);
                }
                choice.table_flip -= step;
                choice.scale = s;
                *settings = next;
                raised = true;
                break;
            }
            if !raised {
                break;
            }
        }
    }

    /// What the next interactive frame of `preset` renders with to fit `budget_ms` of GPU time,
    /// at most `max_scale` of the full size: the full frame when it fits, when there is no
    /// budget (0 or less) or when nothing has been measured yet.
    pub fn choose(&self, preset: &Preset, budget_ms: f64, max_scale: f32) -> Choice {
        let max_scale = max_scale.clamp(0.1, 1.0);
        let mut settings: Vec<(&'static str, Setting)> = self.ran.iter().map(|&p| (p, self.setting(preset, p))).collect();
        let total = |settings: &[(&'static str, Setting)], s: f32| {
            let (fixed, pixels) = self.frame_parts(settings);
            fixed + pixels * (s * s) as f64
        };
        let mut choice = Choice { predicted_ms: total(&settings, max_scale), scale: max_scale, ..Choice::none() };
        // Not `budget_ms <= 0.0`: a NaN budget is no budget either.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let no_budget = !(budget_ms > 0.0);
        if no_budget || settings.is_empty() || choice.predicted_ms <= budget_ms {
            return choice;
        }
        // Lower settings while the frame is over the budget: least error per ms first, the
        // scale among them once its error is known.
        let mut scale = max_scale;
        while total(&settings, scale) > budget_ms {
            let now = total(&settings, scale);
            // Each knob once, wherever it sets a pass's time.
            let mut keys: Vec<(String, f64)> = settings.iter().flat_map(|(_, s)| s.iter().cloned()).collect();
            keys.sort_by(|a, b| a.0.cmp(&b.0));
            keys.dedup_by(|a, b| a.0 == b.0);
            // (key, from, lower, added, added per ms saved, raw)
            let mut best: Option<(String, f64, f64, f64, f64, f64)> = None;
            for (key, v) in &keys {
                let (owner, knob) = split_key(key);
                let Some(values) = self.table.get(owner).and_then(|knobs| knobs.get(knob)) else { continue };
                let Some(at) = values.iter().position(|(x, _)| x == v) else { continue };
                let Some((lower, m)) = at.checked_sub(1).and_then(|a| values.get(a)) else { continue };
                let raw = (m.flip - values[at].1.flip).max(1e-5);
                let added = raw * self.flip_factor(owner, knob);
                let saved = now - total(&with_value(&settings, key, *lower), scale);
                if saved > 0.0 && best.as_ref().is_none_or(|b| added / saved < b.4) {
                    best = Some((key.clone(), *v, *lower, added, added / saved, raw));
                }
            }
            let smaller = SCALE_STEPS.iter().copied().find(|&x| x < scale - 1e-4).filter(|_| self.knows_scale_errors());
            if let Some(next) = smaller {
                let added = (self.scale_error(next) - self.scale_error(scale)).max(1e-5);
                let saved = now - total(&settings, next);
                if saved > 0.0 && best.as_ref().is_none_or(|b| added / saved < b.4) {
                    scale = next;
                    continue;
                }
            }
            let Some((key, from, lower, added, _, raw)) = best else { break };
            let (pass, knob) = split_key(&key);
            match choice.lowered.iter_mut().find(|c| c.pass == pass && c.knob == knob) {
                Some(c) => (c.to, c.to_value, c.table_flip) = (show(knob, lower), lower, c.table_flip + raw),
                None => choice.lowered.push(Lowered {
                    pass: pass.to_string(),
                    from: show(knob, from),
                    to: show(knob, lower),
                    knob: knob.to_string(),
                    to_value: lower,
                    from_value: from,
                    table_flip: raw,
                }),
            }
            choice.table_flip += added;
            settings = with_value(&settings, &key, lower);
        }
        let (fixed, pixels) = self.frame_parts(&settings);
        choice.scale = scale;
        if pixels > 0.0 {
            if total(&settings, scale) > budget_ms {
                // Nothing left to lower: the scale for what is left; the pixels keep at least a
                // tenth of the fixed part (smaller would blur for next to no time), even where
                // that is over the budget.
                let room = (budget_ms - fixed).max(0.1 * fixed);
                choice.scale = ((room / pixels).sqrt() as f32).clamp(0.1, scale);
            } else if scale < max_scale {
                // The last step of the scale went past the budget: back up to the largest fit.
                choice.scale = (((budget_ms - fixed).max(0.0) / pixels).sqrt() as f32).clamp(scale, max_scale);
            }
        }
        if self.knows_scale_errors() {
            self.raise_back(&mut choice, &mut settings, budget_ms, max_scale);
        }
        choice.scale_flip = if self.knows_scale_errors() { self.scale_error(choice.scale) } else { 0.0 };
        choice.predicted_ms = total(&settings, choice.scale);
        choice
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::PassRun;

    fn report(passes: &[(&'static str, f64)]) -> FrameReport {
        FrameReport {
            width: 64,
            height: 36,
            passes: passes.iter().map(|&(name, ms)| PassRun { name, ran: true, reason: String::new(), gpu_ms: Some(ms) }).collect(),
            ev100: 0.0,
            sun_elevation_deg: 0.0,
            light: crate::render::frame::LightSource::Sun,
            cpu_ms: 1.0,
            cancelled: false,
            health: None,
            first_use: Vec::new(),
        }
    }

    fn table() -> Table {
        parse_tables(&["pass,knob,value,pass_gpu_ms,frame_gpu_ms,flip_mean,psnr_db,pareto\n\
            ocean,quality (FFT size),Low,10,0,0.028,0,true\n\
            ocean,quality (FFT size),Medium,20,0,0.013,0,true\n\
            ocean,quality (FFT size),High,50,0,0.005,0,true\n\
            ssao,quality,Low,70,0,0.0004,0,true\n\
            ssao,quality,Medium,75,0,0.0003,0,true\n\
            ssao,quality,High,100,0,0.0002,0,true\n\
            ssao,steps (High),8,1,0,0.5,0,true\n\
            shadows,cascades,1,40,0,0.02,0,true\n\
            shadows,cascades,3,100,0,0.002,0,true\n\
            sky,quality,Low,broken,0,0.1,0,true\n"])
    }

    /// The ocean and ssao at High, three cascades: each with levels below it.
    fn at_the_top() -> Preset {
        let mut p = Preset::default();
        set_knob(&mut p, "ocean", "quality", 2.0);
        set_knob(&mut p, "ssao", "quality", 2.0);
        set_knob(&mut p, "shadows", "cascades", 3.0);
        p
    }

    #[test]
    fn the_tables_read_quality_and_named_settings() {
        let t = table();
        assert_eq!(t["ocean"]["quality"][1], (1.0, Measured { ms: 20.0, flip: 0.013, passes: Vec::new() }));
        assert_eq!(t["ssao"].len(), 1, "a qualified knob is left out");
        assert_eq!(t["shadows"]["cascades"].iter().map(|v| v.0).collect::<Vec<_>>(), [1.0, 3.0]);
        assert!(!t.contains_key("sky"), "an unreadable row is left out");
        // The committed tables hold every level of the passes they cover.
        let shipped = parse_tables(TABLES);
        assert_eq!(shipped["shadows"]["quality"].len(), 4);
        assert_eq!(shipped["shadows"]["cascades"].len(), 4);
        assert_eq!(shipped["ocean"]["quality"].len(), 4);
        // The shadows' table times the maps and the lighting that filters them apart.
        let high = &shipped["shadows"]["quality"][2].1;
        assert_eq!(high.passes.iter().map(|(p, _)| p.as_str()).collect::<Vec<_>>(), ["shadows", "lighting"]);
        assert!((high.passes.iter().map(|(_, ms)| ms).sum::<f64>() - high.ms).abs() < 1e-3, "{high:?}");
    }

    #[test]
    fn a_knob_whose_table_times_another_pass_predicts_that_pass() {
        let t = parse_tables(&["pass,knob,value,pass_gpu_ms,frame_gpu_ms,flip_mean,psnr_db,pareto,cost_gpu_ms\n\
            shadows,quality,Low,40,0,0.003,0,true,shadows=20;lighting=20\n\
            shadows,quality,High,60,0,0.002,0,true,shadows=20;lighting=40\n\
            shadows,resolution,1024,30,0,0.005,0,true,shadows=10;lighting=20\n\
            shadows,resolution,2048,40,0,0.002,0,true,shadows=20;lighting=20\n\
            shadows,cascades,1,30,0,0.01,0,true,shadows=10;lighting=20;broken\n"]);
        assert_eq!(t["shadows"]["cascades"][0].1.passes, [("shadows".to_string(), 10.0), ("lighting".to_string(), 20.0)], "an unreadable entry is left out");
        let mut p = Preset::default();
        set_knob(&mut p, "shadows", "quality", 2.0);
        set_knob(&mut p, "shadows", "resolution", 2048.0);
        set_knob(&mut p, "shadows", "cascades", 1.0);
        let mut b = FrameBudget::with_table(t);
        b.measured(&p, 1.0, &report(&[("shadows", 24.0), ("lighting", 30.0), ("gbuffer", 40.0)]));
        // The filter's level halves the lighting and leaves the maps as they are.
        let mut low = p.clone();
        set_knob(&mut low, "shadows", "quality", 0.0);
        let predicted: HashMap<&str, f64> = b.predicted_passes(&low, 1.0).into_iter().collect();
        assert!((predicted["shadows"] - 24.0).abs() < 1e-9, "{predicted:?}");
        assert!((predicted["lighting"] - 15.0).abs() < 1e-9, "{predicted:?}");
        assert!((predicted["gbuffer"] - 40.0).abs() < 1e-9, "{predicted:?}");
        // 94 ms against 80: the filter's step saves 15 ms (the lighting's) for 0.001 of FLIP,
        // the maps' resolution 12 ms (the shadows') for 0.003: the filter goes first, and fits.
        let c = b.choose(&p, 80.0, 1.0);
        assert_eq!(c.describe(), "shadows quality High → Low", "{c:?}");
        assert!((c.predicted_ms - 79.0).abs() < 1e-9, "{c:?}");
        assert_eq!(get_knob(&c.apply(&p), "shadows", "quality"), Some(0.0));
        // Against 70 the resolution follows: both of the maps' and the lighting's parts move.
        let c = b.choose(&p, 70.0, 1.0);
        assert_eq!(c.describe(), "shadows quality High → Low, shadows resolution 2048 → 1024", "{c:?}");
        assert!((c.predicted_ms - 67.0).abs() < 1e-9, "{c:?}");
    }

    #[test]
    fn the_cheapest_error_goes_first_then_the_scale() {
        let p = at_the_top();
        assert_eq!(get_knob(&p, "ocean", "quality"), Some(2.0));
        assert_eq!(get_knob(&p, "shadows", "cascades"), Some(3.0));
        assert_eq!(get_knob(&p, "gbuffer", "quality"), None);
        let mut b = FrameBudget::with_table(table());
        assert!(b.choose(&p, 100.0, 1.0).is_full(), "nothing measured: the full frame");
        b.measured(&p, 1.0, &report(&[("ocean", 50.0), ("ssao", 100.0), ("gbuffer", 60.0), ("shadows", 50.0)]));
        assert!(b.choose(&p, 300.0, 1.0).is_full(), "it fits");
        // 260 ms against 240: ssao High → Medium saves 25 ms for 0.0001 of FLIP, the ocean's
        // step 30 ms for 0.008, one cascade 30 ms for 0.018: ssao goes first and is enough.
        let c = b.choose(&p, 240.0, 1.0);
        assert_eq!(c.describe(), "ssao quality High → Medium");
        assert!((c.predicted_ms - 235.0).abs() < 1e-6, "{c:?}");
        // Far over: every setting down, then the scale. ssao 70, ocean 10, shadows 20, gbuffer 60
        // all per pixel (one size measured): 160 ms at full size, so 80 ms is half the area.
        let c = b.choose(&p, 80.0, 1.0);
        assert_eq!(c.describe(), "ssao quality High → Low, ocean quality High → Low, shadows cascades 3 → 1, scale 0.71");
        assert!((c.scale - 0.5f32.sqrt()).abs() < 1e-4, "{c:?}");
        assert!((c.table_flip - (0.0002 + 0.023 + 0.018)).abs() < 1e-9, "{c:?}");
        // A smaller frame that costs the same: that pass is all fixed, the rest shrinks more.
        b.measured(&p, 0.5, &report(&[("ocean", 12.5), ("ssao", 25.0), ("gbuffer", 60.0), ("shadows", 50.0)]));
        let c = b.choose(&p, 100.0, 1.0);
        let (fixed, pixels): (f64, f64) = (60.0 + 20.0, 80.0);
        assert!((c.scale as f64 - ((100.0 - fixed) / pixels).sqrt()).abs() < 1e-4, "{c:?}");
        let lowered = c.apply(&p);
        assert_eq!(get_knob(&lowered, "ocean", "quality"), Some(0.0));
        assert_eq!(get_knob(&lowered, "shadows", "cascades"), Some(1.0));
        // What was measured at the lowered settings is used as measured.
        b.measured(&lowered, 1.0, &report(&[("ocean", 5.0), ("ssao", 70.0), ("gbuffer", 60.0), ("shadows", 20.0)]));
        b.measured(&p, 1.0, &report(&[("ocean", 50.0), ("ssao", 100.0), ("gbuffer", 60.0), ("shadows", 50.0)]));
        assert!((b.full_at("ocean", &b.setting(&lowered, "ocean")).unwrap_or(0.0) - 5.0).abs() < 1e-9);
        assert!(b.choose(&p, 0.0, 1.0).is_full(), "no budget");
        // A pass's first frame with a new pipeline times its compiling too: not learned.
        let mut first = report(&[("ocean", 500.0), ("ssao", 100.0), ("gbuffer", 60.0), ("shadows", 50.0)]);
        first.first_use = vec!["ocean"];
        b.measured(&p, 1.0, &first);
        assert!((b.full_at("ocean", &b.setting(&p, "ocean")).unwrap_or(0.0) - 50.0).abs() < 1e-9);
        // Nor a spike no pipeline's first use explains (a driver compiling again for a new
        // texture size), until the next frame shows the same.
        let ocean = |b: &FrameBudget| b.full_at("ocean", &b.setting(&p, "ocean")).unwrap_or(0.0);
        let spike = report(&[("ocean", 400.0), ("ssao", 100.0), ("gbuffer", 60.0), ("shadows", 50.0)]);
        b.measured(&p, 1.0, &spike);
        assert!((ocean(&b) - 50.0).abs() < 1e-9);
        b.measured(&p, 1.0, &report(&[("ocean", 60.0), ("ssao", 100.0), ("gbuffer", 60.0), ("shadows", 50.0)]));
        assert!((ocean(&b) - 60.0).abs() < 1e-9, "a time within the bound is learned at once");
        b.measured(&p, 1.0, &spike);
        b.measured(&p, 1.0, &spike);
        assert!((ocean(&b) - 400.0).abs() < 1e-9, "twice in a row: the pass does cost that now");
    }

    #[test]
    fn the_scale_is_a_knob_once_its_error_is_measured() {
        let p = at_the_top();
        let mut b = FrameBudget::with_table(table());
        b.measured(&p, 1.0, &report(&[("ocean", 50.0), ("ssao", 100.0), ("gbuffer", 60.0), ("shadows", 50.0)]));
        let before = b.choose(&p, 150.0, 1.0);
        assert!(before.describe().contains("ocean"), "without the scale's error the settings go first: {before:?}");
        // 0.001 of FLIP per step of the scale: after ssao (2e-5 per ms, then the cheaper of its
        // steps) two steps of the scale (2.2e-5 and 2.6e-5 per ms) are cheaper than the
        // ocean's (2.7e-4), and the last overshoots: the scale backs up to the largest fit,
        // all per pixel, so sqrt(150 / 230) = 0.81 (0.0002 + 0.0019 of expected error). Then
        // ssao back up to Medium: sqrt(150 / 235) = 0.80 adds less to the scale's error
        // (0.00009) than the step took away (0.0001).
        b.set_scale_errors(SCALE_STEPS.iter().enumerate().map(|(i, &s)| (s, i as f64 * 0.001)).collect());
        let c = b.choose(&p, 150.0, 1.0);
        assert_eq!(c.describe(), "ssao quality High → Medium, scale 0.80", "{c:?}");
        assert!((c.scale - (150.0f32 / 235.0).sqrt()).abs() < 1e-4, "{c:?}");
        assert!((c.predicted_ms - 150.0).abs() < 1e-3, "{c:?}");
        assert!((c.scale_flip - (0.002 - (c.scale - 0.8) as f64 / 0.1 * 0.001)).abs() < 1e-6, "{c:?}");
        assert!((c.table_flip - 0.0001).abs() < 1e-9, "{c:?}");
        // A scale that costs much keeps the settings first.
        b.set_scale_errors(SCALE_STEPS.iter().enumerate().map(|(i, &s)| (s, i as f64 * 0.05)).collect());
        assert!(b.choose(&p, 150.0, 1.0).describe().starts_with("ssao quality High → Low, ocean quality High → Medium, shadows cascades 3 → 1"));
    }

    #[test]
    fn a_setting_that_costs_more_error_here_than_its_table_says_goes_later() {
        let p = at_the_top();
        let costs = report(&[("ocean", 50.0), ("ssao", 100.0), ("gbuffer", 60.0), ("shadows", 50.0)]);
        let budget = |per_step: f64| {
            let mut b = FrameBudget::with_table(table());
            b.measured(&p, 1.0, &costs);
            b.set_scale_errors(SCALE_STEPS.iter().enumerate().map(|(i, &s)| (s, i as f64 * per_step)).collect());
            b
        };
        // The scale costs 0.05 a step: ssao, the ocean and two cascades go first. One step at a
        // time ends at the ocean Low and scale 0.97 (0.0412 + 0.0172 of expected error); the
        // ocean raised back to Medium leaves 0.94 to fit (0.0262 + 0.0303), which costs less.
        let mut b = budget(0.05);
        let first = b.choose(&p, 150.0, 1.0);
        assert_eq!(first.describe(), "ssao quality High → Low, ocean quality High → Medium, shadows cascades 3 → 1, scale 0.94", "{first:?}");
        assert!((first.table_flip + first.scale_flip - 0.0565).abs() < 1e-3, "{first:?}");
        b.observed_flip(&first, f64::NAN);
        assert_eq!(b.choose(&p, 150.0, 1.0), first, "nothing is learned from a NaN");
        // The frame showed three times what the tables gave the settings beyond the scale's
        // error: each lowered knob is taken to cost three times its table here, so fewer go
        // down and the scale more.
        b.observed_flip(&first, first.scale_flip + 3.0 * first.table_flip);
        for knob in [("ssao", "quality"), ("ocean", "quality"), ("shadows", "cascades")] {
            assert!((b.flip_factor(knob.0, knob.1) - 3.0).abs() < 1e-9, "{knob:?}");
        }
        let second = b.choose(&p, 150.0, 1.0);
        assert_eq!(second.describe(), "ssao quality High → Low, ocean quality High → Medium, scale 0.87", "{second:?}");
        assert!((second.table_flip - 3.0 * (0.0002 + 0.008)).abs() < 1e-9, "the expected error is the learned one: {second:?}");
        // One frame cannot blame a knob without bound, nor clear it.
        b.observed_flip(&first, 1.0);
        assert!((b.flip_factor("ocean", "quality") - FLIP_FACTOR_RANGE.1).abs() < 1e-9);
        b.observed_flip(&first, first.scale_flip);
        assert!((b.flip_factor("ocean", "quality") - FLIP_FACTOR_RANGE.0).abs() < 1e-9);
        // Where the settings' share is next to nothing the frame tells the scale's error instead.
        let mut b = budget(0.004);
        let first = b.choose(&p, 100.0, 1.0);
        assert_eq!(first.describe(), "ssao quality High → Low, scale 0.66", "{first:?}");
        b.observed_flip(&first, 1.5 * first.scale_flip + first.table_flip);
        assert!((b.scale_factor - 1.5).abs() < 1e-9 && b.flip_factors.is_empty());
        let again = b.choose(&p, 100.0, 1.0);
        assert!((again.scale_flip - 1.5 * first.scale_flip).abs() < 1e-9, "{again:?}");
        b.observed_flip(&again, 100.0 * again.scale_flip);
        assert!((b.scale_factor - SCALE_FACTOR_RANGE.1).abs() < 1e-9);
    }

    #[test]
    fn a_setting_the_scale_made_unnecessary_is_raised_back() {
        let t = parse_tables(&["pass,knob,value,pass_gpu_ms,frame_gpu_ms,flip_mean,psnr_db,pareto\n\
            water,rings,80,30,0,0.010,0,true\n\
            water,rings,160,50,0,0.002,0,true\n"]);
        let mut p = Preset::default();
        set_knob(&mut p, "water", "rings", 160.0);
        let mut b = FrameBudget::with_table(t);
        b.measured(&p, 1.0, &report(&[("water", 50.0), ("gbuffer", 50.0)]));
        // Any resampling costs 0.02, each further step 0.001.
        b.set_scale_errors(SCALE_STEPS.iter().enumerate().map(|(i, &s)| (s, if i == 0 { 0.0 } else { 0.019 + i as f64 * 0.001 })).collect());
        // 100 ms against 85: the rings (0.008 for 20 ms) fit, and cost less than the scale.
        assert_eq!(b.choose(&p, 85.0, 1.0).describe(), "water rings 160 → 80");
        // Against 60 the scale must go down as well; once it has, the rings are worth less
        // than the scale they save: all of it at 0.77 (0.0213) beats both (0.0283).
        let c = b.choose(&p, 60.0, 1.0);
        assert_eq!(c.describe(), "scale 0.77", "{c:?}");
        assert!(c.lowered.is_empty() && c.table_flip.abs() < 1e-9, "{c:?}");
        assert!((c.scale - 0.6f32.sqrt()).abs() < 1e-4 && (c.predicted_ms - 60.0).abs() < 1e-3, "{c:?}");
    }

    #[test]
    fn an_error_bound_is_lowered_by_raising_it() {
        let t = parse_tables(&["pass,knob,value,pass_gpu_ms,frame_gpu_ms,flip_mean,psnr_db,pareto\n\
            gbuffer,lod_error_px,4,40,0,0.01,0,true\n\
            gbuffer,lod_error_px,0,100,0,0,0,true\n\
            gbuffer,lod_error_px,1,60,0,0.002,0,true\n"]);
        assert_eq!(t["gbuffer"]["lod_error_px"].iter().map(|v| v.0).collect::<Vec<_>>(), [4.0, 1.0, 0.0], "least accurate first");
        let mut p = Preset::default();
        p.passes.gbuffer.lod_error_px = 0.0;
        assert_eq!(get_knob(&p, "gbuffer", "lod_error_px"), Some(0.0));
        let mut b = FrameBudget::with_table(t);
        b.measured(&p, 1.0, &report(&[("gbuffer", 100.0)]));
        let c = b.choose(&p, 70.0, 1.0);
        assert_eq!(c.describe(), "gbuffer lod_error_px 0 → 1");
        assert_eq!(get_knob(&c.apply(&p), "gbuffer", "lod_error_px"), Some(1.0));
        assert!((c.predicted_ms - 60.0).abs() < 1e-9, "{c:?}");
    }

    #[test]
    fn fixed_costs_over_the_budget_shrink_only_to_a_tenth() {
        let p = Preset::default();
        let mut b = FrameBudget::with_table(Table::new());
        b.measured(&p, 1.0, &report(&[("gbuffer", 900.0)]));
        b.measured(&p, 0.1, &report(&[("gbuffer", 350.0)]));
        let pp: f64 = 550.0 / 0.99;
        let c = b.choose(&p, 100.0, 1.0);
        assert!((c.scale - ((0.1 * (900.0 - pp)) / pp).sqrt() as f32).abs() < 1e-4, "{c:?}");
        assert!(c.lowered.is_empty());
        // Capped by the render scale, and never below a tenth.
        assert!((b.choose(&p, 100.0, 0.05).scale - 0.1).abs() < 1e-6);
    }

    #[test]
    fn scaled_sizes_keep_the_aspect_where_they_can() {
        assert_eq!(scaled((640, 360), 1.0), (640, 360));
        assert_eq!(scaled((640, 360), 0.46), (288, 162), "18/40 of 16:9");
        assert_eq!(scaled((641, 360), 0.5), (321, 180), "no ratio to keep: rounded");
        assert_eq!(scaled((640, 360), 0.001), (8, 8), "at least 8 pixels");
    }
}
