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
}

impl Snapshot {
    /// The renderer's final image after the frame `report` describes.
    pub fn of(renderer: &Renderer, report: &FrameReport) -> Result<Snapshot, String> {
        let img = renderer.final_image()?;
        let gpu_ms = report.passes.iter().filter(|p| p.ran).filter_map(|p| p.gpu_ms.map(|ms| (p.name.to_owned(), ms))).collect();
        Ok(Snapshot { width: img.width, height: img.height, rgba: img.to_rgba8(), gpu_ms })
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
    /// counts as 0 on the side it did not run.
    pub gpu_ms_delta: BTreeMap<String, f64>,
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
    let mut gpu_ms_delta = BTreeMap::new();
    for name in before.gpu_ms.keys().chain(after.gpu_ms.keys()) {
        let (b, a) = (before.gpu_ms.get(name).copied().unwrap_or(0.0), after.gpu_ms.get(name).copied().unwrap_or(0.0));
        gpu_ms_delta.insert(name.clone(), a - b);
    }
    Some(FrameDiff { flip_mean, flip_max, changed_fraction: changed as f64 / pixels as f64, gpu_ms_delta })
}

#[cfg(test)]
mod tests {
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
