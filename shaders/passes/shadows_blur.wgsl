// shadows blur: a separable Gaussian over one cascade's moments (horizontal, then vertical),
// which is what makes variance shadows soft: the blur is their filter kernel.
// Reads: moments (a 2D array layer). Writes: moments.
#import pavilion::math::{fullscreen_position, unspecialised_i32}

struct BlurParams {
    // x radius (texels), y direction (0 horizontal, 1 vertical), z source layer, w unused.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> blur: BlurParams;
@group(0) @binding(1) var source: texture_2d_array<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    // Not the radius alone: each layer's pass would be compiled again (lib/math.wgsl).
    let r = unspecialised_i32(i32(ceil(blur.params.x)), frag.x);
    let sigma = max(blur.params.x * 0.5, 0.5);
    let dir = select(vec2<i32>(1, 0), vec2<i32>(0, 1), blur.params.y > 0.5);
    let size = vec2<i32>(textureDimensions(source));
    let c = vec2<i32>(frag.xy);
    let layer = i32(blur.params.z);
    var sum = vec4<f32>(0.0);
    var weight = 0.0;
    for (var k = -r; k <= r; k++) {
        let w = exp(-0.5 * f32(k * k) / (sigma * sigma));
        sum += textureLoad(source, clamp(c + dir * k, vec2<i32>(0), size - 1), layer, 0) * w;
        weight += w;
    }
    return sum / weight;
}
