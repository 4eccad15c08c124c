//! glTF 2.0 loading (.gltf with external or embedded buffers, and .glb) into [`AssetData`].
//! Anything the renderer cannot draw is reported with the file and the reason.

use std::path::Path;

use glam::{Mat4, Vec3};
use thiserror::Error;

use super::mesh::{compute_normals, compute_tangents, AlphaMode, AssetData, LightData, LightKind, MaterialData, MeshData, NodeInstance, SamplerData, TextureData, Vertex, Wrap};

#[derive(Debug, Error)]
#[error("{path}: {message}")]
pub struct AssetError {
    pub path: String,
    pub message: String,
}

/// Required extensions the loader implements. Any other required extension is refused.
const SUPPORTED_REQUIRED: &[&str] = &["KHR_mesh_quantization", "KHR_texture_transform", "KHR_materials_emissive_strength", "KHR_lights_punctual"];

/// Limit on node nesting, so a file whose node hierarchy loops is refused instead of recursing.
const MAX_DEPTH: usize = 64;

pub fn load_gltf(path: impl AsRef<Path>) -> Result<AssetData, AssetError> {
    let path = path.as_ref();
    // A reader panic on a malformed file becomes an error naming the file.
    std::panic::catch_unwind(|| load_inner(path)).unwrap_or_else(|_| {
        Err(AssetError { path: path.display().to_string(), message: "the glTF reader failed on this file (malformed data)".into() })
    })
}

fn load_inner(path: &Path) -> Result<AssetData, AssetError> {
    let err = |m: String| AssetError { path: path.display().to_string(), message: m };
    let bytes = std::fs::read(path).map_err(|e| err(format!("cannot read file: {e}")))?;
    // Unsupported required extensions first: their files often fail plain validation too
    // (Draco accessors have no buffer views), and the extension is the real reason.
    let raw = gltf::Gltf::from_slice_without_validation(&bytes).map_err(|e| err(describe_gltf_error(&e)))?;
    for ext in raw.document.extensions_required() {
        if !SUPPORTED_REQUIRED.contains(&ext) {
            let hint = match ext {
                "KHR_draco_mesh_compression" => {
                    " (Draco-compressed meshes; decompress first, e.g. `gltf-transform copy in.gltf out.glb`)"
                }
                "EXT_meshopt_compression" => " (meshopt-compressed buffers; decompress first)",
                "KHR_texture_basisu" => " (Basis Universal textures; convert to PNG or JPEG)",
                _ => "",
            };
            return Err(err(format!("requires glTF extension '{ext}', which Pavilion does not support{hint}")));
        }
    }
    // The crate's validation refuses every required extension; those implemented here pass.
    let mut invalid = Vec::new();
    {
        use gltf::json::validation::Validate;
        let root = raw.document.as_json();
        root.validate(root, gltf::json::Path::new, &mut |path, error| invalid.push((path(), error)));
    }
    invalid.retain(|(path, e)| {
        let implemented = path.as_str().starts_with("extensionsRequired") && matches!(e, gltf::json::validation::Error::Unsupported);
        !implemented
    });
    if !invalid.is_empty() {
        return Err(err(describe_gltf_error(&gltf::Error::Validation(invalid))));
    }
    let gltf = raw;
    let doc = &gltf.document;
    let base = path.parent();
    let buffers = gltf::import_buffers(doc, base, gltf.blob.clone()).map_err(|e| err(format!("buffer: {}", describe_gltf_error(&e))))?;
    let images = gltf::import_images(doc, base, &buffers).map_err(|e| err(format!("image: {}", describe_gltf_error(&e))))?;

    let mut asset = AssetData {
        name: path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
        ..Default::default()
    };
    for (i, img) in images.into_iter().enumerate() {
        let rgba = to_rgba8(&img).ok_or_else(|| err(format!("image {i}: unsupported pixel format {:?}", img.format)))?;
        asset.textures.push(TextureData { name: format!("image{i}"), width: img.width, height: img.height, rgba });
    }
    let tex_image = |t: gltf::texture::Texture| t.source().index();
    for m in doc.materials() {
        let pbr = m.pbr_metallic_roughness();
        let sampler = |t: Option<gltf::texture::Texture>| t.map_or_else(SamplerData::default, |t| sampler_of(&t.sampler()));
        asset.materials.push(MaterialData {
            name: m.name().map(str::to_owned).unwrap_or_else(|| format!("material{}", m.index().unwrap_or(0))),
            base_color: pbr.base_color_factor(),
            roughness: pbr.roughness_factor(),
            metalness: pbr.metallic_factor(),
            // KHR_materials_emissive_strength scales the factor past 1.
            emissive: m.emissive_factor().map(|e| e * m.emissive_strength().unwrap_or(1.0)),
            normal_scale: m.normal_texture().map_or(1.0, |n| n.scale()),
            base_color_tex: pbr.base_color_texture().map(|t| tex_image(t.texture())),
            metallic_roughness_tex: pbr.metallic_roughness_texture().map(|t| tex_image(t.texture())),
            normal_tex: m.normal_texture().map(|t| tex_image(t.texture())),
            occlusion_tex: m.occlusion_texture().map(|t| tex_image(t.texture())),
            emissive_tex: m.emissive_texture().map(|t| tex_image(t.texture())),
            samplers: [
                sampler(pbr.base_color_texture().map(|t| t.texture())),
                sampler(m.normal_texture().map(|t| t.texture())),
                sampler(pbr.metallic_roughness_texture().map(|t| t.texture())),
                sampler(m.occlusion_texture().map(|t| t.texture())),
                sampler(m.emissive_texture().map(|t| t.texture())),
            ],
            alpha_mode: match m.alpha_mode() {
                gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
                gltf::material::AlphaMode::Mask => AlphaMode::Mask,
                gltf::material::AlphaMode::Blend => AlphaMode::Blend,
            },
            alpha_cutoff: m.alpha_cutoff().unwrap_or(0.5).clamp(0.0, 1.0),
            double_sided: m.double_sided(),
        });
    }
    // The UV set and KHR_texture_transform each material's textures are read with: the base
    // colour's (else the metallic-roughness texture's); one set per material is drawn.
    let material_uv: Vec<(u32, Option<[[f32; 3]; 2]>)> = doc
        .materials()
        .map(|m| {
            let pbr = m.pbr_metallic_roughness();
            let Some(info) = pbr.base_color_texture().or_else(|| pbr.metallic_roughness_texture()) else { return (0, None) };
            let others = [m.normal_texture().map(|t| t.tex_coord()), m.occlusion_texture().map(|t| t.tex_coord()), m.emissive_texture().map(|t| t.tex_coord())];
            let set = info.texture_transform().and_then(|t| t.tex_coord()).unwrap_or(info.tex_coord());
            if others.iter().flatten().any(|&o| o != set) {
                log::warn!("{}: material '{}' reads its textures from different UV sets; all are drawn with TEXCOORD_{set}", path.display(), m.name().unwrap_or(""));
            }
            (set, info.texture_transform().map(|t| uv_matrix(t.offset(), t.rotation(), t.scale())))
        })
        .collect();
    let default_material = asset.materials.len();
    let mut needs_default = false;

    // mesh index -> the MeshData indices of its primitives
    let mut mesh_prims: Vec<Vec<usize>> = Vec::new();
    for mesh in doc.meshes() {
        let mut prims = Vec::new();
        for (pi, prim) in mesh.primitives().enumerate() {
            let where_ = format!("mesh {} '{}' primitive {pi}", mesh.index(), mesh.name().unwrap_or(""));
            let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
            let attribute = |sem: gltf::Semantic| prim.get(&sem).map(|a| read_floats(&a, &buffers).map_err(|e| err(format!("{where_}: {sem:?}: {e}"))));
            let Some(positions) = attribute(gltf::Semantic::Positions) else {
                return Err(err(format!("{where_}: has no POSITION attribute")));
            };
            let mut vertices: Vec<Vertex> =
                positions?.into_iter().map(|p| Vertex { position: [p[0], p[1], p[2]], ..Default::default() }).collect();
            if let Some(bad) = vertices.iter().position(|v| !v.position.iter().all(|c| c.is_finite())) {
                return Err(err(format!("{where_}: vertex {bad} has a non-finite position")));
            }
            let n = vertices.len();
            let mut indices: Vec<u32> = match reader.read_indices() {
                Some(ix) => ix.into_u32().collect(),
                None => (0..n as u32).collect(),
            };
            if let Some(&bad) = indices.iter().find(|&&i| i as usize >= n) {
                return Err(err(format!("{where_}: index {bad} is out of range (the primitive has {n} vertices)")));
            }
            indices = match prim.mode() {
                gltf::mesh::Mode::Triangles => {
                    indices.truncate(indices.len() / 3 * 3);
                    indices
                }
                gltf::mesh::Mode::TriangleStrip => strip_to_list(&indices),
                gltf::mesh::Mode::TriangleFan => fan_to_list(&indices),
                other => {
                    // Points and lines have no surface for a deferred renderer; skip them.
                    eprintln!("warning: {}: {where_}: {other:?} primitives are not drawn", path.display());
                    continue;
                }
            };
            let mut has_normals = false;
            if let Some(ns) = attribute(gltf::Semantic::Normals) {
                for (v, nrm) in vertices.iter_mut().zip(ns?) {
                    // Quantised normals are not unit length.
                    v.normal = Vec3::new(nrm[0], nrm[1], nrm[2]).normalize_or_zero().into();
                }
                has_normals = vertices.iter().all(|v| Vec3::from(v.normal).length_squared() > 1e-12 && v.normal.iter().all(|c| c.is_finite()));
            }
            if !has_normals {
                compute_normals(&mut vertices, &indices);
            }
            let (uv_set, uv_transform) = prim.material().index().and_then(|i| material_uv.get(i).copied()).unwrap_or((0, None));
            let uvs = attribute(gltf::Semantic::TexCoords(uv_set)).or_else(|| (uv_set != 0).then(|| attribute(gltf::Semantic::TexCoords(0))).flatten());
            if let Some(uvs) = uvs {
                for (v, uv) in vertices.iter_mut().zip(uvs?) {
                    v.uv = match uv_transform {
                        Some(m) => [m[0][0] * uv[0] + m[0][1] * uv[1] + m[0][2], m[1][0] * uv[0] + m[1][1] * uv[1] + m[1][2]],
                        None => [uv[0], uv[1]],
                    };
                }
            }
            let mut has_colors = false;
            if let Some(cs) = attribute(gltf::Semantic::Colors(0)) {
                // RGB or RGBA, float or normalised integers: linear, alpha 1 when absent.
                for (v, c) in vertices.iter_mut().zip(cs?) {
                    let ch = |k: usize| c.get(k).copied().filter(|x| x.is_finite()).unwrap_or(1.0).clamp(0.0, 1.0);
                    v.color = [ch(0), ch(1), ch(2), if c.len() > 3 { ch(3) } else { 1.0 }];
                }
                has_colors = true;
            }
            match attribute(gltf::Semantic::Tangents) {
                Some(ts) => {
                    for (v, t) in vertices.iter_mut().zip(ts?) {
                        let xyz = Vec3::new(t[0], t[1], t[2]).normalize_or_zero();
                        v.tangent = [xyz.x, xyz.y, xyz.z, if t.get(3).copied().unwrap_or(1.0) < 0.0 { -1.0 } else { 1.0 }];
                    }
                }
                None => compute_tangents(&mut vertices, &indices),
            }
            let material = prim.material().index().unwrap_or_else(|| {
                needs_default = true;
                default_material
            });
            prims.push(asset.meshes.len());
            asset.meshes.push(MeshData { name: where_, vertices, indices, material, has_colors });
        }
        mesh_prims.push(prims);
    }
    if needs_default {
        // glTF's default material: single-sided, opaque.
        asset.materials.push(MaterialData { roughness: 0.6, metalness: 0.0, double_sided: false, ..Default::default() });
    }

    let roots: Vec<gltf::Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        // No scene: draw every node that is nobody's child.
        None => {
            let children: std::collections::HashSet<usize> =
                doc.nodes().flat_map(|n| n.children().map(|c| c.index()).collect::<Vec<_>>()).collect();
            doc.nodes().filter(|n| !children.contains(&n.index())).collect()
        }
    };
    for root in roots {
        let mut out = Placed { nodes: &mut asset.nodes, cameras: &mut asset.cameras, lights: &mut asset.lights, ignored_directional: 0 };
        visit(&root, Mat4::IDENTITY, 0, &mesh_prims, &mut out).map_err(err)?;
        if out.ignored_directional > 0 {
            log::warn!("{}: {} directional light(s) not drawn: the sun (or the HDRI's light) is the scene's directional light", path.display(), out.ignored_directional);
        }
    }
    if asset.nodes.is_empty() {
        return Err(err("the file has no mesh to draw".into()));
    }
    Ok(asset)
}

/// What the node walk places: mesh instances, cameras and lights.
struct Placed<'a> {
    nodes: &'a mut Vec<NodeInstance>,
    cameras: &'a mut Vec<super::mesh::CameraData>,
    lights: &'a mut Vec<LightData>,
    ignored_directional: usize,
}

fn visit(node: &gltf::Node, parent: Mat4, depth: usize, prims: &[Vec<usize>], out: &mut Placed) -> Result<(), String> {
    if depth > MAX_DEPTH {
        return Err(format!("node {} is nested more than {MAX_DEPTH} deep (does the hierarchy loop?)", node.index()));
    }
    let local = Mat4::from_cols_array_2d(&node.transform().matrix());
    let world = parent * local;
    if !world.is_finite() {
        return Err(format!("node {} has a non-finite transform", node.index()));
    }
    if let Some(mesh) = node.mesh() {
        for &m in prims.get(mesh.index()).map(Vec::as_slice).unwrap_or(&[]) {
            out.nodes.push(NodeInstance { mesh: m, world_from_local: world });
        }
    }
    if let Some(cam) = node.camera() {
        let name = cam.name().or(node.name()).map(str::to_owned).unwrap_or_else(|| format!("camera{}", cam.index()));
        let (yfov_rad, znear, zfar) = match cam.projection() {
            gltf::camera::Projection::Perspective(p) => (Some(p.yfov()), p.znear(), p.zfar()),
            gltf::camera::Projection::Orthographic(o) => (None, o.znear(), Some(o.zfar())),
        };
        out.cameras.push(super::mesh::CameraData { name, world_from_camera: world, yfov_rad, znear, zfar });
    }
    if let Some(light) = node.light() {
        use gltf::khr_lights_punctual::Kind;
        let kind = match light.kind() {
            Kind::Directional => None,
            Kind::Point => Some(LightKind::Point),
            Kind::Spot { inner_cone_angle, outer_cone_angle } => {
                let outer = outer_cone_angle.clamp(1e-3, std::f32::consts::FRAC_PI_2);
                Some(LightKind::Spot { inner: inner_cone_angle.clamp(0.0, outer * 0.999), outer })
            }
        };
        match kind {
            None => out.ignored_directional += 1,
            Some(kind) => {
                let name = light.name().or(node.name()).map(str::to_owned).unwrap_or_else(|| format!("light{}", light.index()));
                let finite = |x: f32| x.is_finite().then_some(x);
                out.lights.push(LightData {
                    name,
                    kind,
                    color: light.color().map(|c| finite(c).unwrap_or(1.0).max(0.0)),
                    intensity_cd: finite(light.intensity()).unwrap_or(1.0).max(0.0),
                    range_m: light.range().and_then(finite).filter(|r| *r > 0.0),
                    position: world.transform_point3(Vec3::ZERO),
                    direction: world.transform_vector3(Vec3::NEG_Z).normalize_or(Vec3::NEG_Z),
                });
            }
        }
    }
    for child in node.children() {
        visit(&child, world, depth + 1, prims, out)?;
    }
    Ok(())
}

/// A glTF sampler as the renderer samples it (defaults: repeat, trilinear).
fn sampler_of(s: &gltf::texture::Sampler) -> SamplerData {
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    let wrap = |w: WrappingMode| match w {
        WrappingMode::ClampToEdge => Wrap::Clamp,
        WrappingMode::MirroredRepeat => Wrap::Mirror,
        WrappingMode::Repeat => Wrap::Repeat,
    };
    let (min_linear, mip_linear, mipmaps) = match s.min_filter() {
        Some(MinFilter::Nearest) => (false, false, false),
        Some(MinFilter::Linear) => (true, false, false),
        Some(MinFilter::NearestMipmapNearest) => (false, false, true),
        Some(MinFilter::LinearMipmapNearest) => (true, false, true),
        Some(MinFilter::NearestMipmapLinear) => (false, true, true),
        Some(MinFilter::LinearMipmapLinear) | None => (true, true, true),
    };
    SamplerData { wrap: [wrap(s.wrap_s()), wrap(s.wrap_t())], mag_linear: s.mag_filter() != Some(MagFilter::Nearest), min_linear, mip_linear, mipmaps }
}

/// KHR_texture_transform's offset · rotation · scale as the two rows of a 2×3 matrix.
fn uv_matrix(offset: [f32; 2], rotation: f32, scale: [f32; 2]) -> [[f32; 3]; 2] {
    let (s, c) = rotation.sin_cos();
    [[c * scale[0], s * scale[1], offset[0]], [-s * scale[0], c * scale[1], offset[1]]]
}

/// An accessor's elements as floats, whatever its component type: floats as they are,
/// integers as integers or, when `normalized`, mapped to [0, 1] or [-1, 1] (KHR_mesh_quantization
/// writes both). Sparse accessors are read through the glTF crate's own reader.
fn read_floats(a: &gltf::Accessor, buffers: &[gltf::buffer::Data]) -> Result<Vec<Vec<f32>>, String> {
    use gltf::accessor::DataType as D;
    let dims = a.dimensions().multiplicity();
    let size = a.data_type().size();
    let count = a.count();
    let mut out = vec![vec![0.0f32; dims]; count];
    if a.sparse().is_some() {
        return read_sparse(a, buffers, dims);
    }
    let Some(view) = a.view() else { return Ok(out) };
    let data = buffers.get(view.buffer().index()).ok_or("the accessor's buffer is missing")?;
    // Matrix columns are padded to 4 bytes; the attributes drawn here are vectors.
    let stride = view.stride().unwrap_or(dims * size);
    let start = view.offset() + a.offset();
    let end = start + stride * count.saturating_sub(1) + dims * size;
    if count > 0 && (end > view.offset() + view.length() || end > data.0.len()) {
        return Err(format!("the accessor reads past its buffer view ({end} > {})", (view.offset() + view.length()).min(data.0.len())));
    }
    let norm = a.normalized();
    for (i, v) in out.iter_mut().enumerate() {
        for (k, x) in v.iter_mut().enumerate() {
            let o = start + i * stride + k * size;
            let b = &data.0[o..o + size];
            *x = match a.data_type() {
                D::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                D::I8 if norm => (b[0] as i8 as f32 / 127.0).max(-1.0),
                D::I8 => b[0] as i8 as f32,
                D::U8 if norm => b[0] as f32 / 255.0,
                D::U8 => b[0] as f32,
                D::I16 if norm => (i16::from_le_bytes([b[0], b[1]]) as f32 / 32767.0).max(-1.0),
                D::I16 => i16::from_le_bytes([b[0], b[1]]) as f32,
                D::U16 if norm => u16::from_le_bytes([b[0], b[1]]) as f32 / 65535.0,
                D::U16 => u16::from_le_bytes([b[0], b[1]]) as f32,
                D::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
            };
        }
    }
    Ok(out)
}

fn read_sparse(a: &gltf::Accessor, buffers: &[gltf::buffer::Data], dims: usize) -> Result<Vec<Vec<f32>>, String> {
    let get = |b: gltf::Buffer| buffers.get(b.index()).map(|d| &d.0[..]);
    let bad = || "a sparse accessor that is not of floats".to_string();
    match dims {
        2 => gltf::accessor::Iter::<[f32; 2]>::new(a.clone(), get).map(|it| it.map(|v| v.to_vec()).collect()).ok_or_else(bad),
        3 => gltf::accessor::Iter::<[f32; 3]>::new(a.clone(), get).map(|it| it.map(|v| v.to_vec()).collect()).ok_or_else(bad),
        4 => gltf::accessor::Iter::<[f32; 4]>::new(a.clone(), get).map(|it| it.map(|v| v.to_vec()).collect()).ok_or_else(bad),
        _ => Err(bad()),
    }
}

fn strip_to_list(ix: &[u32]) -> Vec<u32> {
    let mut out = Vec::new();
    for i in 2..ix.len() {
        if i % 2 == 0 {
            out.extend([ix[i - 2], ix[i - 1], ix[i]]);
        } else {
            out.extend([ix[i - 1], ix[i - 2], ix[i]]);
        }
    }
    out
}

fn fan_to_list(ix: &[u32]) -> Vec<u32> {
    (2..ix.len()).flat_map(|i| [ix[0], ix[i - 1], ix[i]]).collect()
}

fn to_rgba8(img: &gltf::image::Data) -> Option<Vec<u8>> {
    use gltf::image::Format as F;
    let p = &img.pixels;
    let px = (img.width * img.height) as usize;
    let from_u16 = |i: usize| (u16::from_le_bytes([p[2 * i], p[2 * i + 1]]) >> 8) as u8;
    let from_f32 = |i: usize| {
        let v = f32::from_le_bytes([p[4 * i], p[4 * i + 1], p[4 * i + 2], p[4 * i + 3]]);
        (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
    };
    let (ch, get): (usize, Box<dyn Fn(usize) -> u8>) = match img.format {
        F::R8 => (1, Box::new(|i| p[i])),
        F::R8G8 => (2, Box::new(|i| p[i])),
        F::R8G8B8 => (3, Box::new(|i| p[i])),
        F::R8G8B8A8 => (4, Box::new(|i| p[i])),
        F::R16 => (1, Box::new(from_u16)),
        F::R16G16 => (2, Box::new(from_u16)),
        F::R16G16B16 => (3, Box::new(from_u16)),
        F::R16G16B16A16 => (4, Box::new(from_u16)),
        F::R32G32B32FLOAT => (3, Box::new(from_f32)),
        F::R32G32B32A32FLOAT => (4, Box::new(from_f32)),
    };
    let needed = px * ch * match img.format {
        F::R16 | F::R16G16 | F::R16G16B16 | F::R16G16B16A16 => 2,
        F::R32G32B32FLOAT | F::R32G32B32A32FLOAT => 4,
        _ => 1,
    };
    if p.len() < needed {
        return None;
    }
    let mut out = Vec::with_capacity(px * 4);
    for i in 0..px {
        let c = |k: usize| get(i * ch + k);
        let rgba = match ch {
            1 => [c(0), c(0), c(0), 255],
            2 => [c(0), c(0), c(0), c(1)],
            3 => [c(0), c(1), c(2), 255],
            _ => [c(0), c(1), c(2), c(3)],
        };
        out.extend(rgba);
    }
    Some(out)
}

fn describe_gltf_error(e: &gltf::Error) -> String {
    match e {
        gltf::Error::Validation(errs) => {
            let list: Vec<String> = errs.iter().take(5).map(|(p, v)| format!("{}: {v}", p.as_str())).collect();
            format!("invalid glTF: {}", list.join("; "))
        }
        other => other.to_string(),
    }
}
