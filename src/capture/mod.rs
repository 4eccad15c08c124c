//! Writing captures (PNG for display, EXR for HDR data) and comparing them with goldens.

pub mod diff;
pub mod pack;
pub mod golden;
pub mod layers;
pub mod sky_bake;

use std::path::Path;

pub use crate::util::{linear_to_srgb, write_atomic};
use crate::util::temp_sibling;

/// Encodes RGBA8 (sRGB-encoded) pixels as PNG bytes.
pub fn encode_png(width: u32, height: u32, rgba: &[u8]) -> Result<Vec<u8>, image::ImageError> {
    let mut out = Vec::new();
    image::write_buffer_with_format(
        &mut std::io::Cursor::new(&mut out),
        rgba,
        width,
        height,
        image::ExtendedColorType::Rgba8,
        image::ImageFormat::Png,
    )?;
    Ok(out)
}

pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> anyhow::Result<()> {
    let bytes = encode_png(width, height, rgba)?;
    write_atomic(path, &bytes)?;
    Ok(())
}

/// Writes linear RGBA floats as an OpenEXR file (atomically).
pub fn write_exr(path: &Path, width: u32, height: u32, rgba: &[f32]) -> anyhow::Result<()> {
    let tmp = temp_sibling(path).with_extension("exr");
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    let w = width as usize;
    exr::prelude::write_rgba_file(&tmp, w, height as usize, |x, y| {
        let i = (y * w + x) * 4;
        (rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3])
    })
    .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    std::fs::rename(&tmp, path)?;
    Ok(())
}

/// Reads the first RGBA layer of an EXR file as (width, height, floats).
pub fn read_exr(path: &Path) -> anyhow::Result<(u32, u32, Vec<f32>)> {
    use exr::prelude::*;
    let image = read_first_rgba_layer_from_file(
        path,
        |res, _| (res.width(), vec![0f32; res.width() * res.height() * 4]),
        |(w, data), pos, (r, g, b, a): (f32, f32, f32, f32)| {
            let i = (pos.y() * *w + pos.x()) * 4;
            data[i..i + 4].copy_from_slice(&[r, g, b, a]);
        },
    )
    .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let size = image.layer_data.size;
    Ok((size.width() as u32, size.height() as u32, image.layer_data.channel_data.pixels.1))
}
