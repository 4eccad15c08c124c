// ssao blur: a depth-aware box over (2r)^2 pixels (the seed's 4x4 at r = 2) that removes
// the noise rotation's pattern without blurring occlusion across depth edges.
// Reads: ssao.raw, gbuffer.depth. Writes: ssao.blurred. Taps: ssao.blurred.
#import pavilion::view::{View, world_from_pixel}
#import pavilion::math::{fullscreen_position, unspecialised_i32}

struct BlurParams {
    // x radius in pixels (0 copies), y relative depth tolerance, zw unused.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> blur: BlurParams;
@group(1) @binding(0) var raw: texture_2d<f32>;
@group(1) @binding(1) var gbuf_depth: texture_depth_2d;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

fn linear_depth(q: vec2<i32>) -> f32 {
    let d = textureLoad(gbuf_depth, q, 0);
    let w = world_from_pixel(view, vec2<f32>(q) + 0.5, max(d, 1e-9));
    return -(view.view_from_world * vec4<f32>(w, 1.0)).z;
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let c = vec2<i32>(frag.xy);
    let r = unspecialised_i32(i32(blur.params.x), frag.x);
    let centre = textureLoad(raw, c, 0).r;
    if r <= 0 || textureLoad(gbuf_depth, c, 0) <= 0.0 {
        return vec4<f32>(centre, centre, centre, 1.0);
    }
    let size = vec2<i32>(textureDimensions(raw));
    let z = linear_depth(c);
    var sum = 0.0;
    var weight = 0.0;
    for (var y = -r; y < r; y += 1) {
        for (var x = -r; x < r; x += 1) {
            let q = clamp(c + vec2<i32>(x, y), vec2<i32>(0), size - 1);
            if textureLoad(gbuf_depth, q, 0) <= 0.0 {
                continue;
            }
            let w = select(0.0, 1.0, abs(linear_depth(q) - z) <= blur.params.y * z);
            sum += textureLoad(raw, q, 0).r * w;
            weight += w;
        }
    }
    let ao = select(centre, sum / weight, weight > 0.0);
    return vec4<f32>(ao, ao, ao, 1.0);
}
