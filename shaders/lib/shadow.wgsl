// Cascaded sun shadows: which cascade covers a point, and PCF filtering.
// Rust side: src/render/passes/shadows.rs (CascadesGpu).
#define_import_path pavilion::shadow

struct Cascades {
    light_from_world: array<mat4x4<f32>, 4>,
    // Far view-space distance of each cascade (m).
    splits: vec4<f32>,
    // World size of one shadow texel in each cascade (m).
    texel_world: vec4<f32>,
    // Depth extent of each cascade's light box (m): converts world bias to depth units.
    depth_range: vec4<f32>,
    // x cascade count, y PCF radius (texels), z normal offset (texels), w depth bias (texels).
    params: vec4<f32>,
    // x PCF taps per axis (1, 3, 5 or 9), y map resolution, z cascade blend band (fraction), w 1 if enabled.
    filtering: vec4<f32>,
    // x filter (0 PCF, 1 VSM, 2 EVSM), y light-bleed reduction (0-1), z EVSM exponent, w moments resolution.
    variance: vec4<f32>,
};

// Cascade i's light matrix, read with constant indices only: indexing an array of a struct
// held by value with a variable makes a compiler copy the whole array to memory first (on
// lavapipe that alone added a quarter second to compiling each shadowed pass).
fn cascade_matrix(c: Cascades, i: u32) -> mat4x4<f32> {
    var m = c.light_from_world[0];
    if i == 1u {
        m = c.light_from_world[1];
    }
    if i == 2u {
        m = c.light_from_world[2];
    }
    if i == 3u {
        m = c.light_from_world[3];
    }
    return m;
}

fn cascade_for(c: Cascades, view_dist: f32) -> u32 {
    let count = u32(c.params.x);
    for (var i = 0u; i < count; i++) {
        if view_dist < c.splits[i] {
            return i;
        }
    }
    return count;
}

// PCF over a taps x taps grid spanning +-radius texels; each tap is a 2x2 bilinear comparison,
// so even one tap is smooth-edged. Returns the lit fraction in [0, 1].
fn pcf(c: Cascades, map: texture_depth_2d_array, i: u32,
       world_pos: vec3<f32>, normal: vec3<f32>, n_dot_l: f32) -> f32 {
    let texel = c.texel_world[i];
    // Normal offset grows with the slope: sin(angle between N and L).
    let slope = sqrt(clamp(1.0 - n_dot_l * n_dot_l, 0.0, 1.0));
    let p = world_pos + normal * (c.params.z * texel * (0.2 + slope));
    let clip = cascade_matrix(c, i) * vec4<f32>(p, 1.0);
    let uv = vec2<f32>(clip.x * 0.5 + 0.5, 0.5 - clip.y * 0.5);
    let bias = c.params.w * texel / max(c.depth_range[i], 1e-3);
    let reference = clip.z - bias;
    if reference >= 1.0 || any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) {
        return 1.0;
    }
    let taps = max(i32(c.filtering.x), 1);
    let half_taps = (taps - 1) / 2;
    let res = c.filtering.y;
    let step = select(0.0, c.params.y / f32(max(half_taps, 1)), half_taps > 0);
    // Each tap is a bilinear comparison of the 2x2 texels around it. The taps together read a
    // block of texels ceil(2 radius) + 2 wide: where the taps overlap (they are at most a
    // texel apart at every level's default radius) each of those is loaded and compared once
    // and weighted by the sum of every tap's bilinear weight on it, which is the same filter
    // with one fetch a texel (and, on a driver that compiles each sampling call site into the
    // shader, the smallest code). Where a wide radius spreads the taps apart, most of the block
    // would weigh nothing: each tap loads its own 2x2 instead. Both loops are in every shader;
    // the one not taken runs no iterations.
    let radius = step * f32(half_taps);
    let width = i32(ceil(2.0 * radius)) + 2;
    let dense = width * width <= 4 * taps * taps;
    let block = select(0, width, dense);
    let centre = uv * res;
    let first = vec2<i32>(floor(centre - radius - 0.5));
    let last = vec2<i32>(i32(res) - 1);
    var lit = 0.0;
    for (var y = 0; y < block; y++) {
        let ky = first.y + y;
        let wy = tap_weight(centre.y - 0.5 - f32(ky), half_taps, step);
        var row = 0.0;
        for (var x = 0; x < block; x++) {
            let kx = first.x + x;
            let wx = tap_weight(centre.x - 0.5 - f32(kx), half_taps, step);
            // Clamped to the edge, as the comparison sampler addresses.
            let depth = textureLoad(map, clamp(vec2<i32>(kx, ky), vec2<i32>(0), last), i, 0);
            row += select(0.0, wx, reference <= depth);
        }
        lit += row * wy;
    }
    let spread = select(-1, half_taps, !dense);
    // A count the compiler cannot know keeps the four loads one call site.
    let corners = select(0, 4, !dense);
    for (var ty = -spread; ty <= spread; ty++) {
        for (var tx = -spread; tx <= spread; tx++) {
            let t = centre + vec2<f32>(f32(tx), f32(ty)) * step - 0.5;
            let k = floor(t);
            let f = t - k;
            for (var j = 0; j < corners; j++) {
                let o = vec2<i32>(j & 1, j >> 1);
                let depth = textureLoad(map, clamp(vec2<i32>(k) + o, vec2<i32>(0), last), i, 0);
                let w = select(1.0 - f, f, o == vec2<i32>(1));
                lit += select(0.0, w.x * w.y, reference <= depth);
            }
        }
    }
    return lit / f32(taps * taps);
}

// Summed bilinear weight on a texel of the taps at t + j step texels from its centre
// (j = -half..half, half at most 4: the Reference level's 9 taps). Written out rather than
// looped: it runs for every texel of the block, and a loop of a count the driver cannot know
// costs lavapipe more in its masks than the sums (lighting and water 5-8 ms each at 640x360).
// The taps beyond `half` add exact zeros first, so the sum is the loop's, bit for bit.
fn tap_weight(t: f32, half: i32, step: f32) -> f32 {
    var w = 0.0;
    w += select(0.0, tent(t - 4.0 * step), half >= 4);
    w += select(0.0, tent(t - 3.0 * step), half >= 3);
    w += select(0.0, tent(t - 2.0 * step), half >= 2);
    w += select(0.0, tent(t - step), half >= 1);
    w += tent(t);
    w += select(0.0, tent(t + step), half >= 1);
    w += select(0.0, tent(t + 2.0 * step), half >= 2);
    w += select(0.0, tent(t + 3.0 * step), half >= 3);
    w += select(0.0, tent(t + 4.0 * step), half >= 4);
    return w;
}

// The bilinear weight of a tap x texels from a texel's centre.
fn tent(x: f32) -> f32 {
    return max(0.0, 1.0 - abs(x));
}

// The cascade covering view distance `view_dist` (x; the count when none) and how far into
// its blend band towards the next the point is (y, 0-1).
fn cascade_blend(c: Cascades, view_dist: f32) -> vec2<f32> {
    let i = cascade_for(c, view_dist);
    if i >= u32(c.params.x) {
        return vec2<f32>(f32(i), 0.0);
    }
    let start = select(0.0, c.splits[max(i, 1u) - 1u], i > 0u);
    let band = (c.splits[i] - start) * c.filtering.z;
    let into_band = (view_dist - (c.splits[i] - band)) / max(band, 1e-3);
    return vec2<f32>(f32(i), clamp(into_band, 0.0, 1.0));
}

// Sun visibility at a surface point by PCF, blending into the next cascade near each split.
// The filter loads the map's texels itself; `samp` is the comparison sampler the callers also
// bind for their own lookups.
fn shadow_visibility(c: Cascades, map: texture_depth_2d_array, samp: sampler_comparison,
                     world_pos: vec3<f32>, normal: vec3<f32>, n_dot_l: f32, view_dist: f32) -> f32 {
    if c.filtering.w < 0.5 {
        return 1.0;
    }
    let b = cascade_blend(c, view_dist);
    let i = u32(b.x);
    let count = u32(c.params.x);
    if i >= count {
        return 1.0;
    }
    // One call site for the cascade and the next it blends into: a driver that inlines each
    // call compiles the filter's samples once, not twice.
    let last = select(i, i + 1u, b.y > 0.0 && i + 1u < count);
    var lit = vec2<f32>(1.0);
    for (var k = i; k <= last; k++) {
        lit[k - i] = pcf(c, map, k, world_pos, normal, n_dot_l);
    }
    var vis = lit.x;
    if b.y > 0.0 {
        vis = mix(vis, lit.y, b.y);
    }
    return vis;
}

// Chebyshev's upper bound on the lit fraction from the mean and second moment, with the
// tail below `bleed` cut off (light-bleeding reduction, Lauritzen 2007).
fn chebyshev(moments: vec2<f32>, t: f32, min_variance: f32, bleed: f32) -> f32 {
    if t <= moments.x {
        return 1.0;
    }
    let variance = max(moments.y - moments.x * moments.x, min_variance);
    let d = t - moments.x;
    let p = variance / (variance + d * d);
    return clamp((p - bleed) / (1.0 - bleed), 0.0, 1.0);
}

// Bilinear moments of cascade i at uv (the moment maps are 32-bit float: loaded, not sampled).
fn moments_at(moments: texture_2d_array<f32>, i: u32, uv: vec2<f32>) -> vec4<f32> {
    let size = vec2<f32>(textureDimensions(moments));
    let p = uv * size - 0.5;
    let f = fract(p);
    let q = vec2<i32>(floor(p));
    let hi = vec2<i32>(size) - 1;
    let a = textureLoad(moments, clamp(q, vec2<i32>(0), hi), i, 0);
    let b = textureLoad(moments, clamp(q + vec2<i32>(1, 0), vec2<i32>(0), hi), i, 0);
    let c = textureLoad(moments, clamp(q + vec2<i32>(0, 1), vec2<i32>(0), hi), i, 0);
    let d = textureLoad(moments, clamp(q + vec2<i32>(1, 1), vec2<i32>(0), hi), i, 0);
    return mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}

// The exponential warps of EVSM (Lauritzen): depth in [0, 1] to [-1, 1], then e^(c d) and -e^(-c d / 8).
fn evsm_warp(depth: f32, c: f32) -> vec2<f32> {
    let d = depth * 2.0 - 1.0;
    return vec2<f32>(exp(c * d), -exp(-c * 0.125 * d));
}

// Variance-filtered (VSM or EVSM) lit fraction in cascade i.
fn variance_lookup(c: Cascades, moments: texture_2d_array<f32>, i: u32, world_pos: vec3<f32>, normal: vec3<f32>) -> f32 {
    let texel = c.texel_world[i];
    let p = world_pos + normal * (c.params.z * texel * 0.5);
    let clip = cascade_matrix(c, i) * vec4<f32>(p, 1.0);
    let uv = vec2<f32>(clip.x * 0.5 + 0.5, 0.5 - clip.y * 0.5);
    if clip.z >= 1.0 || any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) {
        return 1.0;
    }
    let bias = c.params.w * texel / max(c.depth_range[i], 1e-3);
    let t = clip.z - bias * 0.25;
    let m = moments_at(moments, i, uv);
    let bleed = c.variance.y;
    if c.variance.x < 1.5 {
        return chebyshev(m.xy, t, bias * bias, bleed);
    }
    let w = evsm_warp(t, c.variance.z);
    // Minimum variance scaled by the warp's slope at this depth.
    let dw = vec2<f32>(c.variance.z * w.x, c.variance.z * 0.125 * -w.y) * bias;
    let pos = chebyshev(m.xy, w.x, dw.x * dw.x, bleed);
    let neg = chebyshev(m.zw, w.y, dw.y * dw.y, bleed);
    return min(pos, neg);
}

// Sun visibility with the preset's filter: PCF, or VSM / EVSM from the blurred moment maps.
fn shadow_visibility_filtered(c: Cascades, map: texture_depth_2d_array, samp: sampler_comparison, moments: texture_2d_array<f32>,
                              world_pos: vec3<f32>, normal: vec3<f32>, n_dot_l: f32, view_dist: f32) -> f32 {
    if c.variance.x < 0.5 {
        return shadow_visibility(c, map, samp, world_pos, normal, n_dot_l, view_dist);
    }
    if c.filtering.w < 0.5 {
        return 1.0;
    }
    let b = cascade_blend(c, view_dist);
    let i = u32(b.x);
    let count = u32(c.params.x);
    if i >= count {
        return 1.0;
    }
    let last = select(i, i + 1u, b.y > 0.0 && i + 1u < count);
    var lit = vec2<f32>(1.0);
    for (var k = i; k <= last; k++) {
        lit[k - i] = variance_lookup(c, moments, k, world_pos, normal);
    }
    var vis = lit.x;
    if b.y > 0.0 {
        vis = mix(vis, lit.y, b.y);
    }
    return vis;
}
