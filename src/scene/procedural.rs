//! The project's own assets, generated in code and baked to glTF by `pavilion bake assets`:
//! a double-eaved pavilion on stilts with a causeway, a rocky island, rocks and the sea plane.
//! Textures come from procedural height maps through the same bakers artists use.

use std::f32::consts::{PI, TAU};

use glam::{Mat4, Vec2, Vec3};

use super::bake::{height_to_normal, height_to_orm, HeightMap, OrmParams};
use super::mesh::{compute_tangents, AssetData, MaterialData, MeshData, NodeInstance, TextureData, Vertex};
use super::noise::{fbm2, fbm3, hash3, value2};

/// Texture size of the tiling material textures.
const TEX: u32 = 256;

/// The island's centre in world space (metres, XZ); the pavilion stands at the origin.
pub const ISLAND_CENTER: Vec2 = Vec2::new(-8.0, -55.0);

/// Triangle soup builder; every triangle is oriented to face along a hint direction.
#[derive(Default)]
struct Builder {
    v: Vec<Vertex>,
    i: Vec<u32>,
}

impl Builder {
    fn vert(&mut self, p: Vec3, n: Vec3, uv: Vec2) -> u32 {
        self.v.push(Vertex { position: p.to_array(), normal: n.to_array(), tangent: [1.0, 0.0, 0.0, 1.0], uv: uv.to_array(), ..Default::default() });
        self.v.len() as u32 - 1
    }

    fn tri_facing(&mut self, a: u32, b: u32, c: u32, hint: Vec3) {
        let p = |k: u32| Vec3::from(self.v[k as usize].position);
        let n = (p(b) - p(a)).cross(p(c) - p(a));
        if n.dot(hint) >= 0.0 { self.i.extend([a, b, c]) } else { self.i.extend([a, c, b]) }
    }

    /// A flat quad (corners in order around it) facing `n`.
    fn quad(&mut self, p: [Vec3; 4], n: Vec3, uv: [Vec2; 4]) {
        let k: Vec<u32> = (0..4).map(|j| self.vert(p[j], n, uv[j])).collect();
        self.tri_facing(k[0], k[1], k[2], n);
        self.tri_facing(k[0], k[2], k[3], n);
    }

    /// Axis-aligned box; UVs in metres times `uv_scale`.
    fn cuboid(&mut self, c: Vec3, h: Vec3, uv_scale: f32) {
        for axis in 0..3 {
            for s in [-1.0f32, 1.0] {
                let mut n = Vec3::ZERO;
                n[axis] = s;
                let (ua, va) = ((axis + 1) % 3, (axis + 2) % 3);
                let mut pts = [Vec3::ZERO; 4];
                let mut uvs = [Vec2::ZERO; 4];
                for (j, (a, b)) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].into_iter().enumerate() {
                    let mut p = c + n * h;
                    p[ua] += a * h[ua];
                    p[va] += b * h[va];
                    pts[j] = p;
                    uvs[j] = Vec2::new(p[ua], p[va]) * uv_scale;
                }
                self.quad(pts, n, uvs);
            }
        }
    }

    /// Vertical frustum from `base` up `height`, radii `r0` (bottom) to `r1` (top), capped.
    fn cylinder(&mut self, base: Vec3, r0: f32, r1: f32, height: f32, seg: usize, uv_scale: f32) {
        let ring = |s: &mut Builder, y: f32, r: f32, v: f32| -> Vec<u32> {
            (0..=seg)
                .map(|k| {
                    let a = k as f32 / seg as f32 * TAU;
                    let d = Vec3::new(a.cos(), 0.0, a.sin());
                    let slope = (r0 - r1) / height.max(1e-6);
                    let n = (d + Vec3::Y * slope).normalize();
                    s.vert(base + d * r + Vec3::Y * y, n, Vec2::new(k as f32 / seg as f32 * TAU * r0.max(r1) * uv_scale, v))
                })
                .collect()
        };
        let lo = ring(self, 0.0, r0, 0.0);
        let hi = ring(self, height, r1, height * uv_scale);
        for k in 0..seg {
            let mid = base + Vec3::Y * height * 0.5;
            let out = Vec3::from(self.v[lo[k] as usize].position) - mid;
            let hint = Vec3::new(out.x, 0.0, out.z);
            self.tri_facing(lo[k], lo[k + 1], hi[k + 1], hint);
            self.tri_facing(lo[k], hi[k + 1], hi[k], hint);
        }
        for (y, r, n) in [(0.0, r0, -Vec3::Y), (height, r1, Vec3::Y)] {
            if r <= 1e-4 {
                continue;
            }
            let c = self.vert(base + Vec3::Y * y, n, Vec2::ZERO);
            let rim: Vec<u32> = (0..=seg)
                .map(|k| {
                    let a = k as f32 / seg as f32 * TAU;
                    let p = base + Vec3::new(a.cos() * r, y, a.sin() * r);
                    self.vert(p, n, Vec2::new(a.cos(), a.sin()) * r * uv_scale)
                })
                .collect();
            for k in 0..seg {
                self.tri_facing(c, rim[k], rim[k + 1], n);
            }
        }
    }

    /// A regular grid of `nu`×`nv` cells from `f(u, v) -> (position, uv)`, triangles facing
    /// `hint(position)`, smooth normals.
    fn grid(&mut self, nu: usize, nv: usize, f: impl Fn(f32, f32) -> (Vec3, Vec2), hint: impl Fn(Vec3) -> Vec3) {
        let start = self.v.len() as u32;
        let istart = self.i.len();
        for j in 0..=nv {
            for k in 0..=nu {
                let (p, uv) = f(k as f32 / nu as f32, j as f32 / nv as f32);
                self.vert(p, Vec3::Y, uv);
            }
        }
        let id = |k: usize, j: usize| start + (j * (nu + 1) + k) as u32;
        for j in 0..nv {
            for k in 0..nu {
                let (a, b, c, d) = (id(k, j), id(k + 1, j), id(k + 1, j + 1), id(k, j + 1));
                let centre = Vec3::from(self.v[a as usize].position);
                let h = hint(centre);
                self.tri_facing(a, b, c, h);
                self.tri_facing(a, c, d, h);
            }
        }
        smooth_normals(&mut self.v, &self.i[istart..], start as usize);
    }

    /// A tube along a polyline (for roof ridges).
    fn tube(&mut self, pts: &[Vec3], r: f32, sides: usize) {
        if pts.len() < 2 {
            return;
        }
        let start = self.v.len() as u32;
        let istart = self.i.len();
        for (j, &p) in pts.iter().enumerate() {
            let t = if j + 1 < pts.len() { pts[j + 1] - p } else { p - pts[j - 1] }.normalize_or(Vec3::Y);
            let side = t.cross(Vec3::Y).try_normalize().unwrap_or(Vec3::X);
            let up = side.cross(t);
            for k in 0..=sides {
                let a = k as f32 / sides as f32 * TAU;
                let d = side * a.cos() + up * a.sin();
                self.vert(p + d * r, d, Vec2::new(k as f32 / sides as f32, j as f32 * 0.5));
            }
        }
        let row = (sides + 1) as u32;
        for j in 0..pts.len() as u32 - 1 {
            for k in 0..sides as u32 {
                let a = start + j * row + k;
                let (b, c, d) = (a + 1, a + row + 1, a + row);
                let hint = Vec3::from(self.v[a as usize].normal);
                self.tri_facing(a, b, c, hint);
                self.tri_facing(a, c, d, hint);
            }
        }
        smooth_normals(&mut self.v, &self.i[istart..], start as usize);
    }

    fn finish(mut self, name: &str, material: usize) -> MeshData {
        compute_tangents(&mut self.v, &self.i);
        MeshData { name: name.to_owned(), vertices: self.v, indices: self.i, material, has_colors: false }
    }
}

fn smooth_normals(v: &mut [Vertex], idx: &[u32], start: usize) {
    let mut acc = vec![Vec3::ZERO; v.len() - start];
    for t in idx.chunks_exact(3) {
        let p = |k: u32| Vec3::from(v[k as usize].position);
        let n = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
        for &k in t {
            acc[k as usize - start] += n;
        }
    }
    for (i, n) in acc.into_iter().enumerate() {
        v[start + i].normal = n.try_normalize().unwrap_or(Vec3::Y).to_array();
    }
}

/// Material slots of the pavilion asset.
struct Mat;
impl Mat {
    const ROOF: usize = 0;
    const LACQUER: usize = 1;
    const BEAM: usize = 2;
    const MARBLE: usize = 3;
    const GOLD: usize = 4;
    const RAFTER: usize = 5;
}

/// A textured material from a height map and an albedo function of (u, v, height).
fn textured(
    asset: &mut AssetData,
    name: &str,
    height: HeightMap,
    albedo: impl Fn(f32, f32, f32) -> [f32; 3],
    normal_strength: f32,
    orm: OrmParams,
) -> MaterialData {
    let (w, h) = (height.width, height.height);
    let mut rgba = Vec::with_capacity((w * h * 4) as usize);
    for y in 0..h {
        for x in 0..w {
            let (u, v) = ((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
            let c = albedo(u, v, height.data[(y * w + x) as usize]);
            rgba.extend(c.map(|l| (crate::util::linear_to_srgb(l.clamp(0.0, 1.0)) * 255.0).round() as u8));
            rgba.push(255);
        }
    }
    let base = asset.textures.len();
    asset.textures.push(TextureData { name: format!("{name}_albedo"), width: w, height: h, rgba });
    asset.textures.push(TextureData { name: format!("{name}_normal"), width: w, height: h, rgba: height_to_normal(&height, normal_strength) });
    asset.textures.push(TextureData { name: format!("{name}_orm"), width: w, height: h, rgba: height_to_orm(&height, orm) });
    MaterialData {
        name: name.to_owned(),
        base_color: [1.0; 4],
        roughness: 1.0,
        metalness: 1.0,
        base_color_tex: Some(base),
        normal_tex: Some(base + 1),
        metallic_roughness_tex: Some(base + 2),
        occlusion_tex: Some(base + 2),
        ..Default::default()
    }
}

fn mix3(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t]
}

fn scale3(a: [f32; 3], s: f32) -> [f32; 3] {
    a.map(|c| c * s)
}

fn pavilion_materials(asset: &mut AssetData) {
    // Roof tiles: rows of convex tiles running down the slope (image x across, y down the slope).
    let tiles = HeightMap::new(TEX, TEX, |u, v| {
        let across = (u * 8.0).fract();
        let ridge = (across * PI).sin().powf(0.6);
        let course = (v * 8.0).fract();
        ridge * (0.75 + 0.25 * course) + 0.08 * fbm2(u, v, 8, 4, 11)
    });
    let m = textured(asset, "roof_tiles", tiles, |u, v, h| {
        let tile = hash3((u * 8.0) as i32, (v * 8.0) as i32, 0, 3);
        scale3([0.16, 0.17, 0.19], 0.8 + 0.35 * tile + 0.3 * h)
    }, 10.0, OrmParams { base_roughness: 0.5, crevice_roughness: 0.45, metalness: 0.0, occlusion: 0.8 });
    asset.materials.push(m);

    // Red lacquered wood: glossy, with fine grain along v.
    let grain = HeightMap::new(TEX, TEX, |u, v| {
        let g = value2(u * 64.0, v * 4.0 + 3.0 * fbm2(u, v, 4, 3, 5), 0, 7);
        0.5 + 0.3 * g + 0.2 * fbm2(u, v, 16, 3, 9)
    });
    let m = textured(asset, "red_lacquer", grain, |_, _, h| scale3([0.42, 0.045, 0.03], 0.85 + 0.3 * h),
        1.5, OrmParams { base_roughness: 0.22, crevice_roughness: 0.35, metalness: 0.0, occlusion: 0.2 });
    asset.materials.push(m);

    // Painted beams: teal ground with gold bands (after Qing-style decorative painting).
    let paint = HeightMap::new(TEX, TEX, |u, v| 0.5 + 0.5 * fbm2(u, v, 16, 4, 21));
    let m = textured(asset, "painted_beam", paint, |u, v, h| {
        let band = ((v * 4.0).fract() - 0.5).abs() < 0.06 || ((u * 2.0).fract() - 0.5).abs() < 0.03;
        if band { [0.55, 0.38, 0.1] } else { mix3([0.03, 0.16, 0.18], [0.05, 0.1, 0.22], (u * 4.0).fract().round() * 0.6 + 0.2 * h) }
    }, 1.0, OrmParams { base_roughness: 0.55, crevice_roughness: 0.3, metalness: 0.0, occlusion: 0.3 });
    asset.materials.push(m);

    // White marble slabs with joints and faint veins.
    let slabs = HeightMap::new(TEX, TEX, |u, v| {
        let (fu, fv) = ((u * 4.0).fract(), (v * 4.0).fract());
        let joint = (fu.min(1.0 - fu).min(fv.min(1.0 - fv)) * 40.0).min(1.0);
        joint * (0.85 + 0.15 * fbm2(u, v, 8, 5, 31))
    });
    let m = textured(asset, "white_marble", slabs, |u, v, h| {
        let vein = (fbm2(u, v, 4, 5, 41) * 12.0).sin().abs().powf(8.0);
        scale3(mix3([0.72, 0.7, 0.66], [0.52, 0.52, 0.52], vein * 0.6), 0.8 + 0.2 * h)
    }, 6.0, OrmParams { base_roughness: 0.45, crevice_roughness: 0.5, metalness: 0.0, occlusion: 0.7 });
    asset.materials.push(m);

    // Gilded finial: a metal, no textures, fairly smooth.
    asset.materials.push(MaterialData {
        name: "gold".into(),
        base_color: [1.0, 0.77, 0.34, 1.0],
        roughness: 0.28,
        metalness: 1.0,
        ..Default::default()
    });

    // Rafters under the eaves: dark, rough wood.
    let rafter = HeightMap::new(TEX, TEX, |u, v| {
        let board = (u * 16.0).fract();
        (board * 30.0).min(1.0).min((1.0 - board) * 30.0) * (0.8 + 0.2 * fbm2(u, v, 8, 3, 51))
    });
    let m = textured(asset, "rafter_wood", rafter, |_, _, h| scale3([0.16, 0.07, 0.035], 0.8 + 0.3 * h),
        4.0, OrmParams { base_roughness: 0.7, crevice_roughness: 0.25, metalness: 0.0, occlusion: 0.7 });
    asset.materials.push(m);
}

/// One square, concave, upturned roof (庑殿/攒尖 style eaves). Heights in metres.
struct Roof {
    eave_half: f32,
    top_half: f32,
    eave_y: f32,
    top_y: f32,
    /// How far the corners rise at the eave (m).
    upturn: f32,
    /// How far the corners reach out beyond the square eave, as a fraction.
    flare: f32,
    thickness: f32,
}

impl Roof {
    fn point(&self, theta: f32, u: f32) -> Vec3 {
        let (c, s) = (theta.cos(), theta.sin());
        let m = c.abs().max(s.abs());
        let q = Vec2::new(c / m, s / m);
        let corner = q.x.abs().min(q.y.abs());
        let half = self.top_half + (self.eave_half - self.top_half) * u;
        let xz = q * half * (1.0 + self.flare * u * u * corner.powi(2));
        let y = self.eave_y + (self.top_y - self.eave_y) * (1.0 - u).powf(1.7) + self.upturn * u.powi(3) * corner.powi(4);
        Vec3::new(xz.x, y, xz.y)
    }

    fn build(&self, top: &mut Builder, under: &mut Builder, ridges: &mut Builder) {
        let (around, radial) = (160, 14);
        let slant = (self.eave_half - self.top_half).hypot(self.top_y - self.eave_y);
        let perim = 8.0 * self.eave_half;
        top.grid(around, radial, |a, u| {
            let p = self.point(a * TAU, u);
            (p, Vec2::new(a * perim / 1.6, u * slant / 1.6))
        }, |_| Vec3::Y);
        let t = self.thickness;
        under.grid(around, radial, |a, u| {
            let p = self.point(a * TAU, u) - Vec3::Y * t;
            (p, Vec2::new(a * perim / 2.0, u * slant / 2.0))
        }, |_| -Vec3::Y);
        // Eave fascia joining the two surfaces.
        under.grid(around, 1, |a, k| {
            let p = self.point(a * TAU, 1.0) - Vec3::Y * t * k;
            (p, Vec2::new(a * perim / 2.0, k * t))
        }, |p| Vec3::new(p.x, 0.0, p.z));
        // Hip ridges along the four corners, ending in a raised tip.
        for k in 0..4 {
            let theta = PI / 4.0 + k as f32 * PI / 2.0;
            let pts: Vec<Vec3> = (0..=16).map(|j| self.point(theta, j as f32 / 16.0) + Vec3::Y * 0.08).collect();
            ridges.tube(&pts, 0.11, 8);
        }
    }
}

/// The pavilion (亭) on stilts with its causeway, as one asset.
pub fn pavilion() -> AssetData {
    let mut asset = AssetData { name: "pavilion".into(), ..Default::default() };
    pavilion_materials(&mut asset);
    let (mut roof, mut lacquer, mut beam, mut marble, mut gold, mut rafter) =
        (Builder::default(), Builder::default(), Builder::default(), Builder::default(), Builder::default(), Builder::default());

    // Platform on stone stilts standing in the water.
    let deck_y = 1.2;
    marble.cuboid(Vec3::new(0.0, deck_y - 0.2, 0.0), Vec3::new(4.4, 0.2, 4.4), 0.25);
    for ix in 0..4 {
        for iz in 0..4 {
            let p = Vec3::new(-3.6 + ix as f32 * 2.4, -3.0, -3.6 + iz as f32 * 2.4);
            marble.cylinder(p, 0.28, 0.24, deck_y - 0.4 + 3.0, 12, 0.5);
        }
    }
    // Balustrade: posts and a rail around the deck, open towards the causeway (-Z).
    for side in 0..4 {
        let dir = [Vec3::X, Vec3::Z, -Vec3::X, -Vec3::Z][side];
        let along = Vec3::Y.cross(dir);
        for k in 0..=8 {
            let t = -4.2 + k as f32 * 1.05;
            if side == 3 && t.abs() < 1.4 {
                continue;
            }
            marble.cuboid(dir * 4.2 + along * t + Vec3::Y * (deck_y + 0.45), Vec3::new(0.09, 0.45, 0.09), 0.25);
        }
        for (a, b) in if side == 3 { vec![(-4.2, -1.4), (1.4, 4.2)] } else { vec![(-4.2, 4.2)] } {
            let c = dir * 4.2 + along * ((a + b) / 2.0) + Vec3::Y * (deck_y + 0.82);
            let half = along.abs() * ((b - a) / 2.0) + dir.abs() * 0.07 + Vec3::Y * 0.05;
            marble.cuboid(c, half, 0.25);
        }
    }
    // Twelve outer columns and four inner ones, red lacquer on marble bases.
    let col_top = 4.45;
    for k in 0..12 {
        let side = k / 3;
        let t = -3.4 + (k % 3) as f32 * 2.2667;
        let p = match side {
            0 => Vec3::new(t, 0.0, -3.4),
            1 => Vec3::new(3.4, 0.0, t),
            2 => Vec3::new(-t, 0.0, 3.4),
            _ => Vec3::new(-3.4, 0.0, -t),
        } + Vec3::Y * deck_y;
        marble.cylinder(p, 0.3, 0.26, 0.18, 12, 0.5);
        lacquer.cylinder(p + Vec3::Y * 0.18, 0.17, 0.16, col_top - deck_y - 0.18, 14, 0.5);
    }
    for (x, z) in [(-1.9, -1.9), (1.9, -1.9), (1.9, 1.9), (-1.9, 1.9)] {
        lacquer.cylinder(Vec3::new(x, deck_y, z), 0.16, 0.15, 6.1 - deck_y, 14, 0.5);
    }
    // Painted lintels on the column ring, and the drum between the two eaves.
    for side in 0..4 {
        let dir = [Vec3::X, Vec3::Z, -Vec3::X, -Vec3::Z][side];
        let along = Vec3::Y.cross(dir).abs();
        beam.cuboid(dir * 3.4 + Vec3::Y * (col_top + 0.1), along * 3.62 + dir.abs() * 0.14 + Vec3::Y * 0.22, 0.5);
        beam.cuboid(dir * 3.4 + Vec3::Y * (col_top - 0.35), along * 3.5 + dir.abs() * 0.1 + Vec3::Y * 0.08, 0.5);
        beam.cuboid(dir * 1.9 + Vec3::Y * 6.05, along * 2.0 + dir.abs() * 0.12 + Vec3::Y * 0.18, 0.5);
    }
    lacquer.cuboid(Vec3::new(0.0, 6.7, 0.0), Vec3::new(1.95, 0.75, 1.95), 0.5);
    beam.cuboid(Vec3::new(0.0, 7.45, 0.0), Vec3::new(2.15, 0.12, 2.15), 0.5);

    // Two eaves: the lower one over the colonnade, the upper one crowning the drum.
    Roof { eave_half: 5.3, top_half: 2.1, eave_y: 4.95, top_y: 6.45, upturn: 0.75, flare: 0.16, thickness: 0.16 }
        .build(&mut roof, &mut rafter, &mut beam);
    Roof { eave_half: 3.5, top_half: 0.22, eave_y: 7.65, top_y: 10.0, upturn: 0.6, flare: 0.18, thickness: 0.14 }
        .build(&mut roof, &mut rafter, &mut beam);
    // Gilded finial (宝顶).
    gold.cylinder(Vec3::new(0.0, 9.9, 0.0), 0.32, 0.2, 0.25, 16, 1.0);
    gold.grid(24, 12, |a, v| {
        let (th, ph) = (a * TAU, v * PI);
        let d = Vec3::new(th.cos() * ph.sin(), -ph.cos(), th.sin() * ph.sin());
        (Vec3::new(0.0, 10.45, 0.0) + d * 0.3, Vec2::new(a, v))
    }, |p| p - Vec3::new(0.0, 10.45, 0.0));
    gold.cylinder(Vec3::new(0.0, 10.7, 0.0), 0.12, 0.0, 0.55, 16, 1.0);

    // Causeway to the island shore (-Z), on piers.
    let len = 17.0;
    marble.cuboid(Vec3::new(0.0, deck_y - 0.25, -4.4 - len / 2.0), Vec3::new(1.3, 0.15, len / 2.0), 0.25);
    for s in [-1.0f32, 1.0] {
        marble.cuboid(Vec3::new(s * 1.22, deck_y - 0.02, -4.4 - len / 2.0), Vec3::new(0.08, 0.1, len / 2.0), 0.25);
    }
    for k in 0..6 {
        let z = -6.0 - k as f32 * 3.0;
        marble.cuboid(Vec3::new(0.0, -1.5, z), Vec3::new(1.0, 2.6 - 0.25 + deck_y / 2.0 - 0.7, 0.35), 0.25);
    }

    let parts = [
        (roof, "roof", Mat::ROOF),
        (lacquer, "columns", Mat::LACQUER),
        (beam, "beams", Mat::BEAM),
        (marble, "platform", Mat::MARBLE),
        (gold, "finial", Mat::GOLD),
        (rafter, "eaves", Mat::RAFTER),
    ];
    for (b, name, mat) in parts {
        asset.nodes.push(NodeInstance { mesh: asset.meshes.len(), world_from_local: Mat4::IDENTITY });
        asset.meshes.push(b.finish(name, mat));
    }
    asset
}

/// Terrain height in metres above the water at world (x, z).
pub fn island_height(x: f32, z: f32) -> f32 {
    let d = Vec2::new(x, z) - ISLAND_CENTER;
    let ang = d.y.atan2(d.x);
    let radius = 36.0 + 7.0 * (fbm2(ang / TAU + 0.5, 0.3, 6, 3, 61) - 0.5) * 2.0;
    let s = 1.0 - d.length() / radius;
    let n = fbm2(x / 120.0 + 0.5, z / 120.0 + 0.5, 6, 5, 71);
    if s < 0.0 {
        (-0.3 + s * 30.0).max(-6.0)
    } else {
        let hills = 21.0 * s.powf(1.3) * (0.65 + 0.7 * n);
        let crag = 4.0 * (s * 2.0).min(1.0) * (fbm2(x / 40.0 + 0.5, z / 40.0 + 0.5, 4, 4, 81) - 0.4).max(0.0);
        -0.3 + hills + crag
    }
}

/// The rocky island: one textured terrain grid.
pub fn island() -> AssetData {
    let mut asset = AssetData { name: "island".into(), ..Default::default() };
    let span = 200.0;
    let origin = ISLAND_CENTER - Vec2::splat(span / 2.0);
    let to_world = |u: f32, v: f32| origin + Vec2::new(u, v) * span;
    let n = 512;
    // Texture from the terrain itself: sand and wet sand at the shore, grass, and rock where steep.
    let slope = |x: f32, z: f32| {
        let e = 0.8;
        let gx = island_height(x + e, z) - island_height(x - e, z);
        let gz = island_height(x, z + e) - island_height(x, z - e);
        (gx * gx + gz * gz).sqrt() / (2.0 * e)
    };
    let detail = HeightMap::new(n, n, |u, v| {
        let w = to_world(u, v);
        let h = island_height(w.x, w.y);
        let rocky = (slope(w.x, w.y) - 0.55).clamp(0.0, 1.0);
        (0.5 + 0.5 * h / 20.0).clamp(0.0, 1.0) * 0.2 + fbm2(u, v, 64, 3, 91) * (0.4 + 0.6 * rocky)
    });
    let albedo_of = |u: f32, v: f32, hd: f32| {
        let w = to_world(u, v);
        let h = island_height(w.x, w.y);
        let s = slope(w.x, w.y);
        let grass_mix = fbm2(u, v, 32, 3, 95);
        let sand = [0.52, 0.46, 0.34];
        let wet = [0.26, 0.22, 0.16];
        let grass = mix3([0.09, 0.16, 0.04], [0.2, 0.22, 0.07], grass_mix);
        let rock = scale3([0.3, 0.28, 0.26], 0.7 + 0.6 * hd);
        let mut c = if h < 0.15 { wet } else if h < 1.2 { mix3(wet, sand, ((h - 0.15) / 0.5).min(1.0)) } else { mix3(sand, grass, ((h - 1.2) / 0.8).min(1.0)) };
        c = mix3(c, rock, ((s - 0.6) * 2.5).clamp(0.0, 1.0));
        c
    };
    let mut m = textured(&mut asset, "island_ground", detail.clone(), albedo_of, 3.0,
        OrmParams { base_roughness: 0.85, crevice_roughness: 0.1, metalness: 0.0, occlusion: 0.5 });
    // Wet sand at the waterline is smoother: rewrite roughness there.
    if let Some(orm) = asset.textures.get_mut(m.metallic_roughness_tex.unwrap_or(usize::MAX)) {
        for y in 0..n {
            for x in 0..n {
                let w = to_world((x as f32 + 0.5) / n as f32, (y as f32 + 0.5) / n as f32);
                let h = island_height(w.x, w.y);
                let wetness = (1.0 - (h / 0.6)).clamp(0.0, 1.0);
                let k = ((y * n + x) * 4 + 1) as usize;
                let r = orm.rgba[k] as f32 / 255.0;
                orm.rgba[k] = ((r + (0.3 - r) * wetness) * 255.0).round() as u8;
            }
        }
    }
    m.name = "island_ground".into();
    asset.materials.push(m);
    let mut b = Builder::default();
    b.grid(180, 180, |u, v| {
        let w = to_world(u, v);
        (Vec3::new(w.x, island_height(w.x, w.y), w.y), Vec2::new(u, v))
    }, |_| Vec3::Y);
    asset.nodes.push(NodeInstance { mesh: 0, world_from_local: Mat4::IDENTITY });
    asset.meshes.push(b.finish("terrain", 0));
    asset
}

/// A few weathered rocks on the shore and in the shallows.
pub fn rocks() -> AssetData {
    let mut asset = AssetData { name: "rocks".into(), ..Default::default() };
    let stone = HeightMap::new(TEX, TEX, |u, v| fbm2(u, v, 8, 6, 101));
    let m = textured(&mut asset, "rock", stone, |u, v, h| {
        scale3(mix3([0.32, 0.3, 0.27], [0.22, 0.22, 0.2], fbm2(u, v, 4, 3, 103)), 0.7 + 0.5 * h)
    }, 8.0, OrmParams { base_roughness: 0.8, crevice_roughness: 0.2, metalness: 0.0, occlusion: 0.7 });
    asset.materials.push(m);
    let placements = [
        (Vec3::new(6.5, 0.0, 3.0), 1.3, 1),
        (Vec3::new(-6.0, 0.0, -6.5), 1.8, 2),
        (Vec3::new(4.0, 0.0, -19.0), 2.4, 3),
        (Vec3::new(-4.5, 0.0, -21.0), 1.6, 4),
        (Vec3::new(9.0, 0.0, -23.0), 3.2, 5),
        (Vec3::new(-14.0, 0.0, -18.5), 2.8, 6),
        (Vec3::new(12.0, 0.0, 8.5), 0.9, 7),
    ];
    for (k, (p, size, seed)) in placements.into_iter().enumerate() {
        let ground = island_height(p.x, p.z).max(-1.5);
        let centre = Vec3::new(p.x, ground + size * 0.25, p.z);
        let mut b = Builder::default();
        b.grid(32, 16, |a, v| {
            let (th, ph) = (a * TAU, v * PI);
            let d = Vec3::new(th.cos() * ph.sin(), -ph.cos(), th.sin() * ph.sin());
            let bump = fbm3(d.x * 1.7 + seed as f32, d.y * 1.7, d.z * 1.7, 4, seed);
            let squash = Vec3::new(1.0, 0.62, 0.85);
            (centre + d * squash * size * (0.7 + 0.6 * bump), Vec2::new(a * 3.0, v * 1.5) * size)
        }, |q| q - centre);
        asset.nodes.push(NodeInstance { mesh: k, world_from_local: Mat4::IDENTITY });
        asset.meshes.push(b.finish(&format!("rock{k}"), 0));
    }
    asset
}

/// The still-water plane at sea level, reaching the horizon. Replaced by the FFT ocean where
/// a preset enables it.
pub fn sea() -> AssetData {
    let mut asset = AssetData { name: "sea".into(), ..Default::default() };
    let ripples = HeightMap::new(TEX, TEX, |u, v| fbm2(u, v, 8, 5, 111));
    let m = textured(&mut asset, "still_water", ripples, |_, _, _| [0.012, 0.03, 0.035], 1.2,
        OrmParams { base_roughness: 0.06, crevice_roughness: 0.04, metalness: 0.0, occlusion: 0.0 });
    asset.materials.push(m);
    let mut b = Builder::default();
    // Concentric rings: fine near the pavilion, coarse far out, to 4 km.
    b.grid(64, 48, |a, v| {
        let r = 0.5 + 4000.0 * v.powi(3);
        let th = a * TAU;
        let p = Vec3::new(r * th.cos(), 0.0, r * th.sin());
        (p, Vec2::new(p.x, p.z) / 6.0)
    }, |_| Vec3::Y);
    asset.nodes.push(NodeInstance { mesh: 0, world_from_local: Mat4::IDENTITY });
    asset.meshes.push(b.finish("sea", 0));
    asset
}

/// Material test spheres: a row of dielectrics and a row of gold, roughness 0 to 1 left to
/// right, on a grey floor. Used by the test presets to show the BRDF's roughness response.
pub fn spheres() -> AssetData {
    let mut asset = AssetData { name: "spheres".into(), ..Default::default() };
    let mut b_floor = Builder::default();
    b_floor.quad(
        [Vec3::new(-8.0, 0.0, -5.0), Vec3::new(8.0, 0.0, -5.0), Vec3::new(8.0, 0.0, 5.0), Vec3::new(-8.0, 0.0, 5.0)],
        Vec3::Y,
        [Vec2::new(0.0, 0.0), Vec2::new(4.0, 0.0), Vec2::new(4.0, 2.5), Vec2::new(0.0, 2.5)],
    );
    asset.materials.push(MaterialData { name: "floor".into(), base_color: [0.18, 0.18, 0.18, 1.0], roughness: 0.8, metalness: 0.0, ..Default::default() });
    asset.nodes.push(NodeInstance { mesh: 0, world_from_local: Mat4::IDENTITY });
    asset.meshes.push(b_floor.finish("floor", 0));
    for row in 0..2 {
        for k in 0..5 {
            let roughness = k as f32 / 4.0;
            let (name, color, metal) = if row == 0 {
                (format!("plastic_r{k}"), [0.6, 0.08, 0.05, 1.0], 0.0)
            } else {
                (format!("gold_r{k}"), [1.0, 0.77, 0.34, 1.0], 1.0)
            };
            asset.materials.push(MaterialData { name, base_color: color, roughness, metalness: metal, ..Default::default() });
            let centre = Vec3::new(-6.0 + k as f32 * 3.0, 1.0, -1.5 + row as f32 * 3.0);
            let mut b = Builder::default();
            b.grid(48, 24, |a, v| {
                let (th, ph) = (a * TAU, v * PI);
                (centre + Vec3::new(th.cos() * ph.sin(), -ph.cos(), th.sin() * ph.sin()), Vec2::new(a, v))
            }, |q| q - centre);
            asset.nodes.push(NodeInstance { mesh: asset.meshes.len(), world_from_local: Mat4::IDENTITY });
            let mat = asset.materials.len() - 1;
            asset.meshes.push(b.finish(&format!("sphere_{row}_{k}"), mat));
        }
    }
    asset
}

/// A checkered board 4 m wide and 3 m tall standing in the water (its foot 5 cm below the
/// mean level), its broad faces towards ±Z: half-metre squares of white and charcoal, for
/// measuring the water's mirror image against the board itself.
pub fn mirror_board() -> AssetData {
    let mut asset = AssetData { name: "mirror_board".into(), ..Default::default() };
    let flat = HeightMap::new(TEX, TEX, |_, _| 0.0);
    // One texture tile is a metre (uv in metres): 2 × 2 squares of half a metre.
    let checker = |u: f32, v: f32, _| if ((u * 2.0).floor() + (v * 2.0).floor()) as i32 % 2 == 0 { [0.8; 3] } else { [0.04; 3] };
    let m = textured(&mut asset, "checker", flat, checker, 0.0, OrmParams { base_roughness: 0.6, crevice_roughness: 0.6, metalness: 0.0, occlusion: 0.0 });
    asset.materials.push(m);
    let mut b = Builder::default();
    b.cuboid(Vec3::new(0.0, 1.475, 0.0), Vec3::new(2.0, 1.525, 0.1), 1.0);
    asset.nodes.push(NodeInstance { mesh: 0, world_from_local: Mat4::IDENTITY });
    asset.meshes.push(b.finish("board", 0));
    asset
}

/// Every procedural asset with its file name under `scenes/assets/`.
pub fn all() -> Vec<(&'static str, AssetData)> {
    vec![
        ("pavilion.glb", pavilion()),
        ("island.glb", island()),
        ("rocks.glb", rocks()),
        ("sea.glb", sea()),
        ("spheres.glb", spheres()),
        ("mirror_board.glb", mirror_board()),
    ]
}
