// ocean (FFT): radix-2 Stockham stages of the inverse FFT (e^{+i}, unnormalised) along the
// rows or the columns of every cascade's work buffers; log2(N) stages per direction, ping-pong
// between two buffer pairs, natural order out (Govindaraju et al. 2008). A dispatch does one
// stage (`cs_main`, an invocation one butterfly of both packed buffers), or two or three
// (`cs_fused`): an invocation keeps the eight values that only its own butterflies of
// those stages read and write (two pairs' four, or a triple's eight), so a line crosses memory
// once for up to three stages (on
// lavapipe the 128² sea's FFT costs half as much; four stages spill). The fused butterflies
// are the single stages' own, with the same twiddles: the results are the same to the bit.
// Reads and writes: ocean.work.
#import pavilion::ocean::cmul
#import pavilion::math::unspecialised_bool

struct Stage {
    // x N, y sub-transform size Ns of the (first) stage (1, 2, 4, ... N/2), z 1 = columns, w the
    // stages `cs_fused` does (2 or 3).
    params: vec4<u32>,
};

@group(0) @binding(0) var<uniform> stage: Stage;
@group(0) @binding(1) var<storage, read> src_a: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> src_b: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> dst_a: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> dst_b: array<vec4<f32>>;

const TAU: f32 = 6.28318530718;

// Selected, not branched on: a branch on the stage's uniform alone is specialised on by
// lavapipe and compiled again for every stage dispatched (lib/math.wgsl, "Branches on uniforms").
fn element(line: u32, pos: u32, n: u32, base: u32) -> u32 {
    return select(base + line * n + pos, base + pos * n + line, stage.params.z == 1u);
}

fn twiddle2(v: vec4<f32>, w: vec2<f32>) -> vec4<f32> {
    return vec4<f32>(cmul(v.xy, w), cmul(v.zw, w));
}

// The butterfly of a stage of span ns for twiddle index k: (a0 + w a1, a0 - w a1).
fn butterfly(a0: vec4<f32>, a1: vec4<f32>, k: u32, ns: u32) -> array<vec4<f32>, 2> {
    let angle = TAU * f32(k) / f32(2u * ns);
    let t = twiddle2(a1, vec2<f32>(cos(angle), sin(angle)));
    return array<vec4<f32>, 2>(a0 + t, a0 - t);
}

@compute @workgroup_size(64, 1, 1)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = stage.params.x;
    let ns = stage.params.y;
    let j = id.x;
    if j >= n / 2u || id.y >= n {
        return;
    }
    let base = id.z * n * n;
    let line = id.y;
    let k = j % ns;
    let i0 = element(line, j, n, base);
    let i1 = element(line, j + n / 2u, n, base);
    let out0 = (j / ns) * ns * 2u + k;
    let o0 = element(line, out0, n, base);
    let o1 = element(line, out0 + ns, n, base);
    let a = butterfly(src_a[i0], src_a[i1], k, ns);
    dst_a[o0] = a[0];
    dst_a[o1] = a[1];
    let b = butterfly(src_b[i0], src_b[i1], k, ns);
    dst_b[o0] = b[0];
    dst_b[o1] = b[1];
}

// Stages of span ns and 2 ns for the values at t + i N/4: the first stage's butterflies t and
// t + N/4 (twiddle index r = t mod ns) write the inputs of the second's g 2ns + r and
// g 2ns + r + ns (indices r and r + ns), which end at g 4ns + r + i ns (g = t / ns).
fn stage_pair(x: array<vec4<f32>, 4>, r: u32, ns: u32) -> array<vec4<f32>, 4> {
    let a = butterfly(x[0], x[2], r, ns);
    let b = butterfly(x[1], x[3], r, ns);
    let c = butterfly(a[0], b[0], r, 2u * ns);
    let d = butterfly(a[1], b[1], r + ns, 2u * ns);
    return array<vec4<f32>, 4>(c[0], d[0], c[1], d[1]);
}

// The eight values at t + q N/8 of both packed buffers of a line.
struct Eighths {
    a: array<vec4<f32>, 8>,
    b: array<vec4<f32>, 8>,
};

fn load_eighths(line: u32, t: u32, n: u32, base: u32) -> Eighths {
    var v: Eighths;
    for (var q = 0u; q < 8u; q++) {
        let i = element(line, t + q * (n / 8u), n, base);
        v.a[q] = src_a[i];
        v.b[q] = src_b[i];
    }
    return v;
}

// Writes value q at first.x + q ns (q < 4), and at first.y + (q - 4) ns.
fn store_fours(line: u32, first: vec2<u32>, ns: u32, n: u32, base: u32, v: Eighths) {
    for (var q = 0u; q < 8u; q++) {
        let o = element(line, select(first.y, first.x, q < 4u) + (q % 4u) * ns, n, base);
        dst_a[o] = v.a[q];
        dst_b[o] = v.b[q];
    }
}

// Where the values of invocation t of a dispatch of `count` stages from span ns begin.
fn first_out(t: u32, ns: u32, count: u32) -> u32 {
    return (t / ns) * (ns << count) + t % ns;
}

// Two pairs of stages: t's (its quarters are the even eighths) and t + N/8's (the odd ones).
fn two_pairs(x: Eighths, t: u32, u: u32, ns: u32) -> Eighths {
    let a0 = stage_pair(array<vec4<f32>, 4>(x.a[0], x.a[2], x.a[4], x.a[6]), t % ns, ns);
    let a1 = stage_pair(array<vec4<f32>, 4>(x.a[1], x.a[3], x.a[5], x.a[7]), u % ns, ns);
    let b0 = stage_pair(array<vec4<f32>, 4>(x.b[0], x.b[2], x.b[4], x.b[6]), t % ns, ns);
    let b1 = stage_pair(array<vec4<f32>, 4>(x.b[1], x.b[3], x.b[5], x.b[7]), u % ns, ns);
    return Eighths(
        array<vec4<f32>, 8>(a0[0], a0[1], a0[2], a0[3], a1[0], a1[1], a1[2], a1[3]),
        array<vec4<f32>, 8>(b0[0], b0[1], b0[2], b0[3], b1[0], b1[1], b1[2], b1[3]),
    );
}

// Stages of span ns, 2 ns and 4 ns for the values at t + i N/8: within them the Stockham
// stages again, on eight values (the local butterfly j of local span m is the global one of
// twiddle index r + (j mod m) ns), which end at g 8ns + r + i ns.
fn stage_triple(x: array<vec4<f32>, 8>, r: u32, ns: u32) -> array<vec4<f32>, 8> {
    var v = x;
    var w: array<vec4<f32>, 8>;
    for (var q = 0u; q < 3u; q++) {
        let m = 1u << q;
        for (var j = 0u; j < 4u; j++) {
            let k = j & (m - 1u);
            let o = ((j - k) << 1u) + k;
            let b = butterfly(v[j], v[j + 4u], r + k * ns, ns * m);
            w[o] = b[0];
            w[o + m] = b[1];
        }
        v = w;
    }
    return v;
}

// Two stages (stage.params.w = 2: two pairs, t's and t + N/8's) or three (a triple) of
// eight values.
@compute @workgroup_size(64, 1, 1)
fn cs_fused(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = stage.params.x;
    let ns = stage.params.y;
    let t = id.x;
    if t >= n / 8u || id.y >= n {
        return;
    }
    let base = id.z * n * n;
    let x = load_eighths(id.y, t, n, base);
    // Per invocation, so lavapipe does not specialise on the count (lib/math.wgsl).
    if unspecialised_bool(stage.params.w == 3u, f32(t)) {
        let first = first_out(t, ns, 3u);
        let out = Eighths(stage_triple(x.a, t % ns, ns), stage_triple(x.b, t % ns, ns));
        store_fours(id.y, vec2<u32>(first, first + 4u * ns), ns, n, base, out);
    } else {
        let u = t + n / 8u;
        store_fours(id.y, vec2<u32>(first_out(t, ns, 2u), first_out(u, ns, 2u)), ns, n, base, two_pairs(x, t, u, ns));
    }
}
