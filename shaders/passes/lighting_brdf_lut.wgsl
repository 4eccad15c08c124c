// lighting (split-sum BRDF table): scale A and bias B on F0 of the environment's specular
// reflection, by N.V (u) and perceptual roughness (v), for the height-correlated Smith GGX
// BRDF of shaders/lib/brdf.wgsl (Karis 2013). 8192 Hammersley samples of the visible normals
// per texel (within 1e-3 of a quadrature everywhere, grazing and rough included); computed once.
// Writes: lighting.brdf_lut (r A, g B). Taps: lighting.brdf_lut.
#import pavilion::math::PI
#import pavilion::brdf::{alpha_from_roughness, v_smith_ggx_correlated}

@group(0) @binding(0) var out_lut: texture_storage_2d<rgba16float, write>;

const SIZE: u32 = 64u;
const SAMPLES: u32 = 8192u;
// Samples summed per block before the blocks are summed: f32 sums of thousands of values near 1
// would otherwise lose ~1e-4 to rounding.
const BLOCK: u32 = 64u;

fn radical_inverse(bits_in: u32) -> f32 {
    var bits = bits_in;
    bits = (bits << 16u) | (bits >> 16u);
    bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
    bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
    bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
    bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
    return f32(bits) * 2.3283064365386963e-10;
}

// A visible normal of the GGX surface seen from `v` (tangent space, z up), after Heitz 2018,
// "Sampling the GGX Distribution of Visible Normals": the normals a ray from `v` actually hits,
// so no sample is wasted on microfacets facing away and grazing views converge like the rest.
fn sample_vndf(v: vec3<f32>, alpha: f32, u: vec2<f32>) -> vec3<f32> {
    let vh = normalize(vec3<f32>(alpha * v.x, alpha * v.y, v.z));
    let lensq = vh.x * vh.x + vh.y * vh.y;
    var t1 = vec3<f32>(1.0, 0.0, 0.0);
    if lensq > 0.0 {
        t1 = vec3<f32>(-vh.y, vh.x, 0.0) * inverseSqrt(lensq);
    }
    let t2 = cross(vh, t1);
    let r = sqrt(u.x);
    let phi = 2.0 * PI * u.y;
    let p1 = r * cos(phi);
    let s = 0.5 * (1.0 + vh.z);
    let p2 = (1.0 - s) * sqrt(max(1.0 - p1 * p1, 0.0)) + s * r * sin(phi);
    let nh = p1 * t1 + p2 * t2 + sqrt(max(0.0, 1.0 - p1 * p1 - p2 * p2)) * vh;
    return normalize(vec3<f32>(alpha * nh.x, alpha * nh.y, max(nh.z, 1e-6)));
}

// Smith's masking of the view direction for GGX.
fn g1_smith(mu: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    return 2.0 * mu / (mu + sqrt(a2 + (1.0 - a2) * mu * mu));
}

@compute @workgroup_size(8, 8, 1)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= SIZE || id.y >= SIZE {
        return;
    }
    let n_dot_v = (f32(id.x) + 0.5) / f32(SIZE);
    let roughness = (f32(id.y) + 0.5) / f32(SIZE);
    let alpha = alpha_from_roughness(roughness);
    let v = vec3<f32>(sqrt(1.0 - n_dot_v * n_dot_v), 0.0, n_dot_v);
    let g1_v = g1_smith(n_dot_v, alpha);
    var a = 0.0;
    var b = 0.0;
    var block_a = 0.0;
    var block_b = 0.0;
    for (var i = 0u; i < SAMPLES; i++) {
        let xi = vec2<f32>((f32(i) + 0.5) / f32(SAMPLES), radical_inverse(i));
        let h = sample_vndf(v, alpha, xi);
        let v_dot_h = max(dot(v, h), 0.0);
        let l = 2.0 * v_dot_h * h - v;
        let n_dot_l = l.z;
        if n_dot_l > 0.0 {
            // pdf(l) = G1(v) D (V.H) / (N.V) / (4 V.H): f N.L / pdf with F factored out is
            // G2 / G1(v), and G2 = 4 N.L N.V times the height-correlated visibility.
            let weight = v_smith_ggx_correlated(n_dot_v, n_dot_l, alpha) * 4.0 * n_dot_l * n_dot_v / g1_v;
            let fc = pow(1.0 - v_dot_h, 5.0);
            block_a += (1.0 - fc) * weight;
            block_b += fc * weight;
        }
        if (i + 1u) % BLOCK == 0u {
            a += block_a;
            b += block_b;
            block_a = 0.0;
            block_b = 0.0;
        }
    }
    textureStore(out_lut, vec2<i32>(id.xy), vec4<f32>(a / f32(SAMPLES), b / f32(SAMPLES), 0.0, 1.0));
}
