// The workbench's viewport: a tap (copied to Rgba32Float) shown with a channel choice, a value
// range (manual, or the one viewport_range.wgsl found), false colour and NaN/Inf highlight,
// into the display-encoded texture the window draws. Non-finite values are found by their bits: a
// compiler may assume that x != x never holds.
#import pavilion::math::fullscreen_position
#import pavilion::color::linear_to_srgb

struct ViewportParams {
    // x channel (0 rgb, 1..4 r g b a alone); y mode (0 the tap's own display encoding,
    // 1 remap the range to black..white, 2 false colour); z the tap's kind (0 colour, 1 data,
    // 2 normal, 3 depth, 4 shadow depth, 5 HDR); w flags (1 auto range, 2 highlight NaN/Inf).
    mode: vec4<u32>,
    // x, y the manual range; z, w near and far of a depth tap (m).
    range: vec4<f32>,
};

@group(0) @binding(0) var<uniform> params: ViewportParams;
@group(0) @binding(1) var tap: texture_2d<f32>;
// Finite minimum and maximum as order-preserving bits, and the count of non-finite values.
@group(0) @binding(2) var<storage, read> stats: array<u32, 4>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

fn non_finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) == 0x7f800000u;
}

fn is_nan(x: f32) -> bool {
    return non_finite(x) && (bitcast<u32>(x) & 0x007fffffu) != 0u;
}

// Inverse of the order-preserving map in viewport_range.wgsl.
fn from_ordered(u: u32) -> f32 {
    return bitcast<f32>(select(~u, u & 0x7fffffffu, (u & 0x80000000u) != 0u));
}

// A perceptually ordered ramp (dark blue, teal, green, yellow), display-encoded.
fn ramp(t: f32) -> vec3<f32> {
    let s = clamp(t, 0.0, 1.0) * 3.0;
    let i = min(u32(floor(s)), 2u);
    let f = s - f32(i);
    var stops = array<vec3<f32>, 4>(vec3<f32>(0.05, 0.03, 0.35), vec3<f32>(0.1, 0.45, 0.6), vec3<f32>(0.3, 0.75, 0.35), vec3<f32>(0.98, 0.9, 0.15));
    return mix(stops[i], stops[i + 1u], f);
}

// The tap's own display encoding (as `TapImage::to_rgba8` on the CPU).
fn natural(c: vec4<f32>, kind: u32) -> vec3<f32> {
    switch kind {
        case 0u: { return linear_to_srgb(clamp(c.rgb, vec3<f32>(0.0), vec3<f32>(1.0))); }
        case 2u: { return c.rgb * 0.5 + 0.5; }
        case 3u: {
            let near = params.range.z;
            let far = params.range.w;
            if c.r <= 0.0 {
                return vec3<f32>(1.0);
            }
            return vec3<f32>(log(max(near / c.r, near) / near) / log(far / near));
        }
        case 5u: { return linear_to_srgb(max(c.rgb, vec3<f32>(0.0)) / (1.0 + max(c.rgb, vec3<f32>(0.0)))); }
        default: { return c.rgb; }
    }
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let c = textureLoad(tap, vec2<i32>(frag.xy), 0);
    let channel = params.mode.x;
    var v = c.rgb;
    if channel > 0u {
        v = vec3<f32>(c[channel - 1u]);
    }
    var shown: vec3<f32>;
    let bad = non_finite(v.x) || non_finite(v.y) || non_finite(v.z);
    if (params.mode.w & 2u) != 0u && bad {
        let nan = is_nan(v.x) || is_nan(v.y) || is_nan(v.z);
        shown = select(vec3<f32>(0.0, 1.0, 1.0), vec3<f32>(1.0, 0.0, 1.0), nan);
    } else if params.mode.y == 0u && channel == 0u {
        shown = natural(c, params.mode.z);
    } else {
        var lo = params.range.x;
        var hi = params.range.y;
        if (params.mode.w & 1u) != 0u {
            lo = select(0.0, from_ordered(stats[0]), stats[0] <= stats[1]);
            hi = select(0.0, from_ordered(stats[1]), stats[0] <= stats[1]);
        }
        let t = (v - vec3<f32>(lo)) / max(hi - lo, 1e-12);
        let raw = params.mode.z == 1u || params.mode.z == 3u || params.mode.z == 4u;
        if params.mode.y == 2u {
            shown = ramp(t.x);
        } else if raw || params.mode.y == 1u {
            shown = clamp(t, vec3<f32>(0.0), vec3<f32>(1.0));
        } else {
            shown = linear_to_srgb(clamp(t, vec3<f32>(0.0), vec3<f32>(1.0)));
        }
    }
    // Display-encoded, as egui's own images are (Rgba8Unorm, sampled as they are stored).
    return vec4<f32>(clamp(shown, vec3<f32>(0.0), vec3<f32>(1.0)), 1.0);
}
