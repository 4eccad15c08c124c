// sky (sky-view LUT): the sky's luminance around the camera, 192x108 in azimuth and packed
// zenith angle (Hillaire 2020 section 5.3), lit by the sun and the moon. Recomputed when the
// sun, moon, camera altitude or exposure change. Values are pre-exposed.
// Reads: sky.transmittance, sky.multiscatter. Writes: sky.view. Taps: sky.view.
#import pavilion::view::View
#import pavilion::math::finite_rgb
#import pavilion::atmosphere::{Atmosphere, SKY_VIEW_SIZE, sky_view_dir, integrate_scattering,
    atmosphere_origin, lights_of}

struct SkyLutParams {
    // x ray-march steps, y intensity multiplier, z/w unused.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> atmosphere: Atmosphere;
@group(0) @binding(2) var<uniform> lut_params: SkyLutParams;
@group(1) @binding(0) var transmittance_lut: texture_2d<f32>;
@group(1) @binding(1) var multiscatter_lut: texture_2d<f32>;
@group(1) @binding(2) var lut_sampler: sampler;
@group(1) @binding(3) var out_lut: texture_storage_2d<rgba16float, write>;

@compute @workgroup_size(8, 8, 1)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    if f32(id.x) >= SKY_VIEW_SIZE.x || f32(id.y) >= SKY_VIEW_SIZE.y {
        return;
    }
    let origin = atmosphere_origin(atmosphere, view.camera_pos.xyz);
    let uv = (vec2<f32>(id.xy) + 0.5) / SKY_VIEW_SIZE;
    let dir = sky_view_dir(atmosphere, length(origin), uv);
    let lights = lights_of(view.dir_to_sun.xyz, view.sun_top.rgb, view.dir_to_moon.xyz, view.moon_top.rgb);
    let s = integrate_scattering(atmosphere, transmittance_lut, multiscatter_lut, lut_sampler, origin, dir,
        1e9, u32(lut_params.params.x), lights, false, true);
    let l = s.luminance * lut_params.params.y * view.camera_pos.w;
    textureStore(out_lut, vec2<i32>(id.xy), vec4<f32>(finite_rgb(l), 1.0));
}
