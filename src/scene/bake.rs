//! Texture baking for the art workflow: normal maps from height maps, and packed
//! occlusion/roughness/metalness maps (glTF's ORM layout) from the same height maps.

/// A single-channel float image in 0..1, row-major, y down.
#[derive(Clone, Debug)]
pub struct HeightMap {
    pub width: u32,
    pub height: u32,
    pub data: Vec<f32>,
}

impl HeightMap {
    pub fn new(width: u32, height: u32, f: impl Fn(f32, f32) -> f32) -> Self {
        let mut data = Vec::with_capacity((width * height) as usize);
        for y in 0..height {
            for x in 0..width {
                data.push(f((x as f32 + 0.5) / width as f32, (y as f32 + 0.5) / height as f32));
            }
        }
        HeightMap { width, height, data }
    }

    /// Reads a PNG/JPEG (any channel layout; luminance of RGB, 16-bit kept).
    pub fn from_image(img: &image::DynamicImage) -> Self {
        let g = img.to_luma32f();
        HeightMap { width: g.width(), height: g.height(), data: g.into_raw() }
    }

    /// Sample with wrap-around, so tileable inputs give tileable outputs.
    pub fn at(&self, x: i64, y: i64) -> f32 {
        let (w, h) = (self.width as i64, self.height as i64);
        self.data[(y.rem_euclid(h) * w + x.rem_euclid(w)) as usize]
    }
}

/// Tangent-space normal map (glTF / OpenGL convention: +X right, +Y up in the image, +Z out).
/// `strength` is the height range of the map in texels (default 8): larger is bumpier.
pub fn height_to_normal(h: &HeightMap, strength: f32) -> Vec<u8> {
    let mut out = Vec::with_capacity((h.width * h.height * 4) as usize);
    for y in 0..h.height as i64 {
        for x in 0..h.width as i64 {
            // Sobel gradient, y down in the image.
            let s = |dx: i64, dy: i64| h.at(x + dx, y + dy);
            let gx = (s(1, -1) + 2.0 * s(1, 0) + s(1, 1)) - (s(-1, -1) + 2.0 * s(-1, 0) + s(-1, 1));
            let gy = (s(-1, 1) + 2.0 * s(0, 1) + s(1, 1)) - (s(-1, -1) + 2.0 * s(0, -1) + s(1, -1));
            let (dx, dy) = (gx / 8.0 * strength, gy / 8.0 * strength);
            // Image up is -y, so the up-slope is +dy.
            let n = glam::Vec3::new(-dx, dy, 1.0).normalize();
            out.extend([enc(n.x), enc(n.y), enc(n.z), 255]);
        }
    }
    out
}

fn enc(v: f32) -> u8 {
    ((v * 0.5 + 0.5).clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Parameters for [`height_to_orm`].
#[derive(Clone, Copy, Debug)]
pub struct OrmParams {
    /// Roughness on the flat, mid-height parts (0-1).
    pub base_roughness: f32,
    /// How much rougher crevices and lower areas get (0-1): dirt and wear collect there.
    pub crevice_roughness: f32,
    /// Constant metalness written to B (0-1).
    pub metalness: f32,
    /// Strength of the cavity occlusion written to R (0-1).
    pub occlusion: f32,
}

impl Default for OrmParams {
    fn default() -> Self {
        OrmParams { base_roughness: 0.5, crevice_roughness: 0.35, metalness: 0.0, occlusion: 0.6 }
    }
}

/// Occlusion (R), roughness (G) and metalness (B) from a height map: cavities (points lower
/// than their 5×5 neighbourhood) become rougher and occluded, crests smoother.
pub fn height_to_orm(h: &HeightMap, p: OrmParams) -> Vec<u8> {
    let mut out = Vec::with_capacity((h.width * h.height * 4) as usize);
    for y in 0..h.height as i64 {
        for x in 0..h.width as i64 {
            let mut mean = 0.0;
            for dy in -2..=2 {
                for dx in -2..=2 {
                    mean += h.at(x + dx, y + dy);
                }
            }
            mean /= 25.0;
            let cavity = ((mean - h.at(x, y)) * 8.0).clamp(-1.0, 1.0);
            let low = 1.0 - h.at(x, y);
            let rough = (p.base_roughness + p.crevice_roughness * (0.6 * cavity.max(0.0) + 0.4 * low - 0.2)).clamp(0.02, 1.0);
            let ao = (1.0 - p.occlusion * cavity.max(0.0)).clamp(0.0, 1.0);
            out.extend([(ao * 255.0).round() as u8, (rough * 255.0).round() as u8, (p.metalness.clamp(0.0, 1.0) * 255.0).round() as u8, 255]);
        }
    }
    out
}
