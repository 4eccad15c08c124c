//! glTF materials as artists export them, drawn on the GPU: alphaMode MASK (G-buffer and
//! shadow maps) and BLEND (forward, farthest first), doubleSided, samplers, COLOR_0, emissive
//! textures, and KHR_lights_punctual's point and spot lights. Each test writes a small file of
//! its own: quads in the z = 0 plane in front of a white backdrop, seen from +Z.

mod common;

use pavilion::render::Renderer;
use pavilion::scene::{self, Preset};
use serde_json::{json, Value};

/// A quad of its own material, facing +Z (counter-clockwise seen from the camera) unless
/// `facing_away`.
struct Quad {
    center: [f32; 3],
    half: [f32; 2],
    /// UV at the corners: (u0, v0) to (u1, v1).
    uv: [f32; 4],
    material: Value,
    colors: Option<[f32; 4]>,
    facing_away: bool,
}

impl Quad {
    fn new(center: [f32; 3], half: f32, material: Value) -> Quad {
        Quad { center, half: [half, half], uv: [0.0, 0.0, 1.0, 1.0], material, colors: None, facing_away: false }
    }
}

/// Writes a PNG beside the glTF; returns its URI.
fn png(dir: &std::path::Path, name: &str, w: u32, h: u32, px: &[[u8; 4]]) -> String {
    let mut img = image::RgbaImage::new(w, h);
    for (i, p) in img.pixels_mut().enumerate() {
        *p = image::Rgba(px[i]);
    }
    img.save(dir.join(name)).expect("png");
    name.to_owned()
}

/// A glTF buffer being filled: its bytes, views and accessors.
#[derive(Default)]
struct Buf {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Buf {
    fn view(&mut self, bytes: &[u8]) -> usize {
        let offset = self.bin.len();
        self.bin.extend(bytes);
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        self.views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len()}));
        self.views.len() - 1
    }

    fn floats(&mut self, data: &[f32], ty: &str, minmax: Option<([f32; 3], [f32; 3])>) -> usize {
        let per = match ty { "VEC2" => 2, "VEC3" => 3, _ => 4 };
        let view = self.view(&data.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>());
        let mut a = json!({"bufferView": view, "componentType": 5126, "count": data.len() / per, "type": ty});
        if let Some((lo, hi)) = minmax {
            a["min"] = json!(lo);
            a["max"] = json!(hi);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    fn indices(&mut self, ix: &[u16]) -> usize {
        let view = self.view(&ix.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>());
        self.accessors.push(json!({"bufferView": view, "componentType": 5123, "count": ix.len(), "type": "SCALAR"}));
        self.accessors.len() - 1
    }
}

/// Writes the quads (plus a white backdrop at z = -1) and `extra` top-level fields as a .gltf
/// with its buffer beside it; images are (URI, sampler JSON) pairs, texture i using image i.
fn write_gltf(dir: &std::path::Path, quads: &[Quad], images: &[(String, Value)], nodes_extra: Vec<Value>, extra: Value) -> std::path::PathBuf {
    let backdrop = Quad::new([0.0, 0.0, -1.0], 6.0, json!({"name": "backdrop", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0}}));
    // `"noBackdrop": true` in `extra` leaves the sky behind the quads.
    let with_backdrop = extra.get("noBackdrop") != Some(&json!(true));
    let all: Vec<&Quad> = with_backdrop.then_some(&backdrop).into_iter().chain(quads).collect();
    let mut buf = Buf::default();
    let (mut meshes, mut materials, mut nodes) = (vec![], vec![], vec![]);
    for (i, q) in all.iter().enumerate() {
        let [cx, cy, cz] = q.center;
        let [hx, hy] = q.half;
        let corners = [[cx - hx, cy - hy, cz], [cx + hx, cy - hy, cz], [cx + hx, cy + hy, cz], [cx - hx, cy + hy, cz]];
        let pos: Vec<f32> = corners.iter().flatten().copied().collect();
        let nz = if q.facing_away { -1.0 } else { 1.0 };
        let nrm: Vec<f32> = (0..4).flat_map(|_| [0.0, 0.0, nz]).collect();
        let [u0, v0, u1, v1] = q.uv;
        // glTF's v runs down the image: the bottom corners get v1.
        let uv = vec![u0, v1, u1, v1, u1, v0, u0, v0];
        let p = buf.floats(&pos, "VEC3", Some(([cx - hx, cy - hy, cz], [cx + hx, cy + hy, cz])));
        let n = buf.floats(&nrm, "VEC3", None);
        let t = buf.floats(&uv, "VEC2", None);
        let mut attributes = json!({"POSITION": p, "NORMAL": n, "TEXCOORD_0": t});
        if let Some(c) = q.colors {
            attributes["COLOR_0"] = json!(buf.floats(&(0..4).flat_map(|_| c).collect::<Vec<f32>>(), "VEC4", None));
        }
        let order: [u16; 6] = if q.facing_away { [0, 2, 1, 0, 3, 2] } else { [0, 1, 2, 0, 2, 3] };
        let ix = buf.indices(&order);
        meshes.push(json!({"primitives": [{"attributes": attributes, "indices": ix, "material": i}]}));
        materials.push(q.material.clone());
        nodes.push(json!({"mesh": i}));
    }
    let Buf { bin, views, accessors } = buf;
    nodes.extend(nodes_extra);
    std::fs::write(dir.join("m.bin"), &bin).expect("write");
    let mut doc = json!({
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": bin.len(), "uri": "m.bin"}],
        "bufferViews": views,
        "accessors": accessors,
        "meshes": meshes,
        "materials": materials,
        "nodes": nodes,
        "scenes": [{"nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "scene": 0
    });
    if !images.is_empty() {
        doc["images"] = json!(images.iter().map(|(uri, _)| json!({"uri": uri})).collect::<Vec<_>>());
        doc["samplers"] = json!(images.iter().map(|(_, s)| s.clone()).collect::<Vec<_>>());
        doc["textures"] = json!((0..images.len()).map(|i| json!({"source": i, "sampler": i})).collect::<Vec<_>>());
    }
    if let Value::Object(m) = extra {
        for (k, v) in m.into_iter().filter(|(k, _)| k != "noBackdrop") {
            doc[k] = v;
        }
    }
    let path = dir.join("m.gltf");
    std::fs::write(&path, doc.to_string()).expect("write");
    path
}

/// A preset looking at the quads from z = 5, at `hour`, with only what the test needs.
fn preset(dir: &std::path::Path, hour: f32, extra_passes: &str) -> scene::LoadedPreset {
    let text = format!(
        "(assets: [(path: \"m.gltf\")], camera: (position: (0.0, 0.0, 5.0), target: (0.0, 0.0, 0.0), fov_deg: 40.0), time: (hour: {hour}),
          passes: (ocean: (enabled: false), clouds: (enabled: false), ssao: (enabled: false), bloom: (enabled: false), flare: (enabled: false), fxaa: (enabled: false), {extra_passes}))"
    );
    let path = dir.join("m.ron");
    std::fs::write(&path, text).expect("write");
    Preset::load(&path).unwrap_or_else(|e| panic!("{e:?}"))
}

struct Rendered {
    r: Renderer,
    ran: Vec<&'static str>,
    ev100: f32,
}

const W: u32 = 96;
const H: u32 = 54;

fn render(lp: &scene::LoadedPreset) -> Rendered {
    let mut r = Renderer::new(common::gpu(), &common::shaders()).expect("renderer");
    let assets = scene::load_assets(lp).unwrap_or_else(|e| panic!("{e}"));
    let s = r.upload_scene(&assets, &lp.preset);
    let mut v = pavilion::render::View::new();
    let report = r.render_frame(&mut v, &s, &lp.preset, W, H);
    assert!(r.pipeline_errors().is_empty(), "{:?}", r.pipeline_errors().iter().map(|(l, e)| format!("{l}: {e:?}")).collect::<Vec<_>>());
    Rendered { ran: report.ran(), ev100: report.ev100, r }
}

impl Rendered {
    /// The tap's value at the pixel where world point (x, y, 0) lands (the camera sees
    /// ±5·tan 20° ≈ ±1.82 m vertically at z = 0).
    fn at(&self, tap: &str, x: f32, y: f32) -> [f32; 4] {
        let img = self.r.read_tap(tap).unwrap_or_else(|e| panic!("{tap}: {e}"));
        let half_h = 5.0 * 20f32.to_radians().tan();
        let half_w = half_h * W as f32 / H as f32;
        let px = (((x / half_w) * 0.5 + 0.5) * W as f32) as usize;
        let py = ((0.5 - (y / half_h) * 0.5) * H as f32) as usize;
        let i = (py.min(H as usize - 1) * W as usize + px.min(W as usize - 1)) * 4;
        [img.rgba[i], img.rgba[i + 1], img.rgba[i + 2], img.rgba[i + 3]]
    }
}

fn red(alpha_mode: &str, alpha: f32) -> Value {
    json!({"name": "red", "alphaMode": alpha_mode, "pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.0, 0.0, alpha], "metallicFactor": 0.0, "roughnessFactor": 0.8}})
}

/// MASK: a texture whose left half is transparent cuts the quad there, in the G-buffer (the
/// backdrop shows through) and in the sun's shadow map (it casts half the shadow).
#[test]
fn alpha_mask_cuts_the_gbuffer_and_the_shadow_maps() {
    let dir = tempfile::tempdir().expect("tmp");
    let image = png(dir.path(), "cut.png", 2, 1, &[[255, 255, 255, 0], [255, 255, 255, 255]]);
    let nearest = json!({"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071});
    let masked = |mode: &str| {
        let mut m = red(mode, 1.0);
        m["alphaCutoff"] = json!(0.5);
        m["pbrMetallicRoughness"]["baseColorTexture"] = json!({"index": 0});
        m
    };
    let mut depth_covered = Vec::new();
    for mode in ["MASK", "OPAQUE"] {
        write_gltf(dir.path(), &[Quad::new([0.0, 0.0, 0.0], 1.0, masked(mode))], &[(image.clone(), nearest.clone())], vec![], json!({}));
        let lp = preset(dir.path(), 13.0, "shadows: (cascades: 1, distance_m: 20.0, resolution: 512)");
        let out = render(&lp);
        let (left, right) = (out.at("gbuffer.albedo", -0.5, 0.0), out.at("gbuffer.albedo", 0.5, 0.0));
        assert!(right[0] > 0.9 && right[1] < 0.05, "{mode}: the opaque half is red: {right:?}");
        if mode == "MASK" {
            assert!(left[1] > 0.9, "MASK: the backdrop shows through the cut half: {left:?}");
        } else {
            assert!(left[1] < 0.05, "OPAQUE ignores alpha: {left:?}");
        }
        let cascade = out.r.read_tap("shadows.cascade0").expect("cascade");
        // Texels nearer than the far plane: what casts into the cascade (the backdrop too).
        depth_covered.push(cascade.rgba.chunks_exact(4).filter(|c| c[0] < 0.999).count());
    }
    assert!(depth_covered[0] < depth_covered[1], "the cut half casts no shadow: {depth_covered:?} texels covered (MASK, OPAQUE)");
}

/// BLEND: drawn over the lit scene, not into the G-buffer, farthest first: where a near red
/// and a far green half-transparent quad overlap, red (composited last) dominates whichever
/// order the file lists them in.
#[test]
fn blended_surfaces_composite_farthest_first() {
    let dir = tempfile::tempdir().expect("tmp");
    let green = json!({"name": "green", "alphaMode": "BLEND", "pbrMetallicRoughness": {"baseColorFactor": [0.0, 1.0, 0.0, 0.5], "metallicFactor": 0.0, "roughnessFactor": 0.8}});
    let near = Quad::new([0.2, 0.0, 0.5], 0.6, red("BLEND", 0.5));
    let far = Quad::new([-0.2, 0.0, 0.0], 0.6, green.clone());
    for (label, quads) in [("near first", [near, far]), ("far first", [Quad::new([-0.2, 0.0, 0.0], 0.6, green), Quad::new([0.2, 0.0, 0.5], 0.6, red("BLEND", 0.5))])] {
        write_gltf(dir.path(), &quads, &[], vec![], json!({}));
        let out = render(&preset(dir.path(), 13.0, ""));
        assert!(out.ran.contains(&"transparent"), "{label}: {:?}", out.ran);
        // Not in the G-buffer: the backdrop's white is there.
        let g = out.at("gbuffer.albedo", 0.0, 0.0);
        assert!(g[0] > 0.9 && g[1] > 0.9 && g[2] > 0.9, "{label}: blended surfaces stay out of the G-buffer: {g:?}");
        let c = out.at("lighting.hdr", 0.0, 0.0);
        assert!(c.iter().all(|x| x.is_finite()));
        assert!(c[0] > 1.2 * c[1], "{label}: the near red is composited over the far green: {c:?}");
        // Half transparent: the white backdrop's light still comes through (blue stays).
        assert!(c[2] > 0.05 * c[0], "{label}: the backdrop shows through: {c:?}");
    }
    // Against the sky: the sky and clouds, drawn where no geometry wrote depth, are under it.
    let mut sky_only = preset(dir.path(), 13.0, "");
    // (A file needs a mesh: this one is out of view.)
    write_gltf(dir.path(), &[Quad::new([100.0, 0.0, 0.0], 0.1, red("OPAQUE", 1.0))], &[], vec![], json!({"noBackdrop": true}));
    let sky = render(&sky_only).at("lighting.hdr", 0.0, 0.0);
    write_gltf(dir.path(), &[Quad::new([0.0, 0.0, 0.0], 0.6, red("BLEND", 0.8))], &[], vec![], json!({"noBackdrop": true}));
    sky_only = preset(dir.path(), 13.0, "");
    let c = render(&sky_only).at("lighting.hdr", 0.0, 0.0);
    assert!(c[0] > 1.5 * c[2] && (c[0] - sky[0]).abs() > 0.1 * sky[0].max(1e-3), "a red pane before the sky shows: {c:?} (sky {sky:?})");
    // A scene without blended materials does not run the pass.
    write_gltf(dir.path(), &[Quad::new([0.0, 0.0, 0.0], 0.5, red("OPAQUE", 1.0))], &[], vec![], json!({}));
    let out = render(&preset(dir.path(), 13.0, ""));
    assert!(!out.ran.contains(&"transparent"), "{:?}", out.ran);
}

/// doubleSided false culls the back face; true draws it (with its normal flipped).
#[test]
fn single_sided_back_faces_are_culled() {
    let dir = tempfile::tempdir().expect("tmp");
    for double in [false, true] {
        let mut m = red("OPAQUE", 1.0);
        m["doubleSided"] = json!(double);
        let q = Quad { facing_away: true, ..Quad::new([0.0, 0.0, 0.0], 0.8, m) };
        write_gltf(dir.path(), &[q], &[], vec![], json!({}));
        let out = render(&preset(dir.path(), 13.0, ""));
        let g = out.at("gbuffer.albedo", 0.0, 0.0);
        let n = out.at("gbuffer.normal", 0.0, 0.0);
        if double {
            assert!(g[1] < 0.05 && n[2] > 0.9, "double-sided: the back face is drawn, facing the camera: {g:?} {n:?}");
        } else {
            assert!(g[1] > 0.9, "single-sided: the back face is culled and the backdrop shows: {g:?}");
        }
    }
}

/// The file's samplers: a black|white texture magnified NEAREST has only its two values,
/// LINEAR blends between them; CLAMP_TO_EDGE holds the edge texel beyond [0, 1] where REPEAT
/// wraps; COLOR_0 multiplies the base colour; the emissive texture multiplies the factor.
#[test]
fn samplers_vertex_colours_and_emissive_textures() {
    let dir = tempfile::tempdir().expect("tmp");
    let image = png(dir.path(), "bw.png", 2, 1, &[[0, 0, 0, 255], [255, 255, 255, 255]]);
    let textured = json!({"name": "bw", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.0}});
    let albedo_row = |out: &Rendered| -> Vec<f32> { (0..40).map(|i| out.at("gbuffer.albedo", -0.9 + 1.8 * i as f32 / 39.0, 0.0)[0]).collect() };
    let mut rows = Vec::new();
    for mag in [9728, 9729] {
        let s = json!({"magFilter": mag, "minFilter": 9729, "wrapS": 33071, "wrapT": 33071});
        write_gltf(dir.path(), &[Quad::new([0.0, 0.0, 0.0], 1.0, textured.clone())], &[(image.clone(), s)], vec![], json!({}));
        rows.push(albedo_row(&render(&preset(dir.path(), 13.0, ""))));
    }
    let between = |r: &[f32]| r.iter().filter(|&&x| x > 0.05 && x < 0.95).count();
    assert_eq!(between(&rows[0]), 0, "NEAREST: only black and white: {:?}", rows[0]);
    assert!(between(&rows[1]) > 5, "LINEAR: a ramp between: {:?}", rows[1]);

    // UVs 0..3 across the quad: REPEAT shows three black|white periods, CLAMP one edge.
    let mut transitions = Vec::new();
    for wrap in [10497, 33071] {
        let s = json!({"magFilter": 9728, "minFilter": 9728, "wrapS": wrap, "wrapT": wrap});
        let q = Quad { uv: [0.0, 0.0, 3.0, 1.0], ..Quad::new([0.0, 0.0, 0.0], 1.0, textured.clone()) };
        write_gltf(dir.path(), &[q], &[(image.clone(), s)], vec![], json!({}));
        let row = albedo_row(&render(&preset(dir.path(), 13.0, "")));
        transitions.push(row.windows(2).filter(|w| (w[0] > 0.5) != (w[1] > 0.5)).count());
    }
    assert_eq!(transitions, vec![5, 1], "black-white edges with REPEAT and CLAMP_TO_EDGE");

    // COLOR_0 green on a white material; an emissive texture (white) times the factor.
    let mut white = json!({"name": "white", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0}});
    white["emissiveFactor"] = json!([0.5, 0.25, 0.0]);
    white["emissiveTexture"] = json!({"index": 0});
    let s = json!({"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071});
    let q = Quad { colors: Some([0.0, 1.0, 0.0, 1.0]), ..Quad::new([0.0, 0.0, 0.0], 1.0, white) };
    write_gltf(dir.path(), &[q], &[(image, s)], vec![], json!({}));
    let out = render(&preset(dir.path(), 13.0, ""));
    let g = out.at("gbuffer.albedo", 0.5, 0.0);
    assert!(g[0] < 0.05 && g[1] > 0.9 && g[2] < 0.05, "COLOR_0 tints the albedo: {g:?}");
    let (black, white) = (out.at("gbuffer.emissive", -0.5, 0.0), out.at("gbuffer.emissive", 0.5, 0.0));
    assert!(black[0] < 1e-3 && (white[0] - 0.5).abs() < 0.02 && (white[1] - 0.25).abs() < 0.02, "emissive texture × factor: {black:?} {white:?}");
}

/// KHR_lights_punctual: at night with the lanterns off, a spot light in front of the backdrop
/// lights a disc inside its cone and nothing outside; a quad between it and the backdrop casts
/// a shadow; a point light lights the backdrop all round. Directional lights are skipped.
#[test]
fn punctual_lights_light_and_shadow_the_scene() {
    let dir = tempfile::tempdir().expect("tmp");
    let lights = json!({"extensionsUsed": ["KHR_lights_punctual"], "extensions": {"KHR_lights_punctual": {"lights": [
        {"type": "spot", "name": "spot", "color": [1.0, 0.9, 0.8], "intensity": 200.0, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.3}},
        {"type": "directional", "intensity": 5.0}
    ]}}});
    // The spot 3 m in front of the backdrop, pointing at it (-Z, the node's default).
    let light_nodes = vec![json!({"translation": [0.0, 0.0, 2.0], "extensions": {"KHR_lights_punctual": {"light": 0}}}), json!({"extensions": {"KHR_lights_punctual": {"light": 1}}})];
    let occluder = Quad::new([0.15, 0.0, 0.5], 0.05, red("OPAQUE", 1.0));
    write_gltf(dir.path(), &[occluder], &[], light_nodes, lights);
    let lp = preset(dir.path(), 0.5, "");
    let assets = scene::load_assets(&lp).expect("assets");
    assert_eq!(assets.assets[0].0.lights.len(), 1, "the directional light is not drawn as a spot");
    let out = render(&lp);
    assert!(out.ran.contains(&"lanterns"), "the file's lights run the lights pass with the lanterns off: {:?}", out.ran);
    // The automatic exposure meters them (moonlight alone meters about EV -8).
    assert!(out.ev100 > -3.0, "the spot-lit night metered EV {}", out.ev100);
    let lum = |c: [f32; 4]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    // The cone (0.3 rad) meets the backdrop 3 m away within about 0.9 m of its axis.
    let (centre, lit_ring, outside) = (lum(out.at("lighting.hdr", -0.3, 0.3)), lum(out.at("lighting.hdr", 0.0, -0.4)), lum(out.at("lighting.hdr", -1.6, 0.0)));
    assert!(centre > 20.0 * outside.max(1e-6), "inside the cone {centre}, outside {outside}");
    assert!(lit_ring > 0.3 * centre, "the inner cone is evenly lit: {lit_ring} vs {centre}");
    // The occluder (x 0.15 ± 0.05, halfway to the backdrop) shadows x 0.2..0.4 of the backdrop
    // inside the inner cone, seen from the camera at x 0.17..0.33; its mirror image is lit.
    let (shadowed, mirror) = (lum(out.at("lighting.hdr", 0.29, 0.0)), lum(out.at("lighting.hdr", -0.29, 0.0)));
    assert!(shadowed < 0.3 * mirror, "the occluder's shadow: {shadowed} vs {mirror} across the axis");
}
