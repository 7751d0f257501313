//! The report's plots, drawn with plotters' SVG backend into strings.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::stats::{Groups, Rate};
use crate::SweepError;

const W: u32 = 640;
const H: u32 = 400;
const FONT: &str = "sans-serif";
const OK: RGBColor = RGBColor(46, 125, 50);
const FAIL: RGBColor = RGBColor(198, 40, 40);
const BAR: RGBColor = RGBColor(55, 110, 170);

fn err(e: impl std::fmt::Display) -> SweepError {
    SweepError::Report(e.to_string())
}

fn svg(
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), SweepError>,
) -> Result<String, SweepError> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (W, H)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        draw(&root)?;
        root.present().map_err(err)?;
    }
    Ok(s)
}

fn label_at(labels: &[String], v: &SegmentValue<usize>) -> String {
    match v {
        SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => {
            labels.get(*i).cloned().unwrap_or_default()
        }
        SegmentValue::Last => String::new(),
    }
}

/// Success rate per value of one axis: bars with their 95 % Wilson interval.
pub fn success_per_value(g: &Groups, rates: &[Rate]) -> Result<String, SweepError> {
    svg(|root| {
        let k = g.labels.len().max(1);
        let mut chart = ChartBuilder::on(root)
            .caption(format!("success rate per {}", g.axis), (FONT, 18))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(56)
            .build_cartesian_2d((0..k - 1).into_segmented(), 0.0f64..1.05)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_desc(g.axis.as_str())
            .y_desc("success rate (95 % interval)")
            .x_labels(k)
            .x_label_formatter(&|v| label_at(&g.labels, v))
            .y_label_formatter(&|y| format!("{:.0} %", y * 100.0))
            .label_style((FONT, 13))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(rates.iter().enumerate().map(|(i, r)| {
                let mut bar = Rectangle::new(
                    [
                        (SegmentValue::Exact(i), 0.0),
                        (SegmentValue::Exact(i + 1), r.value()),
                    ],
                    BAR.mix(0.8).filled(),
                );
                bar.set_margin(0, 0, 8, 8);
                bar
            }))
            .map_err(err)?;
        chart
            .draw_series(rates.iter().enumerate().map(|(i, r)| {
                let (lo, hi) = r.wilson();
                PathElement::new(
                    vec![
                        (SegmentValue::CenterOf(i), lo),
                        (SegmentValue::CenterOf(i), hi),
                    ],
                    BLACK.stroke_width(2),
                )
            }))
            .map_err(err)?;
        let font = (FONT, 12)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Bottom));
        chart
            .draw_series(rates.iter().enumerate().map(|(i, r)| {
                Text::new(
                    format!("{}/{}", r.k, r.n),
                    (SegmentValue::CenterOf(i), (r.wilson().1 + 0.01).min(1.04)),
                    font.clone(),
                )
            }))
            .map_err(err)?;
        Ok(())
    })
}

/// Red (0) → amber (0.5) → green (1).
fn rate_color(p: f64) -> RGBColor {
    let lerp = |a: (f64, f64, f64), b: (f64, f64, f64), t: f64| {
        RGBColor(
            (a.0 + (b.0 - a.0) * t) as u8,
            (a.1 + (b.1 - a.1) * t) as u8,
            (a.2 + (b.2 - a.2) * t) as u8,
        )
    };
    let (r, y, g) = (
        (198.0, 40.0, 40.0),
        (240.0, 180.0, 50.0),
        (46.0, 125.0, 50.0),
    );
    let p = p.clamp(0.0, 1.0);
    if p < 0.5 {
        lerp(r, y, p * 2.0)
    } else {
        lerp(y, g, (p - 0.5) * 2.0)
    }
}

/// Success rate over two axes: one cell per pair of values, coloured red (0 %) to green
/// (100 %), with the rate and the count written in it.
pub fn heatmap(gx: &Groups, gy: &Groups, rates: &[Vec<Rate>]) -> Result<String, SweepError> {
    svg(|root| {
        let (kx, ky) = (gx.labels.len().max(1), gy.labels.len().max(1));
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!("success rate over {} × {}", gx.axis, gy.axis),
                (FONT, 18),
            )
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d((0..kx - 1).into_segmented(), (0..ky - 1).into_segmented())
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(gx.axis.as_str())
            .y_desc(gy.axis.as_str())
            .x_labels(kx)
            .y_labels(ky)
            .x_label_formatter(&|v| label_at(&gx.labels, v))
            .y_label_formatter(&|v| label_at(&gy.labels, v))
            .label_style((FONT, 13))
            .draw()
            .map_err(err)?;
        let cells: Vec<(usize, usize, Rate)> = (0..gx.labels.len())
            .flat_map(|i| (0..gy.labels.len()).map(move |j| (i, j)))
            .map(|(i, j)| (i, j, rates[i][j]))
            .collect();
        chart
            .draw_series(cells.iter().map(|&(i, j, r)| {
                let color = if r.n == 0 {
                    RGBColor(230, 230, 230)
                } else {
                    rate_color(r.value())
                };
                let mut cell = Rectangle::new(
                    [
                        (SegmentValue::Exact(i), SegmentValue::Exact(j)),
                        (SegmentValue::Exact(i + 1), SegmentValue::Exact(j + 1)),
                    ],
                    color.filled(),
                );
                cell.set_margin(1, 1, 1, 1);
                cell
            }))
            .map_err(err)?;
        let font = (FONT, 13)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Center));
        chart
            .draw_series(cells.iter().filter(|c| c.2.n > 0).map(|&(i, j, r)| {
                // Wide grids get the rate only; the counts are in the tables.
                let text = if kx > 5 {
                    format!("{:.0} %", r.value() * 100.0)
                } else {
                    format!("{:.0} % ({}/{})", r.value() * 100.0, r.k, r.n)
                };
                Text::new(
                    text,
                    (SegmentValue::CenterOf(i), SegmentValue::CenterOf(j)),
                    font.clone(),
                )
            }))
            .map_err(err)?;
        Ok(())
    })
}

/// A histogram of `ok` (successful cases, green) stacked under `bad` (failures, red).
pub fn histogram(title: &str, x_desc: &str, ok: &[f64], bad: &[f64]) -> Result<String, SweepError> {
    svg(|root| {
        let all: Vec<f64> = ok
            .iter()
            .chain(bad)
            .copied()
            .filter(|x| x.is_finite())
            .collect();
        let (mut lo, mut hi) = all
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(*x), b.max(*x))
            });
        if all.is_empty() {
            (lo, hi) = (0.0, 1.0);
        }
        if hi - lo < 1e-9 {
            (lo, hi) = (lo - 0.5, hi + 0.5);
        }
        let bins = 24usize;
        let w = (hi - lo) / bins as f64;
        let bin = |x: f64| (((x - lo) / w) as usize).min(bins - 1);
        let mut c_ok = vec![0u32; bins];
        let mut c_bad = vec![0u32; bins];
        for x in ok.iter().filter(|x| x.is_finite()) {
            c_ok[bin(*x)] += 1;
        }
        for x in bad.iter().filter(|x| x.is_finite()) {
            c_bad[bin(*x)] += 1;
        }
        let top = (0..bins)
            .map(|b| c_ok[b] + c_bad[b])
            .max()
            .unwrap_or(1)
            .max(1);
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 18))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(56)
            .build_cartesian_2d(lo..hi, 0u32..top + top / 10 + 1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_desc(x_desc)
            .y_desc("cases")
            .label_style((FONT, 13))
            .draw()
            .map_err(err)?;
        let x0 = |b: usize| lo + w * b as f64;
        chart
            .draw_series(
                (0..bins).filter(|b| c_ok[*b] > 0).map(|b| {
                    Rectangle::new([(x0(b), 0), (x0(b + 1), c_ok[b])], OK.mix(0.85).filled())
                }),
            )
            .map_err(err)?
            .label(format!("succeeded ({})", ok.len()))
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], OK.filled()));
        chart
            .draw_series((0..bins).filter(|b| c_bad[*b] > 0).map(|b| {
                Rectangle::new(
                    [(x0(b), c_ok[b]), (x0(b + 1), c_ok[b] + c_bad[b])],
                    FAIL.mix(0.85).filled(),
                )
            }))
            .map_err(err)?
            .label(format!("failed ({})", bad.len()))
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], FAIL.filled()));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.3))
            .label_font((FONT, 13))
            .draw()
            .map_err(err)?;
        Ok(())
    })
}
