//! The paper's figures of a walk as PNG images: joint angles (Fig. 12), joint torques (Figs.
//! 13 and 14), normal forces (Figs. 15 and 16), and the force distributor's prediction beside
//! the measured normal forces.
//!
//! Every figure is a grid of panels, one per leg, of time series over the whole walk, with
//! the legs' stance phases (as the gait plans them) shaded, and one legend beside the grid.
//! The text uses the embedded DejaVu Sans: no system fonts are needed.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use hexapod_kin::{LegId, LegJoint};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::control::WalkEventKind;
use crate::walk::{WalkSample, WalkSeries};

/// Size of every figure (pixels).
pub(crate) const SIZE: (u32, u32) = (1200, 900);
/// Width of the legend strip on the right of a figure (pixels).
pub(crate) const LEGEND_WIDTH: u32 = 230;
/// The font family of all text: the name plotters uses by default, so that no text can fall
/// back to a font that is not there.
pub(crate) const FONT: &str = "sans-serif";
/// Colours of the coxa, femur and tibia joints.
const JOINT_COLORS: [RGBColor; 3] = [
    RGBColor(31, 119, 180),
    RGBColor(230, 110, 0),
    RGBColor(40, 150, 40),
];
/// Colour of the measured normal forces.
pub(crate) const MEASURED: RGBColor = RGBColor(31, 119, 180);
/// Colour of the distributor's predicted normal forces.
pub(crate) const PREDICTED: RGBColor = RGBColor(210, 40, 40);
/// Colour of the stance shading.
const STANCE: RGBColor = RGBColor(228, 228, 228);
/// Colour of the reference lines.
pub(crate) const REFERENCE: RGBColor = RGBColor(90, 90, 90);
/// Colours of the instants of a fault and of a re-plan of the gait.
const FAULT: RGBColor = RGBColor(200, 0, 160);
const REPLAN: RGBColor = RGBColor(0, 140, 140);

/// One figure written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Figure {
    /// The PNG file.
    pub path: PathBuf,
    /// What the figure shows, as in its title.
    pub title: String,
}

/// Why a figure could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The directory for the figures could not be created.
    #[error("cannot create the figure directory {}: {source}", path.display())]
    Directory {
        /// The directory.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A figure could not be drawn or saved.
    #[error("cannot write the figure {}: {message}", path.display())]
    Draw {
        /// The figure's file.
        path: PathBuf,
        /// The cause.
        message: String,
    },
}

/// Writes the walk's figures into `dir` (created if missing), returns what it wrote.
///
/// - `fig12_joint_angles_legs_1-3.png`: joint angles (deg) of legs 1-3, measured and the
///   gait's targets;
/// - `fig13_joint_torques_legs_1-3.png`, `fig14_joint_torques_legs_4-6.png`: the torques the
///   servos applied (N.m), the Newton-Euler torques of the measured motion where the walk has
///   them, and the AX-12's stall torque;
/// - `fig15_normal_forces_legs_1-3.png`, `fig16_normal_forces_legs_4-6.png`: the feet's
///   normal forces (N, world z), with a third of the weight for reference;
/// - `distributor_vs_measured.png`: each foot's measured normal force beside the force
///   distributor's prediction, where the walk has one.
///
/// Every panel shades the times the gait has its leg in stance.
pub fn write_figures(series: &WalkSeries, dir: &Path) -> Result<Vec<Figure>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Directory {
        path: dir.to_owned(),
        source,
    })?;
    let end = series
        .samples
        .last()
        .map_or(series.config.duration, |s| s.sensors.time)
        .max(1e-3);
    figure_specs(series)
        .into_iter()
        .map(|spec| {
            let path = dir.join(spec.file);
            let fail = |message: String| PlotError::Draw {
                path: path.clone(),
                message,
            };
            if !register_font() {
                return Err(fail("the embedded font DejaVuSans.ttf is invalid".into()));
            }
            // The backend borrows `path` (and saves again when dropped unsaved): end it here.
            {
                let root = BitMapBackend::new(&path, SIZE).into_drawing_area();
                draw_figure(&root, &spec, series, end)
                    .and_then(|()| root.present())
                    .map_err(|e| fail(e.to_string()))?;
            }
            Ok(Figure {
                path,
                title: spec.title,
            })
        })
        .collect()
}

/// Registers the embedded font under [`FONT`], once; whether it is there.
pub(crate) fn register_font() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED.get_or_init(|| {
        let bytes = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");
        plotters::style::register_font(FONT, FontStyle::Normal, bytes).is_ok()
    })
}

/// How a curve is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stroke {
    /// A solid line.
    Solid,
    /// A dashed line.
    Dashed,
}

/// The value of a curve at a sample, `None` where there is none (the curve has a gap there).
type Value<'a> = Box<dyn Fn(&WalkSample) -> Option<f64> + 'a>;

/// One time series of a panel.
struct Curve<'a> {
    label: String,
    color: RGBColor,
    stroke: Stroke,
    value: Value<'a>,
}

impl<'a> Curve<'a> {
    fn new(
        label: impl Into<String>,
        color: RGBColor,
        stroke: Stroke,
        value: impl Fn(&WalkSample) -> Option<f64> + 'a,
    ) -> Self {
        Self {
            label: label.into(),
            color,
            stroke,
            value: Box::new(value),
        }
    }

    fn style(&self) -> ShapeStyle {
        match self.stroke {
            Stroke::Solid => self.color.stroke_width(2),
            Stroke::Dashed => self.color.stroke_width(1),
        }
    }
}

/// A darker shade of `color`, for a dashed curve that shows on the solid one it often covers.
fn darker(color: RGBColor) -> RGBColor {
    let RGBColor(r, g, b) = color;
    let dark = |c: u8| (f64::from(c) * 0.6) as u8;
    RGBColor(dark(r), dark(g), dark(b))
}

/// Horizontal reference lines drawn in every panel of a figure, with one legend entry.
struct Reference {
    label: String,
    values: Vec<f64>,
}

/// A figure: a grid of panels, one per leg, each with the same kinds of curves.
struct Spec<'a> {
    file: &'static str,
    title: String,
    y_label: &'static str,
    /// The legs of the panels, row by row.
    legs: Vec<LegId>,
    columns: usize,
    curves: Box<dyn Fn(LegId) -> Vec<Curve<'a>> + 'a>,
    references: Vec<Reference>,
}

/// Per joint of `leg` (index `i` in the joint vectors), the curve `solid(s, i)` labelled
/// "<joint> <labels[0]>" and the dashed `dashed(s, i)` labelled "<joint> <labels[1]>".
fn joint_curves<'a>(
    leg: LegId,
    labels: [&str; 2],
    solid: impl Fn(&WalkSample, usize) -> Option<f64> + Copy + 'a,
    dashed: impl Fn(&WalkSample, usize) -> Option<f64> + Copy + 'a,
) -> Vec<Curve<'a>> {
    LegJoint::ALL
        .iter()
        .flat_map(|&joint| {
            let i = 3 * leg.index() + joint.index();
            let color = JOINT_COLORS[joint.index()];
            [
                Curve::new(
                    format!("{joint} {}", labels[0]),
                    color,
                    Stroke::Solid,
                    move |s| solid(s, i),
                ),
                Curve::new(
                    format!("{joint} {}", labels[1]),
                    darker(color),
                    Stroke::Dashed,
                    move |s| dashed(s, i),
                ),
            ]
        })
        .collect()
}

/// The figures of `series`.
fn figure_specs(series: &WalkSeries) -> Vec<Spec<'_>> {
    let (left, right) = LegId::ALL.split_at(3);
    let angles = |leg| {
        joint_curves(
            leg,
            ["measured", "target"],
            |s, i| Some(s.sensors.q[i].to_degrees()),
            |s, i| Some(s.target[i].to_degrees()),
        )
    };
    let torques = |leg| {
        joint_curves(
            leg,
            ["applied", "Newton-Euler"],
            |s, i| Some(s.sensors.torque[i]),
            |s, i| s.newton_euler_torque.map(|t| t[i]),
        )
    };
    let stall_torque = series.stall_torque.min();
    let stall = || Reference {
        label: format!("stall ±{stall_torque} N.m"),
        values: vec![-stall_torque, stall_torque],
    };
    let normal = |leg: LegId| {
        Curve::new("measured", MEASURED, Stroke::Solid, move |s| {
            Some(s.sensors.feet[leg.index()].normal_force.z)
        })
    };
    let predicted = |leg: LegId| {
        Curve::new("distributor", PREDICTED, Stroke::Dashed, move |s| {
            s.predicted_forces.map(|f| f[leg.index()].z)
        })
    };
    let third = || Reference {
        label: format!("weight / 3 = {:.1} N", series.weight / 3.0),
        values: vec![series.weight / 3.0],
    };
    let spec = |file, title: &str, y_label, legs: &[LegId], curves, references| Spec {
        file,
        title: title.into(),
        y_label,
        legs: legs.to_vec(),
        columns: 1,
        curves,
        references,
    };
    vec![
        spec(
            "fig12_joint_angles_legs_1-3.png",
            "Fig. 12 — joint angles, legs 1-3",
            "joint angle (deg)",
            left,
            Box::new(angles),
            vec![],
        ),
        spec(
            "fig13_joint_torques_legs_1-3.png",
            "Fig. 13 — joint torques, legs 1-3",
            "torque (N.m)",
            left,
            Box::new(torques),
            vec![stall()],
        ),
        spec(
            "fig14_joint_torques_legs_4-6.png",
            "Fig. 14 — joint torques, legs 4-6",
            "torque (N.m)",
            right,
            Box::new(torques),
            vec![stall()],
        ),
        spec(
            "fig15_normal_forces_legs_1-3.png",
            "Fig. 15 — normal forces, legs 1-3",
            "normal force (N)",
            left,
            Box::new(move |leg| vec![normal(leg)]),
            vec![third()],
        ),
        spec(
            "fig16_normal_forces_legs_4-6.png",
            "Fig. 16 — normal forces, legs 4-6",
            "normal force (N)",
            right,
            Box::new(move |leg| vec![normal(leg)]),
            vec![third()],
        ),
        Spec {
            // Left legs in the left column, right legs in the right one, front to rear.
            legs: [0, 5, 1, 4, 2, 3].map(|i| LegId::ALL[i]).to_vec(),
            columns: 2,
            ..spec(
                "distributor_vs_measured.png",
                "Force distributor vs measured normal forces",
                "normal force (N)",
                &[],
                Box::new(move |leg| vec![normal(leg), predicted(leg)]),
                vec![],
            )
        },
    ]
}

/// Draws the figure `spec` of `series` on `root`, the time axis from 0 to `end` (s).
fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    spec: &Spec<'_>,
    series: &WalkSeries,
    end: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let area = root.margin(10, 4, 4, 4).titled(&spec.title, (FONT, 30))?;
    let (grid, legend) = area.split_horizontally(SIZE.0 - LEGEND_WIDTH);
    let rows = spec.legs.len().div_ceil(spec.columns);
    let panels = grid.split_evenly((rows, spec.columns));
    let mut legend_curves = Vec::new();
    for (index, (panel, &leg)) in panels.iter().zip(&spec.legs).enumerate() {
        let curves = (spec.curves)(leg);
        let bottom = index / spec.columns == rows - 1;
        draw_panel(panel, spec, &curves, leg, series, end, bottom)?;
        if index == 0 {
            legend_curves = curves;
        }
    }
    let marks: Vec<Mark> = event_marks(series).map(|(_, m)| m).collect();
    draw_legend(&legend, &legend_curves, &spec.references, &marks)
}

/// Draws one panel: the curves of leg `leg` over time, on its stance shading, with the
/// reference lines; the time axis named on the `bottom` row only.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    spec: &Spec<'_>,
    curves: &[Curve<'_>],
    leg: LegId,
    series: &WalkSeries,
    end: f64,
    bottom: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    // The points of every curve, NaN where the curve has no value.
    let points: Vec<Vec<(f64, f64)>> = curves
        .iter()
        .map(|c| {
            series
                .samples
                .iter()
                .map(|s| (s.sensors.time, (c.value)(s).unwrap_or(f64::NAN)))
                .collect()
        })
        .collect();
    let (low, high) = points
        .iter()
        .flatten()
        .map(|p| p.1)
        .chain(
            spec.references
                .iter()
                .flat_map(|r| r.values.iter().copied()),
        )
        .filter(|y| y.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
    let (low, high) = if low < high {
        let pad = 0.06 * (high - low);
        (low - pad, high + pad)
    } else if low == high {
        (low - 1.0, high + 1.0)
    } else {
        (-1.0, 1.0)
    };
    let mut chart = ChartBuilder::on(area)
        .caption(leg.to_string(), (FONT, 20))
        .margin_left(8)
        .margin_right(16)
        .margin_bottom(4)
        .x_label_area_size(if bottom { 44 } else { 26 })
        .y_label_area_size(68)
        .build_cartesian_2d(0.0..end, low..high)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.12))
        .x_desc(if bottom { "time (s)" } else { "" })
        .y_desc(spec.y_label)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 16))
        .x_labels(if spec.columns > 1 { 6 } else { 11 })
        .y_labels(6)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()?;
    chart.draw_series(
        stance_intervals(series, leg)
            .map(|(a, b)| Rectangle::new([(a, low), (b, high)], STANCE.filled())),
    )?;
    for reference in &spec.references {
        for &y in &reference.values {
            chart.draw_series(DashedLineSeries::new(
                [(0.0, y), (end, y)],
                6,
                4,
                REFERENCE.stroke_width(2),
            ))?;
        }
    }
    for (t, mark) in event_marks(series) {
        let line = [(t, low), (t, high)];
        match mark {
            Mark::Fault => chart.draw_series([PathElement::new(line, FAULT.stroke_width(2))])?,
            Mark::Replan => {
                chart.draw_series(DashedLineSeries::new(line, 6, 4, REPLAN.stroke_width(2)))?
            }
        };
    }
    for (curve, points) in curves.iter().zip(&points) {
        for run in points.split(|p| !p.1.is_finite()).filter(|r| !r.is_empty()) {
            let style = curve.style();
            match curve.stroke {
                // Segment by segment: plotters fills a thick polyline as one polygon, which
                // leaves holes where the line doubles back (one-step force spikes).
                Stroke::Solid => chart.draw_series(
                    run.windows(2)
                        .map(|pair| PathElement::new([pair[0], pair[1]], style)),
                )?,
                Stroke::Dashed => {
                    chart.draw_series(DashedLineSeries::new(run.iter().copied(), 6, 4, style))?
                }
            };
        }
    }
    Ok(())
}

/// What a vertical line of a panel marks.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Mark {
    /// A fault happened.
    Fault,
    /// The gait was re-planned.
    Replan,
}

/// The instants (s) of the walk's faults and re-plans.
fn event_marks(series: &WalkSeries) -> impl Iterator<Item = (f64, Mark)> + '_ {
    series.events.iter().filter_map(|e| match e.kind {
        WalkEventKind::Fault(_) => Some((e.time, Mark::Fault)),
        WalkEventKind::Replanned { .. } => Some((e.time, Mark::Replan)),
        _ => None,
    })
}

/// A tick label: `value` with at most three decimals, trailing zeros dropped.
fn tick(value: &f64) -> String {
    // Adding 0 turns -0 into 0.
    format!("{}", (value * 1e3).round() / 1e3 + 0.0)
}

/// The time intervals (s) the gait has `leg` in stance: from the end of the step before the
/// first stance sample to the end of the last.
fn stance_intervals(series: &WalkSeries, leg: LegId) -> impl Iterator<Item = (f64, f64)> + '_ {
    let mut previous = 0.0;
    let mut open: Option<f64> = None;
    let mut samples = series.samples.iter();
    std::iter::from_fn(move || {
        for s in samples.by_ref() {
            let t = s.sensors.time;
            let start = std::mem::replace(&mut previous, t);
            match (s.stance[leg.index()], open) {
                (true, None) => open = Some(start),
                (false, Some(a)) => {
                    open = None;
                    return Some((a, start));
                }
                _ => {}
            }
        }
        open.take().map(|a| (a, previous))
    })
}

/// Draws the legend of a figure in `area`: its curves, its reference lines and the stance
/// shading.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    curves: &[Curve<'_>],
    references: &[Reference],
    marks: &[Mark],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let text = TextStyle::from((FONT, 16).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let entries = curves
        .iter()
        .map(|c| (c.label.as_str(), Some((c.style(), c.stroke))))
        .chain(references.iter().map(|r| {
            let style = REFERENCE.stroke_width(2);
            (r.label.as_str(), Some((style, Stroke::Dashed)))
        }))
        .chain(
            [
                (marks.contains(&Mark::Fault), "fault", FAULT, Stroke::Solid),
                (
                    marks.contains(&Mark::Replan),
                    "gait re-planned",
                    REPLAN,
                    Stroke::Dashed,
                ),
            ]
            .into_iter()
            .filter(|entry| entry.0)
            .map(|(_, label, color, stroke)| (label, Some((color.stroke_width(2), stroke)))),
        )
        .chain([("stance (gait)", None)]);
    for (k, (label, line)) in entries.enumerate() {
        let y = 60 + 28 * k as i32;
        let (x0, x1) = (8, 48);
        match line {
            Some((style, Stroke::Solid)) => {
                area.draw(&PathElement::new([(x0, y), (x1, y)], style))?;
            }
            Some((style, Stroke::Dashed)) => {
                area.draw(&DashedPathElement::new([(x0, y), (x1, y)], 6, 4, style))?;
            }
            None => area.draw(&Rectangle::new([(x0, y - 9), (x1, y + 9)], STANCE.filled()))?,
        }
        area.draw(&Text::new(label, (x1 + 8, y), text.clone()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::ops::ControlFlow;

    use hexapod_kin::Robot;

    use super::*;
    use crate::walk::{WalkConfig, rollout};

    /// A fresh directory under the system's temporary directory.
    fn temp_dir(name: &str) -> PathBuf {
        let unique = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        std::env::temp_dir().join(format!(
            "hexapod-plots-{name}-{}-{unique}",
            std::process::id()
        ))
    }

    #[test]
    fn writes_every_figure_as_png() {
        let config = WalkConfig {
            duration: 2.0,
            ..WalkConfig::paper()
        };
        let series = rollout(&Robot::phantomx(), &config, |_| ControlFlow::Continue(()))
            .expect("the walk runs");
        let dir = temp_dir("figures").join("nested");
        let figures = write_figures(&series, &dir).expect("the figures are written");
        let names: Vec<_> = figures
            .iter()
            .map(|f| f.path.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(
            names,
            [
                "fig12_joint_angles_legs_1-3.png",
                "fig13_joint_torques_legs_1-3.png",
                "fig14_joint_torques_legs_4-6.png",
                "fig15_normal_forces_legs_1-3.png",
                "fig16_normal_forces_legs_4-6.png",
                "distributor_vs_measured.png",
            ]
        );
        assert!(figures[1].title.starts_with("Fig. 13"));
        for figure in &figures {
            let bytes = std::fs::read(&figure.path).expect("the figure exists");
            assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "{:?}", figure.path);
            assert_eq!(&bytes[12..16], b"IHDR", "{:?}", figure.path);
            let be = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
            assert_eq!((be(16), be(20)), SIZE, "{:?}", figure.path);
        }
        std::fs::remove_dir_all(dir.parent().unwrap()).ok();
    }

    #[test]
    fn an_unwritable_directory_is_an_error() {
        let config = WalkConfig {
            duration: 0.001,
            settle_time: 0.0,
            ..WalkConfig::paper()
        };
        let series = rollout(&Robot::phantomx(), &config, |_| ControlFlow::Continue(()))
            .expect("a walk of one step runs");
        let file = temp_dir("file");
        std::fs::write(&file, b"not a directory").expect("a temporary file");
        let error = write_figures(&series, &file.join("figures")).expect_err("not a directory");
        assert!(matches!(error, PlotError::Directory { .. }), "{error}");
        assert!(error.to_string().contains("figures"), "{error}");
        std::fs::remove_file(&file).ok();
        // A figure's file that cannot be written: a directory in its place.
        let dir = temp_dir("blocked");
        let blocked = dir.join("fig12_joint_angles_legs_1-3.png");
        std::fs::create_dir_all(&blocked).expect("a temporary directory");
        match write_figures(&series, &dir) {
            Err(PlotError::Draw { path, .. }) => assert_eq!(path, blocked),
            other => panic!("{other:?}"),
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
