// ocean (evolve): the initial spectrum h0(k) to h(k, t) = h0(k) e^{iwt} + conj(h0(-k)) e^{-iwt}
// with w = sqrt(g k) (quantised to the loop), and from it the spectra of the eight fields, packed two per complex
// transform: (h, Dx), (Dz, dh/dx), (dh/dz, dDx/dx), (dDz/dz, dDx/dz). Also writes |h(k, t)|
// for the spectrum tap. Reads: ocean.h0 (uploaded from the CPU). Writes: ocean.work.
#import pavilion::ocean::{OceanFrame, cmul, conj, mul_i}

@group(0) @binding(0) var<uniform> frame: OceanFrame;
@group(0) @binding(1) var<storage, read> h0: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read_write> out_a: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> out_b: array<vec4<f32>>;
@group(0) @binding(4) var spectrum_tap: texture_storage_2d_array<rgba16float, write>;

const GRAVITY: f32 = 9.80665;
const TAU: f32 = 6.28318530718;

@compute @workgroup_size(8, 8, 1)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = u32(frame.params.x);
    if id.x >= n || id.y >= n {
        return;
    }
    let c = id.z;
    let base = c * n * n;
    let idx = base + id.y * n + id.x;
    let half = i32(n / 2u);
    let k = vec2<f32>(f32(i32(id.x) - half), f32(i32(id.y) - half)) * (TAU / frame.lengths[c]);
    let kl = length(k);
    // Dispersion quantised to the loop (lengths.w = 2 pi / loop), so the ocean repeats.
    let w0 = frame.lengths.w;
    let w = floor(sqrt(GRAVITY * kl) / w0) * w0 * frame.params.y;
    let e = vec2<f32>(cos(w), sin(w));
    let mx = (n - id.x) % n;
    let mz = (n - id.y) % n;
    let h = cmul(h0[idx], e) + cmul(conj(h0[base + mz * n + mx]), conj(e));
    var u = vec2<f32>(0.0);
    if kl > 1e-6 {
        u = k / kl;
    }
    let lambda = frame.params.z;
    // The displacement is drawn choppy (x lambda); its derivatives are the linear sea's own
    // (lambda = 1), which breaking is judged by: the resolve applies lambda for the slopes.
    let dx1 = -mul_i(h) * u.x;
    let dz1 = -mul_i(h) * u.y;
    let dx = dx1 * lambda;
    let dz = dz1 * lambda;
    let sx = mul_i(h) * k.x;
    let sz = mul_i(h) * k.y;
    let dxdx = mul_i(dx1) * k.x;
    let dzdz = mul_i(dz1) * k.y;
    let dxdz = mul_i(dx1) * k.y;
    // Pack a + i b for two real fields a, b.
    out_a[idx] = vec4<f32>(h + mul_i(dx), dz + mul_i(sx));
    out_b[idx] = vec4<f32>(sz + mul_i(dxdx), dzdz + mul_i(dxdz));
    textureStore(spectrum_tap, vec2<i32>(id.xy), i32(c), vec4<f32>(length(h), length(h0[idx]), kl, 1.0));
}
