// Evaluates the atmosphere's phase functions (lib/atmosphere.wgsl) for a list of (g, cos)
// pairs, so the GPU can be compared with the CPU mirror in src/scene/atmosphere.rs.
#import pavilion::atmosphere::{rayleigh_phase, hg_phase, cornette_shanks_phase}

@group(0) @binding(0) var<storage, read> probes: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read_write> results: array<vec4<f32>>;

@compute @workgroup_size(64)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= arrayLength(&probes) {
        return;
    }
    let g = probes[i].x;
    let c = probes[i].y;
    results[i] = vec4<f32>(rayleigh_phase(c), hg_phase(g, c), cornette_shanks_phase(g, c), 0.0);
}
