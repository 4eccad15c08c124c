// shadows moments: one cascade's depth to the moments that variance shadow maps filter, at
// half the map's resolution (the 2x2 depths' moments averaged: an exact prefilter).
//   VSM:  (d, d^2)            EVSM: (e^(c d'), e^(2 c d'), -e^(-c' d'), e^(-2 c' d')), d' = 2d - 1
// Reads: shadows.map. Writes: the cascade's moments (then blurred by shadows_blur.wgsl).
#import pavilion::math::{fullscreen_position, unspecialised_bool}
#import pavilion::shadow::evsm_warp

struct MomentParams {
    // x filter (1 VSM, 2 EVSM), y EVSM exponent, z cascade layer, w unused.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> moments: MomentParams;
@group(0) @binding(1) var shadow_map: texture_depth_2d_array;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let base = vec2<i32>(frag.xy) * 2;
    let layer = i32(moments.params.z);
    var sum = vec4<f32>(0.0);
    // Not the filter alone: each cascade's pass would be compiled again (lib/math.wgsl).
    let vsm = unspecialised_bool(moments.params.x < 1.5, frag.x);
    for (var k = 0; k < 4; k++) {
        let d = textureLoad(shadow_map, base + vec2<i32>(k & 1, k >> 1u), layer, 0);
        if vsm {
            sum += vec4<f32>(d, d * d, 0.0, 0.0);
        } else {
            let w = evsm_warp(d, moments.params.y);
            sum += vec4<f32>(w.x, w.x * w.x, w.y, w.y * w.y);
        }
    }
    return sum * 0.25;
}
