//! `pavilion tradeoff`: for each pass with quality levels, render the preset at every level
//! of each knob (the preset's other settings unchanged) and at the pass's reference (every
//! knob at its most accurate), and record the pass's GPU time and the final image's error
//! against the reference (FLIP mean and PSNR). The Pareto front and a recommended setting per
//! time budget follow from the table.

use crate::capture::golden::{flip_compare, Tolerance};
use crate::render::scene_gpu::GpuScene;
use crate::render::{Renderer, View};
use crate::scene::Preset;

pub use crate::render::passes::{knobs, passes_with_levels, PassKnobs, Variant};

/// One measured variant.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Row {
    pub pass: &'static str,
    pub knob: &'static str,
    pub value: String,
    /// GPU time of the passes the knob affects (ms), the sum of `cost_ms`: see [`PassKnobs::cost`].
    pub pass_ms: f64,
    /// Each of them, in the order of [`PassKnobs::cost`]: its median over a round's frames, in
    /// the fastest of the [`ROUNDS`]. What the frame budget
    /// predicts each pass's time by (a shadow filter's level changes the lighting's, not the
    /// shadow maps').
    pub cost_ms: Vec<(&'static str, f64)>,
    /// Median GPU time of the whole frame (ms), in its fastest round.
    pub frame_ms: f64,
    pub flip_mean: f64,
    pub psnr_db: f64,
    /// Not beaten by any other variant of the pass in both time and error.
    pub pareto: bool,
}

/// The variants are timed in turn this many times, each keeping its fastest round: on a shared
/// machine whose speed drifts, variants timed one after the other would differ by the hour.
pub const ROUNDS: usize = 3;

/// One round of one variant: each cost pass's median, and the frame's.
#[derive(Clone)]
struct Timing {
    cost_ms: Vec<(&'static str, f64)>,
    frame_ms: f64,
}

impl Timing {
    /// Each figure at its least over `rounds`.
    fn fastest(rounds: &[Timing]) -> Option<Timing> {
        let least = |f: &dyn Fn(&Timing) -> f64| rounds.iter().map(f).fold(f64::NAN, f64::min);
        let first = rounds.first()?;
        let cost_ms = first.cost_ms.iter().enumerate().map(|(i, (name, _))| (*name, least(&|t| t.cost_ms.get(i).map_or(f64::NAN, |c| c.1)))).collect();
        Some(Timing { cost_ms, frame_ms: least(&|t| t.frame_ms) })
    }
}

fn time(renderer: &mut Renderer, scene: &GpuScene, p: &Preset, cost: &[&'static str], size: (u32, u32), frames: u32) -> Timing {
    let mut each: Vec<Vec<f64>> = vec![Vec::new(); cost.len()];
    let mut frame_ms = Vec::new();
    // One warm-up frame: the first frame after a change pays for new shadow maps and shaders.
    let mut view = View::new();
    renderer.render_frame(&mut view, scene, p, size.0, size.1);
    for _ in 0..frames.max(1) {
        let r = renderer.render_frame(&mut view, scene, p, size.0, size.1);
        for (times, name) in each.iter_mut().zip(cost) {
            times.push(r.passes.iter().filter(|x| x.name == *name).filter_map(|x| x.gpu_ms).sum::<f64>());
        }
        frame_ms.push(r.passes.iter().filter_map(|x| x.gpu_ms).sum::<f64>());
    }
    let med = |v: &[f64]| super::Stats::of(v).map_or(f64::NAN, |s| s.median);
    let cost_ms = cost.iter().zip(&each).map(|(name, times)| (*name, med(times))).collect();
    Timing { cost_ms, frame_ms: med(&frame_ms) }
}

/// The final image of a fresh sequence's first frame of `p`: other passes' per-frame jitter and
/// temporal history would otherwise add noise that is not this knob's error.
fn image(renderer: &mut Renderer, scene: &GpuScene, p: &Preset, size: (u32, u32)) -> Result<Vec<u8>, String> {
    let mut view = View::new();
    renderer.render_frame(&mut view, scene, p, size.0, size.1);
    Ok(renderer.final_image()?.to_rgba8())
}

/// Renders every variant of `pass`, timing them in turn [`ROUNDS`] times; `progress` is
/// called after each variant's image and each later round.
pub fn run(
    renderer: &mut Renderer,
    scene: &GpuScene,
    knobs: &PassKnobs,
    size: (u32, u32),
    frames: u32,
    mut progress: impl FnMut(&str),
) -> Result<Vec<Row>, String> {
    // Each frame does the passes' whole work, still as the frames are.
    renderer.passes.shadows.reuse = false;
    renderer.passes.ocean.reuse = false;
    let reference = image(renderer, scene, &knobs.reference, size)?;
    progress("reference");
    // Each knob's row at the preset's own value is the same frame: rendered and timed once, so
    // the table gives the default one time under every knob and the budget's ratios along each
    // knob start from the same figure.
    let same_as = first_equal(&knobs.variants.iter().map(|v| &v.preset).collect::<Vec<_>>());
    let mut errors = Vec::new();
    for (i, v) in knobs.variants.iter().enumerate() {
        if same_as[i] < i {
            errors.push(errors[same_as[i]]);
            continue;
        }
        let img = image(renderer, scene, &v.preset, size)?;
        let (cmp, _) = flip_compare(size.0, size.1, &reference, &img, Tolerance::default());
        errors.push((cmp.mean as f64, super::psnr(&reference, &img)));
        progress(&format!("{} = {}", v.knob, v.value));
    }
    let mut rounds: Vec<Vec<Timing>> = vec![Vec::new(); knobs.variants.len()];
    for round in 0..ROUNDS {
        for (i, v) in knobs.variants.iter().enumerate() {
            if same_as[i] == i {
                rounds[i].push(time(renderer, scene, &v.preset, knobs.cost, size, frames));
            }
        }
        progress(&format!("timing round {} of {ROUNDS}", round + 1));
    }
    let mut rows = Vec::new();
    for (i, (v, (flip_mean, psnr_db))) in knobs.variants.iter().zip(errors).enumerate() {
        let t = Timing::fastest(&rounds[same_as[i]]).ok_or("no timing")?;
        rows.push(Row {
            pass: knobs.pass,
            knob: v.knob,
            value: v.value.clone(),
            pass_ms: t.cost_ms.iter().map(|(_, ms)| ms).sum(),
            cost_ms: t.cost_ms,
            frame_ms: t.frame_ms,
            flip_mean,
            psnr_db,
            pareto: false,
        });
    }
    mark_pareto(&mut rows);
    Ok(rows)
}

/// For each item, the index of the first item equal to it (its own where none before is).
fn first_equal<T: PartialEq>(items: &[T]) -> Vec<usize> {
    (0..items.len()).map(|i| (0..i).find(|&j| items[j] == items[i]).unwrap_or(i)).collect()
}

/// How far a pass's reference is from something more accurate still (FLIP mean, PSNR dB, and
/// what it was): the pass's own setting beyond the reference where it has one (the ocean's
/// FFT 1024), else the reference itself rendered at twice the size each way and averaged down
/// 2 × 2 in linear light (detail its pixels cannot resolve). A converged reference differs from
/// it less than its levels differ from the reference.
pub fn reference_convergence(renderer: &mut Renderer, scene: &GpuScene, knobs: &PassKnobs, size: (u32, u32)) -> Result<(f64, f64, &'static str), String> {
    renderer.passes.shadows.reuse = false;
    renderer.passes.ocean.reuse = false;
    let reference = image(renderer, scene, &knobs.reference, size)?;
    if let Some((what, beyond)) = &knobs.beyond {
        let img = image(renderer, scene, beyond, size)?;
        let (cmp, _) = flip_compare(size.0, size.1, &reference, &img, Tolerance::default());
        return Ok((cmp.mean as f64, super::psnr(&reference, &img), what));
    }
    let (w, h) = (size.0 as usize, size.1 as usize);
    image(renderer, scene, &knobs.reference, (size.0 * 2, size.1 * 2))?;
    let big = renderer.final_image()?;
    let mut small = big.clone();
    (small.width, small.height) = (size.0, size.1);
    small.rgba = (0..h * w)
        .flat_map(|i| {
            let (x, y) = (i % w, i / w);
            let at = |dx: usize, dy: usize| &big.rgba[((2 * y + dy) * 2 * w + 2 * x + dx) * 4..][..4];
            (0..4).map(move |c| (at(0, 0)[c] + at(1, 0)[c] + at(0, 1)[c] + at(1, 1)[c]) * 0.25).collect::<Vec<f32>>()
        })
        .collect();
    let img = small.to_rgba8();
    let (cmp, _) = flip_compare(size.0, size.1, &reference, &img, Tolerance::default());
    Ok((cmp.mean as f64, super::psnr(&reference, &img), "the reference 2×2 supersampled"))
}

/// Marks the rows no other row beats in both time and error.
pub fn mark_pareto(rows: &mut [Row]) {
    let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.pass_ms, r.flip_mean)).collect();
    for (i, r) in rows.iter_mut().enumerate() {
        let (t, e) = pts[i];
        r.pareto = t.is_finite()
            && !pts.iter().enumerate().any(|(j, &(t2, e2))| j != i && t2 <= t && e2 <= e && (t2 < t || e2 < e));
    }
}

/// For each time budget (ms for the pass), the most accurate variant that fits.
pub fn recommend(rows: &[Row]) -> Vec<(f64, String)> {
    let mut budgets: Vec<f64> = rows.iter().filter(|r| r.pareto).map(|r| r.pass_ms).collect();
    budgets.sort_by(f64::total_cmp);
    budgets.dedup();
    budgets
        .into_iter()
        .filter_map(|b| {
            rows.iter()
                .filter(|r| r.pass_ms <= b)
                .min_by(|a, c| a.flip_mean.total_cmp(&c.flip_mean))
                .map(|r| (b, format!("{} = {} (FLIP {:.4}, {:.1} dB)", r.knob, r.value, r.flip_mean, r.psnr_db)))
        })
        .collect()
}

/// The table as CSV; its last column, `cost_gpu_ms`, is each cost pass's time as
/// `name=ms` joined by `;` (`shadows=23.1000;lighting=25.4000`).
pub fn to_csv(rows: &[Row]) -> String {
    let mut s = String::from("pass,knob,value,pass_gpu_ms,frame_gpu_ms,flip_mean,psnr_db,pareto,cost_gpu_ms\n");
    for r in rows {
        let each: Vec<String> = r.cost_ms.iter().map(|(name, ms)| format!("{name}={ms:.4}")).collect();
        s.push_str(&format!("{},{},{},{:.4},{:.4},{:.6},{:.3},{},{}\n", r.pass, r.knob, r.value, r.pass_ms, r.frame_ms, r.flip_mean, r.psnr_db, r.pareto, each.join(";")));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_items_point_at_the_first() {
        assert_eq!(first_equal(&[3, 1, 3, 2, 1, 3]), vec![0, 1, 0, 3, 1, 0]);
        assert_eq!(first_equal::<u8>(&[]), Vec::<usize>::new());
    }

    /// The water's knobs hold the preset's own grid and march once per knob: those rows are
    /// one frame, rendered and timed once, and the other settings each their own.
    #[test]
    fn each_knobs_default_row_is_one_frame() {
        let k = knobs(&Preset::default(), "water").expect("water has knobs");
        let same = first_equal(&k.variants.iter().map(|v| &v.preset).collect::<Vec<_>>());
        let shared: Vec<(&str, &str)> = (0..same.len()).filter(|&i| same[i] != i || same.iter().filter(|&&s| s == i).count() > 1).map(|i| (k.variants[i].knob, k.variants[i].value.as_str())).collect();
        assert_eq!(shared, vec![("rings", "160"), ("segments", "128"), ("ssr_steps", "24")]);
    }
}
