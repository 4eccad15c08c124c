//! What an edit changed in the frame. The frames before and after are rendered the same way
//! (a restarted view: frame 0, the same jitter and particle time), so an edit that changes
//! nothing reports zero.

use std::collections::BTreeMap;

use crate::render::{FrameReport, Renderer};

/// The displayed frame (sRGB RGBA8) and each pass's GPU time, kept to compare with the next.
#[derive(Clone, Debug)]
pub struct Snapshot {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
    pub gpu_ms: BTreeMap<String, f64>,
    /// The passes whose time in this frame includes compiling a pipeline it used first
    /// ([`FrameReport::first_use`]).
    pub compiled: Vec<String>,
}

impl Snapshot {
    /// The renderer's final image after the frame `report` describes.
    pub fn of(renderer: &Renderer, report: &FrameReport) -> Result<Snapshot, String> {
        Ok(Snapshot::of_image(&renderer.final_image()?, report))
    }

    /// A frame's final image, already read back, with the report of the frame it ended.
    pub fn of_image(img: &crate::render::taps::TapImage, report: &FrameReport) -> Snapshot {
        let gpu_ms = report.passes.iter().filter(|p| p.ran).filter_map(|p| p.gpu_ms.map(|ms| (p.name.to_owned(), ms))).collect();
        let compiled = report.first_use.iter().map(|p| (*p).to_owned()).collect();
        Snapshot { width: img.width, height: img.height, rgba: img.to_rgba8(), gpu_ms, compiled }
    }
}

/// The difference between two frames, as `watch` prints it after each good reload.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FrameDiff {
    /// Mean and largest FLIP error of the after frame against the before frame.
    pub flip_mean: f32,
    pub flip_max: f32,
    /// Fraction of pixels whose displayed value changed at all.
    pub changed_fraction: f64,
    /// Each pass's GPU time after minus before (ms); a pass that stopped or started running
    /// counts as 0 on the side it did not run. Passes in `compiled` are left out.
    pub gpu_ms_delta: BTreeMap<String, f64>,
    /// The passes whose time on either side included compiling a new pipeline (a driver that
    /// compiles on first use, as lavapipe does): their difference would be the compiler's.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub compiled: Vec<String>,
}

/// An RGBA8 image of size `from` resampled bilinearly to `to` (texel centres aligned, edges
/// clamped): how a preview rendered small is shown at the output's size.
pub fn scale_rgba8(rgba: &[u8], from: (u32, u32), to: (u32, u32)) -> Vec<u8> {
    let (fw, fh) = (from.0.max(1) as usize, from.1.max(1) as usize);
    let (tw, th) = (to.0 as usize, to.1 as usize);
    let at = |x: usize, y: usize, c: usize| rgba.get((y * fw + x) * 4 + c).copied().unwrap_or(0) as f32;
    let mut out = vec![0u8; tw * th * 4];
    for y in 0..th {
        let v = ((y as f32 + 0.5) * fh as f32 / th as f32 - 0.5).clamp(0.0, (fh - 1) as f32);
        let (y0, fy) = (v.floor() as usize, v.fract());
        let y1 = (y0 + 1).min(fh - 1);
        for x in 0..tw {
            let u = ((x as f32 + 0.5) * fw as f32 / tw as f32 - 0.5).clamp(0.0, (fw - 1) as f32);
            let (x0, fx) = (u.floor() as usize, u.fract());
            let x1 = (x0 + 1).min(fw - 1);
            for c in 0..4 {
                let top = at(x0, y0, c) * (1.0 - fx) + at(x1, y0, c) * fx;
                let bottom = at(x0, y1, c) * (1.0 - fx) + at(x1, y1, c) * fx;
                out[(y * tw + x) * 4 + c] = (top * (1.0 - fy) + bottom * fy).round() as u8;
            }
        }
    }
    out
}

/// What showing the refined frame at each of the frame budget's scales
/// ([`crate::render::budget::SCALE_STEPS`]) costs in FLIP, the budget's model of the scale's error. `rgba` (sRGB
/// RGBA8 at `size`) is the frame, or the frame shrunk by `shrink` where errors are judged on a
/// smaller copy (the workbench's): scale s is then s / `shrink` of it, and none where that is
/// the whole. It is sampled at the small frame's pixel centres, as a render at that size samples
/// the scene, then scaled up as a preview is shown: a model of the scale's error measured on the
/// scene in view, not taken from a table. On the lakeside at 640×360 it was 5-25 % under the
/// FLIP of frames really rendered at 0.5, 0.7 and 0.9 of the size (their noise and jitter
/// fall elsewhere too).
pub fn scale_errors(rgba: &[u8], size: (u32, u32), shrink: f32) -> Vec<(f32, f64)> {
    let (w, h) = (size.0.max(1) as usize, size.1.max(1) as usize);
    crate::render::budget::SCALE_STEPS
        .iter()
        .map(|&s| {
            let of_this = s / shrink.clamp(1e-3, 1.0);
            if of_this >= 1.0 {
                return (s, 0.0);
            }
            let (sw, sh) = crate::render::budget::scaled(size, of_this);
            let (sw, sh) = (sw as usize, sh as usize);
            let mut small = vec![0u8; sw * sh * 4];
            for (y, row) in small.chunks_exact_mut(sw * 4).enumerate() {
                let from_y = (((y as f32 + 0.5) * h as f32 / sh as f32) as usize).min(h - 1);
                for (x, px) in row.chunks_exact_mut(4).enumerate() {
                    let from_x = (((x as f32 + 0.5) * w as f32 / sw as f32) as usize).min(w - 1);
                    let at = (from_y * w + from_x) * 4;
                    px.copy_from_slice(rgba.get(at..at + 4).unwrap_or(&[0; 4]));
                }
            }
            let shown = scale_rgba8(&small, (sw as u32, sh as u32), size);
            let (cmp, _) = crate::capture::golden::flip_compare(size.0, size.1, rgba, &shown, crate::capture::golden::Tolerance::default());
            (s, cmp.mean as f64)
        })
        .collect()
}

/// The difference of `after` against `before`; None when their sizes differ.
pub fn diff(before: &Snapshot, after: &Snapshot) -> Option<FrameDiff> {
    if (before.width, before.height) != (after.width, after.height) {
        return None;
    }
    let pixels = (before.rgba.len() / 4).max(1);
    let changed = before.rgba.chunks_exact(4).zip(after.rgba.chunks_exact(4)).filter(|(a, b)| a != b).count();
    let (flip_mean, flip_max) = if changed == 0 {
        (0.0, 0.0)
    } else {
        let (c, _) = super::golden::flip_compare(before.width, before.height, &before.rgba, &after.rgba, Default::default());
        (c.mean, c.max)
    };
    let mut compiled: Vec<String> = before.compiled.iter().chain(&after.compiled).cloned().collect();
    compiled.sort_unstable();
    compiled.dedup();
    let mut gpu_ms_delta = BTreeMap::new();
    for name in before.gpu_ms.keys().chain(after.gpu_ms.keys()).filter(|n| !compiled.contains(n)) {
        let (b, a) = (before.gpu_ms.get(name).copied().unwrap_or(0.0), after.gpu_ms.get(name).copied().unwrap_or(0.0));
        gpu_ms_delta.insert(name.clone(), a - b);
    }
    Some(FrameDiff { flip_mean, flip_max, changed_fraction: changed as f64 / pixels as f64, gpu_ms_delta, compiled })
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_pass_that_compiled_is_not_timed_against_one_that_did_not() {
        let snap = |ms: &[(&str, f64)], compiled: &[&str]| super::Snapshot {
            width: 2,
            height: 1,
            rgba: vec![9; 8],
            gpu_ms: ms.iter().map(|(n, m)| ((*n).to_owned(), *m)).collect(),
            compiled: compiled.iter().map(|n| (*n).to_owned()).collect(),
        };
        let d = super::diff(&snap(&[("sky", 10.0), ("clouds", 20.0)], &[]), &snap(&[("sky", 400.0), ("clouds", 25.0)], &["sky"])).expect("same size");
        assert_eq!(d.compiled, ["sky"]);
        assert_eq!(d.gpu_ms_delta.keys().collect::<Vec<_>>(), ["clouds"]);
        assert!((d.gpu_ms_delta["clouds"] - 5.0).abs() < 1e-12);
    }

    #[test]
    fn the_scale_errors_grow_as_the_frame_shrinks() {
        // Fine stripes: everything a smaller frame cannot hold.
        let (w, h) = (96u32, 54u32);
        let rgba: Vec<u8> = (0..w * h).flat_map(|i| if (i % w) % 3 == 0 { [230, 230, 230, 255] } else { [20, 20, 20, 255] }).collect();
        let e = super::scale_errors(&rgba, (w, h), 1.0);
        assert_eq!(e.len(), crate::render::budget::SCALE_STEPS.len());
        assert_eq!(e[0], (1.0, 0.0));
        assert!(e[1..].iter().all(|&(_, v)| v > 0.01), "{e:?}");
        // Judged on a copy shrunk by half: the scales down to a half are the whole copy.
        let half = super::scale_errors(&rgba, (w, h), 0.5);
        assert!(half.iter().filter(|(s, _)| *s >= 0.5).all(|&(_, v)| v == 0.0), "{half:?}");
        assert!(half.iter().filter(|(s, _)| *s < 0.5).all(|&(_, v)| v > 0.01), "{half:?}");
        let flat = vec![128u8; (w * h * 4) as usize];
        assert!(super::scale_errors(&flat, (w, h), 1.0).iter().all(|&(_, v)| v < 1e-6));
    }

    #[test]
    fn scaling_up_interpolates_between_texel_centres() {
        // Two texels, black and white, to four: the outer ones keep their texel's value (edges
        // clamp), the inner ones lie a quarter and three quarters of the way.
        let src = [0, 0, 0, 255, 200, 200, 200, 255];
        let out = super::scale_rgba8(&src, (2, 1), (4, 1));
        let red: Vec<u8> = out.chunks(4).map(|p| p[0]).collect();
        assert_eq!(red, vec![0, 50, 150, 200]);
        assert!(out.chunks(4).all(|p| p[3] == 255));
        // The same size is the identity.
        assert_eq!(super::scale_rgba8(&src, (2, 1), (2, 1)), src.to_vec());
    }
}
