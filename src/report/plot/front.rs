//! The Pareto front: three 2-D projections on logarithmic axes and a 3-D view (paper Fig. 5),
//! with several fronts overlaid (improved vs traditional MOPSO) and labelled reference points
//! (the paper's Table 4 points A-D).

use std::ops::Range;

use plotters::coord::Shift;
use plotters::coord::combinators::{BindKeyPoints, LogCoord};
use plotters::prelude::*;

use super::ticks::{TickedAxis, Ticks, log_ticks};
use super::{CAPTION_PX, DESC_PX, DrawResult, Figure, TICK_PX, colour, log_range, title_3d_axes};

/// One front: objective vectors `[S1, S2, S3]` (any positive units).
#[derive(Clone, Debug, PartialEq)]
pub struct FrontSeries {
    /// Legend text, e.g. `"improved MOPSO"`.
    pub label: String,
    /// The front's objective vectors. Non-finite or non-positive values are not drawn (the axes
    /// are logarithmic).
    pub points: Vec<[f64; 3]>,
}

/// A labelled reference point, e.g. the paper's solution `"C"`.
#[derive(Clone, Debug, PartialEq)]
pub struct FrontMark {
    /// Text drawn beside the point.
    pub label: String,
    /// Objective vector `[S1, S2, S3]`.
    pub point: [f64; 3],
}

/// The Pareto front figure: projections `S1–S2`, `S1–S3`, `S2–S3` and a 3-D view, 2 × 2 panels.
#[derive(Clone, Debug, PartialEq)]
pub struct FrontPlot {
    /// Figure title.
    pub title: String,
    /// Axis descriptions of the three objectives, with units.
    pub axes: [String; 3],
    /// Fronts, drawn in order (first: blue circles, second: orange triangles, ...).
    pub series: Vec<FrontSeries>,
    /// Reference points (black crosses with their label).
    pub marks: Vec<FrontMark>,
    /// Legend text of the reference points, e.g. `"paper, Table 4"`.
    pub marks_label: String,
}

impl FrontPlot {
    /// The trajectory problem's axes: `S1` travel time \[s\], `S2` summed RMS joint acceleration
    /// [rad/s²] (the paper's "energy consumption", eq. 46), `S3` summed RMS jerk [rad/s³] (eq. 47).
    pub fn trajectory_axes() -> [String; 3] {
        [
            "S1 travel time [s]".into(),
            "S2 RMS acceleration [rad/s²]".into(),
            "S3 RMS jerk [rad/s³]".into(),
        ]
    }

    /// The range of objective `i`'s logarithmic axis.
    fn axis_range(&self, i: usize) -> Range<f64> {
        log_range(self.values(i))
    }

    /// The labelled ticks of objective `i`'s axis: at least `min` where 1-2-5 per decade (or a
    /// denser set) gives them, never fewer than 3 ([`log_ticks`]).
    pub(crate) fn axis_ticks(&self, i: usize, min: usize) -> Ticks {
        log_ticks(&self.axis_range(i), min)
    }

    /// All drawable values of objective `i` (fronts and marks), for the axis ranges.
    fn values(&self, i: usize) -> impl Iterator<Item = f64> + '_ {
        let fronts = self
            .series
            .iter()
            .flat_map(move |s| s.points.iter().map(move |p| p[i]));
        fronts.chain(self.marks.iter().map(move |m| m.point[i]))
    }
}

/// Fewest labelled ticks asked of a 2-D panel's axes and of the 3-D view's ([`log_ticks`]).
const TICKS_2D: usize = 4;
const TICKS_3D: usize = 3;

/// Light grid lines of a logarithmic axis over `r`: `m · 10^e`, `m = 1 … 9`, inside `r`.
fn minor_lines(r: &Range<f64>) -> Vec<f64> {
    let (e0, e1) = (r.start.log10().floor() as i32, r.end.log10().ceil() as i32);
    (e0..=e1)
        .flat_map(|e| (1..10).map(move |m| f64::from(m) * 10f64.powi(e)))
        .filter(|v| r.contains(v))
        .collect()
}

/// An axis description without its words, for the 3-D view's short edges: `"S2 [rad/s²]"`
/// from `"S2 RMS acceleration [rad/s²]"` (the first word and the unit).
fn short_title(desc: &str) -> String {
    let first = desc.split(' ').next().unwrap_or(desc);
    match desc.find('[') {
        Some(i) if !first.starts_with('[') => format!("{first} {}", &desc[i..]),
        _ => desc.to_string(),
    }
}

/// Whether a point can be drawn on logarithmic axes.
fn drawable(p: &[f64; 3]) -> bool {
    p.iter().all(|v| v.is_finite() && *v > 0.0)
}

impl Figure for FrontPlot {
    fn size(&self) -> (u32, u32) {
        (1400, 1050)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let body = root.titled(&self.title, ("sans-serif", CAPTION_PX + 4))?;
        let panels = body.split_evenly((2, 2));
        let corners = [
            SeriesLabelPosition::UpperRight,
            SeriesLabelPosition::UpperRight,
            SeriesLabelPosition::LowerRight,
        ];
        for (k, (ix, iy)) in [(0, 1), (0, 2), (1, 2)].into_iter().enumerate() {
            self.projection(&panels[k], ix, iy, corners[k].clone())?;
        }
        self.view_3d(&panels[3])
    }
}

impl FrontPlot {
    /// One 2-D projection, objective `ix` against objective `iy`, log–log.
    fn projection<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        ix: usize,
        iy: usize,
        legend_at: SeriesLabelPosition,
    ) -> DrawResult<DB> {
        let (xt, yt) = (self.axis_ticks(ix, TICKS_2D), self.axis_ticks(iy, TICKS_2D));
        let axis = |i: usize, t: &Ticks| {
            let r = self.axis_range(i);
            let minor = minor_lines(&r);
            LogCoord::from(r.log_scale())
                .with_key_points(t.values.clone())
                .with_light_points(minor)
        };
        let mut chart = ChartBuilder::on(area)
            .margin(14)
            .x_label_area_size(50)
            .y_label_area_size(72)
            .build_cartesian_2d(axis(ix, &xt), axis(iy, &yt))?;
        let (xl, yl) = (|v: &f64| xt.label(v), |v: &f64| yt.label(v));
        chart
            .configure_mesh()
            .x_desc(self.axes[ix].as_str())
            .y_desc(self.axes[iy].as_str())
            .axis_desc_style(("sans-serif", DESC_PX))
            .label_style(("sans-serif", TICK_PX))
            .x_label_formatter(&xl)
            .y_label_formatter(&yl)
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        let at = |p: &[f64; 3]| (p[ix], p[iy]);
        for (s, series) in self.series.iter().enumerate() {
            let c = colour(s);
            let points = series.points.iter().filter(|p| drawable(p));
            if s % 2 == 0 {
                chart
                    .draw_series(points.map(|p| Circle::new(at(p), 3, c.mix(0.8).filled())))?
                    .label(series.label.as_str())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
            } else {
                chart
                    .draw_series(
                        points.map(|p| TriangleMarker::new(at(p), 4, c.mix(0.8).filled())),
                    )?
                    .label(series.label.as_str())
                    .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 5, c.filled()));
            }
        }
        if !self.marks.is_empty() {
            let style = TextStyle::from(("sans-serif", DESC_PX).into_font()).color(&BLACK);
            chart
                .draw_series(self.marks.iter().filter(|m| drawable(&m.point)).map(|m| {
                    EmptyElement::at(at(&m.point))
                        + Cross::new((0, 0), 6, BLACK.stroke_width(2))
                        + Text::new(m.label.clone(), (7, -20), style.clone())
                }))?
                .label(self.marks_label.as_str())
                .legend(|(x, y)| Cross::new((x + 10, y), 5, BLACK.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(legend_at)
            .label_font(("sans-serif", TICK_PX + 1))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
    }

    /// The 3-D view: `log10 S1` to the right, `log10 S2` into the page, `log10 S3` up.
    fn view_3d<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let lr = |i: usize| {
            let r = self.axis_range(i);
            r.start.log10()..r.end.log10()
        };
        let ticks: [Ticks; 3] =
            std::array::from_fn(|i| self.axis_ticks(i, TICKS_3D).mapped(f64::log10));
        let axis = |i: usize| TickedAxis::new(lr(i), &ticks[i]);
        let mut chart = ChartBuilder::on(area)
            .margin(20)
            .caption("3-D view (log scales)", ("sans-serif", DESC_PX))
            .build_cartesian_3d(axis(0), axis(2), axis(1))?;
        chart.with_projection(|mut p| {
            p.yaw = 0.7;
            p.pitch = 0.35;
            p.scale = 0.8;
            p.into_matrix()
        });
        let (xl, yl, zl) = (
            |v: &f64| ticks[0].label(v),
            |v: &f64| ticks[2].label(v),
            |v: &f64| ticks[1].label(v),
        );
        chart
            .configure_axes()
            .label_style(("sans-serif", TICK_PX))
            .x_formatter(&xl)
            .y_formatter(&yl)
            .z_formatter(&zl)
            .max_light_lines(1)
            .draw()?;
        let at = |p: &[f64; 3]| (p[0].log10(), p[2].log10(), p[1].log10());
        for (s, series) in self.series.iter().enumerate() {
            let c = colour(s);
            let points = series.points.iter().filter(|p| drawable(p));
            if s % 2 == 0 {
                chart.draw_series(points.map(|p| Circle::new(at(p), 3, c.mix(0.8).filled())))?;
            } else {
                chart.draw_series(
                    points.map(|p| TriangleMarker::new(at(p), 4, c.mix(0.8).filled())),
                )?;
            }
        }
        let style = TextStyle::from(("sans-serif", DESC_PX).into_font()).color(&BLACK);
        chart.draw_series(self.marks.iter().filter(|m| drawable(&m.point)).map(|m| {
            EmptyElement::at(at(&m.point))
                + Cross::new((0, 0), 6, BLACK.stroke_width(2))
                + Text::new(m.label.clone(), (7, -20), style.clone())
        }))?;
        let short: Vec<String> = self.axes.iter().map(|a| short_title(a)).collect();
        title_3d_axes(
            &mut chart,
            [lr(0), lr(2), lr(1)],
            [&short[0], &short[2], &short[1]],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plot(points: Vec<[f64; 3]>, marks: Vec<FrontMark>) -> FrontPlot {
        FrontPlot {
            title: "front".into(),
            axes: FrontPlot::trajectory_axes(),
            series: vec![FrontSeries {
                label: "ours".into(),
                points,
            }],
            marks,
            marks_label: "paper".into(),
        }
    }

    /// Every axis of every panel, 2-D and 3-D, gets at least 3 labelled ticks: on the paper
    /// scenario (A-D marked, three decades of S3) and on a custom one whose front spans less
    /// than a decade per objective (S1 4.2-9.2 s, S3 0.59-6.5: once only "4, 8" and no S3
    /// label below 1).
    #[test]
    fn every_panel_axis_has_three_labelled_ticks() {
        let custom: Vec<[f64; 3]> = (0..50)
            .map(|i| {
                let t = 4.248 + 4.904 * f64::from(i) / 49.0;
                [t, 50.0 / t.powf(2.0), 900.0 / t.powf(3.4)]
            })
            .collect();
        let marks = crate::report::paper::TABLE4
            .iter()
            .map(|(l, p)| FrontMark {
                label: l.to_string(),
                point: *p,
            })
            .collect();
        for fig in [plot(custom.clone(), vec![]), plot(custom, marks)] {
            for i in 0..3 {
                for min in [TICKS_2D, TICKS_3D] {
                    let t = fig.axis_ticks(i, min);
                    let r = fig.axis_range(i);
                    assert!(t.values.len() >= 3, "axis {i}: {:?}", t.labels);
                    assert!(
                        t.values.iter().all(|v| r.contains(v)),
                        "{r:?} {:?}",
                        t.values
                    );
                }
            }
        }
    }

    #[test]
    fn short_titles_keep_the_symbol_and_unit() {
        assert_eq!(short_title("S2 RMS acceleration [rad/s²]"), "S2 [rad/s²]");
        assert_eq!(short_title("f1"), "f1");
        assert_eq!(short_title("[s]"), "[s]");
    }
}
