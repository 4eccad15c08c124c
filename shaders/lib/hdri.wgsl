// HDRI environments: a lat-long map looked up by world direction. The map's centre (u = 0.5)
// lies towards -Z and u = 0.75 towards +X before the map's rotation about +Y; the top row is
// the zenith. Mirrors src/scene/hdri.rs (`uv_of_dir`, `to_world`).
#define_import_path pavilion::hdri
#import pavilion::math::PI

struct Hdri {
    // x cos, y sin of the map's rotation; z cd/m^2 per stored value; w the texture's width.
    params: vec4<f32>,
};

// The map's (u, v) seen in world direction `dir`: the world turned back by the rotation.
fn hdri_uv(h: Hdri, dir: vec3<f32>) -> vec2<f32> {
    let c = h.params.x;
    let s = h.params.y;
    let d = normalize(vec3<f32>(dir.x * c - dir.z * s, dir.y, dir.x * s + dir.z * c));
    let u = 0.5 + atan2(d.x, -d.z) / (2.0 * PI);
    let v = acos(clamp(d.y, -1.0, 1.0)) / PI;
    return vec2<f32>(fract(u), v);
}

// Radiance (cd/m^2) towards `dir`, from the mip whose texels are `texel_rad` radians across.
// An explicit level: the u seam would fool screen-space derivatives.
fn hdri_radiance(h: Hdri, map: texture_2d<f32>, map_sampler: sampler, dir: vec3<f32>, texel_rad: f32) -> vec3<f32> {
    let lod = max(log2(max(texel_rad, 1e-9) * h.params.w / (2.0 * PI)), 0.0);
    return textureSampleLevel(map, map_sampler, hdri_uv(h, dir), lod).rgb * h.params.z;
}
