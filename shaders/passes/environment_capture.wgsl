// environment (capture): the sky into a cube map around the scene, for image-based
// lighting: the atmosphere from the sky-view LUT, with the cloud layer's average cover
// (opacity and base radiance computed on the CPU from the cloud settings) over the upper
// hemisphere. The sun and moon discs are left out: they are the directional light. A full
// cloud march here crashes lavapipe's driver, and the capture is blurred into irradiance and
// rough reflections anyway. Values are pre-exposed. A fragment shader drawn once per face.
// Reads: sky.view. Writes: environment.cube.
#import pavilion::view::View
#import pavilion::math::{finite_rgb, fullscreen_position}
#import pavilion::cubemap::{EnvParams, cube_dir}
#import pavilion::atmosphere::{Atmosphere, sky_view_uv, atmosphere_origin}

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> atmosphere: Atmosphere;
@group(0) @binding(2) var<uniform> env: EnvParams;
@group(1) @binding(0) var sky_view_lut: texture_2d<f32>;
@group(1) @binding(1) var wrap_sampler: sampler;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let uv = frag.xy / env.params.x * 2.0 - 1.0;
    let dir = cube_dir(u32(env.params.w), uv);
    let origin = atmosphere_origin(atmosphere, view.camera_pos.xyz);
    var l = textureSampleLevel(sky_view_lut, wrap_sampler, sky_view_uv(atmosphere, length(origin), dir), 0.0).rgb;
    // Airglow and starlight, dimmed through the atmosphere roughly by the air mass.
    l += vec3<f32>(0.8, 1.0, 0.9) * view.sky.w * view.camera_pos.w * smoothstep(-0.02, 0.2, dir.y) * 0.7;
    // The layer thins towards the horizon, where the sky shows through the gaps in perspective.
    let cover = env.cloud.a * smoothstep(0.0, 0.15, dir.y);
    // A layer's base darkens towards its limb as 2/3 + mu (the march's limb darkening).
    let limb = mix(1.0, (2.0 / 3.0 + max(dir.y, 0.0)) / (5.0 / 3.0), env.params.y);
    l = mix(l, env.cloud.rgb * limb, cover);
    return vec4<f32>(finite_rgb(l), 1.0);
}
