// clouds (composite): the cloud march upsampled to the frame and blended over the lit scene
// and sky (hdr * transmittance + luminance). With temporal reprojection, the result is also
// blended with the previous frame's clouds reprojected through the clouds' distance, which
// removes the jitter's noise when the view holds still.
// The march is upsampled within the silhouettes of the scene's geometry (a depth-aware
// bilinear). Reads: clouds.march, clouds.data, clouds.history, gbuffer.depth. Writes: lighting.hdr (blend One,
// SrcAlpha), clouds.history (the next frame's).
#import pavilion::view::{View, ray_from_pixel}
#import pavilion::math::{finite_rgb, fullscreen_position}

struct CompositeParams {
    // x history weight (0 = off), y 1 = the history is valid, z/w unused.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> composite: CompositeParams;
@group(0) @binding(2) var march_color: texture_2d<f32>;
@group(0) @binding(3) var march_data: texture_2d<f32>;
@group(0) @binding(4) var history: texture_2d<f32>;
@group(0) @binding(5) var linear_sampler: sampler;
@group(0) @binding(6) var gbuf_depth: texture_depth_2d;

struct CompositeOut {
    @location(0) hdr: vec4<f32>,
    @location(1) history: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

// The march at this pixel, from the (possibly coarser) march: bilinear among the texels
// whose rays ended the same way as this pixel's (at the scene's geometry, or in the sky), so
// a cloud never bleeds over a silhouette nor the sky behind through the clouds beside it.
fn upsample(uv: vec2<f32>, pixel: vec2<i32>) -> vec4<f32> {
    let dims = vec2<i32>(textureDimensions(march_color));
    let geometry = select(0.0, 1.0, textureLoad(gbuf_depth, pixel, 0) > 0.0);
    let p = uv * vec2<f32>(dims) - 0.5;
    let base = vec2<i32>(floor(p));
    let f = p - floor(p);
    var sum = vec4<f32>(0.0);
    var wsum = 0.0;
    for (var k = 0; k < 4; k++) {
        let o = vec2<i32>(k & 1, k >> 1u);
        let q = clamp(base + o, vec2<i32>(0), dims - 1);
        let bilinear = select(1.0 - f.x, f.x, o.x == 1) * select(1.0 - f.y, f.y, o.y == 1);
        let same = abs(textureLoad(march_data, q, 0).b - geometry) < 0.5;
        let w = bilinear * select(1e-3, 1.0, same) + 1e-6;
        sum += textureLoad(march_color, q, 0) * w;
        wsum += w;
    }
    return sum / wsum;
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> CompositeOut {
    let uv = frag.xy * view.viewport.zw;
    var c = upsample(uv, vec2<i32>(frag.xy));
    let w = composite.params.x;
    if w > 0.0 && composite.params.y > 0.5 {
        let dist_km = textureSampleLevel(march_data, linear_sampler, uv, 0.0).g;
        let dir = ray_from_pixel(view, frag.xy);
        let world = view.camera_pos.xyz + dir * max(dist_km * 1000.0, 1.0);
        let prev = view.prev_clip_from_world * vec4<f32>(world, 1.0);
        let puv = vec2<f32>(prev.x / prev.w * 0.5 + 0.5, 0.5 - prev.y / prev.w * 0.5);
        if prev.w > 0.0 && all(puv >= vec2<f32>(0.0)) && all(puv <= vec2<f32>(1.0)) {
            let h = textureSampleLevel(history, linear_sampler, puv, 0.0);
            // Clamp the history to a box around the current value to avoid ghosting.
            let lo = min(c, c * 0.5);
            let hi = max(c * 1.5, c + vec4<f32>(0.02));
            c = mix(c, clamp(h, lo, hi), w);
        }
    }
    var out: CompositeOut;
    out.hdr = vec4<f32>(finite_rgb(c.rgb), clamp(c.a, 0.0, 1.0));
    out.history = out.hdr;
    return out;
}
