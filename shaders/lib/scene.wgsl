// Per-draw objects, materials and the vertex layout shared by the geometry passes.
// Rust side: src/render/scene_gpu.rs (ObjectGpu, MaterialGpu, Vertex).
#define_import_path pavilion::scene

struct Object {
    world_from_local: mat4x4<f32>,
    // Inverse transpose of world_from_local's upper 3x3, in a 4x4 for alignment.
    normal_from_local: mat4x4<f32>,
    // x 1 when the mesh has vertex colours (COLOR_0), yzw unused.
    flags: vec4<f32>,
};

struct Material {
    // Linear base colour times the preset's tint; a = alpha.
    base_color: vec4<f32>,
    // rgb emissive (cd/m^2), w roughness factor.
    emissive_roughness: vec4<f32>,
    // x metalness factor, y normal-map scale, z alpha mode (0 opaque, 1 mask, 2 blend), w alpha cutoff.
    params: vec4<f32>,
};

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) tangent: vec4<f32>,
    @location(3) uv: vec2<f32>,
    // Linear RGBA, white where the mesh has none (applied only when Object.flags.x is 1).
    @location(4) color: vec4<f32>,
};
