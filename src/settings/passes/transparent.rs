//! Settings of the `transparent` pass: `passes.transparent` in a preset. The pass is `render/passes/transparent.rs`.

use crate::settings;

settings! {
    /// Tunables under `passes.transparent`: the glTF files' blended (alphaMode BLEND) surfaces.
    pub struct TransparentParams {
        /// Draw blended surfaces (default true). Off, or in a scene without them: nothing is recorded.
        enabled: bool = true,
    }
}
