// ocean (resolve): the transformed work buffers to the textures the water samples: per
// cascade the displacement (x, height, z) and the slopes, the Jacobian of the horizontal
// displacement and foam. The surface breaks where the whole sea's Jacobian falls below the
// threshold: this cascade's J plus the other cascades' (read where this texel lies, first order),
// and the sub-grid waves' Gaussian first-order part of known variance, so the chance that it
// breaks is Phi((threshold - J) / sigma). The Jacobian is the linear sea's own (its orbital
// displacement, lambda = 1): how choppy the surface is drawn does not make it break. The cover
// it leaves builds and fades with the decay time, and it rides with the water (the grid is
// Lagrangian). The (-1)^(x+z) factor moves k = 0 to the array's corner.
// Reads: ocean.work, the previous foam. Writes: ocean.displacement, ocean.derivatives.
#import pavilion::ocean::{OceanFrame, normal_cdf}
#import pavilion::math::unspecialised_bool

@group(0) @binding(0) var<uniform> frame: OceanFrame;
@group(0) @binding(1) var<storage, read> work_a: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> work_b: array<vec4<f32>>;
@group(0) @binding(3) var previous: texture_2d_array<f32>;
@group(0) @binding(4) var out_displacement: texture_storage_2d_array<rgba16float, write>;
@group(0) @binding(5) var out_derivatives: texture_storage_2d_array<rgba16float, write>;

// The other cascades' Jacobians less one where this texel lies, from the previous step (a
// frame's lag): with this cascade's, the first-order Jacobian of the whole resolved sea.
fn others_jacobian(c: u32, texel: vec2<u32>, n: u32) -> f32 {
    let world = vec2<f32>(texel) / f32(n) * frame.lengths[c];
    var sum = 0.0;
    for (var o = 0u; o < 3u; o++) {
        if o == c {
            continue;
        }
        // The nearest grid point: grid point j is the field at j * length / n.
        let t = vec2<u32>(fract(world / frame.lengths[o]) * f32(n) + 0.5) % n;
        sum += textureLoad(previous, vec2<i32>(t), i32(o), 0).z - 1.0;
    }
    return sum;
}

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
    // The linear sea's displacement derivatives (lambda = 1), and the drawn surface's.
    let ax = b.y;
    let az = b.z;
    let axz = b.w;
    let jacobian = (1.0 + ax) * (1.0 + az) - axz * axz;
    let lambda = frame.params.z;
    let dxdx = lambda * ax;
    let dzdz = lambda * az;
    // The first step knows only this cascade; later ones the whole resolved sea, and only the
    // sub-grid waves remain to be taken as Gaussian (so the foam gathers where the sea folds).
    var sea_jacobian = jacobian;
    var sigma = max(frame.breaking[id.z], 1e-3);
    let later = unspecialised_bool(frame.foam.w > 0.5, f32(id.x));
    if later {
        sea_jacobian = jacobian + others_jacobian(id.z, id.xy, n);
        sigma = max(frame.breaking.w, 1e-3);
    }
    let breaking = normal_cdf((frame.foam.x - sea_jacobian) / sigma);
    // Foam relaxes towards gain x the breaking probability with the decay time: where breaking
    // persists the cover is gain x p, after it stops it fades to 1/e in the decay time. The
    // first frame starts at that balance.
    let balance = breaking * frame.foam.y;
    var foam = saturate(balance);
    if later {
        let old = textureLoad(previous, vec2<i32>(id.xy), i32(id.z), 0).w;
        let keep = exp(-frame.foam.z / max(frame.params.w, 1e-3));
        foam = saturate(old * keep + balance * (1.0 - keep));
    }
    let p = vec2<i32>(id.xy);
    textureStore(out_displacement, p, i32(id.z), vec4<f32>(dx, height, dz, 1.0));
    // Slopes of the displaced surface (chain rule through the choppy displacement).
    let slope = vec2<f32>(sx / max(1.0 + dxdx, 0.1), sz / max(1.0 + dzdz, 0.1));
    textureStore(out_derivatives, p, i32(id.z), vec4<f32>(slope, jacobian, foam));
}
