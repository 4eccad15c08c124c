//! `pavilion bench`: per-pass GPU time (timestamp queries) and CPU time per frame over N
//! frames after warm-up, each against a trivial full-screen pass timed in the same run, and
//! the GPU memory of the frame's render targets.

use super::Stats;
use crate::render::scene_gpu::GpuScene;
use crate::render::Renderer;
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
}

pub fn run(renderer: &mut Renderer, scene: &GpuScene, preset: &Preset, name: &str, adapter: String, size: (u32, u32), warmup: u32, frames: u32) -> BenchReport {
    let mut view = crate::render::View::new();
    // Each frame does every pass's whole work: what is kept between still frames is not timed.
    renderer.passes.shadows.reuse = false;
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
        s
    }
}
