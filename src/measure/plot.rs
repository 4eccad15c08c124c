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
