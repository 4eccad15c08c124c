//! The glTF loader: the project's own baked assets, third-party samples from Debian's
//! assimp-testmodels, and files it must refuse with a clear reason.

mod common;

use std::path::{Path, PathBuf};

use pavilion::scene::gltf_load::load_gltf;

const SAMPLES: &str = "/usr/share/assimp/models/glTF2";

fn sample(rel: &str) -> PathBuf {
    let p = Path::new(SAMPLES).join(rel);
    assert!(p.exists(), "{} is missing: install Debian's assimp-testmodels package (.ci/run does)", p.display());
    p
}

#[test]
fn reads_third_party_samples() {
    for rel in [
        "BoxTextured-glTF-Binary/BoxTextured.glb",
        "BoxTextured-glTF/BoxTextured.gltf",
        "BoxTextured-glTF-Embedded/BoxTextured.gltf",
        "2CylinderEngine-glTF-Binary/2CylinderEngine.glb",
        "ClearCoat-glTF/ClearCoatTest.gltf",
        "cameras/Cameras.gltf",
        "textureTransform/TextureTransformTest.gltf",
        "simple_skin/simple_skin.gltf",
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_05.gltf",
        "BoxTextured-glTF-pbrSpecularGlossiness/BoxTextured.gltf",
    ] {
        let a = load_gltf(sample(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
        assert!(a.triangle_count() > 0, "{rel}: no triangles");
        for m in &a.meshes {
            assert!(m.vertices.iter().all(|v| v.position.iter().chain(&v.normal).chain(&v.tangent).all(|c| c.is_finite())), "{rel}: non-finite vertex");
            let n = m.vertices.len() as u32;
            assert!(m.indices.iter().all(|&i| i < n));
        }
    }
    let boxed = load_gltf(sample("BoxTextured-glTF-Binary/BoxTextured.glb")).expect("box");
    assert_eq!(boxed.textures.len(), 1);
    assert!(boxed.materials[0].base_color_tex.is_some(), "the box's texture reaches its material");
    let engine = load_gltf(sample("2CylinderEngine-glTF-Binary/2CylinderEngine.glb")).expect("engine");
    assert!(engine.nodes.len() > 20, "the engine's node hierarchy is flattened into instances");
}

fn refused(rel: &str) -> String {
    match load_gltf(sample(rel)) {
        Ok(_) => panic!("{rel} loaded but must be refused"),
        Err(e) => {
            let text = e.to_string();
            assert!(text.starts_with(&sample(rel).display().to_string()), "error names the file: {text}");
            text
        }
    }
}

#[test]
fn refuses_what_it_cannot_draw_with_the_reason() {
    assert!(refused("draco/2CylinderEngine.gltf").contains("Draco"));
    assert!(refused("IndexOutOfRange/IndexOutOfRange.gltf").contains("out of range"));
    assert!(refused("MissingBin/BoxTextured.gltf").to_lowercase().contains("buffer"));
    assert!(refused("BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb").contains("invalid glTF"));
    assert!(refused("SchemaFailures/sceneWrongType.gltf").contains("invalid"));
    assert!(refused("TestNoRootNode/NoScene.gltf").contains("invalid glTF"));
    assert!(refused("RecursiveNodes/RecursiveNodes.gltf").contains("nested"));
    // Only points or lines: nothing a deferred renderer can shade.
    assert!(refused("glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_00.gltf").contains("no mesh to draw"));
}

#[test]
fn survives_broken_bytes() {
    let dir = tempfile::tempdir().expect("tmp");
    for (name, bytes) in [("empty.glb", &b""[..]), ("garbage.glb", &b"glTF\x02\x00\x00\x00garbage"[..]), ("text.gltf", &b"{ not json"[..])] {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).expect("write");
        let e = load_gltf(&p).expect_err("broken file must be refused");
        assert!(e.to_string().contains(name));
    }
    assert!(load_gltf(dir.path().join("missing.glb")).expect_err("missing").to_string().contains("cannot read"));
}

#[test]
fn the_baked_assets_are_valid_gltf_with_pbr_maps() {
    for name in ["pavilion.glb", "island.glb", "rocks.glb", "sea.glb", "spheres.glb"] {
        let a = load_gltf(common::repo().join("scenes/assets").join(name)).unwrap_or_else(|e| panic!("{e}"));
        assert!(a.triangle_count() > 1000, "{name}");
    }
    let p = load_gltf(common::repo().join("scenes/assets/pavilion.glb")).expect("pavilion");
    let names: Vec<&str> = p.materials.iter().map(|m| m.name.as_str()).collect();
    for want in ["roof_tiles", "red_lacquer", "white_marble", "gold"] {
        assert!(names.contains(&want), "{want} in {names:?}");
    }
    let roof = p.materials.iter().find(|m| m.name == "roof_tiles").expect("roof");
    assert!(roof.base_color_tex.is_some() && roof.normal_tex.is_some() && roof.metallic_roughness_tex.is_some());
    // The roughness map really varies (glTF packs roughness in G).
    let orm = &p.textures[roof.metallic_roughness_tex.unwrap_or(0)];
    let g: Vec<u8> = orm.rgba.chunks_exact(4).map(|c| c[1]).collect();
    let (lo, hi) = (g.iter().min().copied().unwrap_or(0), g.iter().max().copied().unwrap_or(0));
    assert!(hi - lo > 60, "roof roughness map spans {lo}..{hi}");
}

#[test]
fn bake_reproduces_the_committed_assets() {
    for (name, asset) in pavilion::scene::procedural::all() {
        let fresh = pavilion::scene::glb_write::to_glb(&asset).expect("encode");
        let committed = std::fs::read(common::repo().join("scenes/assets").join(name)).expect("committed asset");
        assert!(fresh == committed, "{name} differs from `pavilion bake assets` output: re-run the bake and commit");
    }
}

/// What `gltfpack` (Debian's meshoptimizer tool) writes by default: positions, normals and
/// texture coordinates quantised (KHR_mesh_quantization), the dequantisation in the node
/// transforms and KHR_texture_transform. The packed file draws what the original draws.
#[test]
fn gltfpack_outputs_load_as_their_originals() {
    let dir = tempfile::tempdir().expect("tmp");
    for rel in ["BoxTextured-glTF/BoxTextured.gltf", "2CylinderEngine-glTF-Binary/2CylinderEngine.glb", "textureTransform/TextureTransformTest.gltf", "cameras/Cameras.gltf"] {
        let packed = dir.path().join(format!("{}.glb", rel.replace('/', "_")));
        let out = std::process::Command::new("gltfpack").arg("-i").arg(sample(rel)).arg("-o").arg(&packed).output().expect("gltfpack (Debian's gltfpack package)");
        assert!(out.status.success(), "gltfpack {rel}: {}", String::from_utf8_lossy(&out.stderr));
        let original = load_gltf(sample(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
        let p = load_gltf(&packed).unwrap_or_else(|e| panic!("gltfpack of {rel}: {e}"));
        // gltfpack drops degenerate triangles (the engine has about a tenth).
        let (tp, to) = (p.triangle_count(), original.triangle_count());
        assert!(tp <= to && tp * 10 >= to * 8, "{rel}: {tp} triangles packed of {to}");
        let (a, b) = (original.bounds().expect("bounds"), p.bounds().expect("bounds"));
        let size = (a.1 - a.0).length();
        assert!((a.0 - b.0).length() < 2e-3 * size && (a.1 - b.1).length() < 2e-3 * size, "{rel}: bounds {a:?} became {b:?}");
        // Quantised normals are unit after decoding; texture coordinates are the original's
        // after KHR_texture_transform (compared as ranges: gltfpack reorders vertices).
        let uv_range = |x: &pavilion::scene::mesh::AssetData| {
            let mut r = [f32::INFINITY, f32::INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY];
            for v in x.meshes.iter().flat_map(|m| &m.vertices) {
                r = [r[0].min(v.uv[0]), r[1].min(v.uv[1]), r[2].max(v.uv[0]), r[3].max(v.uv[1])];
            }
            r
        };
        for m in &p.meshes {
            assert!(m.vertices.iter().all(|v| (glam::Vec3::from(v.normal).length() - 1.0).abs() < 1e-3), "{rel}: normals");
        }
        let (ra, rb) = (uv_range(&original), uv_range(&p));
        assert!(ra.iter().zip(&rb).all(|(x, y)| (x - y).abs() < 2e-3 * (ra[2] - ra[0]).abs().max(1.0)), "{rel}: uv range {ra:?} became {rb:?}");
    }
}

/// The file's cameras, placed by their nodes and the preset's asset placement; `render
/// --camera NAME` looks through one, and an unknown or orthographic one is refused with why.
#[test]
fn the_files_cameras_can_be_looked_through() {
    let dir = tempfile::tempdir().expect("tmp");
    let preset = dir.path().join("cams.ron");
    let text = format!("(assets: [(path: \"{}\", position: (10.0, 0.0, 0.0))], passes: (shadows: (enabled: false)))", sample("cameras/Cameras.gltf").display());
    std::fs::write(&preset, text).expect("write");
    let lp = pavilion::scene::Preset::load(&preset).expect("preset");
    let assets = pavilion::scene::load_assets(&lp).expect("assets");
    let cams = assets.cameras();
    assert_eq!(cams.len(), 2, "{cams:?}");
    // Unnamed cameras take their index: camera0 perspective, camera1 orthographic.
    let mut cam = lp.preset.camera.clone();
    assets.look_through("camera0", &mut cam).expect("perspective camera");
    assert!((glam::Vec3::from(cam.position) - glam::Vec3::new(10.5, 0.5, 3.0)).length() < 1e-5, "{:?}", cam.position);
    assert!((glam::Vec3::from(cam.target) - glam::Vec3::from(cam.position) - glam::Vec3::NEG_Z).length() < 1e-5);
    assert!((cam.fov_deg - 0.7f32.to_degrees()).abs() < 1e-3);
    assert!(assets.look_through("camera1", &mut cam).expect_err("orthographic").contains("orthographic"));
    let e = assets.look_through("nope", &mut cam).expect_err("unknown");
    assert!(e.contains("camera0") && e.contains("camera1"), "{e}");
    // From the command line.
    let out = common::pavilion().args(["render"]).arg(&preset).args(["--camera", "camera0", "--size", "32x18", "--out"]).arg(dir.path()).output().expect("run");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = common::pavilion().args(["render"]).arg(&preset).args(["--camera", "nope", "--size", "32x18", "--out"]).arg(dir.path()).output().expect("run");
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("camera0"), "{}", String::from_utf8_lossy(&out.stderr));
}

/// A small file per feature: KHR_materials_emissive_strength scales the emissive factor, and
/// TEXCOORD_1 is read where the material's textures ask for it.
#[test]
fn emissive_strength_and_a_second_uv_set_are_read() {
    let dir = tempfile::tempdir().expect("tmp");
    // One triangle: positions, then TEXCOORD_0 (all zero) and TEXCOORD_1 (0.25, 0.75).
    let mut bin: Vec<u8> = Vec::new();
    for p in [[0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        p.iter().for_each(|x| bin.extend(x.to_le_bytes()));
    }
    for _ in 0..3 {
        [0f32, 0.0].iter().for_each(|x| bin.extend(x.to_le_bytes()));
    }
    for _ in 0..3 {
        [0.25f32, 0.75].iter().for_each(|x| bin.extend(x.to_le_bytes()));
    }
    // A 1×1 PNG for the texture.
    let mut png = Vec::new();
    image::RgbaImage::from_pixel(1, 1, image::Rgba([255, 255, 255, 255])).write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png).expect("png");
    std::fs::write(dir.path().join("glow.bin"), &bin).expect("write");
    std::fs::write(dir.path().join("white.png"), &png).expect("write");
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_materials_emissive_strength"],
        "buffers": [{"byteLength": bin.len(), "uri": "glow.bin"}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24}, {"buffer": 0, "byteOffset": 60, "byteLength": 24}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"}
        ],
        "images": [{"uri": "white.png"}],
        "textures": [{"source": 0}],
        "materials": [{"name": "glow", "emissiveFactor": [1.0, 0.5, 0.25], "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 8.0}},
            "pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "texCoord": 1}}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1, "TEXCOORD_1": 2}, "material": 0}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0
    });
    let path = dir.path().join("glow.gltf");
    std::fs::write(&path, json.to_string()).expect("write");
    let a = load_gltf(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(a.materials[0].emissive, [8.0, 4.0, 2.0]);
    assert!(a.meshes[0].vertices.iter().all(|v| v.uv == [0.25, 0.75]), "TEXCOORD_1 drawn: {:?}", a.meshes[0].vertices[0].uv);
}
