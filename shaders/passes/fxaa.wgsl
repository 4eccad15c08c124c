// fxaa: Timothy Lottes's FXAA 3.11, PC quality path, on the tone-mapped image: local
// contrast against edge_threshold / edge_threshold_min, edge direction from the 3x3 luma,
// a search along the edge with the quality preset's step sizes, and a sub-pixel blend scaled
// by subpix. Luma is perceptual (sRGB-encoded luminance). A flat image is returned untouched.
// Reads: tonemap.ldr. Writes: fxaa.ldr. Taps: fxaa.ldr.
#import pavilion::math::{fullscreen_position, saturate}
#import pavilion::color::{luminance, linear_to_srgb}

struct FxaaParams {
    // x subpix (0-1), y edge threshold, z edge threshold min, w search steps (<= 12).
    params: vec4<f32>,
    // The quality preset's step sizes, in pixels.
    steps: array<vec4<f32>, 3>,
};

@group(0) @binding(0) var<uniform> fxaa: FxaaParams;
@group(0) @binding(1) var source: texture_2d<f32>;
@group(0) @binding(2) var linear_sampler: sampler;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

fn luma_of(c: vec3<f32>) -> f32 {
    return linear_to_srgb(vec3<f32>(luminance(c))).x;
}

fn luma_at(uv: vec2<f32>) -> f32 {
    return luma_of(textureSampleLevel(source, linear_sampler, uv, 0.0).rgb);
}

fn step_size(i: u32) -> f32 {
    return fxaa.steps[i / 4u][i % 4u];
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let size = vec2<f32>(textureDimensions(source));
    let texel = 1.0 / size;
    let pos = frag.xy * texel;
    let center = textureSampleLevel(source, linear_sampler, pos, 0.0);
    let luma_m = luma_of(center.rgb);
    let luma_s = luma_at(pos + vec2<f32>(0.0, 1.0) * texel);
    let luma_e = luma_at(pos + vec2<f32>(1.0, 0.0) * texel);
    let luma_n = luma_at(pos + vec2<f32>(0.0, -1.0) * texel);
    let luma_w = luma_at(pos + vec2<f32>(-1.0, 0.0) * texel);
    let range_max = max(max(luma_n, luma_w), max(luma_e, max(luma_s, luma_m)));
    let range_min = min(min(luma_n, luma_w), min(luma_e, min(luma_s, luma_m)));
    let range = range_max - range_min;
    if range < max(fxaa.params.z, range_max * fxaa.params.y) {
        return center;
    }
    let luma_nw = luma_at(pos + vec2<f32>(-1.0, -1.0) * texel);
    let luma_se = luma_at(pos + vec2<f32>(1.0, 1.0) * texel);
    let luma_ne = luma_at(pos + vec2<f32>(1.0, -1.0) * texel);
    let luma_sw = luma_at(pos + vec2<f32>(-1.0, 1.0) * texel);
    let luma_ns = luma_n + luma_s;
    let luma_we = luma_w + luma_e;
    let subpix_nswe = luma_ns + luma_we;
    let edge_horz1 = -2.0 * luma_m + luma_ns;
    let edge_vert1 = -2.0 * luma_m + luma_we;
    let luma_nese = luma_ne + luma_se;
    let luma_nwne = luma_nw + luma_ne;
    let edge_horz2 = -2.0 * luma_e + luma_nese;
    let edge_vert2 = -2.0 * luma_n + luma_nwne;
    let luma_nwsw = luma_nw + luma_sw;
    let luma_swse = luma_sw + luma_se;
    let edge_horz4 = abs(edge_horz1) * 2.0 + abs(edge_horz2);
    let edge_vert4 = abs(edge_vert1) * 2.0 + abs(edge_vert2);
    let edge_horz3 = -2.0 * luma_w + luma_nwsw;
    let edge_vert3 = -2.0 * luma_s + luma_swse;
    let edge_horz = abs(edge_horz3) + edge_horz4;
    let edge_vert = abs(edge_vert3) + edge_vert4;
    let subpix_nwswnese = luma_nwsw + luma_nese;
    let horz_span = edge_horz >= edge_vert;
    var length_sign = texel.x;
    let subpix_a = subpix_nswe * 2.0 + subpix_nwswnese;
    var ln = luma_n;
    var ls = luma_s;
    if !horz_span {
        ln = luma_w;
        ls = luma_e;
    } else {
        length_sign = texel.y;
    }
    let subpix_b = subpix_a * (1.0 / 12.0) - luma_m;
    let gradient_n = ln - luma_m;
    let gradient_s = ls - luma_m;
    var luma_nn = ln + luma_m;
    let luma_ss = ls + luma_m;
    let pair_n = abs(gradient_n) >= abs(gradient_s);
    let gradient = max(abs(gradient_n), abs(gradient_s));
    if pair_n {
        length_sign = -length_sign;
    }
    let subpix_c = saturate(abs(subpix_b) / range);
    var pos_b = pos;
    var off_np = vec2<f32>(0.0, texel.y);
    if horz_span {
        off_np = vec2<f32>(texel.x, 0.0);
        pos_b.y += length_sign * 0.5;
    } else {
        pos_b.x += length_sign * 0.5;
    }
    var pos_n = pos_b - off_np * step_size(0u);
    var pos_p = pos_b + off_np * step_size(0u);
    let subpix_d = -2.0 * subpix_c + 3.0;
    var luma_end_n = luma_at(pos_n);
    let subpix_e = subpix_c * subpix_c;
    var luma_end_p = luma_at(pos_p);
    if !pair_n {
        luma_nn = luma_ss;
    }
    let gradient_scaled = gradient * 0.25;
    let luma_mm = luma_m - luma_nn * 0.5;
    let subpix_f = subpix_d * subpix_e;
    let luma_mlt_zero = luma_mm < 0.0;
    luma_end_n -= luma_nn * 0.5;
    luma_end_p -= luma_nn * 0.5;
    var done_n = abs(luma_end_n) >= gradient_scaled;
    var done_p = abs(luma_end_p) >= gradient_scaled;
    if !done_n { pos_n -= off_np * step_size(1u); }
    if !done_p { pos_p += off_np * step_size(1u); }
    let steps = min(u32(fxaa.params.w), 12u);
    for (var i = 2u; i < steps; i++) {
        if done_n && done_p {
            break;
        }
        if !done_n { luma_end_n = luma_at(pos_n) - luma_nn * 0.5; }
        if !done_p { luma_end_p = luma_at(pos_p) - luma_nn * 0.5; }
        done_n = abs(luma_end_n) >= gradient_scaled;
        done_p = abs(luma_end_p) >= gradient_scaled;
        if !done_n { pos_n -= off_np * step_size(i); }
        if !done_p { pos_p += off_np * step_size(i); }
    }
    var dst_n = pos.y - pos_n.y;
    var dst_p = pos_p.y - pos.y;
    if horz_span {
        dst_n = pos.x - pos_n.x;
        dst_p = pos_p.x - pos.x;
    }
    let good_span_n = (luma_end_n < 0.0) != luma_mlt_zero;
    let good_span_p = (luma_end_p < 0.0) != luma_mlt_zero;
    let span_length = dst_p + dst_n;
    let direction_n = dst_n < dst_p;
    let dst = min(dst_n, dst_p);
    let good_span = select(good_span_p, good_span_n, direction_n);
    let subpix_g = subpix_f * subpix_f;
    let pixel_offset = dst * (-1.0 / max(span_length, 1e-8)) + 0.5;
    let subpix_h = subpix_g * fxaa.params.x;
    let pixel_offset_good = select(0.0, pixel_offset, good_span);
    let pixel_offset_subpix = max(pixel_offset_good, subpix_h);
    var uv = pos;
    if horz_span {
        uv.y += pixel_offset_subpix * length_sign;
    } else {
        uv.x += pixel_offset_subpix * length_sign;
    }
    return vec4<f32>(textureSampleLevel(source, linear_sampler, uv, 0.0).rgb, center.a);
}
