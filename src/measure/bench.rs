//! `pavilion bench`: per-pass GPU time (timestamp queries) and CPU time per frame over N
//! frames after warm-up, each against a trivial full-screen pass timed in the same run, and
//! the GPU memory of the frame's render targets.

use super::Stats;
use crate::render::scene_gpu::GpuScene;
use crate::render::Renderer;
use crate::render::budget::{scaled, Choice, FrameBudget};
use crate::scene::Preset;

#[derive(Clone, Debug, serde::Serialize)]
pub struct PassBench {
    pub name: &'static str,
    /// How many of the measured frames ran the pass.
    pub frames_run: usize,
    /// GPU milliseconds; `None` without timestamp queries or when the pass never ran.
    pub gpu_ms: Option<Stats>,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct BenchReport {
    pub scene: String,
    pub adapter: String,
    pub width: u32,
    pub height: u32,
    pub warmup_frames: u32,
    pub frames: u32,
    pub passes: Vec<PassBench>,
    /// Sum of the passes' median GPU times.
    pub gpu_total_ms: Option<f64>,
    /// Median GPU time of a trivial full-screen pass (one HDR texel copied per pixel) at the
    /// same size, timed after each measured frame: the table quotes every pass and the total
    /// as a multiple of it, which holds across machines where milliseconds do not.
    pub floor_ms: Option<f64>,
    /// Wall time of a whole frame on the CPU, submission to completion.
    pub cpu_frame_ms: Stats,
    /// Bytes of GPU memory held by the frame's render targets and shadow maps.
    pub target_bytes: u64,
    /// With `--budget`: the frame the budget chose and how far it is from the refined one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub budget: Option<BudgetBench>,
}

/// `bench --budget MS`: the interactive frame the budget chooses for the preset, timed, and
/// its error against the refined frame (the preset's own levels at full size).
#[derive(Clone, Debug, serde::Serialize)]
pub struct BudgetBench {
    pub budget_ms: f64,
    /// The levels lowered and the scale, with the time the measurements predicted.
    pub choice: Choice,
    /// Its size (pixels).
    pub width: u32,
    pub height: u32,
    /// Its GPU time per frame (sum of the passes' medians) and as a multiple of the floor.
    pub gpu_total_ms: Option<f64>,
    pub floor_multiple: Option<f64>,
    /// FLIP of the chosen frame, scaled up to the full size, against the refined frame: each
    /// the first frame of a fresh view, so temporal jitter is not counted.
    pub flip_mean: f64,
    pub flip_max: f64,
    /// Each pass that ran: its predicted GPU time and its median over the frames timed (ms).
    pub passes: Vec<PredictedPass>,
}

/// One pass of the budget's frame: what the budget's measurements predicted it would cost and
/// what it did.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PredictedPass {
    pub name: &'static str,
    pub predicted_ms: Option<f64>,
    pub gpu_ms: Option<f64>,
}

/// What the budget chooses for `preset` at `size`, found by rendering: the full frame's costs,
/// then up to [`SEARCH_ROUNDS`] rounds of choosing and rendering the choice (each teaches the
/// budget the costs at its settings and size, and the error the settings cost here), until a
/// choice it rendered is chosen again.
pub fn find_budget(renderer: &mut Renderer, scene: &GpuScene, preset: &Preset, size: (u32, u32), budget_ms: f64) -> Choice {
    find_budget_with(renderer, scene, preset, size, budget_ms).0
}

/// [`find_budget`], with the budget that chose (what it measured).
fn find_budget_with(renderer: &mut Renderer, scene: &GpuScene, preset: &Preset, size: (u32, u32), budget_ms: f64) -> (Choice, FrameBudget) {
    let mut budget = FrameBudget::default();
    let mut view = crate::render::View::new();
    renderer.render_frame(&mut view, scene, preset, size.0, size.1);
    budget.measured(preset, 1.0, &median_frame(renderer, &mut view, scene, preset, size));
    // The scale's error as this scene shows it.
    let refined = first_frame(renderer, scene, preset, size).ok();
    if let Some(refined) = &refined {
        budget.set_scale_errors(crate::capture::diff::scale_errors(refined, size, 1.0));
    }
    let mut choice = budget.choose(preset, budget_ms, 1.0);
    for _ in 0..SEARCH_ROUNDS {
        if choice.is_full() {
            break;
        }
        let lowered = choice.apply(preset);
        // At full size and at the chosen one: the levels' own costs, and what shrinks with
        // the size. The first frame at new levels builds what they need (a smaller ocean grid).
        for s in [1.0, choice.scale] {
            let (w, h) = scaled(size, s);
            renderer.render_frame(&mut view, scene, &lowered, w, h);
            budget.measured(&lowered, w as f32 / size.0 as f32, &median_frame(renderer, &mut view, scene, &lowered, (w, h)));
        }
        // And what the choice really costs in error: the settings' share of it as this scene
        // shows it, where the tables were measured on another.
        if let Some(Ok((flip, _))) = refined.as_ref().map(|refined| flip_against(renderer, scene, &lowered, size, scaled(size, choice.scale), refined)) {
            budget.observed_flip(&choice, flip);
        }
        let next = budget.choose(preset, budget_ms, 1.0);
        if next == choice {
            break;
        }
        choice = next;
    }
    (choice, budget)
}

/// Rounds of the budget's search: each renders its choice six times and once more for its FLIP.
const SEARCH_ROUNDS: usize = 5;

/// The first frame of a fresh view of `preset` at `size`, as RGBA8: what the budget's frames
/// are compared with (a fresh view's, so no frame before it carries into it).
fn first_frame(renderer: &mut Renderer, scene: &GpuScene, preset: &Preset, size: (u32, u32)) -> Result<Vec<u8>, String> {
    let mut fresh = crate::render::View::new();
    renderer.render_frame(&mut fresh, scene, preset, size.0, size.1);
    Ok(renderer.final_image()?.to_rgba8())
}

/// The FLIP (mean, max) of `lowered`'s first frame at `small`, scaled up to `size` as a
/// preview is shown, against `refined` ([`first_frame`] of the preset at `size`).
fn flip_against(renderer: &mut Renderer, scene: &GpuScene, lowered: &Preset, size: (u32, u32), small: (u32, u32), refined: &[u8]) -> Result<(f64, f64), String> {
    let image = first_frame(renderer, scene, lowered, small)?;
    let up = crate::capture::diff::scale_rgba8(&image, small, size);
    let (cmp, _) = crate::capture::golden::flip_compare(size.0, size.1, refined, &up, crate::capture::golden::Tolerance::default());
    Ok((cmp.mean as f64, cmp.max as f64))
}

/// Frames rendered for each cost the budget learns: one frame's passes on a shared machine
/// can take half again as long as the next one's.
const BUDGET_SAMPLES: usize = 3;

/// [`BUDGET_SAMPLES`] frames of `preset` at `size`: the last one's report with each pass's GPU
/// time, and the CPU time, the median of the frames'.
fn median_frame(renderer: &mut Renderer, view: &mut crate::render::View, scene: &GpuScene, preset: &Preset, size: (u32, u32)) -> crate::render::FrameReport {
    let reports: Vec<_> = (0..BUDGET_SAMPLES).map(|_| renderer.render_frame(view, scene, preset, size.0, size.1)).collect();
    let median = |xs: Vec<f64>| Stats::of(&xs).map(|s| s.median);
    let mut out = reports[reports.len() - 1].clone();
    for p in out.passes.iter_mut() {
        p.gpu_ms = median(reports.iter().filter_map(|r| r.passes.iter().find(|q| q.name == p.name && q.ran).and_then(|q| q.gpu_ms)).collect());
    }
    out.cpu_ms = median(reports.iter().map(|r| r.cpu_ms).collect()).unwrap_or(out.cpu_ms);
    out
}

/// Finds what the budget chooses ([`find_budget`]), times it over `frames` and compares it
/// with the refined frame.
pub fn run_budget(renderer: &mut Renderer, scene: &GpuScene, preset: &Preset, size: (u32, u32), budget_ms: f64, warmup: u32, frames: u32) -> Result<BudgetBench, String> {
    renderer.passes.shadows.reuse = false;
    renderer.passes.ocean.reuse = false;
    let (choice, budget) = find_budget_with(renderer, scene, preset, size, budget_ms);
    let lowered = choice.apply(preset);
    let predicted = budget.predicted_passes(&lowered, choice.scale);
    let (w, h) = scaled(size, choice.scale);
    let mut view = crate::render::View::new();
    for _ in 0..warmup.max(1) {
        renderer.render_frame(&mut view, scene, &lowered, w, h);
    }
    let mut floor = Vec::new();
    let reports: Vec<_> = (0..frames.max(1))
        .map(|_| {
            let r = renderer.render_frame(&mut view, scene, &lowered, w, h);
            floor.extend(renderer.floor_ms(size.0, size.1));
            r
        })
        .collect();
    let names: Vec<&'static str> = reports[0].passes.iter().filter(|p| p.ran).map(|p| p.name).collect();
    let median_of = |n: &str| Stats::of(&reports.iter().filter_map(|r| r.passes.iter().find(|p| p.name == n && p.ran).and_then(|p| p.gpu_ms)).collect::<Vec<_>>()).map(|s| s.median);
    let passes: Vec<PredictedPass> = names.iter().map(|&name| PredictedPass { name, predicted_ms: predicted.iter().find(|(p, _)| *p == name).map(|(_, ms)| *ms), gpu_ms: median_of(name) }).collect();
    let medians: Vec<f64> = passes.iter().filter_map(|p| p.gpu_ms).collect();
    let total = (!medians.is_empty()).then(|| medians.iter().sum::<f64>());
    let floor = Stats::of(&floor).map(|s| s.median).filter(|f| *f > 0.0);
    // Both images the first frame of a fresh view.
    let refined = first_frame(renderer, scene, preset, size)?;
    let (flip_mean, flip_max) = flip_against(renderer, scene, &lowered, size, (w, h), &refined)?;
    Ok(BudgetBench {
        budget_ms,
        choice,
        width: w,
        height: h,
        gpu_total_ms: total,
        floor_multiple: total.zip(floor).map(|(t, f)| t / f),
        flip_mean,
        flip_max,
        passes,
    })
}

pub fn run(renderer: &mut Renderer, scene: &GpuScene, preset: &Preset, name: &str, adapter: String, size: (u32, u32), warmup: u32, frames: u32) -> BenchReport {
    let mut view = crate::render::View::new();
    // Each frame does every pass's whole work: what is kept between still frames is not timed.
    renderer.passes.shadows.reuse = false;
    renderer.passes.ocean.reuse = false;
    for _ in 0..warmup {
        renderer.render_frame(&mut view, scene, preset, size.0, size.1);
    }
    let mut floor = Vec::new();
    let reports: Vec<_> = (0..frames.max(1))
        .map(|_| {
            let r = renderer.render_frame(&mut view, scene, preset, size.0, size.1);
            floor.extend(renderer.floor_ms(size.0, size.1));
            r
        })
        .collect();
    let names: Vec<&'static str> = reports[0].passes.iter().map(|p| p.name).collect();
    let passes: Vec<PassBench> = names
        .iter()
        .map(|&n| {
            let runs: Vec<_> = reports.iter().filter_map(|r| r.passes.iter().find(|p| p.name == n && p.ran)).collect();
            let ms: Vec<f64> = runs.iter().filter_map(|p| p.gpu_ms).collect();
            PassBench { name: n, frames_run: runs.len(), gpu_ms: Stats::of(&ms) }
        })
        .collect();
    let total: Vec<f64> = passes.iter().filter_map(|p| p.gpu_ms.map(|s| s.median)).collect();
    let cpu: Vec<f64> = reports.iter().map(|r| r.cpu_ms).collect();
    BenchReport {
        scene: name.to_owned(),
        adapter,
        width: reports[0].width,
        height: reports[0].height,
        warmup_frames: warmup,
        frames: frames.max(1),
        gpu_total_ms: (!total.is_empty()).then(|| total.iter().sum()),
        floor_ms: Stats::of(&floor).map(|s| s.median),
        passes,
        cpu_frame_ms: Stats::of(&cpu).unwrap_or_default(),
        target_bytes: renderer.target_bytes(),
        budget: None,
    }
}

impl BenchReport {
    pub fn table(&self) -> String {
        let mut s = format!(
            "{} at {}x{} on {} ({} frames after {} warm-up)\n{:<10} {:>9} {:>9} {:>9} {:>9} {:>8}\n",
            self.scene, self.width, self.height, self.adapter, self.frames, self.warmup_frames, "pass", "median", "p10", "p90", "max", "× floor"
        );
        let ratio = |ms: f64| self.floor_ms.filter(|f| *f > 0.0).map_or("-".to_owned(), |f| format!("{:.1}", ms / f));
        for p in &self.passes {
            match p.gpu_ms {
                Some(t) => s.push_str(&format!("{:<10} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>8}\n", p.name, t.median, t.p10, t.p90, t.max, ratio(t.median))),
                None if p.frames_run == 0 => s.push_str(&format!("{:<10} {:>9}\n", p.name, "skipped")),
                None => s.push_str(&format!("{:<10} {:>9}\n", p.name, "n/a")),
            }
        }
        if let Some(t) = self.gpu_total_ms {
            s.push_str(&format!("{:<10} {:>9.3} {:>29} {:>8}  (GPU ms, sum of medians)\n", "total", t, "", ratio(t)));
        }
        if let Some(f) = self.floor_ms {
            s.push_str(&format!("{:<10} {:>9.3}  (GPU ms of a trivial full-screen pass at this size, the unit of × floor)\n", "floor", f));
        }
        let c = self.cpu_frame_ms;
        s.push_str(&format!("CPU frame  {:>9.3} {:>9.3} {:>9.3} {:>9.3}  (ms, wall)\n", c.median, c.p10, c.p90, c.max));
        s.push_str(&format!("render targets and shadow maps: {:.1} MiB\n", self.target_bytes as f64 / (1024.0 * 1024.0)));
        if let Some(b) = &self.budget {
            let times = |ms: Option<f64>, x: Option<f64>| match (ms, x) {
                (Some(ms), Some(x)) => format!("{ms:.1} ms ({x:.1}× floor)"),
                (Some(ms), None) => format!("{ms:.1} ms"),
                _ => "n/a".into(),
            };
            let own = times(self.gpu_total_ms, self.gpu_total_ms.zip(self.floor_ms.filter(|f| *f > 0.0)).map(|(t, f)| t / f));
            s.push_str(&format!("budget {:.0} ms: {} ({}x{})\n", b.budget_ms, b.choice.describe(), b.width, b.height));
            s.push_str(&format!("  GPU {} a frame, predicted {:.1} ms; the preset's own levels {}\n", times(b.gpu_total_ms, b.floor_multiple), b.choice.predicted_ms, own));
            s.push_str(&format!(
                "  FLIP {:.4} mean, {:.3} max against the refined frame (expected of the levels {:.4}: the tables, as this scene's frames bore them out; the scale's measured error {:.4})\n",
                b.flip_mean, b.flip_max, b.choice.table_flip, b.choice.scale_flip
            ));
            let ms = |x: Option<f64>| x.map_or("-".into(), |v| format!("{v:.1}"));
            let each: Vec<String> = b.passes.iter().map(|p| format!("{} {} / {}", p.name, ms(p.gpu_ms), ms(p.predicted_ms))).collect();
            s.push_str(&format!("  per pass, GPU ms / predicted: {}\n", each.join(", ")));
        }
        s
    }
}
