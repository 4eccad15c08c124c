#define_import_path pavilion::math

const PI: f32 = 3.14159265358979;
const INV_PI: f32 = 0.31830988618379;

fn saturate(x: f32) -> f32 {
    return clamp(x, 0.0, 1.0);
}

// Branches on uniforms: `n` in a form a driver cannot specialise the shader on. `guard` is any
// per-invocation value below 1e30 (a depth, a view-space z, a pixel coordinate). Mesa's
// lavapipe (before 23.1) rewrites a shader with the values of the uniforms that a loop bound
// or a branch reads alone, and compiles it again on every bind without a cache: 5-35 ms a
// pass at any frame size. A bound that also depends on `guard` is left alone; elsewhere the
// select costs one compare.
fn unspecialised_u32(n: u32, guard: f32) -> u32 {
    return select(n, 0u, guard > 1e30);
}

fn unspecialised_i32(n: i32, guard: f32) -> i32 {
    return select(n, 0, guard > 1e30);
}

fn unspecialised_bool(b: bool, guard: f32) -> bool {
    return b & !(guard > 1e30);
}

// Largest finite value written to half-float targets; keeps HDR outputs finite.
const HALF_MAX: f32 = 60000.0;

fn finite_rgb(c: vec3<f32>) -> vec3<f32> {
    // NaN fails every comparison, so select() maps it to 0 as well.
    let ok = c == c;
    return min(select(vec3<f32>(0.0), c, ok), vec3<f32>(HALF_MAX));
}

// Full-screen triangle: vertex index 0..2 to a clip position covering the viewport.
fn fullscreen_position(index: u32) -> vec4<f32> {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
}
