// Evaluates the lighting pass's BRDF (lib/brdf.wgsl) for a list of inputs, so the GPU can be
// compared with the CPU mirror in src/render/brdf.rs.
#import pavilion::brdf::{Surface, brdf_cos}

struct Probe {
    n: vec4<f32>,
    v: vec4<f32>,
    l: vec4<f32>,
    // rgb base colour, w perceptual roughness.
    base_rough: vec4<f32>,
    // x metalness.
    metal: vec4<f32>,
};

@group(0) @binding(0) var<storage, read> probes: array<Probe>;
@group(0) @binding(1) var<storage, read_write> results: array<vec4<f32>>;

@compute @workgroup_size(64)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= arrayLength(&probes) {
        return;
    }
    let p = probes[i];
    let s = Surface(p.base_rough.rgb, p.base_rough.w, p.metal.x);
    results[i] = vec4<f32>(brdf_cos(s, p.n.xyz, p.v.xyz, p.l.xyz), 0.0);
}
