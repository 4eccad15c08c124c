#define_import_path pavilion::math

const PI: f32 = 3.14159265358979;
const INV_PI: f32 = 0.31830988618379;

fn saturate(x: f32) -> f32 {
    return clamp(x, 0.0, 1.0);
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
