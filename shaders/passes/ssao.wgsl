// ssao: ambient occlusion from the G-buffer's depth and normals, in view space.
//   method 0 — the seed's hemisphere kernel (Crytek/Chapman): samples in the normal's
//     hemisphere, scaled towards the centre, rotated by a 4x4 tiled noise, compared against
//     the depth buffer with a range check. Fast, then blurred.
//   method 1 — GTAO (Jimenez et al. 2016): per slice through the view vector, the two
//     horizons found by marching the depth buffer, and the cosine-weighted visible arc
//     integrated in closed form about the normal projected into the slice. Unoccluded
//     flat ground integrates to exactly 1.
// At half resolution each texel of ssao.raw traces the frame's pixel (2x, 2y) against the
// full-resolution depth: the same radius in pixels, a quarter of the work; ssao_blur brings it
// back up. View-space positions come from depth through the perspective's own terms, not two
// 4x4 products per sample.
// Only the texels that see a surface are traced (fs_surfaces marks them in a depth of the
// traced size, which the trace's pass tests against).
// Reads: gbuffer.depth, gbuffer.normal. Writes: ssao.raw (r visibility, 1 = open; g the traced
// pixel's view distance in metres, 0 for the sky). Taps: ssao.raw.
#import pavilion::view::{View, world_from_pixel, view_distance}
#import pavilion::math::{PI, saturate, fullscreen_position, unspecialised_u32, unspecialised_bool}
#import pavilion::noise::{hash_u32, pixel_jitter}

struct SsaoParams {
    // x method (0 hemisphere, 1 GTAO), y samples (hemisphere) or slices (GTAO), z steps per side (GTAO), w jitter on (1/0).
    method: vec4<f32>,
    // x radius (m), y intensity (exponent on the visibility), z depth bias (m, hemisphere), w projection scale (pixels per metre at 1 m).
    shape: vec4<f32>,
    // x, y the half-extents of the view at 1 m (tan of the half field of view across and up),
    // z the frame's pixels per texel of ssao.raw along each axis (1 or 2), w unused.
    frame: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> ssao: SsaoParams;
@group(1) @binding(0) var gbuf_depth: texture_depth_2d;
@group(1) @binding(1) var gbuf_normal: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

fn view_position(pixel: vec2<f32>, depth: f32) -> vec3<f32> {
    let z = view_distance(view, depth);
    let ndc = vec2<f32>(pixel.x * view.viewport.z * 2.0 - 1.0, 1.0 - pixel.y * view.viewport.w * 2.0);
    return vec3<f32>(ndc * ssao.frame.xy * z, -z);
}

// Depth at the centre of the pixel containing `p` (0 outside the image: treated as sky).
fn depth_at(p: vec2<f32>) -> f32 {
    let size = vec2<i32>(textureDimensions(gbuf_depth));
    let q = vec2<i32>(floor(p));
    if any(q < vec2<i32>(0)) || any(q >= size) {
        return 0.0;
    }
    return textureLoad(gbuf_depth, q, 0);
}

fn unit_hash(i: u32) -> f32 {
    return f32(hash_u32(i)) / 4294967296.0;
}

fn hemisphere(pixel: vec2<f32>, noise_at: vec2<f32>, p: vec3<f32>, n: vec3<f32>) -> f32 {
    // World space: the kernel is oriented by the world normal; depths compare in view space.
    let pz = (view.view_from_world * vec4<f32>(p, 1.0)).z;
    let radius = ssao.shape.x;
    // Under a pixel the kernel resolves nothing but depth noise.
    if radius * ssao.shape.w / max(-pz, 1e-3) < 1.0 {
        return 1.0;
    }
    // Depths are compared at pixel centres: a surface seen at a grazing angle changes depth by
    // about z * (pixel angle) / cos(view angle) across one pixel, so the bias grows with half of it
    // (and with the depth buffer's reconstruction error, ~2e-4 z).
    let cos_v = abs(dot(n, normalize(view.camera_pos.xyz - p)));
    let bias = ssao.shape.z + abs(pz) * (2e-4 + 0.5 * view.sky.y / max(cos_v, 0.05));
    let count = unspecialised_u32(u32(ssao.method.y), pz);
    // The seed's 4x4 rotation noise, tiled over the screen; over traced texels of 2x2 pixels
    // a 2x2 tile, which the blur's box of whole texels still averages.
    let tile = select(4u, 2u, ssao.frame.z > 1.5);
    let cell = vec2<u32>(noise_at) % vec2<u32>(tile);
    let a = unit_hash(cell.x + cell.y * 4u + 101u) * 2.0 * PI * ssao.method.w;
    let random = vec3<f32>(cos(a), sin(a), 0.0);
    let t = normalize(random - n * dot(random, n) + vec3<f32>(1e-4, 0.0, 0.0) * step(0.999, abs(dot(random, n))));
    let b = cross(n, t);
    var occlusion = 0.0;
    for (var i = 0u; i < count; i += 1u) {
        // A fixed kernel: points in the +Z hemisphere, denser towards the centre.
        let u = unit_hash(i * 3u);
        let v = unit_hash(i * 3u + 1u);
        let w = unit_hash(i * 3u + 2u);
        let phi = 2.0 * PI * u;
        let cos_t = sqrt(1.0 - v);
        let sin_t = sqrt(v);
        var scale = (f32(i) + 0.5) / f32(count);
        scale = mix(0.1, 1.0, scale * scale);
        let k = vec3<f32>(cos(phi) * sin_t, sin(phi) * sin_t, cos_t) * mix(0.2, 1.0, w) * scale;
        let s = p + (t * k.x + b * k.y + n * k.z) * radius;
        let sz = (view.view_from_world * vec4<f32>(s, 1.0)).z;
        let c = view.clip_from_world * vec4<f32>(s, 1.0);
        if sz >= -1e-3 || c.w <= 0.0 {
            continue;
        }
        let ndc = c.xy / c.w;
        let px = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5) * view.viewport.xy;
        let d = depth_at(px);
        if d <= 0.0 {
            continue;
        }
        let scene_z = view_position(floor(px) + 0.5, d).z;
        let range = smoothstep(0.0, 1.0, radius / max(abs(pz - scene_z), 1e-4));
        occlusion += select(0.0, 1.0, scene_z >= sz + bias) * range;
    }
    return 1.0 - occlusion / f32(max(count, 1u));
}

fn fast_acos(x: f32) -> f32 {
    return acos(clamp(x, -1.0, 1.0));
}

fn gtao(pixel: vec2<f32>, noise_at: vec2<f32>, p: vec3<f32>, n: vec3<f32>) -> f32 {
    let radius = ssao.shape.x;
    let slices = unspecialised_u32(u32(ssao.method.y), p.z);
    let steps = unspecialised_u32(u32(ssao.method.z), p.z);
    let v = normalize(-p);
    let radius_px = radius * ssao.shape.w / max(-p.z, 1e-3);
    if radius_px < 1.0 {
        return 1.0;
    }
    // XeGTAO's distance falloff: samples fade out over the outer 61.5 % of the radius.
    let falloff_range = 0.615 * radius;
    let falloff_mul = -1.0 / falloff_range;
    let falloff_add = (radius - falloff_range) / falloff_range + 1.0;
    let jitter = ssao.method.w;
    // The slices turn by a quarter of their spacing over each 2x2 of texels (a Bayer order),
    // which the blur's box averages whole; the steps take interleaved gradient noise.
    let cell = vec2<u32>(noise_at) % vec2<u32>(2u);
    let slice_noise = mix(0.5, (f32((cell.x * 2u + cell.y * 3u) % 4u) + 0.5) / 4.0, jitter);
    let step_noise = mix(0.5, pixel_jitter(noise_at + vec2<f32>(37.0, 17.0), 0.0), jitter);
    var visibility = 0.0;
    for (var s = 0u; s < slices; s += 1u) {
        let phi = (f32(s) + slice_noise) / f32(slices) * PI;
        let dir = vec3<f32>(cos(phi), sin(phi), 0.0);
        // View-space +y is up, the image's +y is down.
        let omega = vec2<f32>(dir.x, -dir.y) * radius_px;
        let ortho = dir - dot(dir, v) * v;
        let axis = normalize(cross(ortho, v));
        let proj_n = n - axis * dot(n, axis);
        let proj_len = length(proj_n);
        if proj_len < 1e-4 {
            visibility += 1.0;
            continue;
        }
        let sign_n = select(-1.0, 1.0, dot(ortho, proj_n) >= 0.0);
        let cos_n = saturate(dot(proj_n, v) / proj_len);
        let ang_n = sign_n * fast_acos(cos_n);
        let low0 = cos(ang_n + 0.5 * PI);
        let low1 = cos(ang_n - 0.5 * PI);
        var hc0 = low0;
        var hc1 = low1;
        for (var j = 0u; j < steps; j += 1u) {
            var t = (f32(j) + step_noise) / f32(steps);
            t = t * t;
            var off = omega * t;
            // At least one pixel away along the larger axis, or the centre samples itself.
            let len = max(abs(off.x), abs(off.y));
            off = off * (max(len, 1.0) / max(len, 1e-6));
            for (var side = 0u; side < 2u; side += 1u) {
                let q = pixel + select(off, -off, side == 1u);
                let d = depth_at(q);
                // The sky occludes nothing; the pixel itself is no horizon.
                if d <= 0.0 || all(floor(q) == floor(pixel)) {
                    continue;
                }
                let delta = view_position(floor(q) + 0.5, d) - p;
                let dist = length(delta);
                if dist < 1e-5 {
                    continue;
                }
                let c = dot(delta / max(dist, 1e-6), v);
                let w = saturate(dist * falloff_mul + falloff_add);
                if side == 0u {
                    hc0 = max(hc0, mix(low0, c, w));
                } else {
                    hc1 = max(hc1, mix(low1, c, w));
                }
            }
        }
        var h0 = -fast_acos(hc1);
        var h1 = fast_acos(hc0);
        h0 = ang_n + clamp(h0 - ang_n, -0.5 * PI, 0.5 * PI);
        h1 = ang_n + clamp(h1 - ang_n, -0.5 * PI, 0.5 * PI);
        let sin_n = sin(ang_n);
        let arc0 = (cos_n + 2.0 * h0 * sin_n - cos(2.0 * h0 - ang_n)) * 0.25;
        let arc1 = (cos_n + 2.0 * h1 * sin_n - cos(2.0 * h1 - ang_n)) * 0.25;
        visibility += proj_len * (arc0 + arc1);
    }
    return visibility / f32(max(slices, 1u));
}

// The traced texels that see a surface, as a depth the trace's own pass tests against: the
// frame's depth at the pixel each texel traces, 0 where it sees the sky.
@fragment
fn fs_surfaces(@builtin(position) frag: vec4<f32>) -> @builtin(frag_depth) f32 {
    let size = vec2<i32>(textureDimensions(gbuf_depth));
    return textureLoad(gbuf_depth, min(vec2<i32>(frag.xy) * i32(ssao.frame.z), size - 1), 0);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(gbuf_depth));
    let q = min(vec2<i32>(frag.xy) * i32(ssao.frame.z), size - 1);
    let pixel = vec2<f32>(q) + 0.5;
    let depth = textureLoad(gbuf_depth, q, 0);
    if depth <= 0.0 {
        return vec4<f32>(1.0, 0.0, 0.0, 1.0);
    }
    let p = view_position(pixel, depth);
    let n_world = textureLoad(gbuf_normal, q, 0).xyz;
    let n = normalize((view.view_from_world * vec4<f32>(n_world, 0.0)).xyz + vec3<f32>(0.0, 0.0, 1e-6));
    var vis = 1.0;
    if unspecialised_bool(ssao.method.x < 0.5, depth) {
        let world = world_from_pixel(view, pixel, depth);
        vis = hemisphere(pixel, frag.xy, world, normalize(n_world));
    } else {
        vis = gtao(pixel, frag.xy, p, n);
    }
    vis = pow(saturate(vis), ssao.shape.y);
    return vec4<f32>(vis, -p.z, 0.0, 1.0);
}
