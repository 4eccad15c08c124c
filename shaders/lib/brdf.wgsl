// Cook-Torrance microfacet BRDF as in Filament / Karis 2013:
//   f_spec = D * V * F, with D = GGX (Trowbridge-Reitz), V = height-correlated Smith-GGX
//   visibility (Heitz 2014, V = G2 / (4 N.L N.V)), F = Schlick; f_diff = Lambert.
// alpha = perceptual_roughness^2. The CPU mirror in src/render/brdf.rs is tested against this
// file (tests/brdf.rs).
#define_import_path pavilion::brdf

#import pavilion::math::{PI, INV_PI}

// Smallest alpha used: keeps D finite for a mirror (roughness 0) under a delta light.
const MIN_ALPHA: f32 = 0.002;

fn alpha_from_roughness(roughness: f32) -> f32 {
    let r = clamp(roughness, 0.0, 1.0);
    return max(r * r, MIN_ALPHA);
}

fn d_ggx(n_dot_h: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    return a2 / (PI * d * d);
}

// Beckmann's distribution of normals: a Gaussian distribution of slopes with α² the mean
// square slope (2σ² per axis), as Cox and Munk found the sea's to be (near enough; their
// skewness and peakedness are small). GGX has the same α but a core 0.77 times as wide and
// far heavier tails, which is right for rough solids and wrong for water.
fn d_beckmann(n_dot_h: f32, alpha: f32) -> f32 {
    let a2 = max(alpha * alpha, 1e-7);
    let c2 = max(n_dot_h * n_dot_h, 1e-7);
    let tan2 = (1.0 - c2) / c2;
    return exp(-tan2 / a2) / (PI * a2 * c2 * c2);
}

fn v_smith_ggx_correlated(n_dot_v: f32, n_dot_l: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let gv = n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);
    let gl = n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);
    return 0.5 / max(gv + gl, 1e-7);
}

fn f_schlick(f0: vec3<f32>, v_dot_h: f32) -> vec3<f32> {
    let f = pow(1.0 - clamp(v_dot_h, 0.0, 1.0), 5.0);
    return f0 + (vec3<f32>(1.0) - f0) * f;
}

struct Surface {
    base_color: vec3<f32>,
    roughness: f32,
    metalness: f32,
};

// Settled snow (cover 0-1) whitens and roughens what faces the sky, above the water (where
// it melts). Shared by the sun's and the lanterns' lighting so both see the same surface.
fn with_snow(s: Surface, n: vec3<f32>, world_y: f32, cover_in: f32) -> Surface {
    let cover = cover_in * smoothstep(0.55, 0.9, n.y) * smoothstep(0.0, 0.3, world_y);
    return Surface(mix(s.base_color, vec3<f32>(0.85), cover), mix(s.roughness, 0.8, cover), s.metalness * (1.0 - cover));
}

// What the waves reach is wet: up to `top` metres above the mean water level (half the sea's
// significant wave height; 0, no sea, nothing), fading over a hand's breadth above. A film of
// water darkens a rough dielectric (light trapped by total internal reflection in the film,
// Lekner & Dorf 1988) and makes it glossy; a metal only glossy. Shared by every pass that
// lights the scene's surfaces so each sees the same surface.
fn with_wet(s: Surface, world_y: f32, top: f32) -> Surface {
    if top <= 0.0 {
        return s;
    }
    let wet = 1.0 - smoothstep(top, top + 0.1 + 0.2 * top, world_y);
    let dark = mix(vec3<f32>(1.0), 0.35 + 0.4 * s.base_color, wet * (1.0 - s.metalness));
    return Surface(s.base_color * dark, mix(s.roughness, min(s.roughness, 0.3), wet), s.metalness);
}

fn f0_of(s: Surface) -> vec3<f32> {
    // Dielectrics reflect 4% at normal incidence (IOR 1.5); metals tint by their base colour.
    return mix(vec3<f32>(0.04), s.base_color, s.metalness);
}

// BRDF times N.L for one light direction (outgoing radiance per unit irradiance).
fn brdf_cos(s: Surface, n: vec3<f32>, v: vec3<f32>, l: vec3<f32>) -> vec3<f32> {
    let n_dot_l = dot(n, l);
    if n_dot_l <= 0.0 {
        return vec3<f32>(0.0);
    }
    let n_dot_v = max(dot(n, v), 1e-4);
    let h = normalize(v + l);
    let n_dot_h = max(dot(n, h), 0.0);
    let v_dot_h = max(dot(v, h), 0.0);
    let alpha = alpha_from_roughness(s.roughness);
    let f = f_schlick(f0_of(s), v_dot_h);
    let spec = d_ggx(n_dot_h, alpha) * v_smith_ggx_correlated(n_dot_v, n_dot_l, alpha) * f;
    let diffuse = (vec3<f32>(1.0) - f) * (1.0 - s.metalness) * s.base_color * INV_PI;
    return (diffuse + spec) * n_dot_l;
}

// Analytic fit of the split-sum environment BRDF (Karis 2014, after Lazarov 2013):
// returns the scale and bias applied to F0.
fn env_brdf_approx(n_dot_v: f32, roughness: f32) -> vec2<f32> {
    let c0 = vec4<f32>(-1.0, -0.0275, -0.572, 0.022);
    let c1 = vec4<f32>(1.0, 0.0425, 1.04, -0.04);
    let r = roughness * c0 + c1;
    let a004 = min(r.x * r.x, exp2(-9.28 * n_dot_v)) * r.x + r.y;
    return vec2<f32>(-1.04, 1.04) * a004 + r.zw;
}
