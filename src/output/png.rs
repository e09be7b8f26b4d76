//! PNG images of our SVG charts: the SVG document is parsed by usvg and
//! rasterised by tiny-skia (both through resvg), with its text set in the one
//! font built into the binary, so a chart's PNG is the same picture as its SVG,
//! labels included, and does not depend on the fonts a machine has installed.
//!
//! The font is a subset of DejaVu Sans 2.37 (Latin-1, Greek, common
//! punctuation and mathematical signs; `assets/fonts/`, with its licence and
//! how the subset was made). Every family an SVG names, `sans-serif` included,
//! falls back to it.
//!
//! ```
//! use derail::output::svg::Chart;
//! let mut c = Chart::new("Critical speed").x_label("angle, deg").y_label("speed, km/h");
//! c.line("boundary", "#c0392b", &[(0.0, 180.0), (10.0, 150.0)]);
//! let png = derail::output::png::encode(&c.to_svg()).unwrap();
//! assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
//! ```

use std::path::Path;
use std::sync::{Arc, OnceLock};

use resvg::tiny_skia::{Color, Pixmap, Transform};
use resvg::usvg::{self, fontdb};

use crate::error::{Error, Result};

/// The built-in font (TrueType): DejaVu Sans, subset.
pub const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-subset.ttf");

/// The family name of [`FONT`].
pub const FONT_FAMILY: &str = "DejaVu Sans";

/// The font database of every render: [`FONT`] alone, standing for every
/// generic family. Built once.
fn fonts() -> Arc<fontdb::Database> {
    static DB: OnceLock<Arc<fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = fontdb::Database::new();
        db.load_font_source(fontdb::Source::Binary(Arc::new(FONT)));
        db.set_sans_serif_family(FONT_FAMILY);
        db.set_serif_family(FONT_FAMILY);
        db.set_monospace_family(FONT_FAMILY);
        db.set_cursive_family(FONT_FAMILY);
        db.set_fantasy_family(FONT_FAMILY);
        Arc::new(db)
    })
    .clone()
}

/// The SVG document rendered at its own size (its `width` × `height`, px) on
/// a white background.
pub fn render(svg: &str) -> std::result::Result<Pixmap, String> {
    let options = usvg::Options {
        font_family: FONT_FAMILY.to_string(),
        fontdb: fonts(),
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(svg, &options).map_err(|e| format!("SVG not parsed: {e}"))?;
    let size = tree.size().to_int_size();
    let mut pixmap = Pixmap::new(size.width(), size.height())
        .ok_or_else(|| format!("no {} × {} px image", size.width(), size.height()))?;
    pixmap.fill(Color::WHITE);
    resvg::render(&tree, Transform::identity(), &mut pixmap.as_mut());
    Ok(pixmap)
}

/// The PNG file (8-bit RGBA) of [`render`].
pub fn encode(svg: &str) -> std::result::Result<Vec<u8>, String> {
    render(svg)?
        .encode_png()
        .map_err(|e| format!("PNG not encoded: {e}"))
}

/// Render `svg` and write the PNG to `path` (through [`super::write_atomic`]).
pub fn write(path: &Path, svg: &str) -> Result<()> {
    let png = encode(svg).map_err(|e| Error::output(path, e))?;
    super::write_atomic(path, &png)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dark_pixels(p: &Pixmap, (x0, y0, x1, y1): (u32, u32, u32, u32)) -> usize {
        let dark = |x, y| {
            let c = p.pixel(x, y).unwrap();
            c.red() < 128 && c.green() < 128 && c.blue() < 128
        };
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| dark(x, y))
            .count()
    }

    /// Contract: the font database holds the built-in font alone, named
    /// DejaVu Sans; text in a generic family (`sans-serif`) is drawn with it:
    /// dark pixels where the text is and none elsewhere; the image has the
    /// SVG's size and a white background, and the same SVG renders to the
    /// same bytes twice.
    #[test]
    fn text_renders_in_the_built_in_font() {
        let db = fonts();
        let faces: Vec<_> = db.faces().collect();
        assert_eq!(faces.len(), 1);
        assert_eq!(faces[0].families[0].0, FONT_FAMILY);
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="200" height="60" font-family="sans-serif" font-size="20"><text x="10" y="30">Derailment, km/h</text></svg>"#;
        let p = render(svg).unwrap();
        assert_eq!((p.width(), p.height()), (200, 60));
        assert!(dark_pixels(&p, (0, 10, 200, 35)) > 100, "no text drawn");
        assert_eq!(dark_pixels(&p, (0, 36, 200, 60)), 0, "ink below the text");
        assert_eq!(dark_pixels(&p, (0, 0, 200, 8)), 0, "ink above the text");
        let corner = p.pixel(199, 59).unwrap();
        assert_eq!(
            (corner.red(), corner.green(), corner.blue()),
            (255, 255, 255)
        );
        assert_eq!(encode(svg).unwrap(), encode(svg).unwrap());
    }

    /// Contract: the subset holds a glyph for every character our charts'
    /// labels use or are likely to (ASCII, Latin-1 such as ° and ×, Greek
    /// such as θ, dashes, − ≤ ≥ ≈ ∞): each draws ink, where a character the
    /// font lacks (and a space) draws nothing.
    #[test]
    fn the_subset_covers_chart_labels() {
        let ink = |c: char| {
            let svg = format!(
                r#"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40" font-size="24"><text x="8" y="28">{}</text></svg>"#,
                super::super::svg::esc(&c.to_string())
            );
            dark_pixels(&render(&svg).unwrap(), (0, 0, 40, 40))
        };
        assert_eq!(ink('\u{4e00}'), 0, "a character outside the subset");
        assert_eq!(ink(' '), 0);
        let wanted = ('!'..='~')
            .chain(['°', '×', 'µ', 'θ', 'Θ', 'α', 'Δ', 'μ', 'ω', '–', '—', '…'])
            .chain(['′', '−', '≤', '≥', '≈', '∞', '·', '²', '₀']);
        for c in wanted {
            assert!(ink(c) > 0, "{c:?} (U+{:04X}) is missing", c as u32);
        }
    }
}
