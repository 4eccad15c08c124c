// The viewport's value range: the finite minimum and maximum of the shown channel(s) of a tap
// and the count of non-finite values, reduced on the GPU (the window reads 16 bytes back, not
// the image). Floats are compared as order-preserving unsigned bits.

struct ViewportParams {
    mode: vec4<u32>,
    range: vec4<f32>,
};

@group(0) @binding(0) var<uniform> params: ViewportParams;
@group(0) @binding(1) var tap: texture_2d<f32>;
// [0] minimum, [1] maximum (ordered bits; cleared to 0xffffffff and 0), [2] non-finite count.
@group(0) @binding(2) var<storage, read_write> stats: array<atomic<u32>, 4>;

var<workgroup> lo: atomic<u32>;
var<workgroup> hi: atomic<u32>;
var<workgroup> bad: atomic<u32>;

fn to_ordered(x: f32) -> u32 {
    let u = bitcast<u32>(x);
    return select(u | 0x80000000u, ~u, (u & 0x80000000u) != 0u);
}

fn non_finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) == 0x7f800000u;
}

fn add(x: f32) {
    if non_finite(x) {
        atomicAdd(&bad, 1u);
    } else {
        atomicMin(&lo, to_ordered(x));
        atomicMax(&hi, to_ordered(x));
    }
}

@compute @workgroup_size(8, 8, 1)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) local: u32) {
    if local == 0u {
        atomicStore(&lo, 0xffffffffu);
        atomicStore(&hi, 0u);
        atomicStore(&bad, 0u);
    }
    workgroupBarrier();
    let size = textureDimensions(tap);
    if id.x < size.x && id.y < size.y {
        let c = textureLoad(tap, vec2<i32>(id.xy), 0);
        let channel = params.mode.x;
        if channel == 0u {
            add(c.r);
            add(c.g);
            add(c.b);
        } else {
            add(c[channel - 1u]);
        }
    }
    workgroupBarrier();
    if local == 0u {
        atomicMin(&stats[0], atomicLoad(&lo));
        atomicMax(&stats[1], atomicLoad(&hi));
        atomicAdd(&stats[2], atomicLoad(&bad));
    }
}
