//! Scenes: presets (RON), glTF assets, camera, the sun and moon ephemerides, the atmosphere model and the procedural assets.

pub mod atmosphere;
pub mod bake;
pub mod camera;
pub mod glb_write;
pub mod gltf_load;
pub mod hdri;
pub mod mesh;
pub mod moon;
pub mod noise;
pub mod ocean;
pub mod procedural;
pub mod sun;

/// The preset schema lives in the settings leaf; scenes load and save it.
pub use crate::settings::preset;
pub use crate::settings::preset::{LoadedPreset, Preset, PresetError};
pub use crate::settings::Quality;

use std::path::PathBuf;

/// The assets of a preset, loaded, with their placement.
pub struct SceneAssets {
    pub assets: Vec<(mesh::AssetData, glam::Mat4, preset::AssetRef)>,
    /// The HDRI environment `passes.sky.hdri` names, read and analysed.
    pub hdri: Option<std::sync::Arc<hdri::HdriMap>>,
}

pub use gltf_load::AssetError;

/// Loads every glTF file a preset names (paths relative to the preset's folder).
pub fn load_assets(p: &LoadedPreset) -> Result<SceneAssets, gltf_load::AssetError> {
    let mut assets = Vec::new();
    for a in &p.preset.assets {
        let path: PathBuf = p.base_dir().join(&a.path);
        let data = gltf_load::load_gltf(&path)?;
        let m = glam::Mat4::from_scale_rotation_translation(
            glam::Vec3::splat(a.scale),
            glam::Quat::from_rotation_y(a.rotation_y_deg.to_radians()),
            glam::Vec3::from(a.position),
        );
        assets.push((data, m, a.clone()));
    }
    let hdri = match &p.preset.passes.sky.hdri {
        Some(h) => Some(std::sync::Arc::new(hdri::HdriMap::load(&p.base_dir().join(&h.path))?)),
        None => None,
    };
    Ok(SceneAssets { assets, hdri })
}
