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
