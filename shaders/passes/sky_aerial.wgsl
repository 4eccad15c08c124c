// sky (aerial-perspective LUT): in-scattered light and transmittance between the camera and
// 32 depth slices for 32x32 directions of the view frustum (Hillaire 2020 section 5.4),
// slices spaced quadratically to 32 km. One thread marches one direction through all slices.
// Reads: sky.transmittance, sky.multiscatter. Writes: sky.aerial (rgb pre-exposed
// in-scattering, a mean transmittance). Taps: sky.aerial (slice 8).
#import pavilion::view::{View, ray_from_uv}
#import pavilion::math::finite_rgb
#import pavilion::atmosphere::{Atmosphere, AERIAL_SLICES, AERIAL_MAX_KM, integrate_scattering,
    atmosphere_origin, lights_of}

struct SkyLutParams {
    // x steps per slice, y intensity multiplier, z distance multiplier, w unused.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> atmosphere: Atmosphere;
@group(0) @binding(2) var<uniform> lut_params: SkyLutParams;
@group(1) @binding(0) var transmittance_lut: texture_2d<f32>;
@group(1) @binding(1) var multiscatter_lut: texture_2d<f32>;
@group(1) @binding(2) var lut_sampler: sampler;
@group(1) @binding(3) var out_lut: texture_storage_2d_array<rgba16float, write>;

@compute @workgroup_size(8, 8, 1)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = u32(AERIAL_SLICES);
    if id.x >= size || id.y >= size {
        return;
    }
    let uv = (vec2<f32>(id.xy) + 0.5) / AERIAL_SLICES;
    let dir = ray_from_uv(view, uv);
    let origin = atmosphere_origin(atmosphere, view.camera_pos.xyz);
    let lights = lights_of(view.dir_to_sun.xyz, view.sun_top.rgb, view.dir_to_moon.xyz, view.moon_top.rgb);
    let steps = u32(lut_params.params.x);
    var lum = vec3<f32>(0.0);
    var trans = vec3<f32>(1.0);
    var prev = 0.0;
    for (var i = 0u; i < size; i++) {
        let x = (f32(i) + 1.0) / AERIAL_SLICES;
        let t = AERIAL_MAX_KM * x * x * lut_params.params.z;
        // March this slice's segment from where the last one ended.
        let s = integrate_scattering(atmosphere, transmittance_lut, multiscatter_lut, lut_sampler,
            origin + dir * prev, dir, t - prev, steps, lights, false, false);
        lum += trans * s.luminance;
        trans *= s.transmittance;
        prev = t;
        let l = lum * lut_params.params.y * view.camera_pos.w;
        textureStore(out_lut, vec2<i32>(id.xy), i32(i), vec4<f32>(finite_rgb(l), dot(trans, vec3<f32>(1.0 / 3.0))));
    }
}
