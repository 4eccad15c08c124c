//! Every pass's settings, one module per pass under the pass's name, and THE pass registry.

pub mod bloom;
pub mod clouds;
pub mod dof;
pub mod environment;
pub mod flare;
pub mod fxaa;
pub mod gbuffer;
pub mod lanterns;
pub mod lighting;
pub mod ocean;
pub mod particles;
pub mod reflection;
pub mod shadows;
pub mod sky;
pub mod ssao;
pub mod tonemap;
pub mod transparent;
pub mod volumetrics;
pub mod water;

pub use bloom::*;
pub use clouds::*;
pub use dof::*;
pub use environment::*;
pub use flare::*;
pub use fxaa::*;
pub use gbuffer::*;
pub use lanterns::*;
pub use lighting::*;
pub use ocean::*;
pub use particles::*;
pub use reflection::*;
pub use shadows::*;
pub use sky::*;
pub use ssao::*;
pub use tonemap::*;
pub use transparent::*;
pub use volumetrics::*;
pub use water::*;

/// THE pass registry: every pass once, in frame order — its name (the Rust module
/// `render/passes/<name>.rs`, the shader `shaders/passes/<name>.wgsl`, the preset key
/// `passes.<name>`, the GPU timer label and the prefix of its taps), its settings, its pass
/// type and one line on what it does. Everything that lists passes expands this: the preset's
/// `passes` section with its schema and range checks, the renderer's passes, the pass list, the
/// taps, the tradeoff knobs and the workbench's controls. `$then` receives the lines.
#[macro_export]
macro_rules! for_each_pass {
    ($then:ident) => {
        $then! {
            sky: SkyParams, SkyPass, "atmosphere LUTs (Hillaire 2020), the sky, sun, moon, stars and aerial perspective";
            environment: EnvironmentParams, EnvironmentPass, "sky and clouds captured into a cube map, filtered for image-based light";
            ocean: OceanParams, OceanPass, "FFT ocean: spectrum evolved and inverse-transformed per cascade on the GPU";
            shadows: ShadowParams, ShadowsPass, "cascaded shadow maps of the sun (or the moon at night)";
            lanterns: LanternParams, LanternsPass, "point lights lit at dusk and night, and the glTF files' point and spot lights, with cube-map shadows (re-rendered only when they change), added after lighting";
            gbuffer: GBufferParams, GBufferPass, "materials into the G-buffer";
            ssao: SsaoParams, SsaoPass, "ambient occlusion of the sky light: hemisphere kernel (fast) or GTAO";
            lighting: LightingParams, LightingPass, "directional light (PBR, shadowed) and image-based sky light";
            reflection: ReflectionParams, ReflectionPass, "the scene mirrored about the mean water level and lit forward: what calm water reflects, on screen or not";
            water: WaterParams, WaterPass, "the ocean surface: reflection, refraction, glint, foam, subsurface glow";
            clouds: CloudParams, CloudsPass, "ray-marched volumetric clouds and the 2D layer";
            transparent: TransparentParams, TransparentPass, "the glTF files' blended surfaces, lit forward and composited farthest first";
            volumetrics: VolumetricsParams, VolumetricsPass, "light shafts in height fog through the shadow map";
            dof: DofParams, DofPass, "depth of field of a thin-lens camera: depth-band box blur or gather bokeh";
            particles: ParticleParams, ParticlesPass, "GPU-simulated snow and lantern flames, lit, soft, fogged and blurred by the lens";
            bloom: BloomParams, BloomPass, "light spilling around bright things (mip chain or Gaussian)";
            flare: FlareParams, FlarePass, "lens ghosts and halo from the sun, moon and lanterns, occluded by geometry and clouds";
            tonemap: TonemapParams, TonemapPass, "HDR (with bloom) to display sRGB, dithered";
            fxaa: FxaaParams, FxaaPass, "FXAA 3.11 on the display image";
        }
    };
}

/// The preset's `passes` section, from the registry.
macro_rules! passes_section {
    ($($name:ident: $params:ident, $pass:ident, $doc:literal;)*) => {
        /// Every pass's parameters, under `passes.<name>`, in frame order.
        #[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct Passes {
            $( #[doc = $doc] pub $name: $params, )*
        }

        impl Passes {
            /// Every pass's name, in frame order.
            pub const NAMES: &'static [&'static str] = &[$(stringify!($name)),*];

            /// The settings of pass `name`.
            pub fn section(&self, name: &str) -> Option<&dyn super::Settings> {
                match name {
                    $( stringify!($name) => Some(&self.$name), )*
                    _ => None,
                }
            }

            /// The settings of pass `name`, to edit.
            pub fn section_mut(&mut self, name: &str) -> Option<&mut dyn super::Settings> {
                match name {
                    $( stringify!($name) => Some(&mut self.$name), )*
                    _ => None,
                }
            }

            /// (`passes.<name>`, fields) of every pass.
            pub fn schema() -> Vec<(&'static str, Vec<super::FieldInfo>)> {
                vec![$( (concat!("passes.", stringify!($name)), <$params as super::Settings>::fields()), )*]
            }

            /// Every value of every pass outside its documented range.
            pub fn check_ranges(&self, out: &mut Vec<super::RangeError>) {
                use super::Settings;
                $( self.$name.check_ranges(concat!("passes.", stringify!($name)), out); )*
            }
        }
    };
}

crate::for_each_pass!(passes_section);
