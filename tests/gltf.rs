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
