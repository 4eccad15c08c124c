//! Layered EXR for compositing: one file with the final HDR image as R, G, B, A, the linear view
//! depth as Z, and each tap as its own layer (`gbuffer.normal.R` ...), the way Nuke, Blender
//! and OpenEXR's tools read layers. Half floats where the values fit, full floats for depth;
//! ZIP compression; the exposure, the camera and the preset in the header.

use std::path::Path;

use anyhow::{Context, Result};
use exr::prelude::*;

use crate::render::taps::TapImage;

/// What the header says about the frame.
pub struct FrameInfo<'a> {
    pub preset: &'a str,
    pub ev100: f32,
    pub camera_position: [f32; 3],
    pub camera_target: [f32; 3],
    pub fov_deg: f32,
    pub near_m: f32,
    pub far_m: f32,
}

/// Written where no surface is: far beyond anything (as Blender does), but finite.
pub const Z_NOTHING: f32 = 1e10;

/// Linear view depth in metres from the reverse-Z depth buffer of a perspective camera
/// (1 at `near`, 0 at `far`: d = n (f - z) / (z (f - n))).
pub fn linear_depth(d: f32, near: f32, far: f32) -> f32 {
    if d <= 0.0 {
        return Z_NOTHING;
    }
    near * far / (d * (far - near) + near)
}

/// Whether every value survives as a half float (finite and within its range).
fn fits_half(values: &[f32]) -> bool {
    values.iter().all(|v| v.is_finite() && v.abs() <= 65504.0)
}

fn channel(name: &str, values: Vec<f32>, full: bool) -> AnyChannel<FlatSamples> {
    if full || !fits_half(&values) {
        AnyChannel::new(name, FlatSamples::F32(values))
    } else {
        AnyChannel::new(name, FlatSamples::F16(values.into_iter().map(f16::from_f32).collect()))
    }
}

/// The four channels of an RGBA image named `prefix.R` ... (bare R, G, B, A without a prefix).
fn rgba_channels(prefix: &str, rgba: &[f32], full: bool, out: &mut Vec<AnyChannel<FlatSamples>>) {
    for (i, c) in ["R", "G", "B", "A"].iter().enumerate() {
        let name = if prefix.is_empty() { (*c).to_owned() } else { format!("{prefix}.{c}") };
        out.push(channel(&name, rgba.chunks_exact(4).map(|p| p[i]).collect(), full));
    }
}

/// Writes `path` atomically: `hdr` as the main layer, `depth` (the reverse-Z buffer) as Z in
/// metres, and every tap of the frame's size as a layer of its name. Returns the taps left out
/// because their size differs (a single-part EXR has one size).
pub fn write(path: &Path, hdr: &TapImage, depth: Option<&TapImage>, taps: &[TapImage], info: &FrameInfo) -> Result<Vec<String>> {
    let (w, h) = (hdr.width as usize, hdr.height as usize);
    let mut channels = Vec::new();
    rgba_channels("", &hdr.rgba, false, &mut channels);
    if let Some(d) = depth.filter(|d| (d.width, d.height) == (hdr.width, hdr.height)) {
        let z = d.rgba.chunks_exact(4).map(|p| linear_depth(p[0], info.near_m, info.far_m)).collect();
        channels.push(channel("Z", z, true));
    }
    let mut left_out = Vec::new();
    for t in taps {
        if (t.width, t.height) != (hdr.width, hdr.height) {
            left_out.push(format!("{} ({}x{})", t.name, t.width, t.height));
            continue;
        }
        // Depth-like taps keep their precision.
        let full = matches!(t.kind, crate::render::taps::TapKind::Depth { .. } | crate::render::taps::TapKind::ShadowDepth);
        rgba_channels(&t.name, &t.rgba, full, &mut channels);
    }
    let encoding = Encoding { compression: Compression::ZIP16, blocks: Blocks::ScanLines, line_order: LineOrder::Increasing };
    let layer = Layer::new((w, h), LayerAttributes::default(), encoding, AnyChannels::sort(SmallVec::from_vec(channels)));
    let mut layer = layer;
    layer.attributes.software_name = Some(Text::from(concat!("pavilion ", env!("CARGO_PKG_VERSION"))));
    let mut image = Image::from_layer(layer);
    let other = &mut image.attributes.other;
    let v3 = |v: [f32; 3]| AttributeValue::FloatVec3((v[0], v[1], v[2]));
    other.insert(Text::from("ev100"), AttributeValue::F32(info.ev100));
    other.insert(Text::from("preset"), AttributeValue::Text(Text::from(info.preset)));
    other.insert(Text::from("cameraPosition"), v3(info.camera_position));
    other.insert(Text::from("cameraTarget"), v3(info.camera_target));
    other.insert(Text::from("cameraFovDeg"), AttributeValue::F32(info.fov_deg));
    other.insert(Text::from("nearClip"), AttributeValue::F32(info.near_m));
    other.insert(Text::from("farClip"), AttributeValue::F32(info.far_m));
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = path.with_extension("layers.tmp.exr");
    image.write().to_file(&tmp).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("renaming into {}", path.display()))?;
    Ok(left_out)
}

#[cfg(test)]
mod tests {
    #[test]
    fn depth_is_linear_in_metres() {
        let (n, f) = (0.1f32, 4000.0f32);
        for z in [0.1f32, 1.0, 37.5, 3999.0] {
            let d = n * (f - z) / (z * (f - n));
            assert!((super::linear_depth(d, n, f) - z).abs() < 1e-3 * z, "{z}");
        }
        assert_eq!(super::linear_depth(0.0, n, f), super::Z_NOTHING);
    }
}
