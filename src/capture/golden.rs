//! Golden images: a capture compared with a stored PNG by FLIP (Andersson et al. 2020) under a
//! tolerance. A missing golden fails; goldens are written only when `PAVILION_UPDATE_GOLDEN=1`.

use std::path::{Path, PathBuf};

/// Set to `1` to create or accept goldens.
pub const UPDATE_ENV: &str = "PAVILION_UPDATE_GOLDEN";

/// Pass/fail limits of a golden comparison.
#[derive(Clone, Copy, Debug)]
pub struct Tolerance {
    /// Largest allowed mean FLIP error (0 = identical, 1 = maximal).
    pub mean: f32,
    /// A pixel "fails" above this FLIP value.
    pub pixel_threshold: f32,
    /// Largest allowed fraction of failing pixels.
    pub max_failing_fraction: f32,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance { mean: 0.01, pixel_threshold: 0.1, max_failing_fraction: 0.002 }
    }
}

#[derive(Clone, Debug)]
pub struct Comparison {
    pub mean: f32,
    pub max: f32,
    pub failing_fraction: f32,
    pub passed: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum GoldenError {
    #[error("golden {0} is missing; render it and accept it with {UPDATE_ENV}=1")]
    Missing(PathBuf),
    #[error("golden {golden}: size {gw}x{gh} differs from the capture's {w}x{h}")]
    Size { golden: PathBuf, gw: u32, gh: u32, w: u32, h: u32 },
    #[error(
        "golden {golden}: FLIP mean {mean:.4} (limit {mean_limit}), failing pixels {failing:.4}% (limit {fail_limit}%); actual and diff written to {out}"
    )]
    Mismatch { golden: PathBuf, mean: f32, mean_limit: f32, failing: f32, fail_limit: f32, out: PathBuf },
    #[error("golden {0}: {1}")]
    Io(PathBuf, String),
}

/// FLIP between two RGBA8 sRGB images of the same size; returns the comparison and the error map.
pub fn flip_compare(w: u32, h: u32, reference: &[u8], test: &[u8], tol: Tolerance) -> (Comparison, Vec<f32>) {
    let rgb = |p: &[u8]| p.chunks_exact(4).flat_map(|c| [c[0], c[1], c[2]]).collect::<Vec<u8>>();
    let r = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(reference));
    let t = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(test));
    // 67 pixels per degree: a 0.7 m wide monitor of 3840 pixels seen from 0.7 m (FLIP's default).
    let map = nv_flip::flip(r, t, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let pool = nv_flip::FlipPool::from_image(&map);
    let values = map.to_vec();
    let failing = values.iter().filter(|&&v| v > tol.pixel_threshold).count() as f32 / values.len().max(1) as f32;
    let mean = pool.mean();
    let cmp = Comparison {
        mean,
        max: pool.max_value(),
        failing_fraction: failing,
        passed: mean <= tol.mean && failing <= tol.max_failing_fraction,
    };
    (cmp, values)
}

/// Compares a capture with `golden_dir/<name>.png`. Writes the actual image and the FLIP map
/// to `out_dir` on failure. With [`UPDATE_ENV`]`=1` the capture becomes the golden.
pub fn check(
    golden_dir: &Path,
    out_dir: &Path,
    name: &str,
    w: u32,
    h: u32,
    rgba: &[u8],
    tol: Tolerance,
) -> Result<Comparison, GoldenError> {
    let golden = golden_dir.join(format!("{name}.png"));
    if std::env::var(UPDATE_ENV).is_ok_and(|v| v == "1") {
        super::write_png(&golden, w, h, rgba).map_err(|e| GoldenError::Io(golden.clone(), e.to_string()))?;
        return Ok(Comparison { mean: 0.0, max: 0.0, failing_fraction: 0.0, passed: true });
    }
    if !golden.exists() {
        return Err(GoldenError::Missing(golden));
    }
    let img = image::open(&golden).map_err(|e| GoldenError::Io(golden.clone(), e.to_string()))?.to_rgba8();
    if img.width() != w || img.height() != h {
        return Err(GoldenError::Size { golden, gw: img.width(), gh: img.height(), w, h });
    }
    let (cmp, map) = flip_compare(w, h, img.as_raw(), rgba, tol);
    if !cmp.passed {
        let actual = out_dir.join(format!("{name}.actual.png"));
        let diff = out_dir.join(format!("{name}.flip.png"));
        let _ = super::write_png(&actual, w, h, rgba);
        let diff_rgba: Vec<u8> = map.iter().flat_map(|&v| {
            let g = (v.clamp(0.0, 1.0) * 255.0) as u8;
            [g, g, g, 255]
        }).collect();
        let _ = super::write_png(&diff, w, h, &diff_rgba);
        return Err(GoldenError::Mismatch {
            golden,
            mean: cmp.mean,
            mean_limit: tol.mean,
            failing: cmp.failing_fraction * 100.0,
            fail_limit: tol.max_failing_fraction * 100.0,
            out: out_dir.to_path_buf(),
        });
    }
    Ok(cmp)
}

/// Size every test preset is rendered at for its golden (small, so CI stays fast).
pub const GOLDEN_SIZE: (u32, u32) = (192, 108);

/// Renders every preset directly in `scenes_dir` and compares it with
/// `golden_dir/<preset>/final.png`. Returns one result per preset, in name order.
pub fn run_all(
    gpu: &crate::gpu::Gpu,
    shaders: &Path,
    scenes_dir: &Path,
    golden_dir: &Path,
    out_dir: &Path,
) -> anyhow::Result<Vec<(String, Result<Comparison, String>)>> {
    let mut renderer = crate::render::Renderer::new(gpu, shaders).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut presets: Vec<PathBuf> = std::fs::read_dir(scenes_dir)?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    presets.sort();
    let mut results = Vec::new();
    for path in presets {
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let result = render_and_compare(&mut renderer, &path, &name, golden_dir, out_dir);
        results.push((name, result));
    }
    Ok(results)
}

/// Renders one preset at [`GOLDEN_SIZE`] and compares it with its golden.
pub fn render_and_compare(
    renderer: &mut crate::render::Renderer,
    preset: &Path,
    name: &str,
    golden_dir: &Path,
    out_dir: &Path,
) -> Result<Comparison, String> {
    let lp = crate::scene::Preset::load(preset)
        .map_err(|e| e.iter().map(|x| x.to_string()).collect::<Vec<_>>().join("\n"))?;
    let assets = crate::scene::load_assets(&lp).map_err(|e| e.to_string())?;
    let scene = renderer.upload_scene(&assets, &lp.preset);
    let (w, h) = GOLDEN_SIZE;
    // The first frame of a sequence: no temporal history, particles and flicker at time 0,
    // whatever was rendered before.
    let mut view = crate::render::View::new();
    renderer.render_frame(&mut view, &scene, &lp.preset, w, h);
    let img = renderer.final_image()?;
    check(&golden_dir.join(name), &out_dir.join(name), "final", w, h, &img.to_rgba8(), Tolerance::default()).map_err(|e| e.to_string())
}
