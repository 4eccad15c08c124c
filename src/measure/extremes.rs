//! The extremes sweep: every numeric setting of the schema at both ends of its documented
//! range, plus the special points of the sun's path, and every shader parameter at both ends
//! of its `@range`, rendered small; every tap must be finite.

use crate::render::Renderer;
use crate::settings::preset::schema;
use crate::scene::{Preset, SceneAssets};

/// The cases for a base preset: (what changed, the preset).
pub fn cases(base: &Preset) -> Vec<(String, Preset)> {
    let mut out = Vec::new();
    let base = every_pass_on(base);
    for (key, fields) in schema() {
        for f in fields {
            let Some((lo, hi)) = f.range else { continue };
            for v in [lo, hi] {
                let mut p = base.clone();
                // The expert aerosol coefficients act only in their own mode.
                if key.ends_with("sky") && f.name.starts_with("mie_") {
                    p.passes.sky.aerosol = crate::settings::passes::AerosolModel::Coefficients;
                }
                // Cross-field rules (near < far, target != position) can reject an extreme
                // alone; those combinations are preset errors, not renders.
                if p.set_number(key, f.name, v) && p.range_errors().is_empty() {
                    out.push((format!("{key}.{} = {v}", f.name), p));
                }
            }
        }
    }
    for hour in [0.0, 4.9, 5.2, 12.0, 19.0, 24.0] {
        let mut p = base.clone();
        p.time.hour = hour;
        out.push((format!("time.hour = {hour}"), p));
    }
    let mut zenith = base.clone();
    (zenith.time.latitude_deg, zenith.time.day_of_year, zenith.time.hour) = (23.44, 172, 12.0);
    out.push(("sun at the zenith".into(), zenith));
    let mut inside = base.clone();
    inside.camera.position[1] = inside.passes.clouds.bottom_m + inside.passes.clouds.thickness_m * 0.5;
    out.push(("camera inside the cloud layer".into(), inside));
    let mut high = base.clone();
    (high.camera.position[1], high.camera.target[1]) = (60000.0, 59990.0);
    out.push(("camera at 60 km looking down".into(), high));
    let mut reference = base.clone();
    (reference.passes.sky.quality, reference.passes.clouds.quality, reference.passes.volumetrics.quality) =
        (crate::settings::Quality::Reference, crate::settings::Quality::Reference, crate::settings::Quality::Reference);
    out.push(("sky, clouds and volumetrics at Reference".into(), reference));
    for filter in [crate::render::passes::ShadowFilter::Vsm, crate::render::passes::ShadowFilter::Evsm] {
        let mut p = base.clone();
        p.passes.shadows.filter = filter;
        out.push((format!("shadows.filter = {filter:?}"), p));
    }
    let mut post = base.clone();
    (post.passes.ssao.quality, post.passes.dof.quality, post.passes.flare.quality) = (crate::settings::Quality::Low, crate::settings::Quality::Low, crate::settings::Quality::Reference);
    out.push(("hemisphere SSAO, box-band depth of field, Reference flare".into(), post));
    let mut full_moon = base.clone();
    (full_moon.time.day_of_year, full_moon.time.hour) = (180, 23.5);
    out.push(("full-moon night (the moon is the light)".into(), full_moon));
    let mut horizon = base.clone();
    horizon.time.hour = horizon_hour(&horizon);
    out.push((format!("sun on the horizon (hour {:.4})", horizon.time.hour), horizon));
    out
}

/// The afternoon hour at which the sun's centre crosses the horizon (bisection).
fn horizon_hour(p: &Preset) -> f32 {
    let elev = |h: f32| {
        let mut t = p.time.clone();
        t.hour = h;
        crate::scene::sun::dir_to_sun(&t).y
    };
    let (mut a, mut b) = (12.0f32, 24.0f32);
    if elev(a) <= 0.0 || elev(b) >= 0.0 {
        return 18.0;
    }
    for _ in 0..40 {
        let m = 0.5 * (a + b);
        if elev(m) > 0.0 { a = m } else { b = m }
    }
    0.5 * (a + b)
}

/// The base of the sweep: every pass on (so each pass's settings are exercised), lanterns lit
/// with snow and flames at small counts, and a material override to sweep.
fn every_pass_on(base: &Preset) -> Preset {
    let mut base = base.clone();
    // Material overrides are swept on every material the preset overrides; make sure there is one.
    if base.materials.is_empty() {
        base.materials.insert("roof_tiles".into(), Default::default());
    }
    base.passes.clouds.enabled = true;
    base.passes.volumetrics.enabled = true;
    base.passes.ocean.enabled = true;
    base.passes.bloom.enabled = true;
    base.passes.fxaa.enabled = true;
    base.passes.ocean.quality = crate::settings::Quality::Low;
    base.passes.ssao.enabled = true;
    base.passes.dof.enabled = true;
    base.passes.flare.enabled = true;
    // Lanterns always lit, with snow and flames, at small counts (their own extremes sweep the counts).
    (base.passes.lanterns.enabled, base.passes.lanterns.lit_below_deg, base.passes.lanterns.shadow_resolution) = (true, 90.0, 128);
    (base.passes.particles.enabled, base.passes.particles.snow, base.passes.particles.fire) = (true, true, true);
    (base.passes.particles.snow_count, base.passes.particles.fire_count, base.passes.particles.warmup_s) = (500, 32, 1.0);
    base
}

/// The shaders' own parameters at both ends of their `@range` (both values of a `bool`), on
/// the same every-pass-on base as [`cases`].
pub fn shader_param_cases(base: &Preset, params: &[crate::shader::params::ShaderParam]) -> Vec<(String, Preset)> {
    use crate::settings::preset::ShaderValue;
    use crate::shader::params::ParamType;
    let base = every_pass_on(base);
    let mut out = Vec::new();
    for p in params {
        let values: Vec<ShaderValue> = match (p.ty, p.range) {
            (ParamType::Bool, _) => vec![ShaderValue::Bool(false), ShaderValue::Bool(true)],
            (_, Some((lo, hi))) => vec![ShaderValue::Number(lo), ShaderValue::Number(hi)],
            (_, None) => continue,
        };
        for v in values {
            let mut case = base.clone();
            case.shader_params.entry(p.file.clone()).or_default().insert(p.name.clone(), v);
            out.push((format!("shader_params.{}.{} = {v:?}", p.file, p.name), case));
        }
    }
    out
}

/// Renders one case and returns the first non-finite value found, as text.
pub fn check(renderer: &mut Renderer, assets: &SceneAssets, p: &Preset, size: (u32, u32)) -> Result<(), String> {
    let scene = renderer.upload_scene(assets, p);
    renderer.render_frame(&mut crate::render::View::new(), &scene, p, size.0, size.1);
    for name in Renderer::tap_names() {
        let Ok(tap) = renderer.read_tap(name) else { continue };
        if let Some((i, v)) = tap.first_non_finite() {
            let px = i / 4;
            return Err(format!("tap {name} is {v} at pixel ({}, {})", px % tap.width as usize, px / tap.width as usize));
        }
    }
    Ok(())
}
