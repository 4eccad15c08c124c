// tonemap: pre-exposed HDR to display sRGB with Reinhard (the seed's), ACES (Hill's fit of
// the RRT+ODT) or AgX (Sobotka; polynomial fit of the default look).
// Reads: lighting.hdr, bloom.mip0 (blended before the curve). Writes: tonemap.ldr (Rgba8UnormSrgb). Taps: tonemap.ldr.
#import pavilion::math::fullscreen_position
#import pavilion::color::{linear_to_srgb, srgb_to_linear}
#import pavilion::noise::hash_u32

struct TonemapParams {
    // x operator (0 Reinhard, 1 ACES, 2 AgX, 3 none/clamp), y white-balance-free gain, z 1 = dither, w unused.
    params: vec4<f32>,
    // x bloom intensity (0 = off), y 1 / bloom levels, z 1 = add (Gaussian) instead of lerp, w unused.
    bloom: vec4<f32>,
};

@group(0) @binding(0) var<uniform> tonemap: TonemapParams;
@group(0) @binding(1) var hdr: texture_2d<f32>;
@group(0) @binding(2) var bloom_tex: texture_2d<f32>;
@group(0) @binding(3) var bloom_sampler: sampler;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

fn reinhard(x: vec3<f32>) -> vec3<f32> {
    return x / (vec3<f32>(1.0) + x);
}

fn aces_rrt_odt(v: vec3<f32>) -> vec3<f32> {
    let a = v * (v + 0.0245786) - 0.000090537;
    let b = v * (0.983729 * v + 0.4329510) + 0.238081;
    return a / b;
}

fn aces(c: vec3<f32>) -> vec3<f32> {
    // sRGB -> ACES AP1 (with the RRT's saturation), fit, AP1 -> sRGB.
    let i = vec3<f32>(
        dot(c, vec3<f32>(0.59719, 0.35458, 0.04823)),
        dot(c, vec3<f32>(0.07600, 0.90834, 0.01566)),
        dot(c, vec3<f32>(0.02840, 0.13383, 0.83777)));
    let f = aces_rrt_odt(i);
    let o = vec3<f32>(
        dot(f, vec3<f32>(1.60475, -0.53108, -0.07367)),
        dot(f, vec3<f32>(-0.10208, 1.10813, -0.00605)),
        dot(f, vec3<f32>(-0.00327, -0.07276, 1.07602)));
    return clamp(o, vec3<f32>(0.0), vec3<f32>(1.0));
}

fn agx_contrast(x: vec3<f32>) -> vec3<f32> {
    let x2 = x * x;
    let x4 = x2 * x2;
    return 15.5 * x4 * x2 - 40.14 * x4 * x + 31.96 * x4 - 6.868 * x2 * x + 0.4298 * x2 + 0.1191 * x - 0.00232;
}

fn agx(c: vec3<f32>) -> vec3<f32> {
    let min_ev = -12.47393;
    let max_ev = 4.026069;
    let i = vec3<f32>(
        dot(c, vec3<f32>(0.842479062253094, 0.0784335999999992, 0.0792237451477643)),
        dot(c, vec3<f32>(0.0423282422610123, 0.878468636469772, 0.0791661274605434)),
        dot(c, vec3<f32>(0.0423756549057051, 0.0784336, 0.879142973793104)));
    let lg = clamp((log2(max(i, vec3<f32>(1e-10))) - min_ev) / (max_ev - min_ev), vec3<f32>(0.0), vec3<f32>(1.0));
    let s = agx_contrast(lg);
    let o = vec3<f32>(
        dot(s, vec3<f32>(1.19687900512017, -0.0980208811401368, -0.0990297440797205)),
        dot(s, vec3<f32>(-0.0528968517574562, 1.15190312990417, -0.0989611768448433)),
        dot(s, vec3<f32>(-0.0529716355144438, -0.0980434501171241, 1.15107367264116)));
    // The fit outputs display-encoded values; return linear for the sRGB target to encode.
    return pow(clamp(o, vec3<f32>(0.0), vec3<f32>(1.0)), vec3<f32>(2.2));
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    var c = max(textureLoad(hdr, vec2<i32>(frag.xy), 0).rgb, vec3<f32>(0.0));
    if tonemap.bloom.x > 0.0 {
        let uv = frag.xy / vec2<f32>(textureDimensions(hdr));
        let b = textureSampleLevel(bloom_tex, bloom_sampler, uv, 0.0).rgb;
        if tonemap.bloom.z > 0.5 {
            c += b * tonemap.bloom.x;
        } else {
            // Energy-conserving: the sum of the levels averaged, mixed in (Jimenez 2014).
            c = mix(c, b * tonemap.bloom.y, tonemap.bloom.x);
        }
    }
    c *= tonemap.params.y;
    let op = u32(tonemap.params.x);
    var m: vec3<f32>;
    switch op {
        case 0u: { m = reinhard(c); }
        case 1u: { m = aces(c); }
        case 2u: { m = agx(c); }
        default: { m = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0)); }
    }
    if tonemap.params.z > 0.5 {
        // Triangular-PDF noise of +-1 LSB in the encoded (sRGB) domain, where the 8-bit steps are.
        let p = vec2<u32>(frag.xy);
        let h0 = f32(hash_u32(p.x * 1973u + p.y * 9277u) >> 8u) / 16777216.0;
        let h1 = f32(hash_u32(p.x * 26699u + p.y * 3011u + 1u) >> 8u) / 16777216.0;
        let n = (h0 + h1 - 1.0) / 255.0;
        let enc = clamp(linear_to_srgb(m) + vec3<f32>(n), vec3<f32>(0.0), vec3<f32>(1.0));
        m = srgb_to_linear(enc);
    }
    return vec4<f32>(m, 1.0);
}
