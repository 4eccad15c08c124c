// Copies a colour tap (any float texture) into an Rgba32Float image for readback and
// display, optionally broadcasting one channel.
#import pavilion::math::fullscreen_position

struct TapParams {
    // x channel (0 = rgba, 1..4 = r, g, b, a broadcast), y/z/w unused.
    params: vec4<u32>,
};

@group(0) @binding(0) var<uniform> tap: TapParams;
@group(0) @binding(1) var source: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

fn pick(c: vec4<f32>, channel: u32) -> vec4<f32> {
    switch channel {
        case 1u: { return vec4<f32>(c.rrr, 1.0); }
        case 2u: { return vec4<f32>(c.ggg, 1.0); }
        case 3u: { return vec4<f32>(c.bbb, 1.0); }
        case 4u: { return vec4<f32>(c.aaa, 1.0); }
        default: { return c; }
    }
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return pick(textureLoad(source, vec2<i32>(frag.xy), 0), tap.params.x);
}
