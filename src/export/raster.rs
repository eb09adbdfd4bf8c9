//! PNG from SVG (feature `export-image`): resvg parses an exported SVG and tiny-skia, a CPU
//! rasteriser, paints it; no GPU. Every PNG Crumble writes is the picture of its SVG, so the
//! two formats show the same thing.
//!
//! Text is set in the embedded fonts (egui's defaults: Ubuntu Light as the SVG's `sans-serif`,
//! Hack for the glyphs it lacks);
//! no system font is read, so a picture is the same on every machine with the same build.

use std::sync::{Arc, OnceLock};

use resvg::{tiny_skia, usvg};

/// The font database: the embedded font only, as `sans-serif`.
fn fonts() -> Arc<usvg::fontdb::Database> {
    static FONTS: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    FONTS
        .get_or_init(|| {
            let mut database = usvg::fontdb::Database::new();
            database.load_font_data(epaint_default_fonts::UBUNTU_LIGHT.to_vec());
            // The fallback for the glyphs Ubuntu Light lacks (∝, ½ …), as in egui.
            database.load_font_data(epaint_default_fonts::HACK_REGULAR.to_vec());
            let family = database
                .faces()
                .next()
                .and_then(|face| face.families.first())
                .map(|(name, _)| name.clone());
            if let Some(family) = family {
                database.set_sans_serif_family(family);
            }
            Arc::new(database)
        })
        .clone()
}

/// The PNG of the SVG document `svg`, at the document's size in pixels (its `width` and
/// `height`); the error says what is wrong with the document.
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>, String> {
    let options = usvg::Options {
        fontdb: fonts(),
        font_family: "sans-serif".to_owned(),
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(svg, &options).map_err(|e| format!("bad SVG: {e}"))?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| format!("cannot paint {}×{} pixels", size.width(), size.height()))?;
    resvg::render(
        &tree,
        tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| format!("cannot encode the PNG: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::draw::Rgba;
    use crate::export::svg_doc::{Anchor, Paint, SvgDocument};

    #[test]
    fn a_png_has_the_svg_size_and_its_colours() {
        let mut doc = SvgDocument::new(20, 10, Rgba::rgb(0, 0, 255));
        doc.rect((10.0, 0.0), (10.0, 10.0), Paint::fill(Rgba::rgb(255, 0, 0)));
        let png = svg_to_png(&doc.finish()).unwrap();
        let pixmap = tiny_skia::Pixmap::decode_png(&png).unwrap();
        assert_eq!((pixmap.width(), pixmap.height()), (20, 10));
        let left = pixmap.pixel(2, 5).unwrap();
        let right = pixmap.pixel(17, 5).unwrap();
        assert_eq!((left.red(), left.blue()), (0, 255));
        assert_eq!((right.red(), right.blue()), (255, 0));
    }

    #[test]
    fn text_is_painted_with_the_embedded_font() {
        let blank = SvgDocument::new(60, 20, Rgba::rgb(0, 0, 0));
        let mut doc = blank.clone();
        doc.text(
            (2.0, 15.0),
            14.0,
            Anchor::Start,
            Rgba::rgb(255, 255, 255),
            "a = 1",
        );
        let lit = |svg: String| {
            let pixmap = tiny_skia::Pixmap::decode_png(&svg_to_png(&svg).unwrap()).unwrap();
            pixmap.pixels().iter().filter(|p| p.red() > 128).count()
        };
        assert_eq!(lit(blank.finish()), 0);
        assert!(lit(doc.finish()) > 20, "no glyphs painted");
    }
}
