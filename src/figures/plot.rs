//! Line, dashed, marker and arrow charts written as SVG and PNG with plotters.

use super::error::FigureError;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = crate::render::text::DEJAVU_SANS;
static REGISTER: Once = Once::new();

/// Registers the shipped DejaVu Sans as plotters' "sans-serif" (once).
pub fn register_font() {
    REGISTER.call_once(|| {
        // The bytes are a valid TTF shipped with the crate.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Solid line.
    Line,
    /// Dashed line.
    Dashed,
    /// Filled circles, no line.
    Markers,
    /// Filled circles joined by a thin line.
    LineMarkers,
    /// Open squares joined by a dashed line (a second family of series
    /// beside `LineMarkers`, told apart without colour).
    DashedMarkers,
}

/// One labelled series.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label (empty: not in the legend).
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
    /// How to draw it.
    pub kind: Kind,
    /// Colour index into the palette.
    pub colour: usize,
}

impl Series {
    /// A series of `kind` in palette colour `colour`.
    pub fn new(
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        kind: Kind,
        colour: usize,
    ) -> Self {
        Self {
            label: label.into(),
            points,
            kind,
            colour,
        }
    }
}

/// A chart: axes labels, series, extra polylines (arrows, outlines).
#[derive(Clone, Debug, Default)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Unlabelled polylines (colour index, points), e.g. arrows and outlines.
    pub paths: Vec<(usize, Vec<(f64, f64)>)>,
    /// Same scale on both axes.
    pub equal_aspect: bool,
    /// Include y = 0 in the range.
    pub y_from_zero: bool,
}

/// The palette: black, red, blue, green, orange, purple, brown, grey.
pub fn colour(k: usize) -> RGBColor {
    const P: [RGBColor; 8] = [
        RGBColor(0, 0, 0),
        RGBColor(214, 39, 40),
        RGBColor(31, 119, 180),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(127, 127, 127),
    ];
    P[k % P.len()]
}

/// Size of the plot area's side of a chart.
const SIZE: (u32, u32) = (800, 560);

/// Width of the legend panel beside the plot (charts with labelled series),
/// so that the legend never covers data.
const LEGEND_WIDTH: u32 = 300;

impl Chart {
    /// A chart with a title and axis labels.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Default::default()
        }
    }

    /// Adds a series.
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Writes `stem.svg` and `stem.png`.
    pub fn save(&self, stem: &Path) -> Result<(), FigureError> {
        register_font();
        let svg = stem.with_extension("svg");
        let png = stem.with_extension("png");
        let size = self.size();
        self.draw(SVGBackend::new(&svg, size).into_drawing_area())
            .map_err(|e| self.plot_error(&svg, e))?;
        self.draw(BitMapBackend::new(&png, size).into_drawing_area())
            .map_err(|e| self.plot_error(&png, e))
    }

    /// Whether any series is labelled (and the chart has a legend panel).
    fn has_legend(&self) -> bool {
        self.series.iter().any(|s| !s.label.is_empty())
    }

    /// The picture size: the plot, plus the legend panel if there is one.
    fn size(&self) -> (u32, u32) {
        if self.has_legend() {
            (SIZE.0 + LEGEND_WIDTH, SIZE.1)
        } else {
            SIZE
        }
    }

    /// The error of drawing this chart into `path`.
    fn plot_error(
        &self,
        path: &Path,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> FigureError {
        FigureError::Plot {
            title: self.title.clone(),
            path: path.to_path_buf(),
            source: Box::new(source),
        }
    }

    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let pts = self
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .chain(self.paths.iter().flat_map(|p| p.1.iter()))
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if x0 > x1 {
            return ((0.0, 1.0), (0.0, 1.0));
        }
        if self.y_from_zero {
            y0 = y0.min(0.0);
            y1 = y1.max(0.0);
        }
        let pad = |a: f64, b: f64| {
            let d = if b > a {
                0.05 * (b - a)
            } else {
                0.5 * a.abs().max(1e-3)
            };
            (a - d, b + d)
        };
        let (mut xr, mut yr) = (pad(x0, x1), pad(y0, y1));
        if self.equal_aspect {
            // Plot area is about 700 x 470 px.
            let ratio = 470.0 / 700.0;
            let (w, h) = (xr.1 - xr.0, yr.1 - yr.0);
            if h / w < ratio {
                let c = 0.5 * (yr.0 + yr.1);
                yr = (c - 0.5 * w * ratio, c + 0.5 * w * ratio);
            } else {
                let c = 0.5 * (xr.0 + xr.1);
                xr = (c - 0.5 * h / ratio, c + 0.5 * h / ratio);
            }
        }
        (xr, yr)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let (plot_area, legend_area) = if self.has_legend() {
            let (p, l) = root.split_horizontally(SIZE.0);
            (p, Some(l))
        } else {
            (root.clone(), None)
        };
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(&self.title, ("sans-serif", 20))
            .margin(14)
            .x_label_area_size(42)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 14))
            .draw()?;
        for (k, pts) in &self.paths {
            let c = colour(*k);
            chart.draw_series(std::iter::once(PathElement::new(
                pts.clone(),
                c.stroke_width(1),
            )))?;
        }
        for s in &self.series {
            let c = colour(s.colour);
            let pts = s.points.clone();
            match s.kind {
                Kind::Line => {
                    chart.draw_series(LineSeries::new(pts, c.stroke_width(2)))?;
                }
                Kind::Dashed => {
                    chart.draw_series(DashedLineSeries::new(pts, 8, 5, c.stroke_width(2)))?;
                }
                Kind::Markers => {
                    chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 4, c.filled())))?;
                }
                Kind::LineMarkers => {
                    chart.draw_series(LineSeries::new(pts.clone(), c.stroke_width(1)))?;
                    chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 4, c.filled())))?;
                }
                Kind::DashedMarkers => {
                    chart.draw_series(DashedLineSeries::new(
                        pts.clone(),
                        6,
                        4,
                        c.stroke_width(1),
                    ))?;
                    chart.draw_series(pts.into_iter().map(|p| {
                        EmptyElement::at(p) + Rectangle::new([(-4, -4), (4, 4)], c.stroke_width(2))
                    }))?;
                }
            }
        }
        if let Some(area) = legend_area {
            self.draw_legend(&area)?;
        }
        root.present()
    }

    /// The legend panel: one row per labelled series, its line and marker
    /// drawn as in the plot, the label wrapped to the panel's width.
    fn draw_legend<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
    where
        DB::ErrorType: 'static,
    {
        let font = ("sans-serif", 14).into_font();
        let mut y = 50;
        for s in self.series.iter().filter(|s| !s.label.is_empty()) {
            let c = colour(s.colour);
            let mid = y + 7;
            let line = vec![(6, mid), (40, mid)];
            match s.kind {
                Kind::Line => area.draw(&PathElement::new(line, c.stroke_width(2)))?,
                Kind::Dashed => dashes(area, mid, 8, c.stroke_width(2))?,
                Kind::Markers => area.draw(&Circle::new((23, mid), 4, c.filled()))?,
                Kind::LineMarkers => {
                    area.draw(&PathElement::new(line, c.stroke_width(1)))?;
                    area.draw(&Circle::new((23, mid), 4, c.filled()))?;
                }
                Kind::DashedMarkers => {
                    dashes(area, mid, 7, c.stroke_width(1))?;
                    area.draw(&Rectangle::new(
                        [(19, mid - 4), (27, mid + 4)],
                        c.stroke_width(2),
                    ))?;
                }
            }
            for line in wrap(&s.label, 30) {
                area.draw(&Text::new(line, (48, y), font.clone()))?;
                y += 17;
            }
            y += 6;
        }
        Ok(())
    }
}

/// Three dashes of `dash` pixels at height `y` of a legend row: the sample of
/// a dashed series.
fn dashes<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    y: i32,
    dash: i32,
    style: ShapeStyle,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB::ErrorType: 'static,
{
    for k in 0..3 {
        let x = 6 + 12 * k;
        area.draw(&PathElement::new(vec![(x, y), (x + dash, y)], style))?;
    }
    Ok(())
}

/// `text` broken at spaces into lines of at most `width` characters (a
/// longer word stays whole).
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = vec![];
    for word in text.split_whitespace() {
        match lines.last_mut() {
            Some(line) if line.len() + 1 + word.len() <= width => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_wrap_at_spaces_within_the_width() {
        assert_eq!(
            wrap("explicit, paper mesh (2 failed)", 16),
            ["explicit, paper", "mesh (2 failed)"]
        );
        assert_eq!(
            wrap("averyveryverylongword x", 5),
            ["averyveryverylongword", "x"]
        );
    }

    #[test]
    fn a_chart_with_labels_puts_its_legend_beside_the_plot() {
        let labelled = Chart::new("t", "x", "y").with(Series::new(
            "a",
            vec![(0.0, 0.0), (1.0, 1.0)],
            Kind::DashedMarkers,
            1,
        ));
        assert_eq!(labelled.size(), (SIZE.0 + LEGEND_WIDTH, SIZE.1));
        let plain = Chart::new("t", "x", "y").with(Series::new("", vec![], Kind::Line, 0));
        assert_eq!(plain.size(), SIZE);
        let dir = tempfile::tempdir().unwrap();
        labelled.save(&dir.path().join("c")).unwrap();
        let svg = std::fs::read_to_string(dir.path().join("c.svg")).unwrap();
        assert!(svg.contains("width=\"1100\""), "{}", &svg[..200]);
    }
}
