//! Convergence of a run: a quality indicator (hypervolume) against the iteration.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{CAPTION_PX, DESC_PX, DrawResult, Figure, TICK_PX, colour, padded_range, tick};

/// One run's indicator history.
#[derive(Clone, Debug, PartialEq)]
pub struct HvCurve {
    /// Legend text; curves with the same label (e.g. several seeds of one variant) share a
    /// colour and one legend entry.
    pub label: String,
    /// `(iteration, indicator value)` pairs, in order.
    pub points: Vec<(f64, f64)>,
}

/// Indicator curves of one or several runs, one panel.
#[derive(Clone, Debug, PartialEq)]
pub struct ConvergencePlot {
    /// Figure title.
    pub title: String,
    /// Horizontal axis description, e.g. `"iteration"`.
    pub x_label: String,
    /// Vertical axis description, e.g. `"hypervolume (normalised objectives)"`.
    pub y_label: String,
    /// The curves.
    pub curves: Vec<HvCurve>,
}

/// The range widened downwards by a third, so that the legend (lower right) sits below rising
/// curves instead of on them.
fn legend_room(r: std::ops::Range<f64>) -> std::ops::Range<f64> {
    (r.start - (r.end - r.start) / 3.0)..r.end
}

impl Figure for ConvergencePlot {
    fn size(&self) -> (u32, u32) {
        (900, 560)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let xs = self
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.0));
        let ys = self
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.1));
        let mut chart = ChartBuilder::on(root)
            .margin(16)
            .caption(&self.title, ("sans-serif", CAPTION_PX))
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(padded_range(xs), legend_room(padded_range(ys)))?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .axis_desc_style(("sans-serif", DESC_PX))
            .label_style(("sans-serif", TICK_PX))
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        let mut labels: Vec<&str> = Vec::new();
        for curve in &self.curves {
            let (group, new_label) = match labels.iter().position(|l| *l == curve.label) {
                Some(g) => (g, false),
                None => {
                    labels.push(&curve.label);
                    (labels.len() - 1, true)
                }
            };
            let c = colour(group);
            let finite = curve
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite());
            let drawn = chart.draw_series(LineSeries::new(finite, c.stroke_width(2)))?;
            if new_label {
                drawn.label(curve.label.as_str()).legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2))
                });
            }
        }
        if !self.curves.is_empty() {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .label_font(("sans-serif", TICK_PX + 1))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()?;
        }
        Ok(())
    }
}
