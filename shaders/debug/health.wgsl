// Image health of a finished frame: NaN and Inf pixels of the HDR image, pixels clipped to
// white or crushed to black after tone mapping, and a histogram of the HDR luminance in EV
// (log2 of the pre-exposed value; 0 is the display's white before the tone curve).
// Each workgroup counts in shared memory and adds its totals once.
#import pavilion::color::luminance

@group(0) @binding(0) var hdr: texture_2d<f32>;
@group(0) @binding(1) var ldr: texture_2d<f32>;
// [0] NaN, [1] Inf, [2] clipped, [3] crushed, [4..8) spare, [8..72) histogram.
@group(0) @binding(2) var<storage, read_write> counts: array<atomic<u32>>;

const BINS: u32 = 64u;
const EV_MIN: f32 = -16.0;
const EV_MAX: f32 = 8.0;
// sRGB 254.5/255 and 0.5/255 in linear: what quantises to full white and to black.
const CLIP: f32 = 0.99545;
const CRUSH: f32 = 0.000152;

var<workgroup> local: array<atomic<u32>, 72>;

fn is_nan(x: f32) -> bool {
    // NaN is the only value that is not equal to itself; the bit test survives fast-math.
    let b = bitcast<u32>(x);
    return (b & 0x7f800000u) == 0x7f800000u && (b & 0x007fffffu) != 0u;
}

fn is_inf(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7fffffffu) == 0x7f800000u;
}

@compute @workgroup_size(8, 8)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    for (var i = li; i < 72u; i += 64u) {
        atomicStore(&local[i], 0u);
    }
    workgroupBarrier();
    let size = textureDimensions(hdr);
    if id.x < size.x && id.y < size.y {
        let c = textureLoad(hdr, vec2<i32>(id.xy), 0).rgb;
        let nan = is_nan(c.r) || is_nan(c.g) || is_nan(c.b);
        let inf = is_inf(c.r) || is_inf(c.g) || is_inf(c.b);
        if nan {
            atomicAdd(&local[0], 1u);
        } else if inf {
            atomicAdd(&local[1], 1u);
        } else {
            let ev = log2(max(luminance(c), 1e-30));
            let t = clamp((ev - EV_MIN) / (EV_MAX - EV_MIN), 0.0, 0.999999);
            atomicAdd(&local[8u + u32(t * f32(BINS))], 1u);
        }
        let d = textureLoad(ldr, vec2<i32>(min(id.xy, textureDimensions(ldr) - 1u)), 0).rgb;
        let m = max(max(d.r, d.g), d.b);
        if m >= CLIP {
            atomicAdd(&local[2], 1u);
        } else if m <= CRUSH {
            atomicAdd(&local[3], 1u);
        }
    }
    workgroupBarrier();
    for (var i = li; i < 72u; i += 64u) {
        let v = atomicLoad(&local[i]);
        if v > 0u {
            atomicAdd(&counts[i], v);
        }
    }
}
