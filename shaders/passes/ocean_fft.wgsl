// ocean (FFT): one radix-2 Stockham stage of the inverse FFT (e^{+i}, unnormalised) along the
// rows or the columns of every cascade's work buffers; log2(N) stages per direction, ping-pong
// between two buffer pairs, natural order out (Govindaraju et al. 2008). Each invocation does
// one butterfly of both packed buffers. Reads and writes: ocean.work.
#import pavilion::ocean::cmul

struct Stage {
    // x N, y sub-transform size Ns (1, 2, 4, ... N/2), z 1 = columns, w unused.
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
    let angle = TAU * f32(k) / f32(2u * ns);
    let w = vec2<f32>(cos(angle), sin(angle));
    let i0 = element(line, j, n, base);
    let i1 = element(line, j + n / 2u, n, base);
    let out0 = (j / ns) * ns * 2u + k;
    let o0 = element(line, out0, n, base);
    let o1 = element(line, out0 + ns, n, base);
    let a0 = src_a[i0];
    let a1 = twiddle2(src_a[i1], w);
    dst_a[o0] = a0 + a1;
    dst_a[o1] = a0 - a1;
    let b0 = src_b[i0];
    let b1 = twiddle2(src_b[i1], w);
    dst_b[o0] = b0 + b1;
    dst_b[o1] = b0 - b1;
}
