//! Scene presets: RON files that describe a scene (assets, camera, time of day, sun, material
//! overrides) and every pass's parameters. Parsing is strict and every error is located.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::passes::*;
use super::ron_locate;
use super::{FieldInfo, RangeError, Settings};
use crate::settings;

settings! {
    /// The viewpoint. Right-handed, Y up, metres.
    pub struct CameraParams {
        /// Eye position in world space, metres.
        position: [f32; 3] = [38.0, 6.0, 34.0] => -100000.0..=100000.0,
        /// Point the camera looks at, metres. Must differ from `position`.
        target: [f32; 3] = [4.0, 3.0, -2.0] => -100000.0..=100000.0,
        /// Vertical field of view in degrees (default 45, range 1-120). The seed used 45.
        fov_deg: f32 = 45.0 => 1.0..=120.0,
        /// Near clip distance in metres (default 0.1, range 0.01-10). Larger improves depth precision.
        near_m: f32 = 0.1 => 0.01..=10.0,
        /// Far clip distance in metres (default 4000, range 10-100000).
        far_m: f32 = 4000.0 => 10.0..=100000.0,
    }
}

settings! {
    /// When and where the scene is: drives the sun's direction.
    pub struct TimeParams {
        /// Local apparent solar time in hours (default 16.5 = 16:30, range 0-24; the sun crosses the meridian at 12:00). `--time HH:MM` overrides it.
        hour: f32 = 16.5 => 0.0..=24.0,
        /// Year (default 2026, range 1900-2100): with the day, it sets the moon's phase and position.
        year: u32 = 2026 => 1900..=2100,
        /// Day of the year (default 172, the June solstice; range 1-366).
        day_of_year: u32 = 172 => 1..=366,
        /// Latitude in degrees north (default 30.25, Hangzhou's West Lake; range -90 to 90).
        latitude_deg: f32 = 30.25 => -90.0..=90.0,
        /// Longitude in degrees east (default 120.16, West Lake; range -180 to 180): converts solar time to the universal time the moon needs.
        longitude_deg: f32 = 120.16 => -180.0..=180.0,
        /// Compass rotation of the scene in degrees: world -Z points this many degrees east of north (default 0, range -180 to 180).
        north_offset_deg: f32 = 0.0 => -180.0..=180.0,
    }
}

settings! {
    /// The sun as a light.
    pub struct SunParams {
        /// Illuminance of the sun above the atmosphere on a surface facing it, lux (default 120000, range 0-200000). The light at the scene follows from the atmosphere's transmittance.
        illuminance_lux: f32 = 120000.0 => 0.0..=200000.0,
        /// Multiplier on the sun's real angular radius for the visible disc (default 1, range 0.1-20). Looks only; light and shadows are unchanged.
        disc_scale: f32 = 1.0 => 0.1..=20.0,
        /// Colour multiplier of the sunlight (default white, range 0-4 per channel).
        tint: [f32; 3] = [1.0, 1.0, 1.0] => 0.0..=4.0,
    }
}

settings! {
    /// The moon as a light and as a disc in the sky.
    pub struct MoonParams {
        /// Illuminance of the full moon above the atmosphere, lux (default 0.26, range 0-100). Other phases follow Allen's magnitude law; raise it for looks.
        illuminance_lux: f32 = 0.26 => 0.0..=100.0,
        /// Multiplier on the moon's real angular radius for the visible disc (default 1, range 0.1-20). Looks only.
        disc_scale: f32 = 1.0 => 0.1..=20.0,
        /// Mean albedo of the lunar surface for the disc (default 0.12, range 0-1).
        albedo: f32 = 0.12 => 0.0..=1.0,
        /// Colour multiplier of the moonlight (default slightly warm 1, 0.96, 0.9; range 0-4 per channel).
        tint: [f32; 3] = [1.0, 0.96, 0.9] => 0.0..=4.0,
    }
}

/// How the exposure is chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ExposureMode {
    /// From the scene's average luminance, estimated from the light and the atmosphere's sky (EV100 with K = 12.5).
    #[default]
    Auto,
    /// `ev100` as given.
    Manual,
}

settings! {
    /// Camera exposure.
    pub struct ExposureParams {
        /// Auto (from sun and sky light) or Manual (`ev100`).
        mode: ExposureMode = ExposureMode::Auto,
        /// Exposure value at ISO 100 for Manual mode (default 14, range -10 to 20). Sunny day ~15, sunset ~10, moonlight ~-2.
        ev100: f32 = 14.0 => -10.0..=20.0,
        /// Added to the exposure in stops (default 0, range -10 to 10); positive brightens.
        compensation_ev: f32 = 0.0 => -10.0..=10.0,
    }
}

settings! {
    /// An override of one material of the scene's assets, by material name.
    pub struct MaterialOverride {
        /// Multiplies the base colour (linear RGB, default none, range 0-4 per channel).
        albedo_tint: Option<[f32; 3]> = None => 0.0..=4.0,
        /// Replaces the glTF roughness factor, which multiplies the roughness map (default none, range 0-1).
        roughness_factor: Option<f32> = None => 0.0..=1.0,
        /// Replaces the glTF metallic factor, which multiplies the metalness map (default none, range 0-1).
        metalness_factor: Option<f32> = None => 0.0..=1.0,
    }
}

settings! {
    /// A glTF 2.0 file placed in the scene.
    pub struct AssetRef {
        /// Path of the .glb/.gltf file, relative to the preset file.
        path: String = String::new(),
        /// Translation in metres.
        position: [f32; 3] = [0.0, 0.0, 0.0] => -100000.0..=100000.0,
        /// Rotation about +Y in degrees (range -360 to 360).
        rotation_y_deg: f32 = 0.0 => -360.0..=360.0,
        /// Uniform scale (default 1, range 0.001-1000).
        scale: f32 = 1.0 => 0.001..=1000.0,
        /// Whether the asset casts sun shadows (default true). Turn off for huge receivers such as a sea plane, which would waste shadow-map depth range.
        cast_shadows: bool = true,
    }
}

/// A scene preset.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Preset {
    /// Shown in the workbench and in logs.
    pub name: String,
    /// One line on what the preset shows.
    pub description: String,
    pub assets: Vec<AssetRef>,
    pub camera: CameraParams,
    pub time: TimeParams,
    pub sun: SunParams,
    pub moon: MoonParams,
    pub exposure: ExposureParams,
    /// Overrides by material name (names as in the glTF files).
    pub materials: BTreeMap<String, MaterialOverride>,
    pub passes: Passes,
    /// Values of the shaders' own `override` constants: shader file (relative to the shader
    /// folder, the file that declares the constant) to constant name to value. Checked against
    /// the shaders when the preset is loaded; `check` validates them too.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub shader_params: ShaderParams,
}

/// Shader file to `override` constant name to value.
pub type ShaderParams = BTreeMap<String, BTreeMap<String, ShaderValue>>;

/// A value for a shader's `override` constant: a number, or true/false for a `bool` one.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ShaderValue {
    Bool(bool),
    Number(f64),
}

impl ShaderValue {
    /// The value as wgpu's pipeline constants take it (booleans as 0 or 1).
    pub fn as_f64(self) -> f64 {
        match self {
            ShaderValue::Bool(b) => b as u8 as f64,
            ShaderValue::Number(v) => v,
        }
    }
}

/// A preset error, located in its file.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct PresetError {
    pub path: String,
    pub line: usize,
    pub col: usize,
    /// Dotted field path (`passes.shadows.cascades`) when known.
    pub field: Option<String>,
    pub message: String,
}

impl fmt::Display for PresetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}: ", self.path, self.line, self.col)?;
        if let Some(field) = &self.field {
            write!(f, "field `{field}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for PresetError {}

/// A parsed preset with the file it came from.
#[derive(Clone, Debug)]
pub struct LoadedPreset {
    pub preset: Preset,
    pub path: PathBuf,
    pub source: String,
}

impl LoadedPreset {
    /// An error on the key at dotted `field` (located at the key when the text has it).
    pub fn error_at(&self, field: &str, message: String) -> PresetError {
        let (line, col) = ron_locate::find_key(&self.source, field).map_or((1, 1), |o| {
            let (l, c, _) = crate::util::line_col(&self.source, o);
            (l, c)
        });
        PresetError { path: self.path.display().to_string(), line, col, field: Some(field.to_owned()), message }
    }

    /// The folder asset paths are relative to.
    pub fn base_dir(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new("."))
    }
}

impl Preset {
    pub fn load(path: impl AsRef<Path>) -> Result<LoadedPreset, Vec<PresetError>> {
        let path = path.as_ref();
        let display = path.display().to_string();
        let source = std::fs::read_to_string(path).map_err(|e| {
            vec![PresetError { path: display.clone(), line: 0, col: 0, field: None, message: format!("cannot read preset: {e}") }]
        })?;
        let preset = Self::parse(&source, &display)?;
        Ok(LoadedPreset { preset, path: path.to_path_buf(), source })
    }

    /// Parses and validates RON text; `display` names the file in errors.
    pub fn parse(source: &str, display: &str) -> Result<Preset, Vec<PresetError>> {
        // Windows editors may start UTF-8 with a byte-order mark; it is not part of the RON.
        let source = source.strip_prefix('\u{feff}').unwrap_or(source);
        let preset: Preset = ron::Options::default().from_str(source).map_err(|e| {
            // ron may point at the whitespace before a value; point at the value itself.
            let mut off = ron_locate::offset_of(source, e.span.start.line, e.span.start.col);
            while source[off..].starts_with([' ', '\t']) {
                off += 1;
            }
            let (line, col, _) = crate::util::line_col(source, off);
            let mut field = ron_locate::key_at(source, off);
            if let ron::Error::NoSuchStructField { found: name, .. } = &e.code {
                // The error sits on the unknown key itself; name the full path of it.
                field = ron_locate::key_spans(source)
                    .into_iter()
                    .find(|k| k.key_offset <= off && off <= k.end_offset.max(k.key_offset + name.len()) && k.path.ends_with(name.as_str()))
                    .map(|k| k.path)
                    .or(field);
            }
            vec![PresetError { path: display.to_owned(), line, col, field, message: e.code.to_string() }]
        })?;
        let errors: Vec<PresetError> = preset
            .range_errors()
            .into_iter()
            .map(|r| {
                let off = ron_locate::find_key(source, &r.path);
                let (line, col) = off.map_or((1, 1), |o| {
                    let (l, c, _) = crate::util::line_col(source, o);
                    (l, c)
                });
                PresetError { path: display.to_owned(), line, col, field: Some(r.path), message: r.message }
            })
            .collect();
        if errors.is_empty() { Ok(preset) } else { Err(errors) }
    }

    /// Every value outside its documented range, plus cross-field rules.
    pub fn range_errors(&self) -> Vec<RangeError> {
        let mut out = Vec::new();
        self.camera.check_ranges("camera", &mut out);
        self.time.check_ranges("time", &mut out);
        self.sun.check_ranges("sun", &mut out);
        self.moon.check_ranges("moon", &mut out);
        self.exposure.check_ranges("exposure", &mut out);
        for (i, a) in self.assets.iter().enumerate() {
            a.check_ranges(&format!("assets[{i}]"), &mut out);
            if a.path.trim().is_empty() {
                out.push(RangeError { path: format!("assets[{i}].path"), message: "asset path is empty".into() });
            }
        }
        for (name, m) in &self.materials {
            m.check_ranges(&format!("materials.{}", super::ron_locate::key_segment(name)), &mut out);
        }
        let p = &self.passes;
        p.check_ranges(&mut out);
        if let Some(h) = &p.sky.hdri {
            h.check_ranges("passes.sky.hdri", &mut out);
            if h.path.trim().is_empty() {
                out.push(RangeError { path: "passes.sky.hdri.path".into(), message: "the HDRI's path is empty".into() });
            }
        }
        if p.lanterns.positions.len() > MAX_LANTERNS {
            out.push(RangeError { path: "passes.lanterns.positions".into(), message: format!("at most {} lanterns", MAX_LANTERNS) });
        }
        if p.lanterns.positions.iter().flatten().any(|x| !x.is_finite() || x.abs() > 100000.0) {
            out.push(RangeError { path: "passes.lanterns.positions".into(), message: "positions must be finite, within 100000 m".into() });
        }
        if self.camera.near_m >= self.camera.far_m {
            out.push(RangeError { path: "camera.far_m".into(), message: "far_m must be greater than near_m".into() });
        }
        let d: f32 = (0..3).map(|i| (self.camera.position[i] - self.camera.target[i]).powi(2)).sum();
        if d < 1e-8 {
            out.push(RangeError { path: "camera.target".into(), message: "target must differ from position".into() });
        }
        out
    }

    /// Serialises as pretty RON (the form presets are saved in).
    pub fn to_ron(&self) -> Result<String, ron::Error> {
        ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::new().depth_limit(4).struct_names(false))
    }
}

impl Preset {
    /// The settings struct at `key` (a prefix from [`schema`], not `materials.*`).
    pub fn section_mut(&mut self, key: &str) -> Option<&mut dyn Settings> {
        if key == HDRI_KEY {
            return self.passes.sky.hdri.as_mut().map(|h| h as &mut dyn Settings);
        }
        if let Some(pass) = key.strip_prefix("passes.") {
            return self.passes.section_mut(pass);
        }
        Some(match key {
            "camera" => &mut self.camera,
            "time" => &mut self.time,
            "sun" => &mut self.sun,
            "moon" => &mut self.moon,
            "exposure" => &mut self.exposure,
            _ => return None,
        })
    }

    /// Sets numeric field `field` of the settings struct at `key` (a prefix from [`schema`]);
    /// `materials.*` sets it on every override. False if there is no such field.
    pub fn set_number(&mut self, key: &str, field: &str, value: f64) -> bool {
        if key == "materials.*" {
            let mut any = false;
            for m in self.materials.values_mut() {
                any |= m.set_number(field, value);
            }
            return any;
        }
        self.section_mut(key).is_some_and(|s| s.set_number(field, value))
    }
}

/// Every documented setting of the schema: (preset key prefix, fields). The extremes suite
/// and the workbench read this table, so it lists every settings struct exactly once.
pub fn schema() -> Vec<(&'static str, Vec<FieldInfo>)> {
    let mut out = vec![
        ("camera", CameraParams::fields()),
        ("time", TimeParams::fields()),
        ("sun", SunParams::fields()),
        ("moon", MoonParams::fields()),
        ("exposure", ExposureParams::fields()),
        ("materials.*", MaterialOverride::fields()),
    ];
    for (key, fields) in Passes::schema() {
        let sky = key == "passes.sky";
        out.push((key, fields));
        // The HDRI's settings right after the sky's, as a section of their own.
        if sky {
            out.push((HDRI_KEY, HdriParams::fields()));
        }
    }
    out
}

/// The schema key of the HDRI's settings (present when `passes.sky.hdri` is set).
pub const HDRI_KEY: &str = "passes.sky.hdri";

impl Preset {
    /// Whether going from `self` to `next` needs the scene's files loaded again: the asset
    /// list or the HDRI's file changed (everything else is uniforms and overrides).
    pub fn files_differ(&self, next: &Preset) -> bool {
        let hdri = |p: &Preset| p.passes.sky.hdri.as_ref().map(|h| h.path.clone());
        self.assets != next.assets || hdri(self) != hdri(next)
    }
}

/// Saves a preset atomically without dropping anything the file had. The changed values are
/// patched into the existing text (comments and layout survive, so git diffs stay small); if
/// the file's structure cannot be patched, the whole preset is written in canonical form and
/// the previous file is kept as `.ron.bak`. Either way the text must parse back to exactly
/// `preset` before it replaces anything.
pub fn save(path: &Path, previous_source: &str, preset: &Preset) -> Result<(), String> {
    let canonical = preset.to_ron().map_err(|e| e.to_string())?;
    let display = path.display().to_string();
    let round_trips = |text: &str| Preset::parse(text, &display).is_ok_and(|p| &p == preset);
    let old_canonical = Preset::parse(previous_source, &display).ok().and_then(|p| p.to_ron().ok());
    let patched = old_canonical
        .and_then(|oc| super::ron_patch::patch(previous_source, &oc, &canonical))
        .filter(|t| round_trips(t));
    let text = match patched {
        Some(t) => t,
        None => {
            if !round_trips(&canonical) {
                return Err("the preset did not survive a round trip; nothing written".into());
            }
            if path.exists() && !previous_source.is_empty() {
                let bak = path.with_extension("ron.bak");
                crate::util::write_atomic(&bak, previous_source.as_bytes()).map_err(|e| e.to_string())?;
            }
            canonical
        }
    };
    crate::util::write_atomic(path, text.as_bytes()).map_err(|e| e.to_string())
}

/// Parses `HH:MM` into hours.
pub fn parse_hhmm(s: &str) -> Option<f32> {
    let (h, m) = s.split_once(':')?;
    let (h, m): (u32, u32) = (h.trim().parse().ok()?, m.trim().parse().ok()?);
    (h <= 24 && m < 60 && !(h == 24 && m > 0)).then(|| h as f32 + m as f32 / 60.0)
}
