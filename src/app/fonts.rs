//! The viewer's fonts: egui's embedded ones, with Hack after Ubuntu Light in the proportional
//! family. Ubuntu Light, egui's text font, lacks glyphs the viewer's text uses ("width ∝ normal
//! force", the ⬇ of a file dropped on the window), which egui would draw as empty boxes; the
//! exported pictures fall back on Hack for them too (`export::raster`).

/// egui's default fonts with Hack as the proportional family's fallback, right after Ubuntu
/// Light (egui's own monospace family already falls back on Ubuntu Light).
pub fn definitions() -> egui::FontDefinitions {
    let mut fonts = egui::FontDefinitions::default();
    let proportional = fonts
        .families
        .entry(egui::FontFamily::Proportional)
        .or_default();
    let after_text_font = proportional.len().min(1);
    proportional.insert(after_text_font, "Hack".to_owned());
    fonts
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// Every character outside ASCII in the code of the viewer and of what it draws (`src/app`,
    /// `src/draw`; comments aside) has a glyph in both families of these fonts: none is drawn
    /// as an empty box. With egui's fonts alone, ∝ and ⬇ have none in the proportional family.
    #[test]
    fn the_viewer_has_a_glyph_for_every_character_its_text_uses() {
        let context = egui::Context::default();
        context.set_fonts(definitions());
        let _ = context.run_ui(egui::RawInput::default(), |_| {});
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut missing = Vec::new();
        for folder in ["app", "draw"] {
            let mut files: Vec<_> = std::fs::read_dir(root.join(folder))
                .expect("the source folder")
                .map(|entry| entry.expect("an entry").path())
                .filter(|path| path.extension().is_some_and(|e| e == "rs"))
                .collect();
            files.sort();
            assert!(!files.is_empty(), "no source in src/{folder}");
            for file in files {
                let text = std::fs::read_to_string(&file).expect("a source file");
                let code = text.lines().filter(|l| !l.trim_start().starts_with("//"));
                for (c, family) in code
                    .flat_map(str::chars)
                    .filter(|c| !c.is_ascii())
                    .flat_map(|c| {
                        [egui::FontFamily::Proportional, egui::FontFamily::Monospace]
                            .map(|family| (c, family))
                    })
                {
                    let font = egui::FontId::new(12.0, family.clone());
                    if !context.fonts_mut(|fonts| fonts.has_glyph(&font, c)) {
                        missing.push(format!("{c:?} ({family:?}) in {}", file.display()));
                    }
                }
            }
        }
        missing.dedup();
        assert!(missing.is_empty(), "no glyph for {missing:#?}");
    }
}
