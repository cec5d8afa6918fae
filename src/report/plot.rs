//! Figures with plotters: line/scatter charts (linear or log axes) and particle field
//! pictures with a colour bar, each written as PNG and SVG. Text uses the embedded DejaVu Sans
//! (no system fonts).

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

const FONT: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";
static REGISTER: Once = Once::new();

fn register() {
    REGISTER.call_once(|| {
        // The bytes are a valid TTF compiled into the binary; a failure is a build defect.
        plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("embedded font is not a valid TTF"));
    });
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mark {
    Line,
    Points,
    LinePoints,
    /// Dashed reference line (e.g. an exact solution).
    Dashed,
}

#[derive(Debug, Clone)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub mark: Mark,
    /// Palette index; None = the series' position.
    pub colour: Option<usize>,
}

impl Series {
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, mark: Mark) -> Series {
        Series {
            name: name.into(),
            points,
            mark,
            colour: None,
        }
    }
    pub fn colour(mut self, k: usize) -> Series {
        self.colour = Some(k);
        self
    }
}

/// A chart: title, axis labels with units, series, optional log axes.
#[derive(Debug, Clone)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub log_x: bool,
    pub log_y: bool,
    /// Corner of the legend.
    pub legend: Legend,
}

/// Where a chart's legend sits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Legend {
    UpperLeft,
    UpperRight,
    LowerLeft,
    LowerRight,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

type DrawResult = Result<(), String>;

fn e<E: std::fmt::Debug>(x: E) -> String {
    format!("{x:?}")
}

fn range(vals: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let v: Vec<f64> = vals
        .filter(|x| x.is_finite() && (!log || *x > 0.0))
        .collect();
    if v.is_empty() {
        return if log { (0.1, 10.0) } else { (0.0, 1.0) };
    }
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    if log {
        let (l, h) = if lo == hi {
            (lo / 2.0, hi * 2.0)
        } else {
            (lo, hi)
        };
        (l / 1.25, h * 1.25)
    } else {
        let span = if hi > lo { hi - lo } else { hi.abs().max(1.0) };
        let pad = 0.06 * span;
        let lo2 = if lo >= 0.0 && lo - pad < 0.0 {
            0.0
        } else {
            lo - pad
        };
        // Headroom above the data for the legend.
        (lo2, hi + 2.5 * pad)
    }
}

/// Tick positions on a log axis: 1, 2, 5 × 10^k inside [lo, hi], finer steps of the decade
/// when that leaves fewer than four.
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let (d0, d1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let pick = |mult: &[f64]| -> Vec<f64> {
        (d0..=d1)
            .flat_map(|d| mult.iter().map(move |m| m * 10f64.powi(d)))
            .filter(|v| *v >= lo && *v <= hi)
            .collect()
    };
    // Many decades: one tick per decade, so that the labels do not overlap.
    if d1 - d0 > 5 {
        return pick(&[1.0]);
    }
    let t = pick(&[1.0, 2.0, 5.0]);
    if t.len() >= 4 {
        return t;
    }
    let t = pick(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
    if t.len() >= 4 {
        return t;
    }
    pick(&[
        1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0,
    ])
}

fn draw_series<'a, DB: DrawingBackend + 'a, X, Y>(
    ctx: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    chart: &Chart,
) -> DrawResult
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    for (k, s) in chart.series.iter().enumerate() {
        let color = PALETTE[s.colour.unwrap_or(k) % PALETTE.len()];
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|(x, y)| {
                x.is_finite()
                    && y.is_finite()
                    && (!chart.log_x || *x > 0.0)
                    && (!chart.log_y || *y > 0.0)
            })
            .collect();
        let style = ShapeStyle::from(&color).stroke_width(2);
        let anno = match s.mark {
            Mark::Line | Mark::LinePoints => ctx
                .draw_series(LineSeries::new(pts.clone(), style))
                .map_err(e)?,
            Mark::Dashed => ctx
                .draw_series(DashedLineSeries::new(pts.clone(), 8, 5, style))
                .map_err(e)?,
            Mark::Points => ctx
                .draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))
                .map_err(e)?,
        };
        if s.mark == Mark::Points {
            anno.label(s.name.clone())
                .legend(move |(x, y)| Circle::new((x + 11, y), 4, color.filled()));
        } else {
            let width = if s.mark == Mark::Dashed { 1 } else { 3 };
            anno.label(s.name.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(width))
            });
        }
        if s.mark == Mark::LinePoints {
            ctx.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))
                .map_err(e)?;
        }
    }
    ctx.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, 15))
        .position(match chart.legend {
            Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
            Legend::UpperRight => SeriesLabelPosition::UpperRight,
            Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
            Legend::LowerRight => SeriesLabelPosition::LowerRight,
        })
        .draw()
        .map_err(e)
}

fn render_chart<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, chart: &Chart) -> DrawResult {
    root.fill(&WHITE).map_err(e)?;
    let all = || chart.series.iter().flat_map(|s| s.points.iter());
    let (x0, x1) = range(all().map(|p| p.0), chart.log_x);
    let (y0, y1) = range(all().map(|p| p.1), chart.log_y);
    let mut b = ChartBuilder::on(&root);
    b.caption(&chart.title, (FAMILY, 22))
        .margin(18)
        .x_label_area_size(52)
        .y_label_area_size(86);
    macro_rules! finish {
        ($xr:expr, $yr:expr) => {{
            let mut ctx = b.build_cartesian_2d($xr, $yr).map_err(e)?;
            ctx.configure_mesh()
                .x_desc(&chart.x_label)
                .y_desc(&chart.y_label)
                .label_style((FAMILY, 15))
                .axis_desc_style((FAMILY, 17))
                .light_line_style(RGBColor(235, 235, 235))
                .y_label_formatter(&|v| super::fmt_axis(*v))
                .x_label_formatter(&|v| super::fmt_axis(*v))
                .draw()
                .map_err(e)?;
            draw_series(&mut ctx, chart)?;
        }};
    }
    let lx = || (x0..x1).log_scale().with_key_points(log_ticks(x0, x1));
    let ly = || (y0..y1).log_scale().with_key_points(log_ticks(y0, y1));
    match (chart.log_x, chart.log_y) {
        (false, false) => finish!(x0..x1, y0..y1),
        (true, false) => finish!(lx(), y0..y1),
        (false, true) => finish!(x0..x1, ly()),
        (true, true) => finish!(lx(), ly()),
    }
    root.present().map_err(e)
}

/// Write `stem.png` and `stem.svg`.
pub fn chart(chart: &Chart, stem: &Path) -> Result<(), String> {
    register();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    render_chart(
        BitMapBackend::new(&png, (960, 640)).into_drawing_area(),
        chart,
    )
    .map_err(|m| format!("{}: {m}", png.display()))?;
    render_chart(SVGBackend::new(&svg, (960, 640)).into_drawing_area(), chart)
        .map_err(|m| format!("{}: {m}", svg.display()))
}

/// A particle field: positions [mm], a value per particle, square markers of the spacing.
#[derive(Debug, Clone)]
pub struct Field {
    pub title: String,
    pub value_label: String,
    pub x_mm: Vec<f64>,
    pub y_mm: Vec<f64>,
    /// Per particle; NaN where the field does not apply (drawn grey, off the colour scale; only
    /// the damage field sets it, for particles that are not of a solid body).
    pub value: Vec<f64>,
    /// Marker size [mm] per particle (its spacing).
    pub size_mm: Vec<f64>,
    /// Colour scale limits; None = data range.
    pub limits: Option<(f64, f64)>,
}

/// Viridis-like map from t ∈ [0, 1] (piecewise linear through 5 viridis stops).
fn colour(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = t * 4.0;
    let k = (s.floor() as usize).min(3);
    let f = s - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let m = |x: f64, y: f64| (x + (y - x) * f).round() as u8;
    RGBColor(m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

fn render_field<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, f: &Field) -> DrawResult {
    root.fill(&WHITE).map_err(e)?;
    let (w, h) = root.dim_in_pixel();
    let (main, bar) = root.split_horizontally(w as i32 - 130);
    let (vmin, vmax) = f.limits.unwrap_or_else(|| {
        let v = f.value.iter().copied().filter(|x| x.is_finite());
        let (a, b) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        if a.is_finite() {
            (a, if b > a { b } else { a + 1.0 })
        } else {
            (0.0, 1.0)
        }
    });
    let half = |k: usize| 0.5 * f.size_mm[k];
    let x0 = (0..f.x_mm.len())
        .map(|k| f.x_mm[k] - half(k))
        .fold(f64::INFINITY, f64::min);
    let x1 = (0..f.x_mm.len())
        .map(|k| f.x_mm[k] + half(k))
        .fold(f64::NEG_INFINITY, f64::max);
    let y0 = (0..f.y_mm.len())
        .map(|k| f.y_mm[k] - half(k))
        .fold(f64::INFINITY, f64::min);
    let y1 = (0..f.y_mm.len())
        .map(|k| f.y_mm[k] + half(k))
        .fold(f64::NEG_INFINITY, f64::max);
    let (x0, x1, y0, y1) = if x0.is_finite() {
        (x0, x1, y0, y1)
    } else {
        (0.0, 1.0, 0.0, 1.0)
    };
    // Equal aspect: fit the data box into the plot area keeping mm square.
    let (mw, mh) = main.dim_in_pixel();
    let (pw, ph) = (mw as f64 - 110.0, mh as f64 - 110.0);
    let scale = (pw / (x1 - x0)).min(ph / (y1 - y0));
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (hx, hy) = (0.5 * pw / scale, 0.5 * ph / scale);
    let mut ctx = ChartBuilder::on(&main)
        .caption(&f.title, (FAMILY, 22))
        .margin(15)
        .x_label_area_size(48)
        .y_label_area_size(56)
        .build_cartesian_2d((cx - hx)..(cx + hx), (cy - hy)..(cy + hy))
        .map_err(e)?;
    ctx.configure_mesh()
        .x_desc("x [mm]")
        .y_desc("y [mm]")
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .disable_mesh()
        .draw()
        .map_err(e)?;
    // A value that is not a number (a particle the field does not apply to) is drawn grey.
    let grey = RGBColor(200, 200, 200);
    ctx.draw_series((0..f.x_mm.len()).map(|k| {
        let t = (f.value[k] - vmin) / (vmax - vmin);
        let (x, y, s) = (f.x_mm[k], f.y_mm[k], half(k));
        let c = if t.is_nan() { grey } else { colour(t) };
        Rectangle::new([(x - s, y - s), (x + s, y + s)], c.filled())
    }))
    .map_err(e)?;
    // Colour bar.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(60)
        .margin_bottom(60)
        .margin_right(10)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..1.0, vmin..vmax)
        .map_err(e)?;
    cb.configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .disable_y_mesh()
        .y_desc(&f.value_label)
        .label_style((FAMILY, 13))
        .axis_desc_style((FAMILY, 15))
        .y_label_formatter(&|v| super::fmt_axis(*v))
        .draw()
        .map_err(e)?;
    let n = 100;
    cb.draw_series((0..n).map(|k| {
        let a = vmin + (vmax - vmin) * k as f64 / n as f64;
        let b = vmin + (vmax - vmin) * (k + 1) as f64 / n as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            colour((k as f64 + 0.5) / n as f64).filled(),
        )
    }))
    .map_err(e)?;
    let _ = h;
    root.present().map_err(e)
}

/// Write `stem.png` and `stem.svg` of a particle field.
pub fn field(f: &Field, stem: &Path) -> Result<(), String> {
    register();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    render_field(BitMapBackend::new(&png, (1100, 520)).into_drawing_area(), f)
        .map_err(|m| format!("{}: {m}", png.display()))?;
    render_field(SVGBackend::new(&svg, (1100, 520)).into_drawing_area(), f)
        .map_err(|m| format!("{}: {m}", svg.display()))
}
