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
