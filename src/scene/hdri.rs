//! HDRI environments: lat-long (equirectangular) maps read from Radiance `.hdr` or OpenEXR
//! (every compression the `exr` crate decodes, DWAA and DWAB included), and what the renderer
//! needs to know about them before the GPU sees them — the brightest region as a directional
//! light (with the map it leaves behind), and the light the rest of the map gives.
//!
//! Directions follow the map's own frame: the centre of the image (u = 0.5) lies towards -Z,
//! u = 0.75 towards +X, the top row at the zenith (+Y). `passes.sky.hdri.rotation_deg` turns
//! the map about +Y in the world.

use std::path::{Path, PathBuf};

use glam::Vec3;

use super::AssetError;

/// Pixels above this are clamped when a map is read (an Inf in a file stays finite).
pub const MAX_VALUE: f32 = 1.0e9;

/// A directional light found in a map: its brightest region.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapLight {
    /// Towards the light, in the map's frame.
    pub dir: Vec3,
    /// What the region adds above its surroundings, integrated over its solid angle: map
    /// units × sr (lux on a surface facing it at `intensity` 1), linear RGB.
    pub rgb_sr: Vec3,
    /// The region's solid angle, sr, and its angular radius about `dir`, radians.
    pub solid_angle_sr: f32,
    pub radius_rad: f32,
    pub pixels: usize,
}

/// A lat-long map, read and analysed.
#[derive(Clone, Debug)]
pub struct HdriMap {
    pub path: PathBuf,
    pub width: u32,
    pub height: u32,
    /// Linear RGB, rows from the zenith down, every value finite and in [0, MAX_VALUE].
    pub pixels: Vec<[f32; 3]>,
    /// The brightest region as a light, when the map has a distinct one.
    pub light: Option<MapLight>,
    /// The map with that region filled from its surroundings: the image-based light when the
    /// region is the directional light.
    pub without_light: Option<Vec<[f32; 3]>>,
    /// Irradiance of an upward-facing surface from the whole map and from the map without
    /// its light, map units × sr.
    pub horizontal_irradiance: f32,
    pub horizontal_irradiance_without_light: f32,
    /// Pixels that were NaN, negative or above MAX_VALUE in the file.
    pub repaired: usize,
}

/// Direction of texel centre (x, y) of a `w`×`h` map, in the map's frame.
pub fn texel_dir(x: f32, y: f32, w: u32, h: u32) -> Vec3 {
    let (u, v) = ((x + 0.5) / w as f32, (y + 0.5) / h as f32);
    dir_of_uv(u, v)
}

/// Direction of map coordinates (u, v) in [0, 1]², in the map's frame.
pub fn dir_of_uv(u: f32, v: f32) -> Vec3 {
    let theta = v * std::f32::consts::PI;
    let phi = (u - 0.5) * std::f32::consts::TAU;
    Vec3::new(theta.sin() * phi.sin(), theta.cos(), -theta.sin() * phi.cos())
}

/// Map coordinates (u, v) of a direction in the map's frame.
pub fn uv_of_dir(d: Vec3) -> (f32, f32) {
    let d = d.normalize_or(Vec3::Y);
    let u = 0.5 + d.x.atan2(-d.z) / std::f32::consts::TAU;
    let v = d.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI;
    (u.rem_euclid(1.0), v)
}

/// A direction of the map's frame in the world, for `rotation_deg`.
pub fn to_world(d: Vec3, rotation_deg: f32) -> Vec3 {
    glam::Quat::from_rotation_y(rotation_deg.to_radians()) * d
}

/// Solid angle of one texel in row `y` of a `w`×`h` map, sr.
pub fn texel_solid_angle(y: u32, w: u32, h: u32) -> f32 {
    let (t0, t1) = (y as f32 / h as f32 * std::f32::consts::PI, (y + 1) as f32 / h as f32 * std::f32::consts::PI);
    std::f32::consts::TAU / w as f32 * (t0.cos() - t1.cos())
}

fn luminance(c: [f32; 3]) -> f32 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

impl HdriMap {
    /// Reads a map and finds its light.
    pub fn load(path: &Path) -> Result<HdriMap, AssetError> {
        let err = |m: String| AssetError { path: path.display().to_string(), message: m };
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        let (width, height, raw) = match ext.as_str() {
            "exr" => read_exr(path).map_err(err)?,
            "hdr" | "pic" => read_hdr(path).map_err(err)?,
            _ => return Err(err("an HDRI must be a Radiance .hdr or an OpenEXR .exr lat-long map".into())),
        };
        HdriMap::from_pixels(path, width, height, raw).map_err(err)
    }

    /// A map from linear RGB rows (zenith first); repairs non-finite values and analyses it.
    pub fn from_pixels(path: &Path, width: u32, height: u32, raw: Vec<[f32; 3]>) -> Result<HdriMap, String> {
        if width < 2 || height < 1 || raw.len() != (width * height) as usize {
            return Err(format!("a {width}×{height} image with {} pixels is not a map", raw.len()));
        }
        if width.abs_diff(2 * height) > width / 8 {
            log::warn!("{}: {width}×{height} is not 2:1; read as a lat-long map anyway", path.display());
        }
        let mut repaired = 0;
        let pixels: Vec<[f32; 3]> = raw
            .into_iter()
            .map(|c| {
                let ok = c.iter().all(|x| x.is_finite() && *x >= 0.0 && *x <= MAX_VALUE);
                if !ok {
                    repaired += 1;
                }
                c.map(|x| if x.is_nan() { 0.0 } else { x.clamp(0.0, MAX_VALUE) })
            })
            .collect();
        if repaired > 0 {
            log::warn!("{}: {repaired} pixels were NaN, negative or infinite; read as 0 or {MAX_VALUE:e}", path.display());
        }
        let mut map = HdriMap {
            path: path.to_path_buf(),
            width,
            height,
            pixels,
            light: None,
            without_light: None,
            horizontal_irradiance: 0.0,
            horizontal_irradiance_without_light: 0.0,
            repaired,
        };
        map.horizontal_irradiance = map.irradiance_up(&map.pixels);
        if let Some((light, filled)) = map.extract_light() {
            map.horizontal_irradiance_without_light = map.irradiance_up(&filled);
            map.light = Some(light);
            map.without_light = Some(filled);
        } else {
            map.horizontal_irradiance_without_light = map.horizontal_irradiance;
        }
        Ok(map)
    }

    /// ∫ L cos θ dω over the upper hemisphere of `pixels` (map units × sr).
    pub fn irradiance_up(&self, pixels: &[[f32; 3]]) -> f32 {
        let (w, h) = (self.width, self.height);
        let mut e = 0.0f64;
        for y in 0..h {
            let cos = texel_dir(0.0, y as f32, w, h).y;
            if cos <= 0.0 {
                continue;
            }
            let omega = texel_solid_angle(y, w, h) as f64;
            let row: f64 = pixels[(y * w) as usize..((y + 1) * w) as usize].iter().map(|&c| luminance(c) as f64).sum();
            e += row * omega * cos as f64;
        }
        e as f32
    }

    /// The brightest region as a light: the texel of highest luminance (averaged with its
    /// neighbours, so a lone hot pixel does not win), grown over the texels brighter than a
    /// quarter of it, up to 15° away. The region must stand out — 20 times the map's median —
    /// or the map has no distinct light (an overcast sky). What it adds above its surroundings
    /// (the ring of texels around it) is the light; the map keeps the surroundings' value there.
    fn extract_light(&self) -> Option<(MapLight, Vec<[f32; 3]>)> {
        let (w, h) = (self.width as usize, self.height as usize);
        let lum: Vec<f32> = self.pixels.iter().map(|&c| luminance(c)).collect();
        let at = |x: isize, y: isize| -> f32 {
            let y = y.clamp(0, h as isize - 1) as usize;
            lum[y * w + x.rem_euclid(w as isize) as usize]
        };
        let mut peak = (0usize, 0usize, -1.0f32);
        for y in 0..h {
            for x in 0..w {
                if lum[y * w + x] <= peak.2 * 0.25 {
                    continue;
                }
                let (xi, yi) = (x as isize, y as isize);
                let s: f32 = (-1..=1).flat_map(|dy| (-1..=1).map(move |dx| (dx, dy))).map(|(dx, dy)| at(xi + dx, yi + dy)).sum::<f32>() / 9.0;
                if s > peak.2 {
                    peak = (x, y, s);
                }
            }
        }
        let mut sorted = lum.clone();
        let mid = sorted.len() / 2;
        let median = *sorted.select_nth_unstable_by(mid, f32::total_cmp).1;
        if peak.2 <= 0.0 || peak.2 < 20.0 * median.max(1e-6) {
            return None;
        }
        let threshold = peak.2 * 0.25;
        let peak_dir = texel_dir(peak.0 as f32, peak.1 as f32, self.width, self.height);
        let max_cos = 15f32.to_radians().cos();
        let mut region = vec![false; w * h];
        let mut stack = vec![(peak.0, peak.1)];
        region[peak.1 * w + peak.0] = true;
        let mut members = Vec::new();
        while let Some((x, y)) = stack.pop() {
            members.push((x, y));
            let neighbours = [(x as isize - 1, y as isize), (x as isize + 1, y as isize), (x as isize, y as isize - 1), (x as isize, y as isize + 1)];
            for (nx, ny) in neighbours {
                if ny < 0 || ny >= h as isize {
                    continue;
                }
                let (nx, ny) = (nx.rem_euclid(w as isize) as usize, ny as usize);
                let i = ny * w + nx;
                if region[i] || lum[i] <= threshold {
                    continue;
                }
                if texel_dir(nx as f32, ny as f32, self.width, self.height).dot(peak_dir) < max_cos {
                    continue;
                }
                region[i] = true;
                stack.push((nx, ny));
            }
        }
        // The surroundings: the texels bordering the region (two texels out).
        let (mut ring, mut ring_w) = (Vec3::ZERO, 0.0f32);
        for &(x, y) in &members {
            for dy in -2isize..=2 {
                for dx in -2isize..=2 {
                    let ny = y as isize + dy;
                    if ny < 0 || ny >= h as isize {
                        continue;
                    }
                    let i = ny as usize * w + (x as isize + dx).rem_euclid(w as isize) as usize;
                    if !region[i] {
                        ring += Vec3::from(self.pixels[i]);
                        ring_w += 1.0;
                    }
                }
            }
        }
        let fill = if ring_w > 0.0 { ring / ring_w } else { Vec3::ZERO };
        let (mut rgb_sr, mut weighted_dir, mut solid) = (Vec3::ZERO, Vec3::ZERO, 0.0f32);
        let mut filled = self.pixels.clone();
        for &(x, y) in &members {
            let omega = texel_solid_angle(y as u32, self.width, self.height);
            let c = Vec3::from(self.pixels[y * w + x]);
            let excess = (c - fill).max(Vec3::ZERO);
            rgb_sr += excess * omega;
            weighted_dir += texel_dir(x as f32, y as f32, self.width, self.height) * luminance(excess.into()) * omega;
            solid += omega;
            filled[y * w + x] = c.min(fill).into();
        }
        let dir = weighted_dir.try_normalize()?;
        let radius = members.iter().map(|&(x, y)| texel_dir(x as f32, y as f32, self.width, self.height).dot(dir).clamp(-1.0, 1.0).acos()).fold(0.0f32, f32::max);
        Some((MapLight { dir, rgb_sr, solid_angle_sr: solid, radius_rad: radius, pixels: members.len() }, filled))
    }
}

impl HdriMap {
    /// One paragraph on the map and its light as `p` uses them (for `render` and the workbench).
    pub fn describe(&self, p: &crate::settings::passes::HdriParams) -> String {
        use crate::settings::passes::HdriLight;
        let mut s = format!("hdri: {} ({}×{})", self.path.display(), self.width, self.height);
        if self.repaired > 0 {
            s += &format!(", {} non-finite or negative pixels repaired", self.repaired);
        }
        match (&self.light, p.light) {
            (Some(l), HdriLight::Extract) => {
                let d = to_world(l.dir, p.rotation_deg);
                let e = l.rgb_sr * p.intensity;
                s += &format!(
                    "; light extracted: elevation {:.1} deg, azimuth {:.1} deg in the map, {:.4} lux ({:.3} {:.3} {:.3}), {:.2} deg radius over {} texels; the rest of the map gives {:.4} lux on the ground",
                    d.y.clamp(-1.0, 1.0).asin().to_degrees(),
                    l.dir.x.atan2(-l.dir.z).to_degrees(),
                    luminance(e.into()),
                    e.x / e.max_element().max(1e-9),
                    e.y / e.max_element().max(1e-9),
                    e.z / e.max_element().max(1e-9),
                    l.radius_rad.to_degrees(),
                    l.pixels,
                    self.horizontal_irradiance_without_light * p.intensity
                );
            }
            (None, HdriLight::Extract) => s += &format!("; no distinct light in the map (nothing 20× brighter than its median): no directional light; the map gives {:.0} lux on the ground", self.horizontal_irradiance * p.intensity),
            (_, mode) => s += &format!("; light: {mode:?}; the map gives {:.0} lux on the ground", self.horizontal_irradiance * p.intensity),
        }
        s
    }
}

/// Reads the first RGB(A) layer of an OpenEXR file as linear RGB rows.
fn read_exr(path: &Path) -> Result<(u32, u32, Vec<[f32; 3]>), String> {
    use exr::prelude::*;
    let image = read_first_rgba_layer_from_file(
        path,
        |size: Vec2<usize>, _: &RgbaChannels| (size.0, vec![[0f32; 3]; size.0 * size.1]),
        |(w, px): &mut (usize, Vec<[f32; 3]>), pos: Vec2<usize>, (r, g, b, _a): (f32, f32, f32, f32)| {
            px[pos.1 * *w + pos.0] = [r, g, b];
        },
    )
    .map_err(|e| match e {
        exr::error::Error::NotSupported(what) => format!("this OpenEXR file uses what the reader does not support ({what}); re-encode it with `exrmaketiled -z zip IN.exr OUT.exr` (Debian's openexr) or `oiiotool IN.exr --compression zip -o OUT.exr`"),
        other => format!("cannot read the OpenEXR map: {other} (an HDRI needs R, G and B channels)"),
    })?;
    let size = image.layer_data.size;
    Ok((size.0 as u32, size.1 as u32, image.layer_data.channel_data.pixels.1))
}

/// Reads a Radiance RGBE file as linear RGB rows.
fn read_hdr(path: &Path) -> Result<(u32, u32, Vec<[f32; 3]>), String> {
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read file: {e}"))?;
    let decoder = image::codecs::hdr::HdrDecoder::new(std::io::BufReader::new(file)).map_err(|e| format!("not a Radiance HDR file: {e}"))?;
    let img = image::DynamicImage::from_decoder(decoder).map_err(|e| format!("cannot decode the Radiance HDR file: {e}"))?;
    let rgb = img.into_rgb32f();
    let (w, h) = rgb.dimensions();
    Ok((w, h, rgb.pixels().map(|p| p.0).collect()))
}

/// Writes linear RGB rows as a ZIP-compressed, full-float OpenEXR file (atomically).
pub fn write_exr(path: &Path, width: u32, height: u32, pixels: &[[f32; 3]], attributes: &[(&str, String)]) -> Result<(), String> {
    use exr::prelude::*;
    let (w, h) = (width as usize, height as usize);
    let channels = SpecificChannels::rgb(|p: Vec2<usize>| {
        let c = pixels[p.1 * w + p.0];
        (c[0], c[1], c[2])
    });
    let mut layer = Layer::new((w, h), LayerAttributes::named("sky"), Encoding::SMALL_LOSSLESS, channels);
    for (k, v) in attributes {
        match *k {
            // OpenEXR's standard attributes have fields of their own.
            "software" => layer.attributes.software_name = Some(Text::from(v.as_str())),
            "comments" => layer.attributes.comments = Some(Text::from(v.as_str())),
            _ => {
                layer.attributes.other.insert(Text::from(*k), AttributeValue::Text(Text::from(v.as_str())));
            }
        }
    }
    layer.encoding.compression = Compression::ZIP16;
    let image = Image::from_layer(layer);
    let tmp = path.with_extension("exr.tmp");
    image.write().to_file(&tmp).map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// The 2×2 box-filtered half of a lat-long map (u wraps).
pub fn downsample(w: u32, h: u32, px: &[[f32; 3]]) -> (u32, u32, Vec<[f32; 3]>) {
    let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
    let mut out = Vec::with_capacity((nw * nh) as usize);
    for y in 0..nh {
        for x in 0..nw {
            let mut s = [0f32; 3];
            let mut n = 0.0;
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let (sx, sy) = ((2 * x + dx) % w, (2 * y + dy).min(h - 1));
                let c = px[(sy * w + sx) as usize];
                (0..3).for_each(|i| s[i] += c[i]);
                n += 1.0;
            }
            out.push(s.map(|v| v / n));
        }
    }
    (nw, nh, out)
}
