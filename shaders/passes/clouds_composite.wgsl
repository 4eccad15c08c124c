// clouds (composite): the cloud march upsampled to the frame and blended over the lit scene
// and sky (hdr * transmittance + luminance). With temporal reprojection, the result is also
// blended with the previous frame's clouds reprojected through the clouds' distance, which
// removes the jitter's noise when the view holds still.
// Reads: clouds.march, clouds.data, clouds.history. Writes: lighting.hdr (blend One,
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

struct CompositeOut {
    @location(0) hdr: vec4<f32>,
    @location(1) history: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> CompositeOut {
    let uv = frag.xy * view.viewport.zw;
    var c = textureSampleLevel(march_color, linear_sampler, uv, 0.0);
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
