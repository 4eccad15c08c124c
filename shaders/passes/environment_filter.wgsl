// environment (filter): the captured cube map convolved into the two maps the lighting reads:
// diffuse irradiance (cosine lobe, stored as E / pi) and the split-sum specular map, one
// roughness per mip, with the GGX lobe under Karis's n = v = r assumption, weighted by N.L.
// Brute-force sums over a grid of the source's directions with their solid angles, so the
// result is deterministic and noise-free. Reads: environment.cube.
// Writes: environment.irradiance, environment.specular (one mip per dispatch).
#import pavilion::math::PI
#import pavilion::cubemap::{cube_dir, texel_solid_angle}
#import pavilion::brdf::{d_ggx, alpha_from_roughness}

struct FilterParams {
    // x mode (0 specular, 1 irradiance, 2 copy), y roughness, z output face size, w source grid size.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> filter_params: FilterParams;
@group(0) @binding(1) var source: texture_cube<f32>;
@group(0) @binding(2) var source_sampler: sampler;
@group(0) @binding(3) var out_cube: texture_storage_2d_array<rgba16float, write>;

@compute @workgroup_size(8, 8, 1)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = u32(filter_params.params.z);
    if id.x >= size || id.y >= size {
        return;
    }
    let uv = (vec2<f32>(id.xy) + 0.5) / f32(size) * 2.0 - 1.0;
    let n = cube_dir(id.z, uv);
    let mode = u32(filter_params.params.x);
    if mode == 2u {
        textureStore(out_cube, vec2<i32>(id.xy), i32(id.z), textureSampleLevel(source, source_sampler, n, 0.0));
        return;
    }
    let alpha = alpha_from_roughness(filter_params.params.y);
    let grid = u32(filter_params.params.w);
    var sum = vec3<f32>(0.0);
    var weight = 0.0;
    for (var face = 0u; face < 6u; face++) {
        for (var y = 0u; y < grid; y++) {
            for (var x = 0u; x < grid; x++) {
                let suv = (vec2<f32>(f32(x), f32(y)) + 0.5) / f32(grid) * 2.0 - 1.0;
                let l = cube_dir(face, suv);
                let n_dot_l = dot(n, l);
                if n_dot_l <= 0.0 {
                    continue;
                }
                let d_omega = texel_solid_angle(suv, f32(grid));
                var w: f32;
                if mode == 1u {
                    w = n_dot_l * d_omega;
                } else {
                    let h = normalize(n + l);
                    w = d_ggx(max(dot(n, h), 0.0), alpha) * n_dot_l * d_omega;
                }
                sum += textureSampleLevel(source, source_sampler, l, 0.0).rgb * w;
                weight += w;
            }
        }
    }
    var out = sum / max(weight, 1e-8);
    if mode == 1u {
        // sum = E (irradiance) / ... normalised by the cosine integral pi: this is E / pi.
        out = sum / PI;
    }
    textureStore(out_cube, vec2<i32>(id.xy), i32(id.z), vec4<f32>(out, 1.0));
}
