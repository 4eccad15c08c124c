//! The atmosphere model on the CPU (Hillaire 2020, the same one shaders/lib/atmosphere.wgsl
//! evaluates): exponential Rayleigh and Mie layers and a tent of ozone over a spherical
//! ground. It gives the sunlight and moonlight that reach the scene (the directional light's
//! colour), a coarse sky luminance for auto exposure, and the reference the GPU lookup tables
//! are tested against. Lengths are kilometres and coefficients 1/km, as in the paper.

use glam::Vec3;

use crate::settings::passes::{AerosolModel, SkyParams};

/// The wavelengths (nm) the red, green and blue channels stand for: those of the Rayleigh
/// coefficients (Bruneton and Neyret 2008, Hillaire 2020).
pub const CHANNEL_WAVELENGTHS_NM: [f32; 3] = [680.0, 550.0, 440.0];

/// The aerosol layer's optical properties: what the Mie terms of the atmosphere are made of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aerosol {
    /// Scattering at sea level, 1/km per channel.
    pub scattering: Vec3,
    /// Extinction (scattering + absorption) at sea level, 1/km per channel.
    pub extinction: Vec3,
    /// Scale height of the exponential profile, km.
    pub scale_height: f32,
    /// Cornette–Shanks phase parameter (not the mean cosine: see `cornette_shanks_asymmetry`).
    pub phase_g: f32,
}

impl Aerosol {
    /// Single-scattering albedo of the average continental aerosol at 550 nm (OPAC
    /// "continental average", Hess et al. 1998: 0.925).
    pub const SINGLE_SCATTERING_ALBEDO: f32 = 0.925;
    /// Its asymmetry parameter, the phase function's mean cosine (OPAC: 0.70 at 550 nm).
    pub const ASYMMETRY: f32 = 0.70;
    /// Scale height of the aerosol, km: most of it lives in the boundary layer.
    pub const SCALE_HEIGHT_KM: f32 = 1.2;

    /// The aerosol implied by an optical depth `aod` at 550 nm and an Ångström exponent
    /// `alpha`: extinction at sea level aod / H at 550 nm, scaled by (λ / 550)^-α per channel,
    /// with the continental single-scattering albedo and asymmetry above.
    pub fn from_turbidity(aod: f32, alpha: f32) -> Aerosol {
        let h = Self::SCALE_HEIGHT_KM;
        let at = |nm: f32| aod.max(0.0) / h * (nm / 550.0).powf(-alpha);
        let extinction = Vec3::from(CHANNEL_WAVELENGTHS_NM.map(at));
        Aerosol {
            scattering: extinction * Self::SINGLE_SCATTERING_ALBEDO,
            extinction,
            scale_height: h,
            phase_g: cornette_shanks_g_for_asymmetry(Self::ASYMMETRY),
        }
    }

    /// What a preset's sky settings say.
    pub fn from_params(p: &SkyParams) -> Aerosol {
        match p.aerosol {
            AerosolModel::Turbidity => Aerosol::from_turbidity(p.aerosol_optical_depth, p.angstrom_exponent),
            AerosolModel::Coefficients => Aerosol {
                // The preset states coefficients per megametre (1e-6/m = 1e-3/km).
                scattering: Vec3::splat(p.mie_scattering * 1e-3),
                extinction: Vec3::splat((p.mie_scattering + p.mie_absorption) * 1e-3),
                scale_height: p.mie_scale_height_km,
                phase_g: p.mie_g,
            },
        }
    }

    /// Vertical optical depth, sea level to space, per channel.
    pub fn optical_depth(&self) -> Vec3 {
        self.extinction * self.scale_height
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Atmosphere {
    pub rayleigh: Vec3,
    pub rayleigh_height: f32,
    pub mie_scattering: Vec3,
    pub mie_extinction: Vec3,
    pub mie_height: f32,
    pub mie_g: f32,
    pub ozone: Vec3,
    pub ozone_peak: f32,
    pub ozone_half_width: f32,
    pub ground_radius: f32,
    pub top_radius: f32,
    pub ground_albedo: f32,
    pub multiple_scattering: bool,
}

crate::uniform! {
    /// Mirrors `Atmosphere` in shaders/lib/atmosphere.wgsl.
    pub struct AtmosphereGpu {
        pub rayleigh: [f32; 4],
        pub mie_scattering: [f32; 4],
        pub mie_extinction: [f32; 4],
        pub ozone: [f32; 4],
        pub radii: [f32; 4],
        pub misc: [f32; 4],
    }
}

impl Atmosphere {
    pub fn from_params(p: &SkyParams) -> Atmosphere {
        // The preset states coefficients per megametre (1e-6/m = 1e-3/km).
        let aerosol = Aerosol::from_params(p);
        Atmosphere {
            rayleigh: Vec3::from(p.rayleigh_scattering) * 1e-3,
            rayleigh_height: p.rayleigh_scale_height_km,
            mie_scattering: aerosol.scattering,
            mie_extinction: aerosol.extinction,
            mie_height: aerosol.scale_height,
            mie_g: aerosol.phase_g,
            ozone: Vec3::from(p.ozone_absorption) * 1e-3,
            ozone_peak: p.ozone_peak_km,
            ozone_half_width: p.ozone_half_width_km,
            ground_radius: p.ground_radius_km,
            top_radius: p.ground_radius_km + p.atmosphere_height_km,
            ground_albedo: p.ground_albedo,
            multiple_scattering: p.multiple_scattering,
        }
    }

    pub fn gpu(&self) -> AtmosphereGpu {
        let v4 = |v: Vec3, w: f32| [v.x, v.y, v.z, w];
        AtmosphereGpu {
            rayleigh: v4(self.rayleigh, self.rayleigh_height),
            mie_scattering: v4(self.mie_scattering, self.mie_height),
            mie_extinction: v4(self.mie_extinction, self.mie_g),
            ozone: v4(self.ozone, self.ozone_peak),
            radii: [self.ground_radius, self.top_radius, self.ozone_half_width, self.ground_albedo],
            misc: [if self.multiple_scattering { 1.0 } else { 0.0 }, 0.0, 0.0, 0.0],
        }
    }

    /// Extinction (1/km) at altitude `h` (km).
    pub fn extinction(&self, h: f32) -> Vec3 {
        let h = h.max(0.0);
        let r = (-h / self.rayleigh_height).exp();
        let m = (-h / self.mie_height).exp();
        let o = (1.0 - (h - self.ozone_peak).abs() / self.ozone_half_width).max(0.0);
        self.rayleigh * r + self.mie_extinction * m + self.ozone * o
    }

    /// Rayleigh and Mie scattering coefficients (1/km per channel) at altitude `h`.
    pub fn scattering(&self, h: f32) -> (Vec3, Vec3) {
        let h = h.max(0.0);
        (self.rayleigh * (-h / self.rayleigh_height).exp(), self.mie_scattering * (-h / self.mie_height).exp())
    }

    /// Distance from radius `r` along zenith cosine `mu` to the top of the atmosphere, and
    /// whether the ray meets the ground first (then the distance to the ground).
    pub fn ray_length(&self, r: f32, mu: f32) -> (f32, bool) {
        let (r, mu) = (r as f64, mu.clamp(-1.0, 1.0) as f64);
        let (rg, rt) = (self.ground_radius as f64, self.top_radius as f64);
        let disc_g = r * r * (mu * mu - 1.0) + rg * rg;
        if mu < 0.0 && disc_g >= 0.0 {
            return ((-r * mu - disc_g.sqrt()).max(0.0) as f32, true);
        }
        let disc_t = (r * r * (mu * mu - 1.0) + rt * rt).max(0.0);
        ((-r * mu + disc_t.sqrt()).max(0.0) as f32, false)
    }

    /// Transmittance from radius `r` along `mu` to the top of the atmosphere, by a midpoint
    /// sum of `steps`; zero if the ground is in the way.
    pub fn transmittance(&self, r: f32, mu: f32, steps: u32) -> Vec3 {
        let (len, ground) = self.ray_length(r, mu);
        if ground {
            return Vec3::ZERO;
        }
        let dt = len / steps.max(1) as f32;
        let mut depth = Vec3::ZERO;
        for i in 0..steps.max(1) {
            let t = (i as f32 + 0.5) * dt;
            let h = (r * r + t * t + 2.0 * r * mu * t).sqrt() - self.ground_radius;
            depth += self.extinction(h) * dt;
        }
        Vec3::new((-depth.x).exp(), (-depth.y).exp(), (-depth.z).exp())
    }

    /// Single-scattered sky luminance (cd/m^2 per lux of light at the top of the atmosphere
    /// times the light's illuminance) seen from altitude `h` (km) along `dir`, lit from
    /// `light` with illuminance `e_top`. Multiple scattering is approximated by a factor from
    /// the single-scattering albedo; this is for exposure, not for pixels.
    pub fn sky_luminance(&self, h: f32, dir: Vec3, light: Vec3, e_top: Vec3, steps: u32) -> Vec3 {
        let r = self.ground_radius + h.max(0.0);
        let (len, _) = self.ray_length(r, dir.y);
        let cos = dir.dot(light);
        let (pr, pm) = (rayleigh_phase(cos), cornette_shanks_phase(self.mie_g, cos));
        let n = steps.max(1);
        let mut lum = Vec3::ZERO;
        let mut depth = Vec3::ZERO;
        let mut prev = 0.0;
        for i in 0..n {
            let t = len * ((i as f32 + 0.5) / n as f32).powi(2);
            let dt = t - prev;
            prev = t;
            let p = Vec3::new(0.0, r, 0.0) + dir * t;
            let pr_len = p.length();
            let hh = pr_len - self.ground_radius;
            let (sr, sm) = self.scattering(hh);
            depth += self.extinction(hh) * dt;
            let t_view = Vec3::new((-depth.x).exp(), (-depth.y).exp(), (-depth.z).exp());
            let t_light = self.transmittance(pr_len, p.dot(light) / pr_len, 12);
            let ms = if self.multiple_scattering { 1.0 + 2.0 * (sr.y + sm.y) / self.extinction(hh).y.max(1e-9) } else { 1.0 };
            lum += t_view * t_light * (sr * pr + sm * pm) * ms * dt;
        }
        lum * e_top
    }
}

impl Atmosphere {
    /// (r, mu) of a transmittance-LUT texel centre (Bruneton's parametrisation, texel centres at
    /// the ends), mirroring `transmittance_r_mu` in shaders/lib/atmosphere.wgsl.
    pub fn transmittance_lut_r_mu(&self, x: u32, y: u32, size: (u32, u32)) -> (f32, f32) {
        let (w, h) = (size.0 as f64, size.1 as f64);
        let uv = ((x as f64 + 0.5) / w, (y as f64 + 0.5) / h);
        let (ux, uy) = ((uv.0 * w - 0.5) / (w - 1.0), (uv.1 * h - 0.5) / (h - 1.0));
        let (rg, rt) = (self.ground_radius as f64, self.top_radius as f64);
        let big_h = (rt * rt - rg * rg).max(0.0).sqrt();
        let rho = big_h * uy.clamp(0.0, 1.0);
        let r = (rho * rho + rg * rg).sqrt();
        let (d_min, d_max) = (rt - r, rho + big_h);
        let d = d_min + ux.clamp(0.0, 1.0) * (d_max - d_min);
        let mu = if d > 0.0 { ((big_h * big_h - rho * rho - d * d) / (2.0 * r * d)).clamp(-1.0, 1.0) } else { 1.0 };
        (r as f32, mu as f32)
    }
}

/// Rayleigh phase function 3/(16 pi) (1 + cos^2).
pub fn rayleigh_phase(cos: f32) -> f32 {
    3.0 / (16.0 * std::f32::consts::PI) * (1.0 + cos * cos)
}

/// Henyey–Greenstein phase function (1 - g^2) / (4 pi (1 + g^2 - 2 g cos)^(3/2)).
/// 1 + g^2 - 2 g cos, written as a sum of non-negative terms so it keeps its precision at the
/// peak (cos = 1 for g > 0, cos = -1 for g < 0) even for g = +-0.999.
fn phase_denominator(g: f32, cos: f32) -> f32 {
    let d = if g >= 0.0 { (1.0 - g) * (1.0 - g) + 2.0 * g * (1.0 - cos) } else { (1.0 + g) * (1.0 + g) - 2.0 * g * (1.0 + cos) };
    d.max(1e-12)
}

pub fn hg_phase(g: f32, cos: f32) -> f32 {
    let d = phase_denominator(g, cos);
    (1.0 - g * g) / (4.0 * std::f32::consts::PI * d * d.sqrt())
}

/// Cornette–Shanks phase function, Hillaire's choice for the atmosphere's Mie scattering.
pub fn cornette_shanks_phase(g: f32, cos: f32) -> f32 {
    let k = 3.0 / (8.0 * std::f32::consts::PI) * (1.0 - g * g) / (2.0 + g * g);
    let d = phase_denominator(g, cos);
    k * (1.0 + cos * cos) / (d * d.sqrt())
}

/// The mean cosine of the Cornette–Shanks phase function with parameter `g`:
/// 3g(4 + g²) / (5(2 + g²)), from integrating (1 + cos²) cos against the HG lobe.
pub fn cornette_shanks_asymmetry(g: f32) -> f32 {
    3.0 * g * (4.0 + g * g) / (5.0 * (2.0 + g * g))
}

/// The Cornette–Shanks parameter whose mean cosine is `asymmetry` (|asymmetry| < 1), by
/// bisection on the monotonic `cornette_shanks_asymmetry`.
pub fn cornette_shanks_g_for_asymmetry(asymmetry: f32) -> f32 {
    let target = asymmetry.clamp(-0.999, 0.999);
    let (mut lo, mut hi) = (-0.999f32, 0.999f32);
    for _ in 0..40 {
        let m = 0.5 * (lo + hi);
        if cornette_shanks_asymmetry(m) < target { lo = m } else { hi = m }
    }
    0.5 * (lo + hi)
}

/// A blend of two HG lobes (forward `g0`, backward `g1`, weight `w` on the first): what the
/// clouds use, normalised because each lobe is.
pub fn dual_lobe_hg(g0: f32, g1: f32, w: f32, cos: f32) -> f32 {
    w * hg_phase(g0, cos) + (1.0 - w) * hg_phase(g1, cos)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrates a phase function over the sphere, in angle from each pole with samples packed
    /// towards it (theta = pi/2 x^3), so the spikes of g = +-0.999 are resolved.
    fn integrate(f: impl Fn(f32) -> f32) -> (f64, f64) {
        let n = 200_000;
        let (mut total, mut mean_cos) = (0.0f64, 0.0f64);
        for pole in [1.0f64, -1.0] {
            for i in 0..n {
                let x = (i as f64 + 0.5) / n as f64;
                let theta = std::f64::consts::FRAC_PI_2 * x * x * x;
                let d_theta = std::f64::consts::FRAC_PI_2 * 3.0 * x * x / n as f64;
                let c = pole * theta.cos();
                let p = f(c as f32) as f64 * 2.0 * std::f64::consts::PI * theta.sin() * d_theta;
                total += p;
                mean_cos += p * c;
            }
        }
        (total, mean_cos)
    }

    #[test]
    fn phase_functions_integrate_to_one() {
        let (r, _) = integrate(rayleigh_phase);
        assert!((r - 1.0).abs() < 1e-4, "Rayleigh {r}");
        for g in [-0.999f32, -0.8, -0.3, 0.0, 0.3, 0.76, 0.9, 0.999] {
            let (total, mean) = integrate(|c| hg_phase(g, c));
            // g = +-0.999 is a spike 0.06 degrees wide, at the edge of f32's resolution of cos.
            let tol = if g.abs() > 0.99 { 2e-2 } else { 1e-4 };
            assert!((total - 1.0).abs() < tol, "HG g={g}: {total}");
            assert!((mean - g as f64).abs() < tol.max(1e-3), "HG mean cosine {mean} for g={g}");
            let (cs, _) = integrate(|c| cornette_shanks_phase(g, c));
            assert!((cs - 1.0).abs() < tol, "Cornette-Shanks g={g}: {cs}");
            let (dl, _) = integrate(|c| dual_lobe_hg(g, -0.3, 0.7, c));
            assert!((dl - 1.0).abs() < tol, "dual lobe g={g}: {dl}");
        }
        assert!((hg_phase(0.0, 0.3) - 1.0 / (4.0 * std::f32::consts::PI)).abs() < 1e-7);
    }

    #[test]
    fn the_cornette_shanks_asymmetry_is_its_integrated_mean_cosine() {
        for g in [-0.9f32, -0.5, 0.0, 0.3, 0.637, 0.8, 0.95] {
            let (_, mean) = integrate(|c| cornette_shanks_phase(g, c));
            assert!((mean - cornette_shanks_asymmetry(g) as f64).abs() < 1e-3, "g={g}: {mean} vs {}", cornette_shanks_asymmetry(g));
            let back = cornette_shanks_g_for_asymmetry(cornette_shanks_asymmetry(g));
            assert!((back - g).abs() < 1e-4, "{g} -> {back}");
        }
    }

    #[test]
    fn turbidity_sets_the_optical_depth_and_its_spectrum() {
        let a = Aerosol::from_turbidity(0.2, 1.3);
        let tau = a.optical_depth();
        assert!((tau.y - 0.2).abs() < 1e-5, "550 nm: {tau}");
        // Ångström's law between the channels' wavelengths.
        let alpha = -(tau.z / tau.x).ln() / (440f32 / 680.0).ln();
        assert!((alpha - 1.3).abs() < 1e-4, "{alpha}");
        assert!((a.scattering.y / a.extinction.y - Aerosol::SINGLE_SCATTERING_ALBEDO).abs() < 1e-6);
        assert!((cornette_shanks_asymmetry(a.phase_g) - Aerosol::ASYMMETRY).abs() < 1e-4);
        // Coarse particles (α = 0) are grey.
        let grey = Aerosol::from_turbidity(0.2, 0.0).optical_depth();
        assert!((grey.x - grey.z).abs() < 1e-6);
        assert_eq!(Aerosol::from_turbidity(0.0, 1.3).extinction, Vec3::ZERO);
    }

    #[test]
    fn transmittance_reddens_towards_the_horizon() {
        let p = SkyParams { aerosol: AerosolModel::Coefficients, ..SkyParams::default() };
        let a = Atmosphere::from_params(&p);
        let r = a.ground_radius + 0.01;
        let zenith = a.transmittance(r, 1.0, 500);
        let horizon = a.transmittance(r, 0.0, 500);
        // Zenith optical depth: Rayleigh 8 km, Mie 1.2 km, ozone 15 km equivalent.
        let tau_blue = 33.1e-3 * 8.0 * (-0.01f32 / 8.0).exp() + 4.44e-3 * 1.2 * (-0.01f32 / 1.2).exp() + 0.085e-3 * 15.0;
        assert!((zenith.z - (-tau_blue).exp()).abs() < 2e-3, "{zenith} vs {}", (-tau_blue).exp());
        assert!(horizon.x / horizon.z > 50.0, "horizon sun is red: {horizon}");
        assert_eq!(a.transmittance(r, -0.5, 100), Vec3::ZERO);
    }
}
