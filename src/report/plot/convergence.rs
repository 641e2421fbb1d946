//! Convergence of a run: a quality indicator (hypervolume) against the evaluations made.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::ticks::linear_axis;
use super::{CAPTION_PX, DESC_PX, DrawResult, Figure, TICK_PX, colour, padded_range};
use crate::stats::median;

/// One run's indicator history.
#[derive(Clone, Debug, PartialEq)]
pub struct HvCurve {
    /// Legend text. Curves with the same label (several seeds of one variant) are drawn as
    /// their median with a band from their minimum to their maximum, one legend entry.
    pub label: String,
    /// `(evaluations, indicator value)` pairs, in order.
    pub points: Vec<(f64, f64)>,
}

/// Indicator curves of one or several runs, one panel.
#[derive(Clone, Debug, PartialEq)]
pub struct ConvergencePlot {
    /// Figure title.
    pub title: String,
    /// Horizontal axis description, e.g. `"evaluations"`.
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

/// The curves of one label: one run, or the median and the min-max band of several.
#[derive(Clone, Debug, PartialEq)]
struct Group {
    /// Legend entry.
    legend: String,
    /// `(x, min, median, max)` at each `x` that every curve of the group has (finite values
    /// only); one curve: `min = median = max`.
    points: Vec<(f64, f64, f64, f64)>,
    /// Number of curves.
    runs: usize,
}

impl ConvergencePlot {
    /// The curves grouped by label, in order of first appearance (see [`HvCurve::label`]).
    fn groups(&self) -> Vec<Group> {
        let mut labels: Vec<&str> = Vec::new();
        for c in &self.curves {
            if !labels.contains(&c.label.as_str()) {
                labels.push(&c.label);
            }
        }
        labels
            .into_iter()
            .map(|label| {
                let members: Vec<&HvCurve> =
                    self.curves.iter().filter(|c| c.label == label).collect();
                // a curve's value at x: its last point at or before x (the indicator after x
                // evaluations), none past its end or where that point is not finite
                let at = |c: &HvCurve, x: f64| {
                    let last = c.points.last()?;
                    if x > last.0 {
                        return None;
                    }
                    c.points
                        .iter()
                        .take_while(|p| p.0 <= x)
                        .last()
                        .map(|p| p.1)
                        .filter(|y| y.is_finite())
                };
                let points = members[0]
                    .points
                    .iter()
                    .filter(|p| p.0.is_finite())
                    .filter_map(|&(x, _)| {
                        let mut ys: Vec<f64> =
                            members.iter().map(|c| at(c, x)).collect::<Option<_>>()?;
                        ys.sort_by(f64::total_cmp);
                        Some((x, ys[0], median(&ys), ys[ys.len() - 1]))
                    })
                    .collect();
                let runs = members.len();
                let legend = if runs == 1 {
                    label.to_string()
                } else {
                    format!("{label}: median of {runs} runs, band min to max")
                };
                Group {
                    legend,
                    points,
                    runs,
                }
            })
            .collect()
    }
}

impl Figure for ConvergencePlot {
    fn size(&self) -> (u32, u32) {
        (900, 560)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let groups = self.groups();
        let xs = groups.iter().flat_map(|g| g.points.iter().map(|p| p.0));
        let ys = groups
            .iter()
            .flat_map(|g| g.points.iter().flat_map(|p| [p.1, p.3]));
        let (x_axis, xt) = linear_axis(padded_range(xs), 10);
        let (y_axis, yt) = linear_axis(legend_room(padded_range(ys)), 9);
        let mut chart = ChartBuilder::on(root)
            .margin(16)
            .caption(&self.title, ("sans-serif", CAPTION_PX))
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(x_axis, y_axis)?;
        let (xl, yl) = (|v: &f64| xt.label(v), |v: &f64| yt.label(v));
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .axis_desc_style(("sans-serif", DESC_PX))
            .label_style(("sans-serif", TICK_PX))
            .x_label_formatter(&xl)
            .y_label_formatter(&yl)
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        for (k, g) in groups.iter().enumerate() {
            let c = colour(k);
            if g.runs > 1 {
                let outline: Vec<(f64, f64)> = g
                    .points
                    .iter()
                    .map(|p| (p.0, p.1))
                    .chain(g.points.iter().rev().map(|p| (p.0, p.3)))
                    .collect();
                chart.draw_series([Polygon::new(outline, c.mix(0.25).filled())])?;
            }
            let line = g.points.iter().map(|p| (p.0, p.2));
            chart
                .draw_series(LineSeries::new(line, c.stroke_width(2)))?
                .label(g.legend.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
        }
        if !groups.is_empty() {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(label: &str, ys: &[f64]) -> HvCurve {
        HvCurve {
            label: label.into(),
            points: ys.iter().enumerate().map(|(i, &y)| (i as f64, y)).collect(),
        }
    }

    /// Three seeds of one variant become one legend entry with their median and min-max band;
    /// a lone run keeps its label; the SVG carries both legend entries.
    #[test]
    fn seeds_of_a_variant_share_a_median_band_and_one_legend_entry() {
        let plot = ConvergencePlot {
            title: "t".into(),
            x_label: "iteration".into(),
            y_label: "hv".into(),
            curves: vec![
                curve("improved", &[1.0, 5.0, 9.0]),
                curve("traditional", &[0.5, 1.0, 1.5]),
                curve("improved", &[3.0, 4.0, f64::NAN]),
                curve("improved", &[2.0, 7.0, 8.0]),
            ],
        };
        let g = plot.groups();
        assert_eq!(g.len(), 2);
        assert_eq!(g[0].legend, "improved: median of 3 runs, band min to max");
        assert_eq!(g[0].runs, 3);
        // Iteration 2 is missing from one seed (NaN), so the band stops at iteration 1.
        assert_eq!(
            g[0].points,
            vec![(0.0, 1.0, 2.0, 3.0), (1.0, 4.0, 5.0, 7.0)]
        );
        assert_eq!(g[1].legend, "traditional");
        assert_eq!(g[1].points[2], (2.0, 1.5, 1.5, 1.5));

        let path = std::env::temp_dir().join(format!("trajswarm-hv-{}.svg", std::process::id()));
        plot.save(&path).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        for entry in [&g[0].legend, &g[1].legend] {
            assert_eq!(svg.matches(entry.as_str()).count(), 1, "{entry}");
        }
    }
}
