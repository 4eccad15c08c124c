// ocean (resolve): the transformed work buffers to the textures the water samples: per
// cascade the displacement (x, height, z) and the slopes, the Jacobian of the horizontal
// displacement and foam, which appears where the surface folds (J below the threshold) and
// decays exponentially over time. The (-1)^(x+z) factor moves k = 0 to the array's corner.
// Reads: ocean.work, the previous foam. Writes: ocean.displacement, ocean.derivatives.
#import pavilion::ocean::OceanFrame

@group(0) @binding(0) var<uniform> frame: OceanFrame;
@group(0) @binding(1) var<storage, read> work_a: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> work_b: array<vec4<f32>>;
@group(0) @binding(3) var previous: texture_2d_array<f32>;
@group(0) @binding(4) var out_displacement: texture_storage_2d_array<rgba16float, write>;
@group(0) @binding(5) var out_derivatives: texture_storage_2d_array<rgba16float, write>;

@compute @workgroup_size(8, 8, 1)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = u32(frame.params.x);
    if id.x >= n || id.y >= n {
        return;
    }
    let idx = id.z * n * n + id.y * n + id.x;
    let sign = select(1.0, -1.0, ((id.x + id.y) & 1u) == 1u);
    let a = work_a[idx] * sign;
    let b = work_b[idx] * sign;
    let height = a.x;
    let dx = a.y;
    let dz = a.z;
    let sx = a.w;
    let sz = b.x;
    let dxdx = b.y;
    let dzdz = b.z;
    let dxdz = b.w;
    let jacobian = (1.0 + dxdx) * (1.0 + dzdz) - dxdz * dxdz;
    let fresh = clamp((frame.foam.x - jacobian) * frame.foam.y, 0.0, 1.0);
    var foam = fresh;
    if frame.foam.w > 0.5 {
        let old = textureLoad(previous, vec2<i32>(id.xy), i32(id.z), 0).w;
        foam = max(fresh, old * exp(-frame.foam.z / max(frame.params.w, 1e-3)));
    }
    let p = vec2<i32>(id.xy);
    textureStore(out_displacement, p, i32(id.z), vec4<f32>(dx, height, dz, 1.0));
    // Slopes of the displaced surface (chain rule through the choppy displacement).
    let slope = vec2<f32>(sx / max(1.0 + dxdx, 0.1), sz / max(1.0 + dzdz, 0.1));
    textureStore(out_derivatives, p, i32(id.z), vec4<f32>(slope, jacobian, foam));
}
