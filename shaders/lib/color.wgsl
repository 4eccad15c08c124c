#define_import_path pavilion::color

// Rec. 709 / sRGB primaries, linear.
fn luminance(c: vec3<f32>) -> f32 {
    return dot(c, vec3<f32>(0.2126, 0.7152, 0.0722));
}
