//! The report's SVG plots, drawn with plotters' SVG backend into strings.
//!
//! Plotters maps every point to whole pixels and formats numbers with Rust's exact float
//! formatting, so the same data gives the same bytes. Text is written as SVG `<text>`
//! elements (no font files are read: plotters is built without its `ttf` feature and only
//! estimates label widths). Each data series is one `<polyline>` with one vertex per
//! sample; markers have colours of their own (see the constants), which is how the tests
//! find them.

use plotters::chart::MeshStyle;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;

use super::data::PlotData;
use super::ReportError;
use crate::present::tick;

/// Size of every plot (pixels).
pub const SIZE: (u32, u32) = (900, 540);

/// Colours of the z_i series (repeating).
pub const SERIES: [(u8, u8, u8); 6] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
];
/// w(t).
pub const INPUT: (u8, u8, u8) = (90, 90, 90);
/// γ (lines and the chosen point).
pub const GAMMA: (u8, u8, u8) = (214, 39, 40);
/// The verified H∞ norm.
pub const NORM: (u8, u8, u8) = (23, 190, 207);
/// Accepted trials of the ε search.
pub const ACCEPTED: (u8, u8, u8) = (31, 119, 180);
/// Trials without an accepted γ.
pub const REJECTED: (u8, u8, u8) = (127, 127, 127);
/// Continuous poles, all.
pub const POLE: (u8, u8, u8) = (214, 39, 40);
/// Continuous poles in the slow-pole panel.
pub const SLOW_POLE: (u8, u8, u8) = (148, 103, 189);
/// Discrete poles.
pub const DISCRETE_POLE: (u8, u8, u8) = (44, 160, 44);
/// The unit circle and the imaginary axis.
pub(crate) const GUIDE: (u8, u8, u8) = (150, 150, 150);

/// The plotters colour of an (r, g, b) constant.
fn rgb(c: (u8, u8, u8)) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// The colour of series `i` (the z_i, the σ_i).
fn series_colour(i: usize) -> RGBColor {
    rgb(SERIES[i % SERIES.len()])
}

const FONT: &str = "sans-serif";

/// A drawing area of an SVG page.
type Area<'s> = DrawingArea<SVGBackend<'s>, Shift>;

/// A chart on an SVG page with coordinates `X`, `Y`.
type Chart<'s, X, Y> = ChartContext<'s, SVGBackend<'s>, Cartesian2d<X, Y>>;

/// The room a chart takes in its area: caption size, margin, label areas (pixels).
struct Frame {
    caption: u32,
    margin: u32,
    x_labels: u32,
    y_labels: u32,
    /// Labels of a secondary y axis on the right (0: none).
    right_labels: u32,
}

/// A chart that fills its page.
const PAGE: Frame = Frame {
    caption: 20,
    margin: 14,
    x_labels: 44,
    y_labels: 80,
    right_labels: 0,
};

/// One SVG file being drawn: the scaffold every plot shares (the white page, a chart with
/// its caption and axes, the legend box), written once.
struct Plot {
    /// The file name, for errors.
    name: &'static str,
}

impl Plot {
    /// The report's error for a failure of plotters.
    fn err<E: std::fmt::Display>(&self) -> impl Fn(E) -> ReportError {
        let plot = self.name;
        move |e| ReportError::Plot {
            plot: plot.to_string(),
            message: e.to_string(),
        }
    }

    /// A white page of `size` drawn by `draw` (under `title` when given), as SVG text.
    fn page(
        &self,
        size: (u32, u32),
        title: Option<&str>,
        draw: impl FnOnce(&Area<'_>) -> Result<(), ReportError>,
    ) -> Result<String, ReportError> {
        let e = self.err();
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
            root.fill(&WHITE).map_err(&e)?;
            match title {
                Some(t) => draw(&root.titled(t, (FONT, 20)).map_err(&e)?)?,
                None => draw(&root)?,
            }
            root.present().map_err(&e)?;
        }
        Ok(svg)
    }

    /// A chart in `area` with `caption`, laid out by `frame`, over the ranges `x` and `y`.
    fn chart<'b, X: AsRangedCoord, Y: AsRangedCoord>(
        &self,
        area: &Area<'b>,
        caption: impl AsRef<str>,
        frame: &Frame,
        x: X,
        y: Y,
    ) -> Result<Chart<'b, X::CoordDescType, Y::CoordDescType>, ReportError> {
        ChartBuilder::on(area)
            .caption(caption, (FONT, frame.caption))
            .margin(frame.margin)
            .x_label_area_size(frame.x_labels)
            .y_label_area_size(frame.y_labels)
            .right_y_label_area_size(frame.right_labels)
            .build_cartesian_2d(x, y)
            .map_err(self.err())
    }

    /// A line through `points` of colour `c` and `width` pixels, with its legend entry.
    fn line<'s, CT: CoordTranslate<From = (f64, f64)>>(
        &self,
        chart: &mut ChartContext<'s, SVGBackend<'s>, CT>,
        points: impl IntoIterator<Item = (f64, f64)>,
        c: RGBColor,
        width: u32,
        label: impl Into<String>,
    ) -> Result<(), ReportError> {
        chart
            .draw_series(LineSeries::new(points, c.stroke_width(width)))
            .map_err(self.err())?
            .label(label)
            .legend(legend_box(c));
        Ok(())
    }

    /// The legend box of `chart`'s labelled series, at `position`.
    fn legend<'s, CT: CoordTranslate>(
        &self,
        chart: &mut ChartContext<'s, SVGBackend<'s>, CT>,
        position: SeriesLabelPosition,
    ) -> Result<(), ReportError> {
        chart
            .configure_series_labels()
            .position(position)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font((FONT, 14))
            .draw()
            .map_err(self.err())
    }
}

/// The mesh of `chart` with its axis descriptions (an empty one is left out) and tick
/// labels (by [`tick`]); the caller may set more, then draws it.
fn axes<'a, 'b, 's, X, Y>(
    chart: &'b mut ChartContext<'a, SVGBackend<'s>, Cartesian2d<X, Y>>,
    x_desc: &str,
    y_desc: &str,
) -> MeshStyle<'a, 'b, X, Y, SVGBackend<'s>>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let mut mesh = chart.configure_mesh();
    mesh.x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label);
    if !x_desc.is_empty() {
        mesh.x_desc(x_desc);
    }
    if !y_desc.is_empty() {
        mesh.y_desc(y_desc);
    }
    mesh
}

fn tick_label(v: &f64) -> String {
    tick(*v)
}

/// The legend's marker of a series of colour `c`.
fn legend_box(c: RGBColor) -> impl Fn((i32, i32)) -> Rectangle<(i32, i32)> {
    move |(x, y)| Rectangle::new([(x, y - 4), (x + 16, y + 4)], c.filled())
}

/// (lo, hi) padded by 5 % of the span (or ±1 around a constant).
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= 0.0 {
        let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return (lo - d, hi + d);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// Decade bounds enclosing positive values.
fn decades(lo: f64, hi: f64) -> (f64, f64) {
    let lo = if lo.is_finite() && lo > 0.0 {
        lo
    } else {
        1e-12
    };
    let hi = if hi.is_finite() && hi > lo {
        hi
    } else {
        lo * 10.0
    };
    let a = lo.log10().floor();
    let mut b = hi.log10().ceil();
    if b <= a {
        b = a + 1.0;
    }
    (10f64.powf(a), 10f64.powf(b))
}

fn min_max(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        })
}

fn z_label(i: usize, n: usize) -> String {
    if n == 1 {
        "z".into()
    } else {
        format!("z{}", i + 1)
    }
}

/// response.svg: z(t) (left axis) and w(t) = e^{−t} (right axis), linear scale.
pub fn response(d: &PlotData) -> Result<String, ReportError> {
    let plot = Plot {
        name: "response.svg",
    };
    let e = plot.err();
    let r = &d.response;
    let t_end = r.times.last().copied().unwrap_or(1.0);
    let (lo, hi) = padded_z(r);
    // w's axis puts w = 0 level with z = 0 when z changes sign.
    let w_top = 1.05;
    let w_bottom = if lo < 0.0 && hi > 0.0 {
        w_top * lo / hi
    } else {
        0.0
    };
    plot.page(SIZE, None, |root| {
        let frame = Frame {
            right_labels: 60,
            ..PAGE
        };
        let mut chart = plot
            .chart(
                root,
                "Response z(t) to w(t) = exp(-t) from rest (linear scale)",
                &frame,
                0.0..t_end,
                lo..hi,
            )?
            .set_secondary_coord(0.0..t_end, w_bottom..w_top);
        axes(&mut chart, "t (s)", "z").draw().map_err(&e)?;
        chart
            .configure_secondary_axes()
            .y_desc("w")
            .y_label_formatter(&tick_label)
            .draw()
            .map_err(&e)?;
        for (i, z) in r.z.iter().enumerate() {
            plot.line(
                &mut chart,
                r.times.iter().copied().zip(z.iter().copied()),
                series_colour(i),
                2,
                format!("{} (left axis)", z_label(i, r.z.len())),
            )?;
        }
        chart
            .draw_secondary_series(LineSeries::new(
                r.times.iter().copied().zip(r.w.iter().copied()),
                rgb(INPUT).stroke_width(1),
            ))
            .map_err(&e)?
            .label("w = exp(-t) (right axis)")
            .legend(legend_box(rgb(INPUT)));
        plot.legend(&mut chart, SeriesLabelPosition::UpperRight)
    })
}

fn padded_z(r: &super::data::Response) -> (f64, f64) {
    let (lo, hi) = min_max(r.z.iter().flatten().copied());
    padded(lo, hi)
}

/// The floor of the log plot: values below it are drawn on it.
pub(crate) fn log_floor(d: &PlotData) -> f64 {
    let r = &d.response;
    let (_, zmax) = min_max(r.z.iter().flatten().map(|v| v.abs()));
    let w_end = r.w.last().copied().unwrap_or(1.0);
    let zmax = if zmax.is_finite() && zmax > 0.0 {
        zmax
    } else {
        1.0
    };
    // Low enough for w at the end and six decades of z, but at most nine decades below z's peak.
    let floor = w_end.min(zmax * 1e-6).max(zmax * 1e-9).max(1e-300);
    10f64.powf(floor.log10().floor())
}

/// response_log.svg: |z_i(t)| and w(t) on a log scale.
pub fn response_log(d: &PlotData) -> Result<String, ReportError> {
    let plot = Plot {
        name: "response_log.svg",
    };
    let e = plot.err();
    let r = &d.response;
    let t_end = r.times.last().copied().unwrap_or(1.0);
    let floor = log_floor(d);
    let (_, zmax) = min_max(r.z.iter().flatten().map(|v| v.abs()));
    let top = decades(floor, zmax.max(1.0)).1;
    plot.page(SIZE, None, |root| {
        let mut chart = plot.chart(
            root,
            "|z(t)| and w(t) = exp(-t) (log scale)",
            &PAGE,
            0.0..t_end,
            (floor..top).log_scale(),
        )?;
        axes(&mut chart, "t (s)", "|z|, w").draw().map_err(&e)?;
        let clip = |v: f64| {
            if v.is_finite() {
                v.abs().clamp(floor, top)
            } else {
                top
            }
        };
        for (i, z) in r.z.iter().enumerate() {
            plot.line(
                &mut chart,
                r.times.iter().copied().zip(z.iter().map(|v| clip(*v))),
                series_colour(i),
                2,
                format!("|{}|", z_label(i, r.z.len())),
            )?;
        }
        plot.line(
            &mut chart,
            r.times.iter().copied().zip(r.w.iter().map(|v| clip(*v))),
            rgb(INPUT),
            2,
            "w = exp(-t)",
        )?;
        plot.legend(&mut chart, SeriesLabelPosition::UpperRight)
    })
}

/// gamma_epsilon.svg: γ(ε) of every trial (log-log); trials without an accepted γ are
/// triangles along the top edge; the chosen design is a filled red circle.
pub fn gamma_epsilon(d: &PlotData) -> Result<String, ReportError> {
    let plot = Plot {
        name: "gamma_epsilon.svg",
    };
    let e = plot.err();
    let mut accepted: Vec<(f64, f64)> = d
        .trials
        .iter()
        .filter_map(|t| t.gamma.map(|g| (t.epsilon, g)))
        .filter(|(x, g)| *x > 0.0 && *g > 0.0 && g.is_finite())
        .collect();
    accepted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let others: Vec<f64> = d
        .trials
        .iter()
        .filter(|t| !matches!(t.gamma, Some(g) if g > 0.0 && g.is_finite()))
        .map(|t| t.epsilon)
        .filter(|x| *x > 0.0)
        .collect();
    let (elo, ehi) = min_max(d.trials.iter().map(|t| t.epsilon).filter(|x| *x > 0.0));
    // 4 % of the decades spanned on each side, so no marker sits on the frame.
    let (xlo, xhi) = {
        let (elo, ehi) = if elo.is_finite() && ehi >= elo && elo > 0.0 {
            (elo, ehi)
        } else {
            (1e-5, 1.0)
        };
        let pad = 10f64.powf(0.04 * (ehi / elo).log10().max(1.0));
        (elo / pad, ehi * pad)
    };
    let (glo, ghi) = min_max(accepted.iter().map(|p| p.1).chain([d.gamma]));
    let (ylo, yhi) = decades(glo, ghi * 1.5);
    let top = yhi / 10f64.powf(0.05 * (yhi / ylo).log10());
    plot.page(SIZE, None, |root| {
        let mut chart = plot.chart(
            root,
            "gamma(epsilon) over the epsilon search",
            &PAGE,
            (xlo..xhi).log_scale(),
            (ylo..yhi).log_scale(),
        )?;
        axes(&mut chart, "epsilon", "gamma").draw().map_err(&e)?;
        chart
            .draw_series(LineSeries::new(
                accepted.iter().copied(),
                rgb(ACCEPTED).stroke_width(1),
            ))
            .map_err(&e)?;
        chart
            .draw_series(
                accepted
                    .iter()
                    .map(|p| Circle::new(*p, 3, rgb(ACCEPTED).stroke_width(1))),
            )
            .map_err(&e)?
            .label(format!("accepted solve ({})", accepted.len()))
            .legend(legend_box(rgb(ACCEPTED)));
        if !others.is_empty() {
            chart
                .draw_series(
                    others
                        .iter()
                        .map(|x| TriangleMarker::new((*x, top), 6, rgb(REJECTED).filled())),
                )
                .map_err(&e)?
                .label(format!("no accepted gamma ({})", others.len()))
                .legend(legend_box(rgb(REJECTED)));
        }
        chart
            .draw_series(std::iter::once(Circle::new(
                (d.chosen_epsilon, d.gamma),
                6,
                rgb(GAMMA).filled(),
            )))
            .map_err(&e)?
            .label(format!(
                "chosen: eps = {}, gamma = {}",
                tick(d.chosen_epsilon),
                tick(d.gamma)
            ))
            .legend(legend_box(rgb(GAMMA)));
        plot.legend(&mut chart, SeriesLabelPosition::LowerRight)
    })
}

fn pole_panel(
    plot: &Plot,
    area: &Area<'_>,
    title: &str,
    poles: &[(f64, f64)],
    color: RGBColor,
    discrete: bool,
) -> Result<(), ReportError> {
    let e = plot.err();
    let (rlo, rhi) = min_max(poles.iter().map(|p| p.0));
    let (ilo, ihi) = min_max(poles.iter().map(|p| p.1));
    let (mut xlo, mut xhi) = if discrete {
        padded(rlo.min(-1.0), rhi.max(1.0))
    } else {
        padded(rlo.min(0.0), rhi.max(0.0))
    };
    let (mut ylo, mut yhi) = if discrete {
        padded(ilo.min(-1.0), ihi.max(1.0))
    } else {
        let m = ilo.abs().max(ihi.abs());
        let m = if m > 0.0 { m } else { 0.1 * (xhi - xlo) };
        padded(-m, m)
    };
    if !(xlo.is_finite() && xhi.is_finite() && xhi > xlo) {
        (xlo, xhi) = (-1.0, 1.0);
    }
    if !(ylo.is_finite() && yhi.is_finite() && yhi > ylo) {
        (ylo, yhi) = (-1.0, 1.0);
    }
    let frame = Frame {
        caption: 16,
        margin: 10,
        x_labels: 40,
        y_labels: 64,
        right_labels: 0,
    };
    let mut chart = plot.chart(area, title, &frame, xlo..xhi, ylo..yhi)?;
    axes(&mut chart, "Re", "Im")
        .x_labels(6)
        .draw()
        .map_err(&e)?;
    if discrete {
        let n = 180;
        chart
            .draw_series(LineSeries::new(
                (0..=n).map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / n as f64;
                    (a.cos(), a.sin())
                }),
                rgb(GUIDE).stroke_width(1),
            ))
            .map_err(&e)?;
    } else if xhi > 0.0 {
        chart
            .draw_series(LineSeries::new(
                [(0.0, ylo), (0.0, yhi)],
                rgb(GUIDE).stroke_width(1),
            ))
            .map_err(&e)?;
    }
    chart
        .draw_series(
            poles
                .iter()
                .map(|p| Cross::new(*p, 5, color.stroke_width(2))),
        )
        .map_err(&e)?;
    Ok(())
}

/// poles.svg: the closed-loop poles (×) in the complex plane: all of them, the slow ones
/// when there is a gap of [`super::data::ZOOM_FACTOR`] between them, and the discrete poles with
/// the unit circle when the design has a sampled-data part.
pub fn poles(d: &PlotData) -> Result<String, ReportError> {
    let plot = Plot { name: "poles.svg" };
    let panels = 1 + usize::from(d.zoom.is_some()) + usize::from(d.discrete_poles.is_some());
    let width = SIZE.0.max(460 * panels as u32);
    plot.page((width, SIZE.1), Some("Closed-loop poles"), |root| {
        let areas = root.split_evenly((1, panels));
        let mut k = 0;
        pole_panel(
            &plot,
            &areas[k],
            &format!("continuous, all {} poles", d.poles.len()),
            &d.poles,
            rgb(POLE),
            false,
        )?;
        if let Some((bound, slow)) = &d.zoom {
            k += 1;
            pole_panel(
                &plot,
                &areas[k],
                &format!("slow poles, |s| <= {} ({})", tick(*bound), slow.len()),
                slow,
                rgb(SLOW_POLE),
                false,
            )?;
        }
        if let Some(z) = &d.discrete_poles {
            k += 1;
            pole_panel(
                &plot,
                &areas[k],
                &format!("discrete (z-plane), {} poles", z.len()),
                z,
                rgb(DISCRETE_POLE),
                true,
            )?;
        }
        Ok(())
    })
}

/// sigma.svg: σ_i(T_wz(jω)) over log ω, with γ and the verified ‖T_wz‖∞.
pub fn sigma(d: &PlotData) -> Result<String, ReportError> {
    let plot = Plot { name: "sigma.svg" };
    let e = plot.err();
    let s = &d.sigma;
    let (wlo, whi) = (
        s.omegas.first().copied().unwrap_or(0.1),
        s.omegas.last().copied().unwrap_or(10.0),
    );
    let (_, smax) = min_max(
        s.sigmas
            .iter()
            .flatten()
            .copied()
            .chain([d.gamma, d.hinf_norm]),
    );
    let smax = if smax.is_finite() && smax > 0.0 {
        smax
    } else {
        1.0
    };
    let floor = {
        let (smin, _) = min_max(s.sigmas.iter().flatten().copied().filter(|v| *v > 0.0));
        smin.max(smax * 1e-12)
    };
    let (ylo, yhi) = decades(floor, smax * 1.5);
    plot.page(SIZE, None, |root| {
        let mut chart = plot.chart(
            root,
            "Singular values of the closed loop w -> z",
            &PAGE,
            (wlo..whi).log_scale(),
            (ylo..yhi).log_scale(),
        )?;
        axes(&mut chart, "omega (rad/s)", "sigma")
            .draw()
            .map_err(&e)?;
        for (i, series) in s.sigmas.iter().enumerate() {
            let label = if s.sigmas.len() == 1 {
                "sigma_max".to_string()
            } else {
                format!("sigma_{}", i + 1)
            };
            let points = s.omegas.iter().copied();
            let points = points.zip(series.iter().map(|v| v.clamp(ylo, yhi)));
            plot.line(&mut chart, points, series_colour(i), 2, label)?;
        }
        for (value, color, name) in [
            (d.gamma, rgb(GAMMA), "gamma"),
            (d.hinf_norm, rgb(NORM), "verified Hinf norm"),
        ] {
            if value.is_finite() && value > 0.0 {
                let label = format!("{name} = {}", tick(value));
                plot.line(&mut chart, [(wlo, value), (whi, value)], color, 1, label)?;
            }
        }
        if d.peak_frequency.is_finite() && d.peak_frequency > wlo && d.peak_frequency < whi {
            chart
                .draw_series(std::iter::once(Circle::new(
                    (d.peak_frequency, d.hinf_norm.clamp(ylo, yhi)),
                    5,
                    rgb(NORM).filled(),
                )))
                .map_err(&e)?;
        }
        plot.legend(&mut chart, SeriesLabelPosition::LowerLeft)
    })
}

/// The nonlinear run in push.svg (solid) and the sampled linear prediction (thin).
pub const NONLINEAR: (u8, u8, u8) = (31, 119, 180);
pub const LINEAR: (u8, u8, u8) = (255, 127, 14);
/// Region-of-attraction bars: what converged, and the bracket up to the first failure.
pub const ROA_CONVERGES: (u8, u8, u8) = (44, 160, 44);
pub const ROA_BRACKET: (u8, u8, u8) = (214, 39, 40);

/// push.svg: one panel per push amplitude, ‖q ⊖ q₀‖∞ of the nonlinear loop and of the
/// sampled linear loop for the same push.
pub fn push(s: &super::data::SimulationData) -> Result<String, ReportError> {
    let plot = Plot { name: "push.svg" };
    let e = plot.err();
    let panels = s.traces.len().max(1);
    let height = 40 + 250 * panels as u32;
    let title = "Pushes w = A exp(-t): nonlinear plant vs sampled linear loop";
    plot.page((SIZE.0, height), Some(title), |root| {
        if s.traces.is_empty() {
            root.draw(&Text::new(
                "no push trajectories (no disturbance channel, or no amplitude recovered)",
                (20, 40),
                (FONT, 16),
            ))
            .map_err(&e)?;
        }
        let areas = root.split_evenly((panels, 1));
        for (tr, area) in s.traces.iter().zip(areas.iter()) {
            let t_end = tr.t.last().copied().filter(|t| *t > 0.0).unwrap_or(1.0);
            let (_, hi) = min_max(tr.nonlinear.iter().chain(&tr.linear).copied());
            let hi = if hi.is_finite() && hi > 0.0 { hi } else { 1.0 };
            let unit = s.disturbance_unit(&tr.disturbance);
            let caption = format!(
                "A = {} {unit} on {}{}",
                crate::present::num(tr.amplitude),
                tr.disturbance,
                if tr.completed {
                    ""
                } else {
                    " (the robot fell)"
                }
            );
            let frame = Frame {
                caption: 16,
                margin: 10,
                x_labels: 36,
                ..PAGE
            };
            let mut chart = plot.chart(area, caption, &frame, 0.0..t_end, 0.0..1.08 * hi)?;
            axes(&mut chart, "t (s)", "max |q - q0| (rad or m)")
                .draw()
                .map_err(&e)?;
            let t = || tr.t.iter().copied();
            let nonlinear = t().zip(tr.nonlinear.iter().copied());
            plot.line(&mut chart, nonlinear, rgb(NONLINEAR), 2, "nonlinear plant")?;
            let linear = t().zip(tr.linear.iter().copied());
            plot.line(&mut chart, linear, rgb(LINEAR), 1, "sampled linear loop")?;
            plot.legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        }
        Ok(())
    })
}

/// contacts.svg (with ground contacts): each foot's normal force (top) and friction ratio
/// abs f_t / f_n (bottom) during the traced pushes at ½ and 1 × the floor push limit, the
/// cone's limit μ drawn dashed; the first 4 s (the push decays as e^(−t)).
pub fn contacts(s: &super::data::SimulationData) -> Result<Option<String>, ReportError> {
    let traces: Vec<&crate::simulate::PushTrace> = s
        .traces
        .iter()
        .filter(|t| !t.contacts.is_empty())
        .rev()
        .take(2)
        .collect();
    if traces.is_empty() {
        return Ok(None);
    }
    let plot = Plot {
        name: "contacts.svg",
    };
    let e = plot.err();
    let t_end = traces
        .iter()
        .filter_map(|t| t.t.last().copied())
        .fold(0.0_f64, f64::max)
        .clamp(0.1, 4.0);
    let within = |t: &f64| *t <= t_end;
    let unit = s.disturbance_unit(&traces[0].disturbance);
    let svg = plot.page(
        (SIZE.0, 640),
        Some("Ground contacts during the pushes at 1/2 and 1 x the floor limit"),
        |root| {
            let areas = root.split_evenly((2, 1));
            let frame = Frame {
                caption: 16,
                margin: 10,
                x_labels: 36,
                ..PAGE
            };
            let (_, fmax) = min_max(
                traces
                    .iter()
                    .flat_map(|t| t.contacts.iter().flat_map(|c| c.normal.iter().copied())),
            );
            let (fmin, _) = min_max(
                traces
                    .iter()
                    .flat_map(|t| t.contacts.iter().flat_map(|c| c.normal.iter().copied())),
            );
            let (lo, hi) = padded(fmin.min(0.0), fmax.max(0.0));
            let mut top = plot.chart(
                &areas[0],
                "normal force f_n (N): below 0 the foot lifts off",
                &frame,
                0.0..t_end,
                lo..hi,
            )?;
            axes(&mut top, "t (s)", "f_n (N)").draw().map_err(&e)?;
            let mu_max = traces
                .iter()
                .flat_map(|t| t.contacts.iter().map(|c| c.friction))
                .fold(0.0_f64, f64::max);
            let (_, rmax) = min_max(traces.iter().flat_map(|t| {
                t.contacts
                    .iter()
                    .flat_map(|c| c.friction_ratio.iter().copied())
            }));
            let rtop = 1.15 * rmax.min(3.0 * mu_max).max(mu_max);
            let mut bottom = plot.chart(
                &areas[1],
                "friction ratio abs f_t / f_n: above mu the foot slips",
                &frame,
                0.0..t_end,
                0.0..rtop,
            )?;
            axes(&mut bottom, "t (s)", "abs f_t / f_n")
                .draw()
                .map_err(&e)?;
            for (j, tr) in traces.iter().rev().enumerate() {
                let width = if j == 0 { 1 } else { 2 };
                for (i, c) in tr.contacts.iter().enumerate() {
                    let label = format!(
                        "{} at A = {} {unit}",
                        c.name,
                        crate::present::num(tr.amplitude)
                    );
                    let t = tr.t.iter().copied();
                    let f = t
                        .clone()
                        .zip(c.normal.iter().copied())
                        .filter(|p| within(&p.0));
                    plot.line(&mut top, f, series_colour(i), width, label.clone())?;
                    let r = t
                        .zip(c.friction_ratio.iter().copied())
                        .filter(|p| within(&p.0))
                        .map(|(t, r)| (t, r.min(rtop)));
                    plot.line(&mut bottom, r, series_colour(i), width, label)?;
                }
            }
            let mus: Vec<f64> = {
                let mut v: Vec<f64> = traces[0].contacts.iter().map(|c| c.friction).collect();
                v.sort_by(f64::total_cmp);
                v.dedup();
                v
            };
            for mu in mus {
                bottom
                    .draw_series(DashedLineSeries::new(
                        [(0.0, mu), (t_end, mu)],
                        6,
                        4,
                        BLACK.stroke_width(1),
                    ))
                    .map_err(&e)?
                    .label(format!("mu = {}", crate::present::num(mu)))
                    .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], BLACK));
            }
            plot.legend(&mut top, SeriesLabelPosition::UpperRight)?;
            plot.legend(&mut bottom, SeriesLabelPosition::UpperRight)
        },
    )?;
    Ok(Some(svg))
}

/// roa.svg: per coordinate, a bar from −(largest negative offset that converged) to
/// +(largest positive one), and beyond each end the bracket up to the smallest offset
/// that failed (none drawn when nothing failed up to the largest tried).
pub fn roa(s: &super::data::SimulationData) -> Result<String, ReportError> {
    let plot = Plot { name: "roa.svg" };
    let e = plot.err();
    let entries = s.figures.roa.as_deref().unwrap_or(&[]);
    let mut names: Vec<&str> = Vec::new();
    for r in entries {
        if !names.contains(&r.coordinate.as_str()) {
            names.push(&r.coordinate);
        }
    }
    let n = names.len().max(1);
    let reach = entries
        .iter()
        .map(|r| r.fails.unwrap_or(r.converges))
        .filter(|x| x.is_finite())
        .fold(0.0_f64, f64::max);
    let reach = if reach > 0.0 { 1.1 * reach } else { 1.0 };
    let height = (120 + 48 * n as u32).max(260);
    plot.page((SIZE.0, height), None, |root| {
        let frame = Frame {
            y_labels: 140,
            ..PAGE
        };
        // one empty row above the bars: the legend's, so that it covers none of them
        let mut chart = plot.chart(
            root,
            "Region of attraction per coordinate (offset from q0 that converges)",
            &frame,
            -reach..reach,
            -0.5..(n as f64 + 0.5),
        )?;
        // the tick at the middle is computed as a rounding error (−2.22e-16): label it 0
        let x_label = |v: &f64| -> String {
            if v.abs() < 1e-9 * reach {
                "0".to_string()
            } else {
                tick(*v)
            }
        };
        let label = |v: &f64| -> String {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < names.len() {
                names[i as usize].to_string()
            } else {
                String::new()
            }
        };
        axes(&mut chart, "offset (rad or m)", "")
            .x_label_formatter(&x_label)
            .disable_y_mesh()
            .y_labels(2 * n + 3)
            .y_label_formatter(&label)
            .draw()
            .map_err(&e)?;
        let bar = |lo: f64, hi: f64, y: f64, c: RGBColor, filled: bool| {
            let style = if filled {
                c.filled()
            } else {
                light(c).filled()
            };
            Rectangle::new([(lo, y - 0.3), (hi, y + 0.3)], style)
        };
        let mut conv = Vec::new();
        let mut brackets = Vec::new();
        for r in entries {
            let Some(i) = names.iter().position(|n| *n == r.coordinate) else {
                continue;
            };
            let y = i as f64;
            let sgn = if r.sign > 0 { 1.0 } else { -1.0 };
            conv.push(bar(0.0, sgn * r.converges, y, rgb(ROA_CONVERGES), true));
            if let Some(f) = r.fails {
                brackets.push(bar(sgn * r.converges, sgn * f, y, rgb(ROA_BRACKET), false));
            }
        }
        chart
            .draw_series(conv)
            .map_err(&e)?
            .label("converges")
            .legend(legend_box(rgb(ROA_CONVERGES)));
        chart
            .draw_series(brackets)
            .map_err(&e)?
            .label("bracket: converges ... fails")
            .legend(legend_box(light(rgb(ROA_BRACKET))));
        plot.legend(&mut chart, SeriesLabelPosition::UpperRight)
    })
}

/// `c` blended with white (35 % of `c`): the bracket of a bar.
fn light(c: RGBColor) -> RGBColor {
    let f = |x: u8| (0.35 * f64::from(x) + 0.65 * 255.0).round() as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}
