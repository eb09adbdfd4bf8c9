//! A small SVG document writer: the shapes the exported frames and roses are made of, in
//! pixel coordinates (x right, y down), with colours as `#rrggbb` and a separate opacity.
//!
//! Numbers are written with two decimals (a hundredth of a pixel), text is XML-escaped.

use std::fmt::Write;

use crate::draw::Rgba;

/// How a shape is painted: an optional fill and an optional outline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Paint {
    /// The fill colour, if filled.
    pub fill: Option<Rgba>,
    /// The outline colour and width in pixels, if outlined.
    pub stroke: Option<(Rgba, f64)>,
}

impl Paint {
    /// Filled with `colour`, no outline.
    pub fn fill(colour: Rgba) -> Self {
        Self {
            fill: Some(colour),
            stroke: None,
        }
    }

    /// Outlined with `colour`, `width` pixels wide, not filled.
    pub fn stroke(colour: Rgba, width: f64) -> Self {
        Self {
            fill: None,
            stroke: Some((colour, width)),
        }
    }

    /// The same paint with an outline of `colour`, `width` pixels wide.
    pub fn with_stroke(self, colour: Rgba, width: f64) -> Self {
        Self {
            stroke: Some((colour, width)),
            ..self
        }
    }

    /// The SVG attributes of this paint.
    fn attributes(&self) -> String {
        let mut out = String::new();
        match self.fill {
            Some(c) => {
                let _ = write!(out, r#" fill="{}""#, hex(c));
                if c.a < 255 {
                    let _ = write!(out, r#" fill-opacity="{:.3}""#, opacity(c));
                }
            }
            None => out.push_str(r#" fill="none""#),
        }
        if let Some((c, width)) = self.stroke {
            let _ = write!(
                out,
                r#" stroke="{}" stroke-width="{width:.2}" stroke-linejoin="round" stroke-linecap="round""#,
                hex(c)
            );
            if c.a < 255 {
                let _ = write!(out, r#" stroke-opacity="{:.3}""#, opacity(c));
            }
        }
        out
    }
}

/// `#rrggbb` of a colour (its opacity apart).
fn hex(c: Rgba) -> String {
    format!("#{:02x}{:02x}{:02x}", c.r, c.g, c.b)
}

/// The opacity of a colour, 0 to 1.
fn opacity(c: Rgba) -> f64 {
    f64::from(c.a) / 255.0
}

/// Where a text's anchor point is along the text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchor {
    /// At the start (left).
    Start,
    /// In the middle.
    Middle,
    /// At the end (right).
    End,
}

/// An SVG document being written: open it with its size, add shapes and groups, then
/// [`SvgDocument::finish`].
#[derive(Clone, Debug)]
pub struct SvgDocument {
    text: String,
    open_groups: usize,
}

impl SvgDocument {
    /// A document `width` × `height` pixels (its viewBox `0 0 width height`), filled with
    /// `background`.
    pub fn new(width: u32, height: u32, background: Rgba) -> Self {
        let mut text = String::new();
        let _ = write!(
            text,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif">"#
        );
        text.push('\n');
        let mut document = Self {
            text,
            open_groups: 0,
        };
        document.rect(
            (0.0, 0.0),
            (f64::from(width), f64::from(height)),
            Paint::fill(background),
        );
        document
    }

    /// Opens a group `<g id="id">`; the shapes until [`SvgDocument::close_group`] go into it.
    pub fn open_group(&mut self, id: &str) {
        let _ = writeln!(self.text, r#"<g id="{}">"#, escape(id));
        self.open_groups += 1;
    }

    /// Closes the innermost open group (nothing if none is open).
    pub fn close_group(&mut self) {
        if self.open_groups > 0 {
            self.text.push_str("</g>\n");
            self.open_groups -= 1;
        }
    }

    /// A closed polygon through `points`.
    pub fn polygon(&mut self, points: impl IntoIterator<Item = (f64, f64)>, paint: Paint) {
        self.points_element("polygon", points, paint);
    }

    /// An open line through `points`.
    pub fn polyline(&mut self, points: impl IntoIterator<Item = (f64, f64)>, paint: Paint) {
        self.points_element("polyline", points, paint);
    }

    /// A straight line from `a` to `b` in `colour`, `width` pixels wide.
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), colour: Rgba, width: f64) {
        let _ = writeln!(
            self.text,
            r#"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}"{}/>"#,
            a.0,
            a.1,
            b.0,
            b.1,
            Paint::stroke(colour, width).attributes()
        );
    }

    /// A circle of `radius` at `centre`.
    pub fn circle(&mut self, centre: (f64, f64), radius: f64, paint: Paint) {
        let _ = writeln!(
            self.text,
            r#"<circle cx="{:.2}" cy="{:.2}" r="{radius:.2}"{}/>"#,
            centre.0,
            centre.1,
            paint.attributes()
        );
    }

    /// An axis-aligned rectangle from `corner` (top left) of `size`.
    pub fn rect(&mut self, corner: (f64, f64), size: (f64, f64), paint: Paint) {
        let _ = writeln!(
            self.text,
            r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}"{}/>"#,
            corner.0,
            corner.1,
            size.0,
            size.1,
            paint.attributes()
        );
    }

    /// `text` in `colour`, `size` pixels high, its baseline through `at`, anchored there by
    /// `anchor`.
    pub fn text(&mut self, at: (f64, f64), size: f64, anchor: Anchor, colour: Rgba, text: &str) {
        let anchor = match anchor {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        };
        let _ = writeln!(
            self.text,
            r#"<text x="{:.2}" y="{:.2}" font-size="{size:.1}" text-anchor="{anchor}"{}>{}</text>"#,
            at.0,
            at.1,
            Paint::fill(colour).attributes(),
            escape(text)
        );
    }

    /// The finished document: every open group closed, `</svg>`.
    pub fn finish(mut self) -> String {
        while self.open_groups > 0 {
            self.close_group();
        }
        self.text.push_str("</svg>\n");
        self.text
    }

    /// A `<polygon>` or `<polyline>` through `points`.
    fn points_element(
        &mut self,
        element: &str,
        points: impl IntoIterator<Item = (f64, f64)>,
        paint: Paint,
    ) {
        let _ = write!(self.text, r#"<{element} points=""#);
        for (k, (x, y)) in points.into_iter().enumerate() {
            if k > 0 {
                self.text.push(' ');
            }
            let _ = write!(self.text, "{x:.2},{y:.2}");
        }
        let _ = writeln!(self.text, r#""{}/>"#, paint.attributes());
    }
}

/// `text` with the XML special characters escaped.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_document_has_its_size_as_viewbox_and_closes_its_groups() {
        let mut doc = SvgDocument::new(40, 30, Rgba::rgb(0, 0, 0));
        doc.open_group("a & b");
        doc.polygon(
            [(0.0, 0.0), (1.0, 0.0), (0.5, 1.0)],
            Paint::fill(Rgba::rgb(255, 0, 16)),
        );
        doc.text((1.0, 2.0), 10.0, Anchor::Start, Rgba::rgb(1, 2, 3), "x < 1");
        let svg = doc.finish();
        assert!(svg.contains(r#"viewBox="0 0 40 30""#), "{svg}");
        assert!(svg.contains(r#"<g id="a &amp; b">"#), "{svg}");
        assert!(svg.contains(r##"points="0.00,0.00 1.00,0.00 0.50,1.00" fill="#ff0010""##));
        assert!(svg.contains(">x &lt; 1</text>"), "{svg}");
        assert_eq!(svg.matches("<g ").count(), svg.matches("</g>").count());
        assert!(svg.ends_with("</svg>\n"));
    }

    #[test]
    fn translucent_colours_carry_their_opacity() {
        let paint = Paint::fill(Rgba::rgb(10, 20, 30).with_opacity(0.5))
            .with_stroke(Rgba::rgb(0, 0, 0), 2.0);
        let attributes = paint.attributes();
        assert!(
            attributes.contains(r#"fill-opacity="0.502""#),
            "{attributes}"
        );
        assert!(
            attributes.contains(r#"stroke-width="2.00""#),
            "{attributes}"
        );
        assert!(!attributes.contains("stroke-opacity"), "{attributes}");
    }
}
