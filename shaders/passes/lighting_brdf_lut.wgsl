// lighting (split-sum BRDF table): scale A and bias B on F0 of the environment's specular
// reflection, by N.V (u) and perceptual roughness (v), for the height-correlated Smith GGX
// BRDF of shaders/lib/brdf.wgsl (Karis 2013). 512 Hammersley samples per texel; computed once.
// Writes: lighting.brdf_lut (r A, g B). Taps: lighting.brdf_lut.
#import pavilion::math::PI
#import pavilion::brdf::{alpha_from_roughness, v_smith_ggx_correlated}

@group(0) @binding(0) var out_lut: texture_storage_2d<rgba16float, write>;

const SIZE: u32 = 64u;
const SAMPLES: u32 = 512u;

fn radical_inverse(bits_in: u32) -> f32 {
    var bits = bits_in;
    bits = (bits << 16u) | (bits >> 16u);
    bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
    bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
    bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
    bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
    return f32(bits) * 2.3283064365386963e-10;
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
    var a = 0.0;
    var b = 0.0;
    for (var i = 0u; i < SAMPLES; i++) {
        let xi = vec2<f32>(f32(i) / f32(SAMPLES), radical_inverse(i));
        // GGX-distributed half vector.
        let phi = 2.0 * PI * xi.x;
        let cos_t = sqrt((1.0 - xi.y) / (1.0 + (alpha * alpha - 1.0) * xi.y));
        let sin_t = sqrt(1.0 - cos_t * cos_t);
        let h = vec3<f32>(sin_t * cos(phi), sin_t * sin(phi), cos_t);
        let l = 2.0 * dot(v, h) * h - v;
        let n_dot_l = l.z;
        let n_dot_h = max(h.z, 0.0);
        let v_dot_h = max(dot(v, h), 0.0);
        if n_dot_l > 0.0 {
            // pdf(l) = D N.H / (4 V.H): the estimator of f * N.L / pdf with F factored out.
            let g_vis = v_smith_ggx_correlated(n_dot_v, n_dot_l, alpha) * 4.0 * n_dot_l * v_dot_h / max(n_dot_h, 1e-6);
            let fc = pow(1.0 - v_dot_h, 5.0);
            a += (1.0 - fc) * g_vis;
            b += fc * g_vis;
        }
    }
    textureStore(out_lut, vec2<i32>(id.xy), vec4<f32>(a / f32(SAMPLES), b / f32(SAMPLES), 0.0, 1.0));
}
