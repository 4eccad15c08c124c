//! CPU-side scene data shared by the procedural generator, the glTF writer and the loader.

use glam::{Mat4, Vec2, Vec3, Vec4};

/// Interleaved vertex as the G-buffer and shadow pipelines read it (64 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    /// xyz tangent, w the bitangent sign (glTF convention).
    pub tangent: [f32; 4],
    pub uv: [f32; 2],
    /// Linear RGBA vertex colour (glTF `COLOR_0`), white where the file has none; it
    /// multiplies the base colour and its alpha.
    pub color: [f32; 4],
}

impl Default for Vertex {
    fn default() -> Self {
        Vertex { position: [0.0; 3], normal: [0.0; 3], tangent: [0.0; 4], uv: [0.0; 2], color: [1.0; 4] }
    }
}

/// Triangles with one material.
#[derive(Clone, Debug, Default)]
pub struct MeshData {
    pub name: String,
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
    pub material: usize,
    /// Whether the vertices carry their own colours (`COLOR_0`): only then are they applied.
    pub has_colors: bool,
}

/// An RGBA8 image as stored in the file (colour space decided by how a material uses it).
#[derive(Clone, Debug)]
pub struct TextureData {
    pub name: String,
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

/// How a material's alpha is used (glTF `alphaMode`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AlphaMode {
    /// Alpha ignored.
    #[default]
    Opaque,
    /// Drawn where alpha ≥ the cutoff, nothing elsewhere, in the G-buffer and the shadow maps.
    Mask,
    /// Blended over what is behind it, drawn forward after the opaque scene, back to front.
    Blend,
}

/// A texture's wrap mode on one axis (glTF sampler `wrapS` / `wrapT`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Wrap {
    Repeat,
    Clamp,
    Mirror,
}

/// How a material texture is sampled (a glTF sampler); the default is glTF's: repeat,
/// trilinear.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SamplerData {
    /// U then V.
    pub wrap: [Wrap; 2],
    pub mag_linear: bool,
    pub min_linear: bool,
    /// Between mip levels: linear, or nearest.
    pub mip_linear: bool,
    /// Whether the minified texture reads its mip chain at all (glTF's NEAREST / LINEAR
    /// minification without a mipmap mode reads the top level only).
    pub mipmaps: bool,
}

impl Default for SamplerData {
    fn default() -> Self {
        SamplerData { wrap: [Wrap::Repeat; 2], mag_linear: true, min_linear: true, mip_linear: true, mipmaps: true }
    }
}

/// The texture slots of a material, in bind-group order.
pub const TEXTURE_SLOTS: [&str; 5] = ["base colour", "normal", "metallic-roughness", "occlusion", "emissive"];

/// A glTF metallic-roughness material.
#[derive(Clone, Debug)]
pub struct MaterialData {
    pub name: String,
    pub base_color: [f32; 4],
    pub roughness: f32,
    pub metalness: f32,
    pub emissive: [f32; 3],
    pub normal_scale: f32,
    /// Texture indices into [`AssetData::textures`].
    pub base_color_tex: Option<usize>,
    pub normal_tex: Option<usize>,
    /// glTF packing: G roughness, B metalness.
    pub metallic_roughness_tex: Option<usize>,
    /// R channel ambient occlusion.
    pub occlusion_tex: Option<usize>,
    /// sRGB emissive colour, multiplying `emissive`.
    pub emissive_tex: Option<usize>,
    /// The samplers of the five textures, in [`TEXTURE_SLOTS`] order.
    pub samplers: [SamplerData; 5],
    pub alpha_mode: AlphaMode,
    /// MASK's threshold (glTF `alphaCutoff`, default 0.5).
    pub alpha_cutoff: f32,
    /// Both faces drawn (true), or back faces culled. glTF's default is false; the procedural
    /// scene's materials are double-sided.
    pub double_sided: bool,
}

impl Default for MaterialData {
    fn default() -> Self {
        MaterialData {
            name: "default".into(),
            base_color: [0.8, 0.8, 0.8, 1.0],
            roughness: 1.0,
            metalness: 1.0,
            emissive: [0.0; 3],
            normal_scale: 1.0,
            base_color_tex: None,
            normal_tex: None,
            metallic_roughness_tex: None,
            occlusion_tex: None,
            emissive_tex: None,
            samplers: [SamplerData::default(); 5],
            alpha_mode: AlphaMode::Opaque,
            alpha_cutoff: 0.5,
            double_sided: true,
        }
    }
}

/// A glTF camera: its name (the camera's, else its node's), where its node puts it, and its
/// projection (None for an orthographic one, which the renderer cannot take).
#[derive(Clone, Debug)]
pub struct CameraData {
    pub name: String,
    pub world_from_camera: glam::Mat4,
    pub yfov_rad: Option<f32>,
    pub znear: f32,
    pub zfar: Option<f32>,
}

/// What a punctual light is (KHR_lights_punctual).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    Point,
    /// Cone half-angles in radians: full intensity inside `inner`, none outside `outer`.
    Spot { inner: f32, outer: f32 },
}

/// A point or spot light from a glTF file (KHR_lights_punctual), placed by its node.
#[derive(Clone, Debug)]
pub struct LightData {
    pub name: String,
    pub kind: LightKind,
    /// Linear RGB colour.
    pub color: [f32; 3],
    /// Luminous intensity, candela.
    pub intensity_cd: f32,
    /// Where the light reaches zero, metres; None: the file gives no range.
    pub range_m: Option<f32>,
    pub position: Vec3,
    /// Where a spot light points (unit; −Z of its node).
    pub direction: Vec3,
}

/// A mesh placed in the asset's space.
#[derive(Clone, Debug)]
pub struct NodeInstance {
    pub mesh: usize,
    pub world_from_local: Mat4,
}

/// The contents of one glTF file (or one procedurally generated asset).
#[derive(Clone, Debug, Default)]
pub struct AssetData {
    pub name: String,
    /// The file's cameras, placed by their nodes (in the file's frame).
    pub cameras: Vec<CameraData>,
    /// The file's point and spot lights, placed by their nodes (in the file's frame).
    pub lights: Vec<LightData>,
    pub meshes: Vec<MeshData>,
    pub materials: Vec<MaterialData>,
    pub textures: Vec<TextureData>,
    pub nodes: Vec<NodeInstance>,
}

impl AssetData {
    /// World-space bounds of every instance.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for n in &self.nodes {
            for v in &self.meshes[n.mesh].vertices {
                let p = n.world_from_local.transform_point3(Vec3::from(v.position));
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        (lo.x <= hi.x).then_some((lo, hi))
    }

    pub fn triangle_count(&self) -> usize {
        self.nodes.iter().map(|n| self.meshes[n.mesh].indices.len() / 3).sum()
    }
}

/// Area-weighted smooth normals from the triangles.
pub fn compute_normals(vertices: &mut [Vertex], indices: &[u32]) {
    let mut acc = vec![Vec3::ZERO; vertices.len()];
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0] as usize, t[1] as usize, t[2] as usize];
        let (pa, pb, pc) = (Vec3::from(vertices[a].position), Vec3::from(vertices[b].position), Vec3::from(vertices[c].position));
        let n = (pb - pa).cross(pc - pa);
        for i in [a, b, c] {
            acc[i] += n;
        }
    }
    for (v, n) in vertices.iter_mut().zip(acc) {
        v.normal = n.try_normalize().unwrap_or(Vec3::Y).to_array();
    }
}

/// Per-vertex tangents from UV derivatives (Lengyel's method), orthogonalised against the
/// normal, with the handedness in w. Vertices without usable UVs get any perpendicular.
pub fn compute_tangents(vertices: &mut [Vertex], indices: &[u32]) {
    let mut tan = vec![Vec3::ZERO; vertices.len()];
    let mut bit = vec![Vec3::ZERO; vertices.len()];
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0] as usize, t[1] as usize, t[2] as usize];
        let p = |i: usize| Vec3::from(vertices[i].position);
        let u = |i: usize| Vec2::from(vertices[i].uv);
        let (e1, e2) = (p(b) - p(a), p(c) - p(a));
        let (d1, d2) = (u(b) - u(a), u(c) - u(a));
        let det = d1.x * d2.y - d2.x * d1.y;
        if det.abs() < 1e-12 {
            continue;
        }
        let r = 1.0 / det;
        let s = (e1 * d2.y - e2 * d1.y) * r;
        let tt = (e2 * d1.x - e1 * d2.x) * r;
        for i in [a, b, c] {
            tan[i] += s;
            bit[i] += tt;
        }
    }
    for (i, v) in vertices.iter_mut().enumerate() {
        let n = Vec3::from(v.normal);
        let t = (tan[i] - n * n.dot(tan[i])).try_normalize().unwrap_or_else(|| n.any_orthonormal_vector());
        let w = if n.cross(t).dot(bit[i]) < 0.0 { -1.0 } else { 1.0 };
        v.tangent = Vec4::from((t, w)).to_array();
    }
}
