// dof tiles: the largest |CoC| in each tile, so a pixel knows how far a blurred neighbour
// (a near object out of focus) can spread over it.
// Reads: dof.coc. Writes: dof tile maxima.
#import pavilion::math::fullscreen_position

struct TileParams {
    // x tile size (px), yzw unused.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> tiles: TileParams;
@group(0) @binding(1) var coc: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let n = i32(tiles.params.x);
    let size = vec2<i32>(textureDimensions(coc));
    let base = vec2<i32>(frag.xy) * n;
    var m = 0.0;
    for (var y = 0; y < n; y += 1) {
        for (var x = 0; x < n; x += 1) {
            let q = min(base + vec2<i32>(x, y), size - 1);
            m = max(m, abs(textureLoad(coc, q, 0).r));
        }
    }
    return vec4<f32>(m, 0.0, 0.0, 1.0);
}
