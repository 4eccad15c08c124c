// Cube-map face directions in wgpu's (Vulkan's) convention: faces +X, -X, +Y, -Y, +Z, -Z,
// texel (u, v) in [-1, 1] with u to the right and v down.
#define_import_path pavilion::cubemap

// Mirrors EnvCaptureGpu: the parameters of one face of an environment capture (the sky's,
// environment_capture.wgsl, and an HDRI's, environment_hdri.wgsl).
struct EnvParams {
    // x face size (texels), y the layer's limb-darkening weight (1 stratus, 0 cumulus), z unused,
    // w the face (0-5).
    params: vec4<f32>,
    // rgb the clouds' radiance straight up (pre-exposed), a their opacity (0 without clouds).
    cloud: vec4<f32>,
};

fn cube_dir(face: u32, uv: vec2<f32>) -> vec3<f32> {
    // Branch-free: the face's axis, and the u and v axes on it.
    let f = min(face, 5u);
    let axis = f / 2u;
    let s = select(1.0, -1.0, (f & 1u) == 1u);
    var d = vec3<f32>(0.0);
    if axis == 0u {
        d = vec3<f32>(s, -uv.y, -s * uv.x);
    } else if axis == 1u {
        d = vec3<f32>(uv.x, s, s * uv.y);
    } else {
        d = vec3<f32>(s * uv.x, -uv.y, s);
    }
    return normalize(d);
}

// Solid angle of a texel of a face of `size` texels, at texel centre uv (Driscoll's formula).
fn texel_solid_angle(uv: vec2<f32>, size: f32) -> f32 {
    let h = 1.0 / size;
    let x0 = uv.x - h;
    let x1 = uv.x + h;
    let y0 = uv.y - h;
    let y1 = uv.y + h;
    return area_element(x0, y0) - area_element(x0, y1) - area_element(x1, y0) + area_element(x1, y1);
}

fn area_element(x: f32, y: f32) -> f32 {
    return atan2(x * y, sqrt(x * x + y * y + 1.0));
}
