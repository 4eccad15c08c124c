//! `pavilion tradeoff`: for each pass with quality levels, render the preset at every level
//! of each knob (the preset's other settings unchanged) and at the pass's reference (every
//! knob at its most accurate), and record the pass's GPU time and the final image's error
//! against the reference (FLIP mean and PSNR). The Pareto front and a recommended setting per
//! time budget follow from the table.

use crate::capture::golden::{flip_compare, Tolerance};
use crate::render::scene_gpu::GpuScene;
use crate::render::Renderer;
use crate::scene::{Preset, Quality};

/// One setting of one knob.
#[derive(Clone, Debug)]
pub struct Variant {
    pub knob: &'static str,
    pub value: String,
    pub preset: Preset,
}

/// The knobs of a pass and its reference.
pub struct PassKnobs {
    pub pass: &'static str,
    /// The passes whose GPU time the knobs change (shadow filtering runs in `lighting`).
    pub cost: &'static [&'static str],
    pub reference: Preset,
    pub variants: Vec<Variant>,
}

/// Passes that have quality levels, with their knobs. New passes with levels add a row here.
pub const PASSES_WITH_LEVELS: &[&str] = &["shadows", "sky", "ocean", "clouds", "volumetrics", "bloom", "ssao", "dof", "lanterns", "flare", "fxaa"];

pub fn knobs(base: &Preset, pass: &str) -> Option<PassKnobs> {
    match pass {
        "shadows" => {
            let mut reference = base.clone();
            let s = &mut reference.passes.shadows;
            (s.enabled, s.quality, s.resolution, s.cascades) = (true, Quality::Reference, 4096, 4);
            let mut variants = Vec::new();
            let with = |f: &dyn Fn(&mut Preset)| {
                let mut p = base.clone();
                p.passes.shadows.enabled = true;
                f(&mut p);
                p
            };
            for q in Quality::ALL {
                variants.push(Variant { knob: "quality", value: format!("{q:?}"), preset: with(&|p| p.passes.shadows.quality = q) });
            }
            for r in [512u32, 1024, 2048, 4096] {
                variants.push(Variant { knob: "resolution", value: r.to_string(), preset: with(&|p| p.passes.shadows.resolution = r) });
            }
            for c in 1u32..=4 {
                variants.push(Variant { knob: "cascades", value: c.to_string(), preset: with(&|p| p.passes.shadows.cascades = c) });
            }
            for f in [crate::render::passes::ShadowFilter::Vsm, crate::render::passes::ShadowFilter::Evsm] {
                variants.push(Variant { knob: "filter", value: format!("{f:?}"), preset: with(&|p| p.passes.shadows.filter = f) });
            }
            Some(PassKnobs { pass: "shadows", cost: &["shadows", "lighting"], reference, variants })
        }
        "sky" => {
            let mut reference = base.clone();
            reference.passes.sky.quality = Quality::Reference;
            let variants = Quality::ALL
                .iter()
                .map(|&q| {
                    let mut p = base.clone();
                    p.passes.sky.quality = q;
                    Variant { knob: "quality", value: format!("{q:?}"), preset: p }
                })
                .collect();
            Some(PassKnobs { pass: "sky", cost: &["sky"], reference, variants })
        }
        "bloom" => {
            let with = |q: Quality| {
                let mut p = base.clone();
                (p.passes.bloom.enabled, p.passes.bloom.quality) = (true, q);
                p
            };
            let variants = Quality::ALL.iter().map(|&q| Variant { knob: "quality (levels)", value: format!("{q:?}"), preset: with(q) }).collect();
            Some(PassKnobs { pass: "bloom", cost: &["bloom"], reference: with(Quality::Reference), variants })
        }
        "ssao" | "dof" | "lanterns" | "flare" | "fxaa" => {
            // One quality knob each; the reference is the pass at Reference.
            let with = |q: Quality| {
                let mut p = base.clone();
                let s = &mut p.passes;
                match pass {
                    "ssao" => (s.ssao.enabled, s.ssao.quality) = (true, q),
                    "dof" => (s.dof.enabled, s.dof.quality) = (true, q),
                    "lanterns" => (s.lanterns.enabled, s.lanterns.quality) = (true, q),
                    "flare" => (s.flare.enabled, s.flare.quality) = (true, q),
                    _ => (s.fxaa.enabled, s.fxaa.quality) = (true, q),
                }
                p
            };
            let variants = Quality::ALL.iter().map(|&q| Variant { knob: "quality", value: format!("{q:?}"), preset: with(q) }).collect();
            let (name, cost): (&'static str, &'static [&'static str]) = match pass {
                "ssao" => ("ssao", &["ssao", "lighting"]),
                "dof" => ("dof", &["dof"]),
                // Their light pass filters the cube shadows; the faces are rendered once.
                "lanterns" => ("lanterns", &["lanterns"]),
                "flare" => ("flare", &["flare"]),
                _ => ("fxaa", &["fxaa"]),
            };
            Some(PassKnobs { pass: name, cost, reference: with(Quality::Reference), variants })
        }
        "ocean" => {
            let with = |q: Quality| {
                let mut p = base.clone();
                (p.passes.ocean.enabled, p.passes.ocean.quality) = (true, q);
                p
            };
            let variants = Quality::ALL.iter().map(|&q| Variant { knob: "quality (FFT size)", value: format!("{q:?}"), preset: with(q) }).collect();
            Some(PassKnobs { pass: "ocean", cost: &["ocean", "water"], reference: with(Quality::Reference), variants })
        }
        "clouds" => {
            let on = |f: &dyn Fn(&mut crate::render::passes::CloudParams)| {
                let mut p = base.clone();
                p.passes.clouds.enabled = true;
                // Single frames: temporal accumulation is measured in the workbench, not here.
                p.passes.clouds.temporal = false;
                f(&mut p.passes.clouds);
                p
            };
            let reference = on(&|c| c.quality = Quality::Reference);
            let mut variants: Vec<Variant> =
                Quality::ALL.iter().map(|&q| Variant { knob: "quality", value: format!("{q:?}"), preset: on(&|c| c.quality = q) }).collect();
            for steps in [16u32, 32, 64, 128] {
                variants.push(Variant { knob: "steps (High)", value: steps.to_string(), preset: on(&|c| (c.quality, c.steps) = (Quality::High, steps)) });
            }
            for scale in [0.25f32, 0.5, 0.75] {
                variants.push(Variant { knob: "resolution (High)", value: format!("{scale}"), preset: on(&|c| (c.quality, c.resolution_scale) = (Quality::High, scale)) });
            }
            Some(PassKnobs { pass: "clouds", cost: &["clouds"], reference, variants })
        }
        "volumetrics" => {
            let on = |f: &dyn Fn(&mut crate::render::passes::VolumetricsParams)| {
                let mut p = base.clone();
                p.passes.volumetrics.enabled = true;
                f(&mut p.passes.volumetrics);
                p
            };
            let reference = on(&|v| v.quality = Quality::Reference);
            let mut variants: Vec<Variant> =
                Quality::ALL.iter().map(|&q| Variant { knob: "quality", value: format!("{q:?}"), preset: on(&|v| v.quality = q) }).collect();
            for steps in [8u32, 16, 32, 64, 128] {
                variants.push(Variant { knob: "steps (High)", value: steps.to_string(), preset: on(&|v| (v.quality, v.steps) = (Quality::High, steps)) });
            }
            Some(PassKnobs { pass: "volumetrics", cost: &["volumetrics"], reference, variants })
        }
        _ => None,
    }
}

/// One measured variant.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Row {
    pub pass: &'static str,
    pub knob: &'static str,
    pub value: String,
    /// Median GPU time of the passes the knob affects (ms): see [`PassKnobs::cost`].
    pub pass_ms: f64,
    /// Median GPU time of the whole frame (ms).
    pub frame_ms: f64,
    pub flip_mean: f64,
    pub psnr_db: f64,
    /// Not beaten by any other variant of the pass in both time and error.
    pub pareto: bool,
}

fn measure(renderer: &mut Renderer, scene: &GpuScene, p: &Preset, cost: &[&str], size: (u32, u32), frames: u32) -> Result<(f64, f64, Vec<u8>), String> {
    let mut pass_ms = Vec::new();
    let mut frame_ms = Vec::new();
    // One warm-up frame: the first frame after a change pays for new shadow maps and shaders.
    renderer.render_frame(scene, p, size.0, size.1);
    for _ in 0..frames.max(1) {
        let r = renderer.render_frame(scene, p, size.0, size.1);
        pass_ms.push(r.passes.iter().filter(|x| cost.contains(&x.name)).filter_map(|x| x.gpu_ms).sum::<f64>());
        frame_ms.push(r.passes.iter().filter_map(|x| x.gpu_ms).sum::<f64>());
    }
    // The image compared is a fresh sequence's first frame: other passes' per-frame jitter and
    // temporal history would otherwise add noise that is not this knob's error.
    renderer.restart_sequence();
    renderer.render_frame(scene, p, size.0, size.1);
    let img = renderer.final_image()?.to_rgba8();
    let med = |v: &[f64]| super::Stats::of(v).map_or(f64::NAN, |s| s.median);
    Ok((med(&pass_ms), med(&frame_ms), img))
}

/// Renders every variant of `pass`; `progress` is called after each render.
pub fn run(
    renderer: &mut Renderer,
    scene: &GpuScene,
    knobs: &PassKnobs,
    size: (u32, u32),
    frames: u32,
    mut progress: impl FnMut(&str),
) -> Result<Vec<Row>, String> {
    let (_, _, reference) = measure(renderer, scene, &knobs.reference, knobs.cost, size, frames)?;
    progress("reference");
    let mut rows = Vec::new();
    for v in &knobs.variants {
        let (pass_ms, frame_ms, img) = measure(renderer, scene, &v.preset, knobs.cost, size, frames)?;
        let (cmp, _) = flip_compare(size.0, size.1, &reference, &img, Tolerance::default());
        rows.push(Row {
            pass: knobs.pass,
            knob: v.knob,
            value: v.value.clone(),
            pass_ms,
            frame_ms,
            flip_mean: cmp.mean as f64,
            psnr_db: super::psnr(&reference, &img),
            pareto: false,
        });
        progress(&format!("{} = {}", v.knob, v.value));
    }
    mark_pareto(&mut rows);
    Ok(rows)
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

pub fn to_csv(rows: &[Row]) -> String {
    let mut s = String::from("pass,knob,value,pass_gpu_ms,frame_gpu_ms,flip_mean,psnr_db,pareto\n");
    for r in rows {
        s.push_str(&format!("{},{},{},{:.4},{:.4},{:.6},{:.3},{}\n", r.pass, r.knob, r.value, r.pass_ms, r.frame_ms, r.flip_mean, r.psnr_db, r.pareto));
    }
    s
}
