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
};

fn cascade_for(c: Cascades, view_dist: f32) -> u32 {
    let count = u32(c.params.x);
    for (var i = 0u; i < count; i++) {
        if view_dist < c.splits[i] {
            return i;
        }
    }
    return count;
}

// PCF over a taps x taps grid spanning +-radius texels; each tap is a hardware 2x2 bilinear
// comparison, so even one tap is smooth-edged. Returns the lit fraction in [0, 1].
fn pcf(c: Cascades, map: texture_depth_2d_array, samp: sampler_comparison, i: u32,
       world_pos: vec3<f32>, normal: vec3<f32>, n_dot_l: f32) -> f32 {
    let texel = c.texel_world[i];
    // Normal offset grows with the slope: sin(angle between N and L).
    let slope = sqrt(clamp(1.0 - n_dot_l * n_dot_l, 0.0, 1.0));
    let p = world_pos + normal * (c.params.z * texel * (0.2 + slope));
    let clip = c.light_from_world[i] * vec4<f32>(p, 1.0);
    let uv = vec2<f32>(clip.x * 0.5 + 0.5, 0.5 - clip.y * 0.5);
    let bias = c.params.w * texel / max(c.depth_range[i], 1e-3);
    let reference = clip.z - bias;
    if reference >= 1.0 || any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) {
        return 1.0;
    }
    let taps = max(i32(c.filtering.x), 1);
    let half_taps = (taps - 1) / 2;
    let step = select(0.0, c.params.y / f32(max(half_taps, 1)), half_taps > 0) / c.filtering.y;
    var lit = 0.0;
    for (var y = -half_taps; y <= half_taps; y++) {
        for (var x = -half_taps; x <= half_taps; x++) {
            let o = vec2<f32>(f32(x), f32(y)) * step;
            lit += textureSampleCompareLevel(map, samp, uv + o, i, reference);
        }
    }
    return lit / f32(taps * taps);
}

// Sun visibility at a surface point, blending into the next cascade near each split.
fn shadow_visibility(c: Cascades, map: texture_depth_2d_array, samp: sampler_comparison,
                     world_pos: vec3<f32>, normal: vec3<f32>, n_dot_l: f32, view_dist: f32) -> f32 {
    if c.filtering.w < 0.5 {
        return 1.0;
    }
    let i = cascade_for(c, view_dist);
    let count = u32(c.params.x);
    if i >= count {
        return 1.0;
    }
    var vis = pcf(c, map, samp, i, world_pos, normal, n_dot_l);
    let start = select(0.0, c.splits[max(i, 1u) - 1u], i > 0u);
    let band = (c.splits[i] - start) * c.filtering.z;
    let into_band = (view_dist - (c.splits[i] - band)) / max(band, 1e-3);
    if into_band > 0.0 {
        let next = select(1.0, pcf(c, map, samp, i + 1u, world_pos, normal, n_dot_l), i + 1u < count);
        vis = mix(vis, next, clamp(into_band, 0.0, 1.0));
    }
    return vis;
}
