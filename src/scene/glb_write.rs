//! Writes [`AssetData`] as a binary glTF 2.0 file (.glb) with embedded PNG textures, so the
//! project's procedural assets go through the same loader as any third-party file.

use std::io::Cursor;
use std::path::Path;

use glam::Vec3;
use serde_json::{json, Value};

use super::mesh::AssetData;

/// Encodes the asset as GLB bytes.
pub fn to_glb(asset: &AssetData) -> Result<Vec<u8>, String> {
    let mut bin: Vec<u8> = Vec::new();
    let mut views: Vec<Value> = Vec::new();
    let mut accessors: Vec<Value> = Vec::new();
    let mut push_view = |bin: &mut Vec<u8>, data: &[u8], target: Option<u32>| -> usize {
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let mut v = json!({ "buffer": 0, "byteOffset": bin.len(), "byteLength": data.len() });
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        bin.extend_from_slice(data);
        views.push(v);
        views.len() - 1
    };

    let mut images = Vec::new();
    for t in &asset.textures {
        let mut png = Vec::new();
        image::write_buffer_with_format(
            &mut Cursor::new(&mut png),
            &t.rgba,
            t.width,
            t.height,
            image::ExtendedColorType::Rgba8,
            image::ImageFormat::Png,
        )
        .map_err(|e| format!("texture '{}': {e}", t.name))?;
        let view = push_view(&mut bin, &png, None);
        images.push(json!({ "bufferView": view, "mimeType": "image/png", "name": t.name }));
    }

    let mut meshes = Vec::new();
    for m in &asset.meshes {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for v in &m.vertices {
            lo = lo.min(Vec3::from(v.position));
            hi = hi.max(Vec3::from(v.position));
        }
        let n = m.vertices.len();
        let attr = |bin: &mut Vec<u8>, push: &mut dyn FnMut(&mut Vec<u8>, &[u8], Option<u32>) -> usize, data: Vec<f32>| push(bin, bytemuck::cast_slice(&data), Some(34962));
        let pos = attr(&mut bin, &mut push_view, m.vertices.iter().flat_map(|v| v.position).collect());
        let nrm = attr(&mut bin, &mut push_view, m.vertices.iter().flat_map(|v| v.normal).collect());
        let tan = attr(&mut bin, &mut push_view, m.vertices.iter().flat_map(|v| v.tangent).collect());
        let uv = attr(&mut bin, &mut push_view, m.vertices.iter().flat_map(|v| v.uv).collect());
        let idx = push_view(&mut bin, bytemuck::cast_slice(&m.indices), Some(34963));
        let base = accessors.len();
        accessors.push(json!({ "bufferView": pos, "componentType": 5126, "count": n, "type": "VEC3", "min": lo.to_array(), "max": hi.to_array() }));
        accessors.push(json!({ "bufferView": nrm, "componentType": 5126, "count": n, "type": "VEC3" }));
        accessors.push(json!({ "bufferView": tan, "componentType": 5126, "count": n, "type": "VEC4" }));
        accessors.push(json!({ "bufferView": uv, "componentType": 5126, "count": n, "type": "VEC2" }));
        accessors.push(json!({ "bufferView": idx, "componentType": 5125, "count": m.indices.len(), "type": "SCALAR" }));
        meshes.push(json!({
            "name": m.name,
            "primitives": [{
                "attributes": { "POSITION": base, "NORMAL": base + 1, "TANGENT": base + 2, "TEXCOORD_0": base + 3 },
                "indices": base + 4,
                "material": m.material,
            }]
        }));
    }

    let materials: Vec<Value> = asset
        .materials
        .iter()
        .map(|m| {
            let mut pbr = json!({
                "baseColorFactor": m.base_color,
                "roughnessFactor": m.roughness,
                "metallicFactor": m.metalness,
            });
            if let Some(t) = m.base_color_tex {
                pbr["baseColorTexture"] = json!({ "index": t });
            }
            if let Some(t) = m.metallic_roughness_tex {
                pbr["metallicRoughnessTexture"] = json!({ "index": t });
            }
            let mut v = json!({ "name": m.name, "pbrMetallicRoughness": pbr, "emissiveFactor": m.emissive });
            if let Some(t) = m.normal_tex {
                v["normalTexture"] = json!({ "index": t, "scale": m.normal_scale });
            }
            if let Some(t) = m.occlusion_tex {
                v["occlusionTexture"] = json!({ "index": t });
            }
            if let Some(t) = m.emissive_tex {
                v["emissiveTexture"] = json!({ "index": t });
            }
            if m.double_sided {
                v["doubleSided"] = json!(true);
            }
            match m.alpha_mode {
                super::mesh::AlphaMode::Opaque => {}
                super::mesh::AlphaMode::Mask => {
                    v["alphaMode"] = json!("MASK");
                    v["alphaCutoff"] = json!(m.alpha_cutoff);
                }
                super::mesh::AlphaMode::Blend => v["alphaMode"] = json!("BLEND"),
            }
            v
        })
        .collect();
    let textures: Vec<Value> = (0..asset.textures.len()).map(|i| json!({ "source": i, "sampler": 0 })).collect();
    let nodes: Vec<Value> = asset
        .nodes
        .iter()
        .map(|n| json!({ "mesh": n.mesh, "matrix": n.world_from_local.to_cols_array() }))
        .collect();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let doc = json!({
        "asset": { "version": "2.0", "generator": "pavilion bake" },
        "scene": 0,
        "scenes": [{ "name": asset.name, "nodes": (0..nodes.len()).collect::<Vec<_>>() }],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "textures": textures,
        "images": images,
        "samplers": [{ "magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497 }],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{ "byteLength": bin.len() }],
    });
    let mut json_bytes = serde_json::to_vec(&doc).map_err(|e| e.to_string())?;
    while json_bytes.len() % 4 != 0 {
        json_bytes.push(b' ');
    }
    let total = 12 + 8 + json_bytes.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_bytes.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json_bytes);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    Ok(out)
}

/// Writes the asset atomically (temporary file, then rename).
pub fn write_glb(asset: &AssetData, path: &Path) -> Result<(), String> {
    let bytes = to_glb(asset)?;
    crate::util::write_atomic(path, &bytes).map_err(|e| format!("{}: {e}", path.display()))
}
