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

// The draw's object as the geometry passes read it, its matrices' columns: per instance, from
// the objects' vertex buffer (src/render/pipelines.rs, OBJECT_ATTRIBUTES), the draw's first
// instance its index. A driver fetches it once for the draw; an index into a storage buffer by
// the instance is a load per vertex on lavapipe. Where it is (all the depth-only casters read):
struct PlacementIn {
    @location(5) world_x: vec4<f32>,
    @location(6) world_y: vec4<f32>,
    @location(7) world_z: vec4<f32>,
    @location(8) world_w: vec4<f32>,
};

// and how its normals turn, with its flags.
struct OrientationIn {
    @location(9) normal_x: vec4<f32>,
    @location(10) normal_y: vec4<f32>,
    @location(11) normal_z: vec4<f32>,
    @location(12) normal_w: vec4<f32>,
    @location(13) flags: vec4<f32>,
};

fn world_from_local(p: PlacementIn) -> mat4x4<f32> {
    return mat4x4<f32>(p.world_x, p.world_y, p.world_z, p.world_w);
}

fn object_of(p: PlacementIn, o: OrientationIn) -> Object {
    return Object(world_from_local(p), mat4x4<f32>(o.normal_x, o.normal_y, o.normal_z, o.normal_w), o.flags);
}

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) tangent: vec4<f32>,
    @location(3) uv: vec2<f32>,
    // Linear RGBA, white where the mesh has none (applied only when Object.flags.x is 1).
    @location(4) color: vec4<f32>,
};
