//! Pictures of a planning run, drawn with [plotters] on plain data (no optimiser or robot types
//! beyond [`crate::robot::JointLimits`]), as PNG or SVG, chosen by the file extension.
//!
//! * [`FrontPlot`]: the Pareto front, three 2-D projections and a 3-D view (paper Fig. 5);
//! * [`ConvergencePlot`]: hypervolume against iteration;
//! * [`JointCurves`]: angle, velocity, acceleration and jerk of every joint (paper Fig. 6);
//! * [`TorquePlot`]: the joint torques with their limits;
//! * [`JointComparison`]: one joint under two solutions (paper Fig. 7);
//! * [`ArmPoses`] and [`write_arm_gif`]: the arm as a 3-D stick figure (paper Fig. 8).
//!
//! Text is rendered with the DejaVu Sans font embedded in the binary (`assets/DejaVuSans.ttf`,
//! Bitstream Vera licence), registered once as plotters' `sans-serif` family, so that no system
//! font library is needed.

mod arm;
mod convergence;
mod front;
mod joints;
mod ticks;

pub use arm::{ArmPoses, arm_polyline, write_arm_gif};
pub use convergence::{ConvergencePlot, HvCurve};
pub use front::{FrontMark, FrontPlot, FrontSeries};
pub use joints::{JointComparison, JointCurves, TorquePlot};

use std::ops::Range;
use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::ranged3d::Cartesian3d;
use plotters::prelude::*;
use plotters::style::text_anchor;

use crate::error::{Error, Result};

/// The error type of a drawing on backend `DB`.
pub type DrawResult<DB> =
    std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A picture that can be drawn on any plotters backend and saved as PNG or SVG.
pub trait Figure {
    /// Picture size in pixels `(width, height)`.
    fn size(&self) -> (u32, u32);

    /// Draws the picture on `root` (already filled white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;

    /// Writes the picture to `path`: PNG for `*.png`, SVG for `*.svg` (case-insensitive).
    fn save(&self, path: &Path) -> Result<()> {
        register_font();
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let size = self.size();
        let failed = |e: String| Error::io(path, std::io::Error::other(e));
        match ext.as_deref() {
            Some("png") => {
                let root = BitMapBackend::new(path, size).into_drawing_area();
                self.render(&root).map_err(|e| failed(e.to_string()))
            }
            Some("svg") => {
                let root = SVGBackend::new(path, size).into_drawing_area();
                self.render(&root).map_err(|e| failed(e.to_string()))
            }
            _ => Err(Error::invalid(
                "picture path",
                format!("{}: the extension must be .png or .svg", path.display()),
            )),
        }
    }

    /// Fills `root` white, draws, and flushes the backend.
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        self.draw(root)?;
        root.present()
    }
}

/// Registers the embedded font as `sans-serif` (once per process).
pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType file shipped in the crate; a failure here could only
        // mean a corrupted build, and would show as missing text, not as a crash.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../../../assets/DejaVuSans.ttf"),
        );
    });
}

/// Colours for joints 1..6 (and series), the "tab10" palette; repeats after ten.
pub(crate) fn colour(i: usize) -> RGBColor {
    const TAB10: [(u8, u8, u8); 10] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
    ];
    let (r, g, b) = TAB10[i % TAB10.len()];
    RGBColor(r, g, b)
}

/// Light grey of the via-time markers.
pub(crate) const VIA_GREY: RGBColor = RGBColor(150, 150, 150);

/// Font size of panel captions, axis descriptions and tick labels [px].
pub(crate) const CAPTION_PX: u32 = 20;
pub(crate) const DESC_PX: u32 = 16;
pub(crate) const TICK_PX: u32 = 13;

/// `[lo, hi]` of the finite values (`[0, 1]` when there are none), widened by 5 % on each side,
/// and `v ± max(|v|/10, 1e-9)` when all values are equal.
pub(crate) fn padded_range(values: impl IntoIterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = finite_min_max(values).unwrap_or((0.0, 1.0));
    if hi > lo {
        let pad = 0.05 * (hi - lo);
        (lo - pad)..(hi + pad)
    } else {
        let pad = (lo.abs() / 10.0).max(1e-9);
        (lo - pad)..(hi + pad)
    }
}

/// A range for a logarithmic axis: the positive finite values, widened by a factor 1.25 on
/// each side; `0.1..10` when there are none.
pub(crate) fn log_range(values: impl IntoIterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = finite_min_max(values.into_iter().filter(|v| *v > 0.0)).unwrap_or((0.1, 10.0));
    (lo / 1.25)..(hi * 1.25)
}

/// Smallest and largest finite value, `None` when there is none.
pub(crate) fn finite_min_max(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Tick label: at most 4 significant digits, no trailing zeros; `|v| < 1e-9` (round-off of a
/// key point at zero) prints as `0`.
pub(crate) fn tick(v: &f64) -> String {
    significant(*v, 4)
}

/// `v` with at most `n >= 1` significant digits, no trailing zeros, `0` below 1e-9.
pub(crate) fn significant(v: f64, n: i32) -> String {
    let a = v.abs();
    if a < 1e-9 {
        return "0".into();
    }
    let s = if !(1e-3..1e4).contains(&a) {
        format!("{v:.1e}")
    } else {
        let digits = (n - 1 - a.log10().floor() as i32).clamp(0, 6) as usize;
        format!("{v:.digits$}")
    };
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The frame delays [cs] of a GIF file (for tests of the animation's timing).
#[cfg(test)]
pub(crate) fn read_gif_delays(path: &Path) -> Vec<u16> {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut dec = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let mut delays = Vec::new();
    while let Some(frame) = dec.read_next_frame().unwrap() {
        delays.push(frame.delay);
    }
    delays
}

/// Sort key of a 3-D box edge: (projected depth, vertical position on the picture).
type EdgeKey = (i32, i32);

/// Draws the three axis titles of a 3-D chart beside the edges on which plotters draws the tick
/// labels (plotters draws no 3-D axis titles itself): the horizontal axes' titles beyond the
/// middle of their edge, away from the picture centre; the vertical (`y`) axis title above the
/// top of its edge. `ranges` are the chart's `x, y, z` ranges.
pub(crate) fn title_3d_axes<DB: DrawingBackend, X, Y, Z>(
    chart: &mut ChartContext<'_, DB, Cartesian3d<X, Y, Z>>,
    ranges: [Range<f64>; 3],
    titles: [&str; 3],
) -> DrawResult<DB>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
    Z: Ranged<ValueType = f64>,
{
    let coord = chart.as_coord_spec();
    let depth = |p: &[f64; 3]| coord.projected_depth(&p[0], &p[1], &p[2]);
    let px = |p: &[f64; 3]| coord.translate(&(p[0], p[1], p[2]));
    let lo = |i: usize| ranges[i].start;
    let hi = |i: usize| ranges[i].end;
    // The back panel perpendicular to axis i (as plotters chooses it in `draw_axis_panel`).
    let panel: [f64; 3] = std::array::from_fn(|i| {
        let a = [lo(0), lo(1), lo(2)];
        let mut c = a;
        c[i] = hi(i);
        if depth(&a) >= depth(&c) { lo(i) } else { hi(i) }
    });
    let centre = px(&std::array::from_fn(|i| 0.5 * (lo(i) + hi(i))));
    let style = TextStyle::from(("sans-serif", DESC_PX).into_font())
        .color(&BLACK)
        .pos(text_anchor::Pos::new(
            text_anchor::HPos::Center,
            text_anchor::VPos::Center,
        ));
    let mut placed = Vec::with_capacity(3);
    for (axis, title) in titles.iter().enumerate() {
        // Candidate edges along `axis` lying in the other two back panels; plotters takes the
        // one of least depth, then the highest on the picture (`draw_axis`).
        let mut best: Option<(EdgeKey, [f64; 3], [f64; 3])> = None;
        for i in (0..3).filter(|&i| i != axis) {
            let j = 3 - axis - i;
            for v in [lo(j), hi(j)] {
                let mut s = [0.0; 3];
                s[i] = panel[i];
                s[j] = v;
                let mut e = s;
                s[axis] = lo(axis);
                e[axis] = hi(axis);
                let key = (depth(&s) + depth(&e), px(&s).1 + px(&e).1);
                if best.is_none_or(|b| key < b.0) {
                    best = Some((key, s, e));
                }
            }
        }
        let Some((_, s, e)) = best else { continue };
        let (at, offset) = if axis == 1 {
            (e, (0, -26))
        } else {
            let m: [f64; 3] = std::array::from_fn(|k| 0.5 * (s[k] + e[k]));
            let q = px(&m);
            let (dx, dy) = ((q.0 - centre.0) as f64, (q.1 - centre.1) as f64);
            let n = dx.hypot(dy).max(1.0);
            (m, ((50.0 * dx / n) as i32, (50.0 * dy / n) as i32))
        };
        placed.push((title.to_string(), (at[0], at[1], at[2]), offset));
    }
    chart.draw_series(
        placed
            .into_iter()
            .map(|(t, p, off)| EmptyElement::at(p) + Text::new(t, off, style.clone())),
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::samples::SampledTrajectory;

    #[test]
    fn ranges_ignore_non_finite_values_and_pad() {
        let r = padded_range([1.0, f64::NAN, 3.0, f64::INFINITY]);
        assert!((r.start - 0.9).abs() < 1e-12 && (r.end - 3.1).abs() < 1e-12);
        let r = padded_range([2.0, 2.0]);
        assert!(r.start < 2.0 && r.end > 2.0);
        assert_eq!(padded_range([f64::NAN]), -0.05..1.05);
        let r = log_range([0.0, -1.0, 0.5, 8.0]);
        assert!((r.start - 0.4).abs() < 1e-12 && (r.end - 10.0).abs() < 1e-12);
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick(&0.0), "0");
        assert_eq!(tick(&2.5), "2.5");
        assert_eq!(tick(&-0.725), "-0.725");
        assert_eq!(tick(&39.5825), "39.58");
        assert_eq!(tick(&0.0001234), "1.2e-4");
        assert_eq!(tick(&-1.1e-16), "0");
        assert_eq!(significant(3.16227, 2), "3.2");
        assert_eq!(significant(31.6227, 2), "32");
    }

    /// A smooth synthetic trajectory: `q_j = a_j sin(w t) + b_j` with exact derivatives.
    fn synthetic(dof: usize, n: usize, duration: f64) -> SampledTrajectory {
        let w = std::f64::consts::PI / duration;
        let mut s = SampledTrajectory {
            dof,
            ..Default::default()
        };
        for i in 0..n {
            let t = duration * i as f64 / (n - 1) as f64;
            s.t.push(t);
            for j in 0..dof {
                let a = 0.3 + 0.2 * j as f64;
                let (sn, cs) = (w * t).sin_cos();
                s.q.push(a * sn - 0.5);
                s.qd.push(a * w * cs);
                s.qdd.push(-a * w * w * sn);
                s.qddd.push(-a * w * w * w * cs);
                s.tau.push(10.0 / (j + 1) as f64 * cs);
            }
        }
        s
    }

    /// Draws every figure on synthetic data, as PNG and SVG, into a temporary folder (or into
    /// `TRAJSWARM_PLOT_DIR` to look at them) and checks that each file is non-empty.
    #[test]
    fn every_figure_renders_on_synthetic_data() {
        let dir = std::env::var_os("TRAJSWARM_PLOT_DIR")
            .map(std::path::PathBuf::from)
            .unwrap_or_else(|| {
                std::env::temp_dir().join(format!("trajswarm-plot-{}", std::process::id()))
            });
        std::fs::create_dir_all(&dir).unwrap();
        let limits = crate::robot::RobotModel::puma560().limits;
        let tr = synthetic(6, 400, 9.0);
        let tr2 = synthetic(6, 400, 10.4);
        let via_times = [0.0, 1.2, 3.6, 5.4, 7.3, 9.0];
        let via_times2 = [0.0, 1.3, 2.4, 5.3, 8.4, 10.4];
        let via_points: Vec<Vec<f64>> = via_times
            .iter()
            .map(|&t| {
                (0..6)
                    .map(|j| (0.3 + 0.2 * j as f64) * (std::f64::consts::PI * t / 9.0).sin() - 0.5)
                    .collect()
            })
            .collect();
        let front = |scale: f64| -> Vec<[f64; 3]> {
            (0..60)
                .map(|i| {
                    let t = 3.75 + 31.0 * (i as f64 / 59.0).powi(2);
                    [t, scale * 40.0 / t.powf(1.9), scale * 300.0 / t.powf(2.8)]
                })
                .collect()
        };
        let oracle = |name: &str| {
            let p = [9.0883, 0.4932, 0.4656];
            FrontMark {
                label: name.into(),
                point: p,
            }
        };
        type Draw<'a> = Box<dyn Fn(&Path) -> Result<()> + 'a>;
        let figures: Vec<(&str, Draw)> = vec![
            (
                "front",
                Box::new(|p: &Path| {
                    FrontPlot {
                        title: "Pareto front".into(),
                        axes: FrontPlot::trajectory_axes(),
                        series: vec![
                            FrontSeries {
                                label: "improved".into(),
                                points: front(1.0),
                            },
                            FrontSeries {
                                label: "traditional".into(),
                                points: front(1.3),
                            },
                        ],
                        marks: vec![oracle("C")],
                        marks_label: "paper, Table 4".into(),
                    }
                    .save(p)
                }),
            ),
            (
                "hv",
                Box::new(|p: &Path| {
                    ConvergencePlot {
                        title: "Hypervolume".into(),
                        x_label: "iteration".into(),
                        y_label: "hypervolume".into(),
                        curves: vec![
                            HvCurve {
                                label: "improved".into(),
                                points: (0..200)
                                    .map(|i| (i as f64, 1.0 - (-(i as f64) / 30.0).exp()))
                                    .collect(),
                            },
                            HvCurve {
                                label: "traditional".into(),
                                points: (0..200)
                                    .map(|i| (i as f64, 0.8 - 0.8 * (-(i as f64) / 50.0).exp()))
                                    .collect(),
                            },
                        ],
                    }
                    .save(p)
                }),
            ),
            (
                "joints",
                Box::new(|p: &Path| {
                    JointCurves {
                        title: "joints".into(),
                        trajectory: &tr,
                        via_times: &via_times,
                        via_points: &via_points,
                        limits: &limits,
                    }
                    .save(p)
                }),
            ),
            (
                "torques",
                Box::new(|p: &Path| {
                    TorquePlot {
                        title: "torques".into(),
                        trajectory: &tr,
                        via_times: &via_times,
                        limits: &limits,
                    }
                    .save(p)
                }),
            ),
            (
                "joint2",
                Box::new(|p: &Path| {
                    JointComparison {
                        title: "joint 2".into(),
                        joint: 1,
                        solutions: vec![
                            ("E (before)".into(), &tr2, &via_times2[..]),
                            ("C (after)".into(), &tr, &via_times[..]),
                        ],
                        via_points: &via_points,
                        limits: &limits,
                    }
                    .save(p)
                }),
            ),
            (
                "arm",
                Box::new(|p: &Path| {
                    ArmPoses {
                        title: "arm".into(),
                        poses: vec![
                            (
                                "start".into(),
                                vec![[0.0; 3], [0.0, 0.2, 0.0], [0.4, 0.2, 0.1], [0.4, 0.2, 0.5]],
                            ),
                            (
                                "end".into(),
                                vec![
                                    [0.0; 3],
                                    [-0.2, 0.0, 0.0],
                                    [-0.2, 0.4, 0.1],
                                    [-0.2, 0.8, 0.1],
                                ],
                            ),
                        ],
                        path: vec![[0.4, 0.2, 0.5], [0.2, 0.5, 0.3], [-0.2, 0.8, 0.1]],
                    }
                    .save(p)
                }),
            ),
        ];
        for (name, draw) in &figures {
            for ext in ["png", "svg"] {
                let path = dir.join(format!("{name}.{ext}"));
                draw(&path).unwrap();
                let len = std::fs::metadata(&path).unwrap().len();
                assert!(len > 1000, "{} has {len} bytes", path.display());
            }
        }
        let frames: Vec<Vec<[f64; 3]>> = (0..5)
            .map(|i| {
                vec![
                    [0.0; 3],
                    [0.1 * i as f64, 0.2, 0.3],
                    [0.3, 0.1 * i as f64, 0.6],
                ]
            })
            .collect();
        let gif = dir.join("arm.gif");
        write_arm_gif(&gif, "motion", &frames, &[0.0, 1.0, 2.0, 3.0, 4.0], 800).unwrap();
        assert!(std::fs::metadata(&gif).unwrap().len() > 1000);
        assert!(write_arm_gif(&gif, "motion", &frames, &[0.0], 800).is_err());
        if std::env::var_os("TRAJSWARM_PLOT_DIR").is_none() {
            std::fs::remove_dir_all(&dir).unwrap();
        }
    }

    #[test]
    fn unknown_extension_is_an_error() {
        let fig = ConvergencePlot {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            curves: vec![],
        };
        let err = fig.save(Path::new("/tmp/x.jpg")).unwrap_err();
        assert!(err.to_string().contains(".png or .svg"), "{err}");
    }
}
