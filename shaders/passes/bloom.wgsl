// bloom: the Call of Duty: Advanced Warfare mip chain (Jimenez 2014). Downsample: a 13-tap
// filter (four overlapping 2x2 box groups and a centre group, weighted 0.5 / 0.125 x 4),
// with a Karis average (weights 1 / (1 + luma)) on the first level so single bright pixels
// do not flicker; upsample: a 3x3 tent, each level added to the one above. The tone mapper
// blends the result energy-conservingly: hdr' = lerp(hdr, bloom / levels, intensity).
// Alternative (the seed's): a bright pass above the threshold and a separable 9-tap Gaussian
// as 5 linear taps. Reads: lighting.hdr. Writes: bloom.mip0..N. Taps: bloom.mip0..3.
#import pavilion::math::{finite_rgb, fullscreen_position, unspecialised_u32}
#import pavilion::color::luminance

struct BloomParams {
    // x mode (0 downsample, 1 first downsample with Karis average, 2 upsample, 3 bright pass,
    //   4 Gaussian horizontal, 5 Gaussian vertical), y tent radius (source texels), z threshold, w unused.
    params: vec4<f32>,
    // xy texel size of the source (1 / size), zw texel size of the target.
    texel: vec4<f32>,
};

@group(0) @binding(0) var<uniform> bloom: BloomParams;
@group(0) @binding(1) var source: texture_2d<f32>;
@group(0) @binding(2) var linear_sampler: sampler;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

fn tap(uv: vec2<f32>, o: vec2<f32>) -> vec3<f32> {
    return textureSampleLevel(source, linear_sampler, uv + o * bloom.texel.xy, 0.0).rgb;
}

fn karis(a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, d: vec3<f32>) -> vec3<f32> {
    let wa = 1.0 / (1.0 + luminance(a));
    let wb = 1.0 / (1.0 + luminance(b));
    let wc = 1.0 / (1.0 + luminance(c));
    let wd = 1.0 / (1.0 + luminance(d));
    return (a * wa + b * wb + c * wc + d * wd) / (wa + wb + wc + wd);
}

fn downsample(uv: vec2<f32>, first: bool) -> vec3<f32> {
    let a = tap(uv, vec2<f32>(-2.0, -2.0));
    let b = tap(uv, vec2<f32>(0.0, -2.0));
    let c = tap(uv, vec2<f32>(2.0, -2.0));
    let d = tap(uv, vec2<f32>(-1.0, -1.0));
    let e = tap(uv, vec2<f32>(1.0, -1.0));
    let f = tap(uv, vec2<f32>(-2.0, 0.0));
    let g = tap(uv, vec2<f32>(0.0, 0.0));
    let h = tap(uv, vec2<f32>(2.0, 0.0));
    let i = tap(uv, vec2<f32>(-1.0, 1.0));
    let j = tap(uv, vec2<f32>(1.0, 1.0));
    let k = tap(uv, vec2<f32>(-2.0, 2.0));
    let l = tap(uv, vec2<f32>(0.0, 2.0));
    let m = tap(uv, vec2<f32>(2.0, 2.0));
    if first {
        // Karis average per 2x2 group, then the groups' weights.
        return karis(d, e, i, j) * 0.5 + karis(a, b, f, g) * 0.125 + karis(b, c, g, h) * 0.125
            + karis(f, g, k, l) * 0.125 + karis(g, h, l, m) * 0.125;
    }
    return (d + e + i + j) * 0.125 + (a + c + k + m) * 0.03125 + (b + f + h + l) * 0.0625 + g * 0.125;
}

fn upsample(uv: vec2<f32>) -> vec3<f32> {
    let r = bloom.params.y;
    var s = tap(uv, vec2<f32>(0.0, 0.0)) * 4.0;
    s += (tap(uv, vec2<f32>(-r, 0.0)) + tap(uv, vec2<f32>(r, 0.0)) + tap(uv, vec2<f32>(0.0, -r)) + tap(uv, vec2<f32>(0.0, r))) * 2.0;
    s += tap(uv, vec2<f32>(-r, -r)) + tap(uv, vec2<f32>(r, -r)) + tap(uv, vec2<f32>(-r, r)) + tap(uv, vec2<f32>(r, r));
    return s / 16.0;
}

// The seed's 9-tap Gaussian as 5 bilinear taps (offsets 0, 1.3846, 3.2308; weights
// 0.2270, 0.3162, 0.0703: w0 + 2 (w1 + w2) = 1).
fn gaussian(uv: vec2<f32>, dir: vec2<f32>) -> vec3<f32> {
    var s = tap(uv, vec2<f32>(0.0)) * 0.2270270270;
    s += (tap(uv, dir * 1.3846153846) + tap(uv, -dir * 1.3846153846)) * 0.3162162162;
    s += (tap(uv, dir * 3.2307692308) + tap(uv, -dir * 3.2307692308)) * 0.0702702703;
    return s;
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let uv = frag.xy * bloom.texel.zw;
    // Not the mode alone: every level's pass would be compiled again (lib/math.wgsl, "Branches
    // on uniforms").
    let mode = unspecialised_u32(u32(bloom.params.x), frag.x);
    var c: vec3<f32>;
    switch mode {
        case 0u: { c = downsample(uv, false); }
        case 1u: { c = downsample(uv, true); }
        case 2u: { c = upsample(uv); }
        case 3u: {
            let s = tap(uv, vec2<f32>(0.0));
            c = s * step(bloom.params.z, luminance(s));
        }
        case 4u: { c = gaussian(uv, vec2<f32>(1.0, 0.0)); }
        default: { c = gaussian(uv, vec2<f32>(0.0, 1.0)); }
    }
    return vec4<f32>(finite_rgb(c), 1.0);
}
