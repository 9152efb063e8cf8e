//! Encoders for rendered pictures: PNG (the `png` crate) and SVG (vector legend, scale bar and
//! text around the map raster, which is embedded as a PNG so that ten million triangles do not
//! become ten million SVG elements).

use std::io::Write;

use base64::Engine;

use super::{label, ramp, Image, Rendered};

/// PNG bytes of an image.
pub fn png_bytes(img: &Image) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, img.width, img.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        let mut w = enc.write_header()?;
        w.write_image_data(&img.rgb)?;
    }
    Ok(out)
}

fn io_err(e: png::EncodingError) -> std::io::Error {
    std::io::Error::other(e.to_string())
}

/// Writes the picture as PNG.
pub fn write_png(r: &Rendered, w: &mut impl Write) -> std::io::Result<()> {
    w.write_all(&png_bytes(&r.picture).map_err(io_err)?)
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Writes the picture as SVG.
pub fn write_svg(r: &Rendered, w: &mut impl Write) -> std::io::Result<()> {
    let (pw, ph) = (r.picture.width, r.picture.height);
    let map_png =
        base64::engine::general_purpose::STANDARD.encode(png_bytes(&r.map).map_err(io_err)?);
    writeln!(
        w,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{pw}" height="{ph}" viewBox="0 0 {pw} {ph}" font-family="sans-serif">"#
    )?;
    writeln!(w, r#"<rect width="100%" height="100%" fill="white"/>"#)?;
    writeln!(
        w,
        r##"<text x="24" y="34" font-size="22" fill="#141414">{}</text>"##,
        esc(&r.style.title)
    )?;
    writeln!(
        w,
        r#"<image x="{}" y="{}" width="{}" height="{}" href="data:image/png;base64,{map_png}"/>"#,
        r.map_x, r.map_y, r.map.width, r.map.height
    )?;
    writeln!(
        w,
        r##"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#787878"/>"##,
        r.map_x as f64 - 0.5,
        r.map_y as f64 - 0.5,
        r.map.width + 1,
        r.map.height + 1
    )?;
    let [bx, by, bw, bh] = r.legend_bar;
    writeln!(
        w,
        r#"<defs><linearGradient id="ramp" x1="0" y1="1" x2="0" y2="0">"#
    )?;
    for k in 0..=8 {
        let t = k as f64 / 8.0;
        let c = ramp(t);
        writeln!(
            w,
            r#"<stop offset="{t}" stop-color="rgb({},{},{})"/>"#,
            c[0] as u8, c[1] as u8, c[2] as u8
        )?;
    }
    writeln!(w, "</linearGradient></defs>")?;
    let z_title = if r.style.unit == "m" { "z (m)" } else { "z" };
    writeln!(
        w,
        r#"<text x="{}" y="{}" font-size="18">{z_title}</text>"#,
        bx as i64 - 8,
        r.map_y + 20
    )?;
    writeln!(
        w,
        r#"<rect x="{bx}" y="{by}" width="{bw}" height="{bh}" fill="url(#ramp)"/>"#
    )?;
    let step = if r.legend_ticks.len() > 1 {
        r.legend_ticks[1] - r.legend_ticks[0]
    } else {
        1.0
    };
    for &v in &r.legend_ticks {
        let t = (v - r.z_range[0]) / (r.z_range[1] - r.z_range[0]);
        let y = by as f64 + (1.0 - t) * (bh - 1) as f64;
        writeln!(
            w,
            r#"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="black"/>"#,
            bx + bw,
            bx + bw + 6
        )?;
        writeln!(
            w,
            r#"<text x="{}" y="{}" font-size="16">{}</text>"#,
            bx + bw + 10,
            y + 5.0,
            esc(&label(v, step))
        )?;
    }
    writeln!(
        w,
        r##"<text x="{}" y="{}" font-size="11" fill="#5a5a5a">hillshade az 315°, alt 45°</text>"##,
        bx as i64 - 8,
        by + bh + 26
    )?;
    let [sx, sy, sl] = r.scale_bar;
    for k in 0..4u32 {
        let x0 = sx + k * sl / 4;
        let x1 = sx + (k + 1) * sl / 4;
        let fill = if k % 2 == 0 { "black" } else { "white" };
        writeln!(
            w,
            r#"<rect x="{x0}" y="{sy}" width="{}" height="8" fill="{fill}" stroke="black" stroke-width="0.5"/>"#,
            x1 - x0
        )?;
    }
    let unit = if r.style.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", r.style.unit)
    };
    writeln!(
        w,
        r#"<text x="{sx}" y="{}" font-size="12">0</text>"#,
        sy + 22
    )?;
    writeln!(
        w,
        r#"<text x="{}" y="{}" font-size="12" text-anchor="end">{}{}</text>"#,
        sx + sl,
        sy + 22,
        label(r.scale_length, r.scale_length),
        esc(&unit)
    )?;
    writeln!(w, "</svg>")
}
