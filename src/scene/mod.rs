//! Scenes: presets (RON), glTF assets, camera, the sun and moon ephemerides, the atmosphere model and the procedural assets.

pub mod atmosphere;
pub mod bake;
pub mod camera;
pub mod glb_write;
pub mod gltf_load;
pub mod hdri;
pub mod lod;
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

impl SceneAssets {
    /// Every camera of the scene's glTF files, placed where the preset puts its asset.
    pub fn cameras(&self) -> Vec<mesh::CameraData> {
        let mut out = Vec::new();
        for (data, placement, _) in &self.assets {
            for c in &data.cameras {
                out.push(mesh::CameraData { world_from_camera: *placement * c.world_from_camera, ..c.clone() });
            }
        }
        out
    }

    /// The preset's camera looking through the file camera `name`: its position, its view
    /// (-Z of its node), its vertical field of view and its clip distances (within the
    /// preset's ranges). An unknown name lists the cameras there are.
    pub fn look_through(&self, name: &str, camera: &mut preset::CameraParams) -> Result<(), String> {
        look_through(&self.cameras(), name, camera)
    }
}

/// `camera` looking through the camera `name` of `cams` (see [`SceneAssets::look_through`]).
pub fn look_through(cams: &[mesh::CameraData], name: &str, camera: &mut preset::CameraParams) -> Result<(), String> {
    {
        let Some(c) = cams.iter().find(|c| c.name == name) else {
            let names: Vec<&str> = cams.iter().map(|c| c.name.as_str()).collect();
            return Err(match names.is_empty() {
                true => format!("no camera '{name}': the scene's glTF files have no cameras"),
                false => format!("no camera '{name}'; the scene's cameras: {}", names.join(", ")),
            });
        };
        let Some(yfov) = c.yfov_rad else { return Err(format!("camera '{name}' is orthographic; only perspective cameras can be looked through")) };
        let m = c.world_from_camera;
        let pos = m.transform_point3(glam::Vec3::ZERO);
        let forward = m.transform_vector3(glam::Vec3::NEG_Z).normalize_or(glam::Vec3::NEG_Z);
        if !pos.is_finite() {
            return Err(format!("camera '{name}' has a non-finite placement"));
        }
        camera.position = pos.into();
        camera.target = (pos + forward).into();
        camera.fov_deg = yfov.to_degrees().clamp(1.0, 120.0);
        camera.near_m = c.znear.clamp(0.01, 10.0);
        camera.far_m = c.zfar.unwrap_or(camera.far_m).clamp(10.0, 100000.0).max(camera.near_m * 2.0);
        Ok(())
    }
}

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
