//! Settings of the `gbuffer` pass: `passes.gbuffer` in a preset. The pass is `render/passes/gbuffer.rs`.

use crate::settings;

settings! {
    /// Tunables under `passes.gbuffer`: switches that isolate what the material maps contribute.
    pub struct GBufferParams {
        /// Apply normal maps (default true). Off shows the geometric normals.
        normal_maps: bool = true,
        /// Multiply roughness and metalness by their maps (default true). Off leaves the glTF factors only.
        roughness_maps: bool = true,
        /// Apply the materials' occlusion maps (default true).
        occlusion_maps: bool = true,
    }
}
