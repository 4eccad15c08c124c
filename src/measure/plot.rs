//! The time-against-error plot of a tradeoff sweep, with the Pareto front marked.

use plotters::prelude::*;

use super::tradeoff::Row;

/// Font files tried for the plot's text, in order (Debian's fonts-dejavu-core first).
const FONTS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/noto/NotoSans-Regular.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
];

fn register_font() -> Result<(), String> {
    static DONE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    DONE.get_or_init(|| {
        let bytes = FONTS.iter().find_map(|p| std::fs::read(p).ok()).ok_or_else(|| {
            format!("no font for the plot's labels; install Debian's fonts-dejavu-core (looked for {})", FONTS.join(", "))
        })?;
        // The font lives for the rest of the process, as plotters requires.
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).map_err(|_| "the plot font is unreadable".to_owned())
    })
    .clone()
}

/// Renders the plot as RGBA8 (`width`×`height`).
pub fn tradeoff_plot(pass: &str, cost: &[&str], rows: &[Row], width: u32, height: u32) -> Result<Vec<u8>, String> {
    register_font()?;
    let mut rgb = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        let err = |e: DrawingAreaErrorKind<_>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        let finite: Vec<&Row> = rows.iter().filter(|r| r.pass_ms.is_finite() && r.flip_mean.is_finite()).collect();
        let tmax = finite.iter().map(|r| r.pass_ms).fold(1e-3, f64::max) * 1.15;
        let emax = finite.iter().map(|r| r.flip_mean).fold(1e-4, f64::max) * 1.15;
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("{pass}: GPU time vs error against the reference"), ("sans-serif", 20))
            .margin(14)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0f64..tmax, 0f64..emax)
            .map_err(err)?;
        chart.configure_mesh().x_desc(format!("GPU time of {} (ms)", cost.join(" + "))).y_desc("FLIP mean vs reference").draw().map_err(err)?;
        let knobs: Vec<&str> = {
            let mut k: Vec<&str> = finite.iter().map(|r| r.knob).collect();
            k.dedup();
            k
        };
        for (ki, knob) in knobs.iter().enumerate() {
            let colour = Palette99::pick(ki).to_rgba();
            let pts: Vec<(f64, f64, String)> =
                finite.iter().filter(|r| r.knob == *knob).map(|r| (r.pass_ms, r.flip_mean, r.value.clone())).collect();
            chart
                .draw_series(pts.iter().map(|(t, e, _)| Circle::new((*t, *e), 5, colour.filled())))
                .map_err(err)?
                .label(*knob)
                .legend(move |(x, y)| Circle::new((x, y), 5, colour.filled()));
            chart
                .draw_series(pts.iter().map(|(t, e, v)| Text::new(v.clone(), (*t, *e), ("sans-serif", 13).into_font())))
                .map_err(err)?;
        }
        let mut front: Vec<(f64, f64)> = finite.iter().filter(|r| r.pareto).map(|r| (r.pass_ms, r.flip_mean)).collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(front.clone(), BLACK.stroke_width(2)))
            .map_err(err)?
            .label("Pareto front")
            .legend(|(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], BLACK.stroke_width(2)));
        chart.draw_series(front.iter().map(|&(t, e)| Circle::new((t, e), 8, BLACK.stroke_width(2)))).map_err(err)?;
        chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw().map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(rgb.chunks_exact(3).flat_map(|c| [c[0], c[1], c[2], 255]).collect())
}

/// The sky's L/L_zenith against a CIE standard sky, one panel per sun elevation: for the clear
/// skies against the azimuth from the sun, one colour per elevation of the sampled ring (the
/// standard as a curve, the render as dots); for the overcast sky against the elevation.
pub fn sky_plot(title: &str, comparisons: &[super::cie::Comparison], width: u32, height: u32) -> Result<Vec<u8>, String> {
    use super::cie::{CieSky, ZENITH_RING_DEG};
    register_font()?;
    let mut rgb = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        let err = |e: DrawingAreaErrorKind<_>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled(title, ("sans-serif", 20)).map_err(err)?;
        let panels = root.split_evenly((1, comparisons.len().max(1)));
        for (c, area) in comparisons.iter().zip(panels.iter()) {
            let sky = CieSky::by_kind(c.cie_type).ok_or("an unknown standard sky")?;
            let sun_zenith = (90.0 - c.sun_elevation_deg).to_radians();
            let caption = (format!("sun {:.0}° up: mean |ln ratio| {:.2}", c.sun_elevation_deg, c.mean_abs_log_ratio), ("sans-serif", 15));
            if c.cie_type == 0 {
                let ymax = c.samples.iter().map(|s| s.rendered.max(s.standard)).fold(1.0, f64::max) * 1.1;
                let mut chart = ChartBuilder::on(area)
                    .caption(caption.0, caption.1)
                    .margin(10)
                    .x_label_area_size(36)
                    .y_label_area_size(48)
                    .build_cartesian_2d(0f64..90.0, 0f64..ymax)
                    .map_err(err)?;
                chart.configure_mesh().light_line_style(WHITE).x_desc("elevation (°)").y_desc(format!("L / L({ZENITH_RING_DEG:.0}°)")).draw().map_err(err)?;
                let standard = |e: f64| sky.relative((90.0 - e).to_radians(), 0.0, sun_zenith) / sky.relative((90.0 - ZENITH_RING_DEG).to_radians(), 0.0, sun_zenith);
                chart
                    .draw_series(LineSeries::new((0..=90).map(|e| (e as f64, standard(e as f64))), BLACK.stroke_width(2)))
                    .map_err(err)?
                    .label("CIE overcast (1 + 2 cos Z) / 3")
                    .legend(|(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], BLACK.stroke_width(2)));
                chart
                    .draw_series(c.samples.iter().map(|s| Circle::new((s.elevation_deg, s.rendered), 5, RED.filled())))
                    .map_err(err)?
                    .label("rendered, ring mean")
                    .legend(|(x, y)| Circle::new((x, y), 5, RED.filled()));
                chart.configure_series_labels().position(SeriesLabelPosition::LowerRight).background_style(WHITE.mix(0.8)).border_style(BLACK).draw().map_err(err)?;
            } else {
                let (lo, hi) = c.samples.iter().fold((1.0f64, 1.0f64), |(lo, hi), s| (lo.min(s.rendered).min(s.standard), hi.max(s.rendered).max(s.standard)));
                let mut chart = ChartBuilder::on(area)
                    .caption(caption.0, caption.1)
                    .margin(10)
                    .x_label_area_size(36)
                    .y_label_area_size(48)
                    .build_cartesian_2d(0f64..180.0, (lo * 0.8..hi * 1.25).log_scale())
                    .map_err(err)?;
                chart
                    .configure_mesh()
                    .light_line_style(WHITE)
                    .y_labels(6)
                    .y_label_formatter(&|v| format!("{v:.2}"))
                    .x_desc("azimuth from the sun (°)")
                    .y_desc("L / L_zenith (lines CIE, dots rendered)")
                    .draw()
                    .map_err(err)?;
                let mut elevations: Vec<f64> = c.samples.iter().map(|s| s.elevation_deg).collect();
                elevations.dedup();
                for (k, &e) in elevations.iter().enumerate() {
                    let colour = [RGBColor(200, 30, 30), RGBColor(20, 140, 40), RGBColor(30, 60, 200)][k % 3];
                    let z = (90.0 - e).to_radians();
                    let curve = (0..=180).map(|a| {
                        let az = (a as f64).to_radians();
                        let chi = CieSky::angle_from_sun(z, az, sun_zenith);
                        (a as f64, sky.relative(z, chi, sun_zenith))
                    });
                    chart
                        .draw_series(LineSeries::new(curve, colour.stroke_width(2)))
                        .map_err(err)?
                        .label(format!("{e:.0}° up"))
                        .legend(move |(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], colour.stroke_width(2)));
                    let dots: Vec<(f64, f64)> = c.samples.iter().filter(|s| s.elevation_deg == e).filter_map(|s| Some((s.azimuth_from_sun_deg?, s.rendered))).collect();
                    chart.draw_series(dots.into_iter().map(|p| Circle::new(p, 5, colour.filled()))).map_err(err)?;
                }
                chart.configure_series_labels().position(SeriesLabelPosition::UpperRight).background_style(WHITE.mix(0.8)).border_style(BLACK).label_font(("sans-serif", 12)).draw().map_err(err)?;
            }
        }
        root.present().map_err(err)?;
    }
    Ok(rgb.chunks_exact(3).flat_map(|c| [c[0], c[1], c[2], 255]).collect())
}

/// The simulated sea against the laws, one panel each: Hs (Pierson–Moskowitz and JONSWAP at the
/// runs' fetch), mss (Cox–Munk) and whitecap coverage (Monahan, log scale, with its factor-of-2
/// band); the laws as curves, the measurements as dots.
pub fn sea_plot(title: &str, runs: &[super::sea::SeaStats], width: u32, height: u32) -> Result<Vec<u8>, String> {
    use super::sea::{cox_munk_mss, jonswap_hs, monahan_whitecap, pierson_moskowitz_hs};
    register_font()?;
    let umax = runs.iter().map(|r| r.wind_speed_m_s).fold(4.0f32, f32::max) as f64 * 1.1;
    let fetch_m = runs.first().map_or(1e7, |r| r.fetch_km * 1000.0);
    let curve = |f: &dyn Fn(f32) -> f32| -> Vec<(f64, f64)> { (1..=200).map(|i| i as f64 / 200.0 * umax).map(|u| (u, f(u as f32) as f64)).collect() };
    let mut rgb = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        let err = |e: DrawingAreaErrorKind<_>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled(title, ("sans-serif", 18)).map_err(err)?;
        let panels = root.split_evenly((1, 3));
        let line = |c: RGBColor| c.stroke_width(2);
        // Significant wave height.
        {
            let ymax = runs.iter().map(|r| r.hs_m as f64).chain(curve(&pierson_moskowitz_hs).into_iter().map(|p| p.1)).fold(0.1, f64::max) * 1.1;
            let mut chart = ChartBuilder::on(&panels[0]).caption("significant wave height", ("sans-serif", 15)).margin(10).x_label_area_size(36).y_label_area_size(48).build_cartesian_2d(0f64..umax, 0f64..ymax).map_err(err)?;
            chart.configure_mesh().light_line_style(WHITE).x_desc("wind at 10 m (m/s)").y_desc("Hs (m)").draw().map_err(err)?;
            chart.draw_series(LineSeries::new(curve(&pierson_moskowitz_hs), line(BLACK))).map_err(err)?.label("Pierson–Moskowitz").legend(|(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], BLACK.stroke_width(2)));
            let blue = RGBColor(30, 60, 200);
            chart
                .draw_series(LineSeries::new(curve(&|u| jonswap_hs(u, fetch_m)), line(blue)))
                .map_err(err)?
                .label(format!("JONSWAP, fetch {:.0} km", fetch_m / 1000.0))
                .legend(move |(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], blue.stroke_width(2)));
            chart.draw_series(runs.iter().map(|r| Circle::new((r.wind_speed_m_s as f64, r.hs_m as f64), 5, RED.filled()))).map_err(err)?.label("simulated").legend(|(x, y)| Circle::new((x, y), 5, RED.filled()));
            chart.configure_series_labels().position(SeriesLabelPosition::UpperLeft).background_style(WHITE.mix(0.8)).border_style(BLACK).label_font(("sans-serif", 12)).draw().map_err(err)?;
        }
        // Mean square slope.
        {
            let ymax = runs.iter().map(|r| r.mss as f64).chain(curve(&cox_munk_mss).into_iter().map(|p| p.1)).fold(0.01, f64::max) * 1.15;
            let mut chart = ChartBuilder::on(&panels[1]).caption("total mean square slope", ("sans-serif", 15)).margin(10).x_label_area_size(36).y_label_area_size(48).build_cartesian_2d(0f64..umax, 0f64..ymax).map_err(err)?;
            chart.configure_mesh().light_line_style(WHITE).x_desc("wind at 10 m (m/s)").y_desc("mss").draw().map_err(err)?;
            let grey = RGBColor(150, 150, 150);
            chart.draw_series(LineSeries::new(curve(&|u| cox_munk_mss(u) * 1.35), grey.stroke_width(1))).map_err(err)?.label("±35 %").legend(move |(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], grey.stroke_width(1)));
            chart.draw_series(LineSeries::new(curve(&|u| cox_munk_mss(u) * 0.65), grey.stroke_width(1))).map_err(err)?;
            chart.draw_series(LineSeries::new(curve(&cox_munk_mss), line(BLACK))).map_err(err)?.label("Cox–Munk, clean surface").legend(|(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], BLACK.stroke_width(2)));
            let green = RGBColor(20, 140, 40);
            chart
                .draw_series(runs.iter().map(|r| Circle::new((r.wind_speed_m_s as f64, r.mss_resolved as f64), 4, green.filled())))
                .map_err(err)?
                .label("simulated: resolved part")
                .legend(move |(x, y)| Circle::new((x, y), 4, green.filled()));
            chart.draw_series(runs.iter().map(|r| Circle::new((r.wind_speed_m_s as f64, r.mss as f64), 5, RED.filled()))).map_err(err)?.label("simulated: total").legend(|(x, y)| Circle::new((x, y), 5, RED.filled()));
            chart.configure_series_labels().position(SeriesLabelPosition::UpperLeft).background_style(WHITE.mix(0.8)).border_style(BLACK).label_font(("sans-serif", 12)).draw().map_err(err)?;
        }
        // Whitecap coverage, on a log scale.
        {
            let lo = 1e-5f64;
            let ymax = runs.iter().map(|r| r.whitecap_fraction as f64).chain(curve(&monahan_whitecap).into_iter().map(|p| p.1 * 2.0)).fold(1e-3, f64::max) * 1.5;
            let mut chart = ChartBuilder::on(&panels[2])
                .caption("whitecap coverage", ("sans-serif", 15))
                .margin(10)
                .x_label_area_size(36)
                .y_label_area_size(56)
                .build_cartesian_2d(0f64..umax, (lo..ymax).log_scale())
                .map_err(err)?;
            chart.configure_mesh().light_line_style(WHITE).y_label_formatter(&|v| format!("{:.3}%", v * 100.0)).x_desc("wind at 10 m (m/s)").y_desc("fraction of the surface").draw().map_err(err)?;
            let grey = RGBColor(150, 150, 150);
            let keep = |v: Vec<(f64, f64)>| v.into_iter().filter(|p| p.1 > lo).collect::<Vec<_>>();
            chart.draw_series(LineSeries::new(keep(curve(&|u| monahan_whitecap(u) * 2.0)), grey.stroke_width(1))).map_err(err)?.label("× 2 and ÷ 2").legend(move |(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], grey.stroke_width(1)));
            chart.draw_series(LineSeries::new(keep(curve(&|u| monahan_whitecap(u) * 0.5)), grey.stroke_width(1))).map_err(err)?;
            chart.draw_series(LineSeries::new(keep(curve(&monahan_whitecap)), line(BLACK))).map_err(err)?.label("Monahan & O’Muircheartaigh 1980").legend(|(x, y)| PathElement::new(vec![(x - 10, y), (x + 10, y)], BLACK.stroke_width(2)));
            chart
                .draw_series(runs.iter().filter(|r| r.whitecap_fraction as f64 > lo).map(|r| Circle::new((r.wind_speed_m_s as f64, r.whitecap_fraction as f64), 5, RED.filled())))
                .map_err(err)?
                .label("simulated")
                .legend(|(x, y)| Circle::new((x, y), 5, RED.filled()));
            chart.configure_series_labels().position(SeriesLabelPosition::LowerRight).background_style(WHITE.mix(0.8)).border_style(BLACK).label_font(("sans-serif", 12)).draw().map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(rgb.chunks_exact(3).flat_map(|c| [c[0], c[1], c[2], 255]).collect())
}
