//! Line and scatter charts in panels, to PNG or SVG (by the file extension), with a font bundled
//! in the binary (Ubuntu Light, from `epaint_default_fonts`) so plots work on a bare machine.

pub mod laps;

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    Line,
    Points,
}

#[derive(Debug, Clone)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    /// Index into the palette.
    pub color: usize,
    pub style: Style,
}

impl Series {
    pub fn line(name: impl Into<String>, color: usize, points: Vec<(f64, f64)>) -> Self {
        Self { name: name.into(), points, color, style: Style::Line }
    }
    pub fn points(name: impl Into<String>, color: usize, points: Vec<(f64, f64)>) -> Self {
        Self { name: name.into(), points, color, style: Style::Points }
    }
}

/// One chart.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Fixed ranges (else from the data with a margin).
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    /// Same scale on both axes (track maps, g-g diagrams).
    pub equal_aspect: bool,
}

impl Panel {
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Default::default()
        }
    }
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(127, 127, 127),
    RGBColor(23, 190, 207),
];

fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            // the bundled font is valid; a failure here would be a build problem
            let _ = plotters::style::register_font(
                "sans-serif",
                style,
                epaint_default_fonts::UBUNTU_LIGHT,
            );
        }
    });
}

fn range(points: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in points.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-9 {
        return (lo - 0.5, hi + 0.5);
    }
    let m = 0.05 * (hi - lo);
    (lo - m, hi + m)
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let mut xr = p
        .x_range
        .unwrap_or_else(|| range(p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0))));
    let mut yr = p
        .y_range
        .unwrap_or_else(|| range(p.series.iter().flat_map(|s| s.points.iter().map(|q| q.1))));
    if p.equal_aspect {
        let (w, h) = area.dim_in_pixel();
        let (w, h) = ((w as f64 - 70.0).max(10.0), (h as f64 - 60.0).max(10.0));
        let sx = (xr.1 - xr.0) / w;
        let sy = (yr.1 - yr.0) / h;
        let s = sx.max(sy);
        let (cx, cy) = (0.5 * (xr.0 + xr.1), 0.5 * (yr.0 + yr.1));
        xr = (cx - 0.5 * s * w, cx + 0.5 * s * w);
        yr = (cy - 0.5 * s * h, cy + 0.5 * s * h);
    }
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .label_style(("sans-serif", 13))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    // plotters draws a line wider than one pixel as a polygon whose corners overshoot, out of
    // the panel, where a dense series turns sharply (plotters-rs/plotters#549): a series with
    // more points than the panel has pixel columns is drawn one pixel wide
    let columns = area.dim_in_pixel().0 as usize;
    let mut named = false;
    for s in &p.series {
        let c = PALETTE[s.color % PALETTE.len()];
        let pts: Vec<(f64, f64)> =
            s.points.iter().copied().filter(|q| q.0.is_finite() && q.1.is_finite()).collect();
        let width = if pts.len() > columns { 1 } else { 2 };
        let anno = match s.style {
            Style::Line => chart
                .draw_series(LineSeries::new(pts, c.stroke_width(width)))
                .map_err(|e| e.to_string())?,
            Style::Points => chart
                .draw_series(pts.into_iter().map(|q| Circle::new(q, 2, c.filled())))
                .map_err(|e| e.to_string())?,
        };
        if !s.name.is_empty() {
            named = true;
            anno.label(&s.name).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2))
            });
        }
    }
    if named {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn draw_all<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    rows: usize,
    cols: usize,
    panels: &[Panel],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((rows, cols));
    for (a, p) in areas.iter().zip(panels) {
        draw_panel(a, p)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Draws `panels` on a `rows` × `cols` grid into `path` (`.png` or `.svg`), `width` × `height` pixels.
pub fn save(
    path: &Path,
    width: u32,
    height: u32,
    rows: usize,
    cols: usize,
    panels: &[Panel],
) -> std::io::Result<()> {
    register_fonts();
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    match ext.as_str() {
        "svg" => {
            let mut text = String::new();
            draw_all(
                SVGBackend::with_string(&mut text, (width, height)).into_drawing_area(),
                rows,
                cols,
                panels,
            )
            .map_err(std::io::Error::other)?;
            crate::files::write_atomic(path, text.as_bytes())
        }
        "png" => {
            let mut buf = vec![0u8; (width * height * 3) as usize];
            draw_all(
                BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area(),
                rows,
                cols,
                panels,
            )
            .map_err(std::io::Error::other)?;
            let tmp = crate::files::temp_beside(path)?;
            crate::render::output::write_png(&tmp, width, height, 3, &buf)?;
            std::fs::rename(&tmp, path)
        }
        other => Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{}: expected a .png or .svg file name, got .{other}", path.display()),
        )),
    }
}
