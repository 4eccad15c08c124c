// G-buffer layout (written by passes/gbuffer.wgsl, read by lighting and debug taps):
//   albedo   Rgba8UnormSrgb  rgb base colour (linear after sampling), a material AO
//   normal   Rgba16Float     xyz world-space unit normal (normal-mapped), w 1 on geometry
//   material Rgba8Unorm      r perceptual roughness, g metalness, b normal-map strength used, a 1
//   emissive Rgba16Float     rgb emitted luminance (cd/m^2, before pre-exposure)
//   depth    Depth32Float    reverse-Z device depth (0 = sky)
#define_import_path pavilion::gbuffer

struct GBufferOut {
    @location(0) albedo: vec4<f32>,
    @location(1) normal: vec4<f32>,
    @location(2) material: vec4<f32>,
    @location(3) emissive: vec4<f32>,
};

// The G-buffer pass's switches, read by every pass that evaluates materials (gbuffer,
// transparent). Rust side: GBufferOptionsGpu in src/render/passes/gbuffer.rs.
struct GBufferOptions {
    // x 1 = use normal maps, y 1 = use roughness/metalness maps, z 1 = use occlusion maps, w unused.
    flags: vec4<f32>,
};
