// The lighting pass's parameters, read by it and by the lanterns' light pass.
// Rust side: src/render/passes/lighting.rs (the `params` array it writes).
#define_import_path pavilion::lighting

struct LightingParams {
    // x ambient intensity, y specular ambient intensity, z shadows on (1/0), w specular mip count.
    params: vec4<f32>,
    // x settled snow cover (0-1), y the top of what the waves wet above the mean water level
    // (m; 0 without a sea), zw unused.
    snow: vec4<f32>,
};
