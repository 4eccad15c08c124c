// sky (transmittance LUT): transmittance from every altitude and zenith angle to the top of
// the atmosphere, 256x64 (Hillaire 2020 section 5.1). Recomputed only when the atmosphere's
// parameters change. Writes: sky.transmittance. Taps: sky.transmittance.
#import pavilion::atmosphere::{Atmosphere, TRANSMITTANCE_SIZE, transmittance_r_mu, optical_depth}

@group(0) @binding(0) var<uniform> atmosphere: Atmosphere;
@group(0) @binding(1) var out_lut: texture_storage_2d<rgba16float, write>;

@compute @workgroup_size(8, 8, 1)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    if f32(id.x) >= TRANSMITTANCE_SIZE.x || f32(id.y) >= TRANSMITTANCE_SIZE.y {
        return;
    }
    let uv = (vec2<f32>(id.xy) + 0.5) / TRANSMITTANCE_SIZE;
    let rm = transmittance_r_mu(atmosphere, uv);
    let t = exp(-optical_depth(atmosphere, rm.x, rm.y, 256u));
    textureStore(out_lut, vec2<i32>(id.xy), vec4<f32>(t, 1.0));
}
