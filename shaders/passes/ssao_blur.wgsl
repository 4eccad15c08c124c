// ssao blur: the traced occlusion to the frame's size, averaged over a depth-aware box of
// (2r)^2 of its texels (the seed's 4x4 at r = 2) that removes the noise's pattern without
// blurring occlusion across depth edges. Each axis weighs a texel by how much of the box,
// moved by the pixel's place between texels, covers it: at full resolution a box centred on
// the pixel, at half resolution the box between the texels around it (no 2x2 blocks).
// A pixel no texel of its own surface reaches (a thin pole at half resolution) takes the
// texel nearest in depth.
// Reads: ssao.raw (r visibility, g view distance), gbuffer.depth. Writes: ssao.blurred.
// Taps: ssao.blurred.
#import pavilion::view::{View, view_distance}
#import pavilion::math::{fullscreen_position, unspecialised_i32}

struct BlurParams {
    // x radius in ssao.raw's texels (0 takes the texel under the pixel), y relative depth
    // tolerance, z the frame's pixels per texel of ssao.raw (1 or 2), w unused.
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

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let c = vec2<i32>(frag.xy);
    let depth = textureLoad(gbuf_depth, c, 0);
    if depth <= 0.0 {
        return vec4<f32>(1.0);
    }
    let s = max(blur.params.z, 1.0);
    let r = unspecialised_i32(i32(blur.params.x), frag.x);
    let size = vec2<i32>(textureDimensions(raw));
    // Texel i traced the frame's pixel s * i: this pixel sits at u in texel units.
    let u = vec2<f32>(c) / s;
    if r <= 0 {
        let a = textureLoad(raw, clamp(vec2<i32>(round(u)), vec2<i32>(0), size - 1), 0).r;
        return vec4<f32>(a, a, a, 1.0);
    }
    let z = view_distance(view, depth);
    let half_width = f32(r) + 0.5;
    let lo = vec2<i32>(floor(u - half_width)) + 1;
    let hi = vec2<i32>(ceil(u + half_width)) - 1;
    var sum = 0.0;
    var weight = 0.0;
    var nearest = 1.0;
    var nearest_dz = 3.4e38;
    for (var y = lo.y; y <= hi.y; y += 1) {
        let wy = clamp(half_width - abs(f32(y) - u.y), 0.0, 1.0);
        for (var x = lo.x; x <= hi.x; x += 1) {
            let wx = clamp(half_width - abs(f32(x) - u.x), 0.0, 1.0);
            let q = clamp(vec2<i32>(x, y), vec2<i32>(0), size - 1);
            let t = textureLoad(raw, q, 0).rg;
            // The sky's texels carry no occlusion of a surface.
            if t.y <= 0.0 {
                continue;
            }
            let dz = abs(t.y - z);
            if dz < nearest_dz {
                nearest_dz = dz;
                nearest = t.x;
            }
            let w = wx * wy * select(0.0, 1.0, dz <= blur.params.y * z);
            sum += t.x * w;
            weight += w;
        }
    }
    let ao = select(nearest, sum / weight, weight > 0.0);
    return vec4<f32>(ao, ao, ao, 1.0);
}
