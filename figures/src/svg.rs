//! A small SVG writer for the figures: line plots with axes, ticks and a legend, and field
//! drawings in metres. Every figure carries a title and a caption naming its data source.
//!
//! Coordinates: a [`Plot`] maps data units to pixels with `y` up; a [`Canvas`] maps field
//! metres (field frame, `y` up) to pixels at a fixed scale.

use std::fmt::Write as _;

/// Escapes text for XML content and attribute values.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// About `target` round tick values (1, 2 or 5 × 10ᵏ apart) covering `[lo, hi]`.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || target == 0 {
        return vec![lo];
    }
    let raw = (hi - lo) / target as f64;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * magnitude);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// One curve of a plot.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label, also the polyline's `id` (made XML-safe).
    pub label: String,
    /// CSS colour.
    pub color: String,
    /// Data points `(x, y)`.
    pub points: Vec<(f64, f64)>,
    /// Dashed line.
    pub dashed: bool,
}

impl Series {
    /// A solid curve.
    pub fn new(label: &str, color: &str, points: Vec<(f64, f64)>) -> Self {
        Self { label: label.into(), color: color.into(), points, dashed: false }
    }

    /// The same curve dashed.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
}

/// An XML id from a label: letters, digits and `-`.
pub fn id_of(label: &str) -> String {
    label
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' })
        .collect()
}

const WIDTH: f64 = 760.0;
const HEIGHT: f64 = 480.0;
const LEFT: f64 = 70.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 60.0;
const BOTTOM: f64 = 80.0;

/// A line plot.
#[derive(Debug, Clone)]
pub struct Plot {
    /// Title, top.
    pub title: String,
    /// Caption: where the data come from, bottom.
    pub caption: String,
    /// Axis labels with units.
    pub x_label: String,
    /// Axis labels with units.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Equal scale on both axes (for trajectories).
    pub equal_axes: bool,
}

impl Plot {
    /// An empty plot.
    pub fn new(title: &str, caption: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.into(),
            caption: caption.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            equal_axes: false,
        }
    }

    /// Data bounds `(x0, x1, y0, y1)` over all finite points, padded a little.
    fn bounds(&self) -> (f64, f64, f64, f64) {
        let pts = self
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        let (mut x0, mut x1, mut y0, mut y1) =
            (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for &(x, y) in pts {
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
        if !x0.is_finite() {
            return (0.0, 1.0, 0.0, 1.0);
        }
        let pad = |a: f64, b: f64| {
            let d = if b > a { 0.04 * (b - a) } else { 0.5 };
            (a - d, b + d)
        };
        let (x0, x1) = pad(x0, x1);
        let (y0, y1) = pad(y0, y1);
        if self.equal_axes {
            let (pw, ph) = (WIDTH - LEFT - RIGHT, HEIGHT - TOP - BOTTOM);
            let scale = ((x1 - x0) / pw).max((y1 - y0) / ph);
            let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
            return (
                cx - 0.5 * scale * pw,
                cx + 0.5 * scale * pw,
                cy - 0.5 * scale * ph,
                cy + 0.5 * scale * ph,
            );
        }
        (x0, x1, y0, y1)
    }

    /// The SVG document.
    pub fn to_svg(&self) -> String {
        let (x0, x1, y0, y1) = self.bounds();
        let (pw, ph) = (WIDTH - LEFT - RIGHT, HEIGHT - TOP - BOTTOM);
        let px = |x: f64| LEFT + (x - x0) / (x1 - x0) * pw;
        let py = |y: f64| TOP + ph - (y - y0) / (y1 - y0) * ph;
        let mut s = header(WIDTH, HEIGHT, &self.title, &self.caption);
        let _ = writeln!(
            s,
            r#"<rect x="{LEFT}" y="{TOP}" width="{pw}" height="{ph}" fill="white" stroke="black"/>"#
        );
        for t in nice_ticks(x0, x1, 8) {
            let x = px(t);
            let _ = writeln!(
                s,
                r##"<line x1="{x:.1}" y1="{TOP}" x2="{x:.1}" y2="{:.1}" stroke="#ddd"/><text x="{x:.1}" y="{:.1}" font-size="11" text-anchor="middle">{}</text>"##,
                TOP + ph,
                TOP + ph + 15.0,
                format_tick(t)
            );
        }
        for t in nice_ticks(y0, y1, 6) {
            let y = py(t);
            let _ = writeln!(
                s,
                r##"<line x1="{LEFT}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#ddd"/><text x="{:.1}" y="{:.1}" font-size="11" text-anchor="end">{}</text>"##,
                LEFT + pw,
                LEFT - 5.0,
                y + 4.0,
                format_tick(t)
            );
        }
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle">{}</text>"#,
            LEFT + 0.5 * pw,
            TOP + ph + 32.0,
            escape(&self.x_label)
        );
        let _ = writeln!(
            s,
            r#"<text x="14" y="{:.1}" font-size="12" text-anchor="middle" transform="rotate(-90 14 {:.1})">{}</text>"#,
            TOP + 0.5 * ph,
            TOP + 0.5 * ph,
            escape(&self.y_label)
        );
        for (k, series) in self.series.iter().enumerate() {
            let points: Vec<String> = series
                .points
                .iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(|&(x, y)| format!("{:.2},{:.2}", px(x), py(y)))
                .collect();
            let dash = if series.dashed { r#" stroke-dasharray="6 4""# } else { "" };
            let _ = writeln!(
                s,
                r#"<polyline id="{}" fill="none" stroke="{}" stroke-width="1.5"{dash} points="{}"/>"#,
                id_of(&series.label),
                escape(&series.color),
                points.join(" ")
            );
            let ly = TOP + 14.0 + 16.0 * k as f64;
            let lx = LEFT + pw - 210.0;
            let _ = writeln!(
                s,
                r#"<line x1="{lx:.1}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="{}" stroke-width="2"{dash}/><text x="{:.1}" y="{:.1}" font-size="11">{}</text>"#,
                lx + 24.0,
                escape(&series.color),
                lx + 30.0,
                ly + 4.0,
                escape(&series.label)
            );
        }
        s.push_str("</svg>\n");
        s
    }
}

fn format_tick(t: f64) -> String {
    let s = format!("{t:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// Splits `text` into lines of at most `width` characters at spaces.
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// Caption characters per line.
const CAPTION_CHARS: usize = 125;
/// Height of a caption line, px.
const CAPTION_LINE: f64 = 14.0;

fn header(w: f64, h: f64, title: &str, caption: &str) -> String {
    let lines = wrap(caption, CAPTION_CHARS);
    let mut s = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"sans-serif\">\n<title>{}</title>\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"10\" y=\"22\" font-size=\"15\">{}</text>\n",
        escape(title),
        escape(title),
    );
    let first = h - 8.0 - CAPTION_LINE * (lines.len().max(1) - 1) as f64;
    for (k, line) in lines.iter().enumerate() {
        let _ = writeln!(
            s,
            r##"<text x="10" y="{:.0}" font-size="11" fill="#444">{}</text>"##,
            first + CAPTION_LINE * k as f64,
            escape(line)
        );
    }
    s
}

/// A drawing in field metres.
#[derive(Debug, Clone)]
pub struct Canvas {
    x0: f64,
    y1: f64,
    scale: f64,
    width: f64,
    height: f64,
    body: String,
}

/// Space above (title) and below (caption) the drawing, px.
const CANVAS_TOP: f64 = 34.0;
const CANVAS_BOTTOM: f64 = 24.0;

impl Canvas {
    /// A canvas showing `[x0, x1] × [y0, y1]` m, `width` px wide.
    pub fn new(x0: f64, x1: f64, y0: f64, y1: f64, width: f64) -> Self {
        let scale = width / (x1 - x0);
        Self { x0, y1, scale, width, height: (y1 - y0) * scale, body: String::new() }
    }

    /// Pixel position of a point in metres.
    pub fn px(&self, x: f64, y: f64) -> (f64, f64) {
        ((x - self.x0) * self.scale, CANVAS_TOP + (self.y1 - y) * self.scale)
    }

    /// A polyline (or closed polygon) through points in metres.
    pub fn polyline(&mut self, id: Option<&str>, pts: &[(f64, f64)], closed: bool, style: &str) {
        let list: Vec<String> = pts
            .iter()
            .map(|&(x, y)| {
                let (a, b) = self.px(x, y);
                format!("{a:.2},{b:.2}")
            })
            .collect();
        let tag = if closed { "polygon" } else { "polyline" };
        let id = id.map(|i| format!(r#" id="{}""#, id_of(i))).unwrap_or_default();
        let _ = writeln!(
            self.body,
            r#"<{tag}{id} points="{}" style="{}"/>"#,
            list.join(" "),
            escape(style)
        );
    }

    /// A line segment.
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), style: &str) {
        let (x1, y1) = self.px(a.0, a.1);
        let (x2, y2) = self.px(b.0, b.1);
        let _ = writeln!(
            self.body,
            r#"<line x1="{x1:.2}" y1="{y1:.2}" x2="{x2:.2}" y2="{y2:.2}" style="{}"/>"#,
            escape(style)
        );
    }

    /// A circle of radius `r` m.
    pub fn circle(&mut self, c: (f64, f64), r: f64, style: &str) {
        let (x, y) = self.px(c.0, c.1);
        let _ = writeln!(
            self.body,
            r#"<circle cx="{x:.2}" cy="{y:.2}" r="{:.2}" style="{}"/>"#,
            r * self.scale,
            escape(style)
        );
    }

    /// An axis-aligned rectangle between two corners.
    pub fn rect(&mut self, a: (f64, f64), b: (f64, f64), style: &str) {
        let (x, y) = self.px(a.0.min(b.0), a.1.max(b.1));
        let (w, h) = ((a.0 - b.0).abs() * self.scale, (a.1 - b.1).abs() * self.scale);
        let _ = writeln!(
            self.body,
            r#"<rect x="{x:.2}" y="{y:.2}" width="{w:.2}" height="{h:.2}" style="{}"/>"#,
            escape(style)
        );
    }

    /// A text label at a point.
    pub fn text(&mut self, p: (f64, f64), text: &str) {
        let (x, y) = self.px(p.0, p.1);
        let _ = writeln!(
            self.body,
            r#"<text x="{x:.2}" y="{y:.2}" font-size="11">{}</text>"#,
            escape(text)
        );
    }

    /// The SVG document with a title and a caption.
    pub fn to_svg(&self, title: &str, caption: &str) -> String {
        let lines = wrap(caption, CAPTION_CHARS).len().max(1) as f64;
        let h = self.height + CANVAS_TOP + CANVAS_BOTTOM + CAPTION_LINE * (lines - 1.0);
        let mut s = header(self.width, h, title, caption);
        s.push_str(&self.body);
        s.push_str("</svg>\n");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escaping_covers_the_xml_specials() {
        assert_eq!(escape(r#"a<b & "c" > 'd'"#), "a&lt;b &amp; &quot;c&quot; &gt; &apos;d&apos;");
        assert_eq!(escape("θ ≈ 0.5 m"), "θ ≈ 0.5 m");
    }

    #[test]
    fn captions_wrap_at_spaces_within_the_width() {
        let text = "Source: a long caption naming the crate and the function that made the data";
        let lines = wrap(text, 20);
        assert!(lines.iter().all(|l| l.chars().count() <= 20), "{lines:?}");
        assert_eq!(lines.join(" "), text);
        assert!(wrap("", 10).is_empty());
        // A word longer than the width stays whole on its own line.
        assert_eq!(wrap("abcdefghijkl x", 5), vec!["abcdefghijkl", "x"]);
    }

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        let t = nice_ticks(0.0, 3.0, 6);
        assert_eq!(t, vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]);
        let t = nice_ticks(-1.23, 4.56, 5);
        assert!(t.iter().all(|v| (-1.23..=4.56).contains(v)));
        assert!(t.len() >= 3 && t.len() <= 11, "{t:?}");
        let step = t[1] - t[0];
        assert!(t.windows(2).all(|w| ((w[1] - w[0]) - step).abs() < 1e-9));
        assert_eq!(nice_ticks(2.0, 2.0, 5), vec![2.0]);
        assert_eq!(nice_ticks(f64::NAN, 1.0, 5).len(), 1);
    }

    #[test]
    fn a_plot_maps_its_extremes_inside_the_frame_and_keeps_every_point() {
        let mut p = Plot::new("T <1>", "source: test", "x, s", "y, m");
        let pts: Vec<(f64, f64)> = (0..100).map(|k| (k as f64, (k as f64 * 0.1).sin())).collect();
        p.series.push(Series::new("a & b", "red", pts));
        p.series.push(Series::new("gap", "blue", vec![(0.0, f64::NAN), (1.0, 1.0)]).dashed());
        let svg = p.to_svg();
        assert!(svg.contains("T &lt;1&gt;") && svg.contains("a &amp; b"));
        let line = svg.lines().find(|l| l.contains(r#"id="a---b""#)).unwrap();
        let points = line.split("points=\"").nth(1).unwrap().trim_end_matches("\"/>");
        let coords: Vec<(f64, f64)> = points
            .split(' ')
            .map(|pair| {
                let (a, b) = pair.split_once(',').unwrap();
                (a.parse().unwrap(), b.parse().unwrap())
            })
            .collect();
        assert_eq!(coords.len(), 100);
        for (x, y) in coords {
            assert!((LEFT..=WIDTH - RIGHT).contains(&x) && (TOP..=HEIGHT - BOTTOM).contains(&y));
        }
        // The non-finite point is dropped, the finite one kept.
        let gap = svg.lines().find(|l| l.contains(r#"id="gap""#)).unwrap();
        assert_eq!(gap.matches(',').count(), 1);
        assert!(svg.trim_end().ends_with("</svg>"));
    }

    #[test]
    fn equal_axes_give_equal_scales() {
        let mut p = Plot::new("", "", "", "");
        p.equal_axes = true;
        p.series.push(Series::new("s", "k", vec![(0.0, 0.0), (10.0, 1.0)]));
        let (x0, x1, y0, y1) = p.bounds();
        let (pw, ph) = (WIDTH - LEFT - RIGHT, HEIGHT - TOP - BOTTOM);
        assert!(((x1 - x0) / pw - (y1 - y0) / ph).abs() < 1e-12);
        assert!(x0 <= 0.0 && x1 >= 10.0 && y0 <= 0.0 && y1 >= 1.0);
    }

    #[test]
    fn the_canvas_puts_y_up() {
        let c = Canvas::new(-1.0, 1.0, -0.5, 0.5, 200.0);
        let (_, top) = c.px(0.0, 0.5);
        let (_, bottom) = c.px(0.0, -0.5);
        assert!(top < bottom);
        assert_eq!(c.px(-1.0, 0.5), (0.0, CANVAS_TOP));
        assert!((c.px(1.0, -0.5).1 - (CANVAS_TOP + 100.0)).abs() < 1e-9);
    }
}
