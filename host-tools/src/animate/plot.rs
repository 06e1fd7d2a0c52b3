//! Plots (PNG), drawn with `plotters` and the bundled DejaVu Sans font (no system fonts needed).

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::FontStyle;
use speechface::landmarks::{INNER_LIPS, JAW, NOSE, OUTER_LIPS};

use crate::data::shape::{FRAME_PX, ShapeModel};

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// A plot could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("{}: cannot draw the plot: {message}", path.display())]
pub struct PlotError {
    /// The file.
    pub path: std::path::PathBuf,
    /// What went wrong.
    pub message: String,
}

pub(crate) fn fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // Only fails for an unreadable font, which the bundled one is not.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

fn err(path: &Path) -> impl Fn(String) -> PlotError + '_ {
    move |message| PlotError {
        path: path.to_owned(),
        message,
    }
}

/// The contours of a 36-point shape (`x0, y0, …` in the 150 px frame) as polylines, y flipped
/// for a chart whose y axis points up.
pub fn contours(x: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let pt = |i: usize| (x[2 * i], FRAME_PX - x[2 * i + 1]);
    let open = |r: std::ops::Range<usize>| r.map(pt).collect::<Vec<_>>();
    let closed = |r: std::ops::Range<usize>| {
        let mut v: Vec<_> = r.clone().map(pt).collect();
        v.push(pt(r.start));
        v
    };
    vec![
        open(JAW),
        open(NOSE),
        closed(OUTER_LIPS),
        closed(INNER_LIPS),
    ]
}

/// The paper's Fig. 2: the mean shape, and the first three modes at ±3 standard deviations.
pub fn shape_modes(model: &ShapeModel, path: &Path) -> Result<(), PlotError> {
    fonts();
    let e = err(path);
    let root = BitMapBackend::new(path, (900, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let panels = root.split_evenly((2, 2));
    let sd = |i: usize| model.variances.get(i).map_or(0.0, |v| v.sqrt());
    for (p, area) in panels.iter().enumerate() {
        let title = if p == 0 {
            "mean shape".to_owned()
        } else if p <= model.k() {
            format!(
                "mode {p} (±3 sd = ±{:.1} px, {:.1}% of variance)",
                3.0 * sd(p - 1),
                100.0 * model.variances[p - 1] / model.total_variance
            )
        } else {
            format!("mode {p} (not kept)")
        };
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(25)
            .y_label_area_size(35)
            .build_cartesian_2d(0f64..FRAME_PX, 0f64..FRAME_PX)
            .map_err(|x| e(x.to_string()))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .draw()
            .map_err(|x| e(x.to_string()))?;
        let mut draw = |x: &[f64], style: ShapeStyle| -> Result<(), PlotError> {
            for c in contours(x) {
                chart
                    .draw_series(LineSeries::new(c, style))
                    .map_err(|x| e(x.to_string()))?;
            }
            Ok(())
        };
        if p == 0 || p > model.k() {
            draw(&model.mean, BLACK.stroke_width(2))?;
            continue;
        }
        let mut b = vec![0.0; model.k()];
        b[p - 1] = -3.0 * sd(p - 1);
        draw(&model.reconstruct(&b), BLUE.stroke_width(2))?;
        b[p - 1] = 3.0 * sd(p - 1);
        draw(&model.reconstruct(&b), RED.stroke_width(2))?;
        draw(&model.mean, RGBColor(150, 150, 150).stroke_width(1))?;
    }
    root.present().map_err(|x| e(x.to_string()))
}

/// A loss curve like the paper's Fig. 4: training and validation MSE per epoch.
/// `epochs` holds `(epoch, train, validation)`.
pub fn loss_curve(epochs: &[(usize, f64, f64)], title: &str, path: &Path) -> Result<(), PlotError> {
    fonts();
    let e = err(path);
    let root = BitMapBackend::new(path, (800, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let last = epochs.last().map_or(1, |x| x.0).max(2);
    let values = epochs
        .iter()
        .flat_map(|x| [x.1, x.2])
        .filter(|v| v.is_finite() && *v > 0.0);
    let hi = values.fold(f64::MIN, f64::max);
    let hi = if hi > 0.0 { hi * 1.08 } else { 1.0 };
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{title}: MSE per epoch (PCA space)"),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(1usize..last, 0f64..hi)
        .map_err(|x| e(x.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("epoch")
        .y_desc("MSE (px²)")
        .y_labels(8)
        .draw()
        .map_err(|x| e(x.to_string()))?;
    chart
        .draw_series(LineSeries::new(
            epochs.iter().map(|x| (x.0, x.1)),
            BLUE.stroke_width(2),
        ))
        .map_err(|x| e(x.to_string()))?
        .label("training")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(
            epochs.iter().map(|x| (x.0, x.2)),
            RED.stroke_width(2),
        ))
        .map_err(|x| e(x.to_string()))?
        .label("validation")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|x| e(x.to_string()))?;
    root.present().map_err(|x| e(x.to_string()))
}

/// The PCA parameters of an animation over time (top) and the inner-lip gap with the phones
/// (bottom). `pca[i]` holds frame `i`'s parameters; `phones` the phone shown at each frame.
pub fn pca_over_time(
    times: &[f64],
    pca: &[&[f32]],
    gap: &[f64],
    phones: Option<&[crate::io::labels::PhoneSegment]>,
    title: &str,
    path: &Path,
) -> Result<(), PlotError> {
    fonts();
    let e = err(path);
    let root = BitMapBackend::new(path, (1200, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let (top, bottom) = root.split_vertically(480);
    let t_end = times.last().copied().unwrap_or(0.0).max(0.04) + 0.02;
    let k = pca.first().map_or(0, |p| p.len());
    let lim = pca
        .iter()
        .flat_map(|p| p.iter())
        .map(|v| f64::from(v.abs()))
        .filter(|v| v.is_finite())
        .fold(1.0f64, f64::max)
        * 1.05;
    let mut chart = ChartBuilder::on(&top)
        .caption(format!("{title}: PCA parameters"), ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(30)
        .y_label_area_size(55)
        .build_cartesian_2d(0f64..t_end, -lim..lim)
        .map_err(|x| e(x.to_string()))?;
    chart
        .configure_mesh()
        .y_desc("px")
        .draw()
        .map_err(|x| e(x.to_string()))?;
    for c in 0..k {
        let color = Palette99::pick(c).to_rgba();
        chart
            .draw_series(LineSeries::new(
                times.iter().zip(pca).map(|(&t, p)| (t, f64::from(p[c]))),
                color.stroke_width(if c < 3 { 2 } else { 1 }),
            ))
            .map_err(|x| e(x.to_string()))?
            .label(format!("b{}", c + 1))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|x| e(x.to_string()))?;
    let g_hi = gap
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(1.0f64, f64::max)
        * 1.25;
    let mut chart = ChartBuilder::on(&bottom)
        .caption("inner-lip gap", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(0f64..t_end, 0f64..g_hi)
        .map_err(|x| e(x.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc("px")
        .draw()
        .map_err(|x| e(x.to_string()))?;
    if let Some(segs) = phones {
        let shade = RGBColor(235, 235, 245);
        for (i, s) in segs
            .iter()
            .enumerate()
            .filter(|(_, s)| !s.phone.is_silence())
        {
            if i % 2 == 0 {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(s.start, 0.0), (s.end, g_hi)],
                        shade.filled(),
                    )))
                    .map_err(|x| e(x.to_string()))?;
            }
            let color = if s.phone.is_bilabial() { RED } else { BLACK };
            chart
                .draw_series(std::iter::once(Text::new(
                    s.phone.name().to_owned(),
                    (0.5 * (s.start + s.end) - 0.012, g_hi * 0.97),
                    ("sans-serif", 13).into_font().color(&color),
                )))
                .map_err(|x| e(x.to_string()))?;
        }
    }
    chart
        .draw_series(LineSeries::new(
            times.iter().zip(gap).map(|(&t, &g)| (t, g)),
            BLUE.stroke_width(2),
        ))
        .map_err(|x| e(x.to_string()))?;
    root.present().map_err(|x| e(x.to_string()))
}

/// One clip of a real-speech evaluation: its openness track over time, the reference phones'
/// midpoints marked (p/b/m red at the bottom, open vowels green at the top, pauses grey).
pub struct OpennessTrack<'a> {
    /// Clip name.
    pub name: &'a str,
    /// Frame times, s.
    pub times: &'a [f64],
    /// Openness per frame, 0–1.
    pub open: &'a [f64],
    /// Reference phones.
    pub segments: &'a [crate::io::labels::PhoneSegment],
}

/// Openness of up to 8 clips, one strip each, with the closed threshold drawn.
pub fn openness_tracks(
    tracks: &[OpennessTrack<'_>],
    threshold: f64,
    title: &str,
    path: &Path,
) -> Result<(), PlotError> {
    fonts();
    let e = err(path);
    let shown = &tracks[..tracks.len().min(8)];
    let height = 60 + 150 * shown.len().max(1) as u32;
    let root = BitMapBackend::new(path, (1200, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let (head, body) = root.split_vertically(40);
    head.draw(&Text::new(title.to_owned(), (12, 10), ("sans-serif", 20)))
        .map_err(|x| e(x.to_string()))?;
    for (t, area) in shown.iter().zip(body.split_evenly((shown.len().max(1), 1))) {
        let t_end = t.times.last().copied().unwrap_or(0.0).max(0.1) + 0.05;
        let mut chart = ChartBuilder::on(&area)
            .caption(t.name, ("sans-serif", 14))
            .margin(6)
            .x_label_area_size(22)
            .y_label_area_size(40)
            .build_cartesian_2d(0f64..t_end, -0.05f64..1.1)
            .map_err(|x| e(x.to_string()))?;
        chart
            .configure_mesh()
            .y_labels(3)
            .draw()
            .map_err(|x| e(x.to_string()))?;
        chart
            .draw_series(LineSeries::new(
                [(0.0, threshold), (t_end, threshold)],
                BLACK.mix(0.3),
            ))
            .map_err(|x| e(x.to_string()))?;
        chart
            .draw_series(LineSeries::new(
                t.times.iter().copied().zip(t.open.iter().copied()),
                BLUE.stroke_width(2),
            ))
            .map_err(|x| e(x.to_string()))?;
        for s in t.segments {
            let mid = 0.5 * (s.start + s.end);
            use crate::animate::speech_eval::{bilabial, is_pause, open_vowel};
            let (y, colour) = if bilabial(s.phone) {
                (0.0, RED)
            } else if open_vowel(s.phone) {
                (1.05, GREEN)
            } else if is_pause(s) {
                (0.0, RGBColor(128, 128, 128))
            } else {
                continue;
            };
            chart
                .draw_series([Circle::new((mid, y), 4, colour.filled())])
                .map_err(|x| e(x.to_string()))?;
        }
    }
    root.present().map_err(|x| e(x.to_string()))?;
    Ok(())
}

/// Quality against lookahead: real-speech figures (0 to 1) above, the synthetic test
/// shape-space MSE below (left out when `mse` is empty).
pub fn lookahead_curve(
    figures: &[(&str, Vec<(f64, f64)>)],
    mse: &[(f64, f64)],
    path: &Path,
) -> Result<(), PlotError> {
    fonts();
    let e = err(path);
    let root =
        BitMapBackend::new(path, (900, if mse.is_empty() { 450 } else { 750 })).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let all = figures.iter().flat_map(|f| f.1.iter()).chain(mse);
    let x_hi = all.map(|p| p.0).fold(0.0f64, f64::max).max(10.0) * 1.05;
    let (top, bottom) = if mse.is_empty() {
        (root.clone(), None)
    } else {
        let (t, b) = root.split_vertically(450);
        (t, Some(b))
    };
    let mut chart = ChartBuilder::on(&top)
        .caption("real speech against lookahead", ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(0f64..x_hi, 0f64..1.35)
        .map_err(|x| e(x.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("lookahead (ms)")
        .y_desc("pooled figure (legend above 1)")
        .draw()
        .map_err(|x| e(x.to_string()))?;
    let colours = [RED, BLACK, BLUE, GREEN];
    for ((name, points), colour) in figures.iter().zip(colours) {
        chart
            .draw_series(LineSeries::new(
                points.iter().copied(),
                colour.stroke_width(2),
            ))
            .map_err(|x| e(x.to_string()))?
            .label(*name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))
            .map_err(|x| e(x.to_string()))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|x| e(x.to_string()))?;
    if let Some(bottom) = bottom {
        let hi = mse.iter().map(|p| p.1).fold(0.0f64, f64::max).max(1e-3) * 1.15;
        let mut chart = ChartBuilder::on(&bottom)
            .caption(
                "synthetic test speaker: shape-space MSE per landmark",
                ("sans-serif", 16),
            )
            .margin(15)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(0f64..x_hi, 0f64..hi)
            .map_err(|x| e(x.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("lookahead (ms)")
            .y_desc("MSE (px²)")
            .draw()
            .map_err(|x| e(x.to_string()))?;
        chart
            .draw_series(LineSeries::new(
                mse.iter().copied(),
                MAGENTA.stroke_width(2),
            ))
            .map_err(|x| e(x.to_string()))?;
        chart
            .draw_series(mse.iter().map(|&p| Circle::new(p, 4, MAGENTA.filled())))
            .map_err(|x| e(x.to_string()))?;
    }
    root.present().map_err(|x| e(x.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png_size(path: &Path) -> (u32, u32) {
        let b = std::fs::read(path).unwrap();
        assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "a PNG file");
        let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
        (be(16), be(20))
    }

    #[test]
    fn loss_curves_and_shape_modes_are_drawn() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let p = dir.join("loss.png");
        loss_curve(&[(1, 10.0, 12.0), (2, 5.0, 7.0), (3, 3.0, 6.5)], "test", &p).unwrap();
        assert_eq!(png_size(&p), (800, 500));
        let mut mean = vec![0.0; crate::data::shape::DIM];
        for (i, m) in mean.iter_mut().enumerate() {
            *m = 20.0 + (i * 37 % 110) as f64;
        }
        let mut b1 = vec![0.0; crate::data::shape::DIM];
        b1[1] = 1.0;
        let model = ShapeModel {
            mean,
            basis: vec![b1],
            variances: vec![4.0],
            total_variance: 5.0,
            target_fraction: 0.98,
            components_needed: 1,
            scale: 1.0,
            offset: [0.0; 2],
            aligned_mean: vec![0.0; crate::data::shape::DIM],
        };
        let p = dir.join("modes.png");
        shape_modes(&model, &p).unwrap();
        assert_eq!(png_size(&p), (900, 900));
        assert!(shape_modes(&model, Path::new("/nonexistent/dir/x.png")).is_err());
    }
}
