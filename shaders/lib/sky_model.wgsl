// The placeholder analytic sky: a zenith-to-horizon gradient whose colours the CPU derives
// from the sun's elevation (src/render/passes/sky.rs), a forward-scattering glow and the sun
// disc with limb darkening. Radiance in cd/m^2 before pre-exposure.
#define_import_path pavilion::sky_model

#import pavilion::view::View
#import pavilion::math::PI

fn sky_gradient(view: View, dir: vec3<f32>) -> vec3<f32> {
    let up = dir.y;
    if up < 0.0 {
        // Below the horizon: fade to the ground within a few degrees.
        return mix(view.sky_horizon.rgb, view.ground_radiance.rgb, clamp(-up * 12.0, 0.0, 1.0));
    }
    let t = pow(clamp(up, 0.0, 1.0), 0.45);
    return mix(view.sky_horizon.rgb, view.sky_zenith.rgb, t);
}

// Sky radiance without the sun disc, including the glow around the sun.
fn sky_radiance(view: View, dir: vec3<f32>) -> vec3<f32> {
    let mu = dot(dir, view.dir_to_sun.xyz);
    // A normalised Henyey-Greenstein lobe, g = 0.76, stands in for aerosol scattering.
    let g = 0.76;
    let hg = (1.0 - g * g) / (4.0 * PI * pow(1.0 + g * g - 2.0 * g * mu, 1.5));
    let haze = 0.00004 * clamp(1.0 - max(dir.y, 0.0), 0.2, 1.0);
    return sky_gradient(view, dir) + view.sun_illuminance.rgb * hg * haze;
}

// Sun disc radiance along `dir` (limb darkening after Neckel & Labs, u = 0.6).
fn sun_disc(view: View, dir: vec3<f32>) -> vec3<f32> {
    let radius = view.dir_to_sun.w;
    let cos_angle = dot(dir, view.dir_to_sun.xyz);
    let angle = acos(clamp(cos_angle, -1.0, 1.0));
    if angle > radius || view.sun_illuminance.w <= 0.0 || dir.y < 0.0 {
        return vec3<f32>(0.0);
    }
    let r = angle / radius;
    let mu = sqrt(max(1.0 - r * r, 0.0));
    let limb = 1.0 - 0.6 * (1.0 - mu);
    // Radiance that integrates to the illuminance over the disc (limb mean 0.8).
    let solid_angle = 2.0 * PI * (1.0 - cos(radius));
    return view.sun_illuminance.rgb / max(view.sun_illuminance.w, 1e-4) / solid_angle * limb / 0.8;
}
