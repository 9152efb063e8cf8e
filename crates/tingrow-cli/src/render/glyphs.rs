//! Text in pictures, from the public-domain 8×8 bitmap font of the `font8x8` crate, scaled by
//! whole pixels (legend labels, scale bar, title).

use font8x8::UnicodeFonts;

use super::Image;

/// Draws `text` with its top-left corner at (x, y), each font pixel `scale` pixels wide.
pub fn draw_text(img: &mut Image, x: i64, y: i64, text: &str, scale: i64, colour: [u8; 3]) {
    let mut cx = x;
    for ch in text.chars() {
        let glyph = font8x8::BASIC_FONTS
            .get(ch)
            .or_else(|| font8x8::LATIN_FONTS.get(ch))
            .unwrap_or([0; 8]);
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8 {
                if bits & (1 << col) != 0 {
                    for sy in 0..scale {
                        for sx in 0..scale {
                            img.put(
                                cx + col * scale + sx,
                                y + row as i64 * scale + sy,
                                colour,
                                1.0,
                            );
                        }
                    }
                }
            }
        }
        cx += 8 * scale;
    }
}

/// Width in pixels of `text` at `scale`.
pub fn text_width(text: &str, scale: i64) -> i64 {
    text.chars().count() as i64 * 8 * scale
}
