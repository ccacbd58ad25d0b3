//! PNG charts for the result pages: stacked phase bars (the paper's Fig. 4 / 5) and x-y plots
//! of simulation against experiment. The font is embedded, so no system fonts are needed.

use std::path::Path;
use std::sync::Once;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// Colours of consecutive bar segments / series.
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

fn register_font() {
    static FONT: Once = Once::new();
    FONT.call_once(|| {
        // The embedded font always parses; should it not, text is simply not drawn.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// A value with three significant digits, for bar labels.
fn three_digits(v: f64) -> String {
    let decimals = (2 - v.abs().max(1e-12).log10().floor() as i32).clamp(0, 6) as usize;
    format!("{v:.decimals$}")
}

fn io_error(e: impl std::fmt::Display) -> std::io::Error {
    std::io::Error::other(e.to_string())
}

/// One bar made of stacked segments, one per phase.
pub struct StackedBar {
    pub label: String,
    pub segments: Vec<f64>,
}

/// Stacked bar chart: `phases` name the segments, bars are drawn left to right.
pub fn stacked_bars(
    path: &Path,
    title: &str,
    y_label: &str,
    phases: &[&str],
    bars: &[StackedBar],
) -> std::io::Result<()> {
    register_font();
    let top = bars
        .iter()
        .map(|b| b.segments.iter().sum::<f64>())
        .fold(0.0, f64::max)
        .max(1e-9)
        * 1.15;
    let width = 220 + 150 * bars.len() as u32;
    let root = BitMapBackend::new(path, (width, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(io_error)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(70)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..bars.len() as f64, 0.0..top)
        .map_err(io_error)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(io_error)?;
    for (i, bar) in bars.iter().enumerate() {
        let x0 = i as f64 + 0.15;
        let x1 = i as f64 + 0.85;
        let mut bottom = 0.0;
        for (k, &value) in bar.segments.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0, bottom), (x1, bottom + value)],
                    colour.filled(),
                )))
                .map_err(io_error)?;
            bottom += value;
        }
        chart
            .draw_series(std::iter::once(Text::new(
                three_digits(bottom),
                (x0, bottom + top * 0.02),
                ("sans-serif", 14),
            )))
            .map_err(io_error)?;
        chart
            .draw_series(std::iter::once(Text::new(
                bar.label.clone(),
                (x0, -top * 0.04),
                ("sans-serif", 13),
            )))
            .map_err(io_error)?;
    }
    for (k, phase) in phases.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(0.0, 0.0), (0.0, 0.0)],
                colour.filled(),
            )))
            .map_err(io_error)?
            .label(*phase)
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 12, y + 6)], colour.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(io_error)?;
    root.present().map_err(io_error)
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    Line,
    Points,
}

pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub mark: Mark,
    /// Written beside each point (e.g. its spacing); empty: none.
    pub labels: Vec<String>,
}

impl Series {
    pub fn new(name: impl Into<String>, mark: Mark, points: Vec<(f64, f64)>) -> Self {
        Series {
            name: name.into(),
            points,
            mark,
            labels: Vec::new(),
        }
    }

    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(name, Mark::Line, points)
    }

    pub fn points(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(name, Mark::Points, points)
    }

    pub fn labelled(mut self, labels: Vec<String>) -> Self {
        self.labels = labels;
        self
    }
}

/// A shaded range, such as an experiment's 2.5-97.5 % band: `lower` and `upper` at the same x.
pub struct Band {
    pub name: String,
    pub lower: Vec<(f64, f64)>,
    pub upper: Vec<(f64, f64)>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    Linear,
    /// Logarithmic, its ticks written as the values (points at or below zero are left out).
    Log,
}

/// An x-y chart: bands under series, the legend in a panel beside the data.
pub struct Plot<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x_scale: Scale,
    pub y_scale: Scale,
    pub bands: Vec<Band>,
    pub series: Vec<Series>,
}

impl<'a> Plot<'a> {
    pub fn new(title: &'a str, x_label: &'a str, y_label: &'a str) -> Self {
        Plot {
            title,
            x_label,
            y_label,
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            bands: Vec::new(),
            series: Vec::new(),
        }
    }

    pub fn log_x(mut self) -> Self {
        self.x_scale = Scale::Log;
        self
    }

    pub fn log_y(mut self) -> Self {
        self.y_scale = Scale::Log;
        self
    }

    /// Whether a point can be drawn on these axes.
    fn shows(&self, (x, y): (f64, f64)) -> bool {
        let on = |v: f64, scale: Scale| v.is_finite() && (scale == Scale::Linear || v > 0.0);
        on(x, self.x_scale) && on(y, self.y_scale)
    }
}

/// The colours of the bands (light) and the series, in order.
const BAND_COLOURS: [RGBColor; 3] = [
    RGBColor(120, 120, 120),
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
];

/// A tick value as a reader would write it: `0.02`, `150`, `1e-8`.
fn tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{v:e}");
    }
    let text = format!("{v:.6}");
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

impl Scale {
    /// Where a value sits on the axis: itself, or its log10.
    fn place(self, v: f64) -> f64 {
        match self {
            Scale::Linear => v,
            Scale::Log => v.log10(),
        }
    }

    /// The value at an axis position.
    fn value(self, at: f64) -> f64 {
        match self {
            Scale::Linear => at,
            Scale::Log => 10f64.powf(at),
        }
    }

    /// Tick positions over `[lo, hi]` (axis positions): round steps (1, 2 or 5 times a
    /// decade), at most about eight to the axis; on a log axis the decades, and 2 and 5 times them when fewer than three show.
    fn ticks(self, lo: f64, hi: f64) -> Vec<f64> {
        match self {
            Scale::Linear => {
                let rough = (hi - lo) / 8.0;
                let decade = 10f64.powf(rough.log10().floor());
                let step = [1.0, 2.0, 5.0, 10.0]
                    .into_iter()
                    .map(|m| m * decade)
                    .find(|&s| s >= rough)
                    .unwrap_or(10.0 * decade);
                let first = (lo / step).ceil() as i64;
                let last = (hi / step).floor() as i64;
                (first..=last).map(|k| k as f64 * step).collect()
            }
            Scale::Log => {
                let steps: &[f64] = if hi - lo < 3.0 {
                    &[1.0, 2.0, 5.0]
                } else {
                    &[1.0]
                };
                (lo.floor() as i32..=hi.ceil() as i32)
                    .flat_map(|k| steps.iter().map(move |m| (m * 10f64.powi(k)).log10()))
                    .filter(|&t| t >= lo && t <= hi)
                    .collect()
            }
        }
    }
}

/// A linear coordinate over axis positions with the ticks given.
struct Axis {
    range: std::ops::Range<f64>,
    ticks: Vec<f64>,
}

impl Axis {
    fn new(range: std::ops::Range<f64>, ticks: Vec<f64>) -> Self {
        Axis { range, ticks }
    }
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let t = (v - self.range.start) / (self.range.end - self.range.start);
        limit.0 + (t * f64::from(limit.1 - limit.0)).round() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.max_num_points() == 0 {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.range.clone()
    }
}

/// `[min, max]` of the axis positions, padded by a little of the span.
fn padded(positions: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = positions.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = (hi - lo).max(1e-9) * 0.06;
    (lo - pad, hi + pad)
}

/// Draws `plot` to a PNG at `path`.
pub fn xy_plot(path: &Path, plot: &Plot) -> std::io::Result<()> {
    // As `pages::write_text` does: a page whose plots come first must not lose its runs to
    // an output directory that does not exist yet.
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    register_font();
    let root = BitMapBackend::new(path, (1180, 620)).into_drawing_area();
    root.fill(&WHITE).map_err(io_error)?;
    let (data, legend) = root.split_horizontally(900);
    draw_data(&data, plot)?;
    draw_legend(&legend, plot)?;
    root.present().map_err(io_error)
}

fn draw_data(area: &DrawingArea<BitMapBackend, Shift>, plot: &Plot) -> std::io::Result<()> {
    let (sx, sy) = (plot.x_scale, plot.y_scale);
    // Everything is drawn at its axis positions; the tick labels give the values.
    let place = |points: &[(f64, f64)]| -> Vec<(f64, f64)> {
        points
            .iter()
            .copied()
            .filter(|&p| plot.shows(p))
            .map(|(x, y)| (sx.place(x), sy.place(y)))
            .collect()
    };
    let all: Vec<(f64, f64)> = plot
        .bands
        .iter()
        .flat_map(|b| place(&b.lower).into_iter().chain(place(&b.upper)))
        .chain(plot.series.iter().flat_map(|s| place(&s.points)))
        .collect();
    let (x0, x1) = padded(all.iter().map(|p| p.0));
    let (y0, y1) = padded(all.iter().map(|p| p.1));
    let mut chart = ChartBuilder::on(area)
        .caption(plot.title, ("sans-serif", 21))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(
            Axis::new(x0..x1, sx.ticks(x0, x1)),
            Axis::new(y0..y1, sy.ticks(y0, y1)),
        )
        .map_err(io_error)?;
    let x_label = |v: &f64| tick(sx.value(*v));
    let y_label = |v: &f64| tick(sy.value(*v));
    chart
        .configure_mesh()
        .x_desc(plot.x_label)
        .y_desc(plot.y_label)
        .x_label_formatter(&x_label)
        .y_label_formatter(&y_label)
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(io_error)?;
    for (k, band) in plot.bands.iter().enumerate() {
        let colour = BAND_COLOURS[k % BAND_COLOURS.len()];
        let mut outline = place(&band.upper);
        outline.extend(place(&band.lower).into_iter().rev());
        chart
            .draw_series(std::iter::once(Polygon::new(
                outline,
                colour.mix(0.35).filled(),
            )))
            .map_err(io_error)?;
    }
    for (k, s) in plot.series.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let shown = place(&s.points);
        match s.mark {
            Mark::Line => chart
                .draw_series(LineSeries::new(shown, colour.stroke_width(2)))
                .map_err(io_error)?,
            Mark::Points => chart
                .draw_series(
                    shown
                        .into_iter()
                        .map(|p| Circle::new(p, 4, colour.filled())),
                )
                .map_err(io_error)?,
        };
        let labelled = s
            .points
            .iter()
            .zip(&s.labels)
            .filter(|(&p, _)| plot.shows(p));
        chart
            .draw_series(labelled.map(|(&(x, y), label)| {
                EmptyElement::at((sx.place(x), sy.place(y)))
                    + Text::new(label.clone(), (6, -14), ("sans-serif", 12))
            }))
            .map_err(io_error)?;
    }
    Ok(())
}

/// The legend in its own panel, so that it never covers data.
fn draw_legend(area: &DrawingArea<BitMapBackend, Shift>, plot: &Plot) -> std::io::Result<()> {
    let font = ("sans-serif", 14).into_font();
    let entries = plot
        .bands
        .iter()
        .enumerate()
        .map(|(k, b)| {
            (
                b.name.as_str(),
                BAND_COLOURS[k % BAND_COLOURS.len()].mix(0.25),
                true,
            )
        })
        .chain(
            plot.series
                .iter()
                .enumerate()
                .map(|(k, s)| (s.name.as_str(), PALETTE[k % PALETTE.len()].mix(1.0), false)),
        );
    for (row, (name, colour, _band)) in entries.enumerate() {
        let y = 60 + 24 * row as i32;
        area.draw(&Rectangle::new([(8, y - 6), (26, y + 6)], colour.filled()))
            .map_err(io_error)?;
        area.draw(&Text::new(name.to_string(), (34, y - 8), font.clone()))
            .map_err(io_error)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plot_into_a_directory_not_made_yet_makes_it() {
        let dir = crate::pages::scratch_dir("plot-test").unwrap();
        let path = dir.join("new").join("deeper").join("plot.png");
        let mut plot = Plot::new("t", "x", "y");
        plot.series
            .push(Series::new("s", Mark::Line, vec![(0.0, 0.0), (1.0, 1.0)]));
        xy_plot(&path, &plot).unwrap();
        assert!(std::fs::metadata(&path).unwrap().len() > 0);
    }

    #[test]
    fn ticks_read_as_the_values_a_reader_writes() {
        assert_eq!(tick(0.02), "0.02");
        assert_eq!(tick(150.0), "150");
        assert_eq!(tick(1e-8), "1e-8");
        assert_eq!(tick(0.0), "0");
    }

    #[test]
    fn log_ticks_are_decades_and_their_halves_and_fifths_on_short_axes() {
        let on = |lo: f64, hi: f64| -> Vec<String> {
            Scale::Log
                .ticks(lo.log10(), hi.log10())
                .into_iter()
                .map(|t| tick(Scale::Log.value(t)))
                .collect()
        };
        assert_eq!(
            on(0.0015, 0.12),
            ["0.002", "0.005", "0.01", "0.02", "0.05", "0.1"]
        );
        assert_eq!(
            on(1.5e-9, 0.2),
            ["1e-8", "1e-7", "1e-6", "1e-5", "1e-4", "0.001", "0.01", "0.1"]
        );
    }

    #[test]
    fn linear_ticks_are_round_steps() {
        let ticks = |lo: f64, hi: f64| -> Vec<String> {
            Scale::Linear.ticks(lo, hi).into_iter().map(tick).collect()
        };
        // At most about eight: a span of 4 takes steps of 0.5, one of 4.8 steps of 1.
        assert_eq!(
            ticks(-0.2, 3.8),
            ["0", "0.5", "1", "1.5", "2", "2.5", "3", "3.5"]
        );
        assert_eq!(ticks(-0.2, 4.6), ["0", "1", "2", "3", "4"]);
    }
}
