//! The Pareto front: three 2-D projections on logarithmic axes and a 3-D view (paper Fig. 5),
//! with several fronts overlaid (improved vs traditional MOPSO) and labelled reference points
//! (the paper's Table 4 points A-D).

use plotters::coord::Shift;
use plotters::coord::combinators::LogCoord;
use plotters::prelude::*;

use super::{
    CAPTION_PX, DESC_PX, DrawResult, Figure, TICK_PX, colour, log_range, significant, tick,
    title_3d_axes,
};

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

    /// All drawable values of objective `i` (fronts and marks), for the axis ranges.
    fn values(&self, i: usize) -> impl Iterator<Item = f64> + '_ {
        let fronts = self
            .series
            .iter()
            .flat_map(move |s| s.points.iter().map(move |p| p[i]));
        fronts.chain(self.marks.iter().map(move |m| m.point[i]))
    }
}

/// A logarithmic axis over the values: ticks at powers of 2 when they span less than about
/// 1.5 decades (e.g. travel times 3.75-35 s: 4, 8, 16, 32), else at powers of 10.
fn log_axis(values: impl Iterator<Item = f64>) -> LogCoord<f64> {
    let r = log_range(values);
    let base = if r.end / r.start < 30.0 { 2.0 } else { 10.0 };
    r.log_scale().base(base).into()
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
        let mut chart = ChartBuilder::on(area)
            .margin(14)
            .x_label_area_size(50)
            .y_label_area_size(72)
            .build_cartesian_2d(log_axis(self.values(ix)), log_axis(self.values(iy)))?;
        chart
            .configure_mesh()
            .x_desc(self.axes[ix].as_str())
            .y_desc(self.axes[iy].as_str())
            .axis_desc_style(("sans-serif", DESC_PX))
            .label_style(("sans-serif", TICK_PX))
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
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
            let r = log_range(self.values(i));
            r.start.log10()..r.end.log10()
        };

        let mut chart = ChartBuilder::on(area)
            .margin(20)
            .caption("3-D view (log scales)", ("sans-serif", DESC_PX))
            .build_cartesian_3d(lr(0), lr(2), lr(1))?;
        chart.with_projection(|mut p| {
            p.yaw = 0.7;
            p.pitch = 0.35;
            p.scale = 0.8;
            p.into_matrix()
        });
        let pow = |v: &f64| significant(10f64.powf(*v), 2);
        chart
            .configure_axes()
            .label_style(("sans-serif", TICK_PX))
            .x_formatter(&pow)
            .y_formatter(&pow)
            .z_formatter(&pow)
            .x_labels(4)
            .y_labels(4)
            .z_labels(4)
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
        title_3d_axes(
            &mut chart,
            [lr(0), lr(2), lr(1)],
            [&self.axes[0], &self.axes[2], &self.axes[1]],
        )
    }
}
