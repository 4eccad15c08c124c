// Point and spot lights (the lanterns, then the glTF files' KHR_lights_punctual lights):
// positions, intensities, cones and the cube shadow map of each, as six perspective faces in a
// depth array (layer = light * 6 + face). Rust side: src/render/passes/lanterns.rs (LanternsGpu).
#define_import_path pavilion::lanterns

const MAX_LANTERNS: u32 = 8u;

struct Lanterns {
    // x count, y shadows on (1/0), z PCF radius (texels), w shadow map resolution.
    params: vec4<f32>,
    // xyz position (m), w range (m): the light fades to zero there.
    lights: array<vec4<f32>, 8>,
    // rgb luminous intensity (cd, flicker applied), w source radius (m).
    colors: array<vec4<f32>, 8>,
    // clip_from_world of each cube face: +X, -X, +Y, -Y, +Z, -Z.
    faces: array<mat4x4<f32>, 48>,
    // x cos of the outer cone (-2 for a point light), y 1 / (cos inner - cos outer), z shadowed (1/0).
    cones: array<vec4<f32>, 8>,
    // xyz the spot's axis (where it points).
    spots: array<vec4<f32>, 8>,
};

// A spot light's cone at direction `from_light` (unit, from the light towards the point): 1
// inside the inner cone, 0 outside the outer one, smooth between (KHR_lights_punctual's
// recommended falloff). Exactly 1 for a point light.
fn spot_cone(cone: vec4<f32>, axis: vec3<f32>, from_light: vec3<f32>) -> f32 {
    let t = clamp((dot(axis, from_light) - cone.x) * cone.y, 0.0, 1.0);
    return t * t;
}

// The face of a cube map around the light that the direction d falls on.
fn cube_face(d: vec3<f32>) -> u32 {
    let a = abs(d);
    if a.x >= a.y && a.x >= a.z {
        return select(1u, 0u, d.x > 0.0);
    }
    if a.y >= a.z {
        return select(3u, 2u, d.y > 0.0);
    }
    return select(5u, 4u, d.z > 0.0);
}

// Inverse-square falloff windowed to zero at the range (Karis 2013), with the source's
// radius bounding it near the light. Returns illuminance per candela on a surface facing it.
fn point_falloff(dist: f32, range: f32, radius: f32) -> f32 {
    let x = dist / max(range, 1e-3);
    let window = clamp(1.0 - x * x * x * x, 0.0, 1.0);
    return window * window / max(dist * dist, radius * radius);
}

// Where a point falls in light i's cube shadow: the layer (light * 6 + face) and the point,
// pushed along the normal by about a texel at its distance, to project with that face's matrix.
// (The uniform is read at the call site: passing the whole struct by value copies it.)
fn lantern_shadow_layer(light: vec3<f32>, i: u32, resolution: f32, world_pos: vec3<f32>, normal: vec3<f32>) -> vec4<f32> {
    let texel = 2.0 * distance(world_pos, light) / max(resolution, 1.0);
    let p = world_pos + normal * texel * 1.5;
    return vec4<f32>(p, f32(i * 6u + cube_face(p - light)));
}

// Lit fraction from one cube face: 3x3 hardware 2x2 comparisons spread over `spread` texels.
fn lantern_shadow(clip_from_world: mat4x4<f32>, map: texture_depth_2d_array, samp: sampler_comparison,
                  at: vec4<f32>, spread: f32, resolution: f32) -> f32 {
    let clip = clip_from_world * vec4<f32>(at.xyz, 1.0);
    if clip.w <= 0.0 {
        return 1.0;
    }
    let ndc = clip.xyz / clip.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    let reference = ndc.z - 2e-4;
    let r = spread / max(resolution, 1.0);
    let layer = u32(at.w);
    var lit = 0.0;
    for (var y = -1; y <= 1; y++) {
        for (var x = -1; x <= 1; x++) {
            let o = vec2<f32>(f32(x), f32(y)) * r;
            lit += textureSampleCompareLevel(map, samp, clamp(uv + o, vec2<f32>(0.0), vec2<f32>(1.0)), layer, reference);
        }
    }
    return lit / 9.0;
}
