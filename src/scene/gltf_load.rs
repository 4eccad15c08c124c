//! glTF 2.0 loading (.gltf with external or embedded buffers, and .glb) into [`AssetData`].
//! Anything the renderer cannot draw is reported with the file and the reason.

use std::path::Path;

use glam::{Mat4, Vec3};
use thiserror::Error;

use super::mesh::{compute_normals, compute_tangents, AssetData, MaterialData, MeshData, NodeInstance, TextureData, Vertex};

#[derive(Debug, Error)]
#[error("{path}: {message}")]
pub struct AssetError {
    pub path: String,
    pub message: String,
}

/// Required extensions the loader implements. Any other required extension is refused.
const SUPPORTED_REQUIRED: &[&str] = &[];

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
    let gltf = gltf::Gltf::from_slice(&bytes).map_err(|e| err(describe_gltf_error(&e)))?;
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
        asset.materials.push(MaterialData {
            name: m.name().map(str::to_owned).unwrap_or_else(|| format!("material{}", m.index().unwrap_or(0))),
            base_color: pbr.base_color_factor(),
            roughness: pbr.roughness_factor(),
            metalness: pbr.metallic_factor(),
            emissive: m.emissive_factor(),
            normal_scale: m.normal_texture().map_or(1.0, |n| n.scale()),
            base_color_tex: pbr.base_color_texture().map(|t| tex_image(t.texture())),
            metallic_roughness_tex: pbr.metallic_roughness_texture().map(|t| tex_image(t.texture())),
            normal_tex: m.normal_texture().map(|t| tex_image(t.texture())),
            occlusion_tex: m.occlusion_texture().map(|t| tex_image(t.texture())),
        });
    }
    let default_material = asset.materials.len();
    let mut needs_default = false;

    // mesh index -> the MeshData indices of its primitives
    let mut mesh_prims: Vec<Vec<usize>> = Vec::new();
    for mesh in doc.meshes() {
        let mut prims = Vec::new();
        for (pi, prim) in mesh.primitives().enumerate() {
            let where_ = format!("mesh {} '{}' primitive {pi}", mesh.index(), mesh.name().unwrap_or(""));
            let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
            let Some(positions) = reader.read_positions() else {
                return Err(err(format!("{where_}: has no POSITION attribute")));
            };
            let mut vertices: Vec<Vertex> =
                positions.map(|p| Vertex { position: p, ..Default::default() }).collect();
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
            if let Some(ns) = reader.read_normals() {
                for (v, nrm) in vertices.iter_mut().zip(ns) {
                    v.normal = nrm;
                }
                has_normals = vertices.iter().all(|v| Vec3::from(v.normal).length_squared() > 1e-12 && v.normal.iter().all(|c| c.is_finite()));
            }
            if !has_normals {
                compute_normals(&mut vertices, &indices);
            }
            if let Some(uvs) = reader.read_tex_coords(0) {
                for (v, uv) in vertices.iter_mut().zip(uvs.into_f32()) {
                    v.uv = uv;
                }
            }
            match reader.read_tangents() {
                Some(ts) => {
                    for (v, t) in vertices.iter_mut().zip(ts) {
                        v.tangent = t;
                    }
                }
                None => compute_tangents(&mut vertices, &indices),
            }
            let material = prim.material().index().unwrap_or_else(|| {
                needs_default = true;
                default_material
            });
            prims.push(asset.meshes.len());
            asset.meshes.push(MeshData { name: where_, vertices, indices, material });
        }
        mesh_prims.push(prims);
    }
    if needs_default {
        asset.materials.push(MaterialData { roughness: 0.6, metalness: 0.0, ..Default::default() });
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
        visit(&root, Mat4::IDENTITY, 0, &mesh_prims, &mut asset.nodes).map_err(err)?;
    }
    if asset.nodes.is_empty() {
        return Err(err("the file has no mesh to draw".into()));
    }
    Ok(asset)
}

fn visit(node: &gltf::Node, parent: Mat4, depth: usize, prims: &[Vec<usize>], out: &mut Vec<NodeInstance>) -> Result<(), String> {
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
            out.push(NodeInstance { mesh: m, world_from_local: world });
        }
    }
    for child in node.children() {
        visit(&child, world, depth + 1, prims, out)?;
    }
    Ok(())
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
