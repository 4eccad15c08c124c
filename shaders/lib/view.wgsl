// Coordinate spaces used everywhere in Pavilion:
//   world: right-handed, +Y up, metres. The sea surface is y = 0. North is -Z (before the
//          preset's north offset), east is +X.
//   view:  camera at the origin looking down -Z, +Y up (right-handed, like world).
//   clip:  wgpu/WebGPU clip space, x and y in [-1, 1], +Y up; depth is REVERSE-Z:
//          1.0 at the near plane, 0.0 at the far plane; the depth buffer clears to 0.0 and
//          tests with Greater. Rust side: `render::REVERSE_Z`, `render::DEPTH_CLEAR`.
//   uv:    texture coordinates, (0, 0) at the top-left of the image, +V down.
//   light: shadow clip space of one cascade: orthographic, depth 0 near the light, 1 far.
//   celestial: equatorial frame of the stars, z to the north celestial pole.
// Matrices are named b_from_a and applied as b_from_a * p_a. Rust mirror: render::frame::ViewGpu.
#define_import_path pavilion::view

struct View {
    clip_from_world: mat4x4<f32>,
    world_from_clip: mat4x4<f32>,
    view_from_world: mat4x4<f32>,
    // The previous frame's clip_from_world (temporal reprojection).
    prev_clip_from_world: mat4x4<f32>,
    celestial_from_world: mat4x4<f32>,
    // xyz camera position (m); w the pre-exposure factor applied to all HDR radiance.
    camera_pos: vec4<f32>,
    // width, height, 1/width, 1/height in pixels.
    viewport: vec4<f32>,
    // xyz unit direction towards the sun; w the sun's drawn angular radius (rad).
    dir_to_sun: vec4<f32>,
    // rgb sun illuminance above the atmosphere (lux, tint applied); w fraction of the disc above the horizon.
    sun_top: vec4<f32>,
    // xyz unit direction towards the moon; w its drawn angular radius (rad).
    dir_to_moon: vec4<f32>,
    // rgb moon illuminance above the atmosphere (lux, phase applied); w illuminated fraction of the disc.
    moon_top: vec4<f32>,
    // xyz unit direction towards the directional light (sun by day, moon by night);
    // w 0 no light, 1 the sun, 2 the moon.
    light_dir: vec4<f32>,
    // rgb the directional light's illuminance at the scene after the atmosphere (lux); w unused.
    light_illuminance: vec4<f32>,
    // near (m), far (m), time (s), frame index.
    near_far: vec4<f32>,
    // x star brightness multiplier, y angular size of a pixel (rad), z moon albedo, w airglow (cd/m^2).
    sky: vec4<f32>,
};

// Pixel centre (in pixels) and device depth to world position.
fn world_from_pixel(view: View, pixel: vec2<f32>, depth: f32) -> vec3<f32> {
    let uv = pixel * view.viewport.zw;
    let ndc = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, depth, 1.0);
    let p = view.world_from_clip * ndc;
    return p.xyz / p.w;
}

// Distance along the view axis (m) of reverse-Z device depth `depth` (near at 1, far at 0)
// under the camera's perspective: cheaper than a point through two 4x4 products.
fn view_distance(view: View, depth: f32) -> f32 {
    let near = view.near_far.x;
    let far = view.near_far.y;
    return near * far / (depth * (far - near) + near);
}

// Unit direction from the camera through a pixel centre.
fn ray_from_pixel(view: View, pixel: vec2<f32>) -> vec3<f32> {
    return normalize(world_from_pixel(view, pixel, 0.5) - view.camera_pos.xyz);
}

// Unit direction from the camera through a point of the image in uv.
fn ray_from_uv(view: View, uv: vec2<f32>) -> vec3<f32> {
    return ray_from_pixel(view, uv * view.viewport.xy);
}

// A thin lens's focus distance (m): `focus` itself, or with `focus` 0 (autofocus) the view
// depth of the scene at the image centre, `far` where that is sky. (The matrices are passed
// rather than the whole View, which would be copied at every call.)
fn lens_focus(focus: f32, depth: texture_depth_2d, world_from_clip: mat4x4<f32>, view_from_world: mat4x4<f32>, far: f32) -> f32 {
    if focus > 0.0 {
        return focus;
    }
    let size = textureDimensions(depth);
    let d = textureLoad(depth, vec2<i32>(size / 2u), 0);
    if d <= 0.0 {
        return far;
    }
    // The centre texel's centre in NDC: x, y within half a texel of 0.
    let uv = (vec2<f32>(size / 2u) + 0.5) / vec2<f32>(size);
    let p = world_from_clip * vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, d, 1.0);
    return -(view_from_world * vec4<f32>(p.xyz / p.w, 1.0)).z;
}
