//! Settings of the `gbuffer` pass: `passes.gbuffer` in a preset. The pass is `render/passes/gbuffer.rs`.

use crate::settings;

settings! {
    /// Tunables under `passes.gbuffer`: the meshes' level of detail, and switches that isolate
    /// what the material maps contribute.
    pub struct GBufferParams {
        /// Apply normal maps (default true). Off shows the geometric normals.
        normal_maps: bool = true,
        /// Multiply roughness and metalness by their maps (default true). Off leaves the glTF factors only.
        roughness_maps: bool = true,
        /// Apply the materials' occlusion maps (default true).
        occlusion_maps: bool = true,
        /// Largest error of the meshes' simplified levels, in pixels of the frame (default 0.25:
        /// a quarter of a pixel, under what the frame resolves; 0 draws every mesh at full
        /// detail; range 0-64). Each cluster of a large mesh is drawn at its coarsest level whose
        /// error, seen from the camera at the cluster's nearest point, is under this; clusters
        /// (and small meshes) out of view are not drawn at any value.
        lod_error_px: f32 = 0.25 => 0.0..=64.0,
    }
}
