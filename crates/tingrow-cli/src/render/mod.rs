//! Pictures of a TIN: a shaded relief (hillshade from azimuth 315°, altitude 45°, multiplied
//! into a colour ramp by z), triangle edges only where they are long enough on screen to be
//! seen, a colour legend, a scale bar and a title. This module owns the layout and the
//! rasteriser; it reads no files (encoding is in [`encode`], glyphs in [`glyphs`]).
//!
//! The rasteriser is a plain edge-function triangle filler at 2× supersampling (then a 2×2 box
//! filter): a TIN is a set of non-overlapping flat triangles, so no depth buffer, path engine
//! or general 2-D library is needed, and 10 million triangles stream through it in seconds.

pub mod encode;
pub mod glyphs;

use std::collections::HashSet;

/// What to draw.
#[derive(Clone, Debug)]
pub struct Style {
    /// Width of the whole picture in pixels.
    pub width: u32,
    /// Edge drawing: only edges at least this many pixels long are drawn (`f64::INFINITY`: none).
    pub min_edge_px: f64,
    /// Vertical exaggeration for the hillshade.
    pub z_factor: f64,
    /// Title line (top left).
    pub title: String,
    /// Label of the scale bar's unit (`m`, or empty for unknown units).
    pub unit: String,
}

/// A mesh to draw (borrowed).
pub struct MeshView<'a> {
    pub xy: &'a [[f64; 2]],
    pub z: &'a [f64],
    pub triangles: &'a [u32],
}

/// An RGB picture.
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

impl Image {
    fn new(width: u32, height: u32, colour: [u8; 3]) -> Image {
        let mut rgb = Vec::with_capacity(width as usize * height as usize * 3);
        for _ in 0..width as usize * height as usize {
            rgb.extend_from_slice(&colour);
        }
        Image { width, height, rgb }
    }

    fn put(&mut self, x: i64, y: i64, c: [u8; 3], alpha: f64) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            return;
        }
        let i = (y as usize * self.width as usize + x as usize) * 3;
        for (px, &ck) in self.rgb[i..i + 3].iter_mut().zip(&c) {
            let old = *px as f64;
            *px = (old + (ck as f64 - old) * alpha).round() as u8;
        }
    }

    fn fill_rect(&mut self, x: i64, y: i64, w: i64, h: i64, c: [u8; 3]) {
        for yy in y..y + h {
            for xx in x..x + w {
                self.put(xx, yy, c, 1.0);
            }
        }
    }
}

/// The parts of a rendered picture, for the PNG and SVG encoders.
pub struct Rendered {
    /// The full picture (map, legend, scale bar, text) as a raster.
    pub picture: Image,
    /// The map alone, and where it sits in the picture.
    pub map: Image,
    pub map_x: u32,
    pub map_y: u32,
    /// Colour range of the legend.
    pub z_range: [f64; 2],
    /// Legend geometry: bar rectangle and tick values.
    pub legend_bar: [u32; 4],
    pub legend_ticks: Vec<f64>,
    /// Scale bar: x, y, length in pixels, and the length it stands for.
    pub scale_bar: [u32; 3],
    pub scale_length: f64,
    pub style: Style,
    /// Number of edges drawn.
    pub edges_drawn: usize,
    /// Map coordinates of the map's top-left corner, and map pixels per unit (for overlays).
    pub origin: [f64; 2],
    pub scale: f64,
}

/// Viridis (matplotlib's default colour map, CC0), sampled at 9 stops.
const RAMP: [[f64; 3]; 9] = [
    [68.0, 1.0, 84.0],
    [71.0, 44.0, 122.0],
    [59.0, 81.0, 139.0],
    [44.0, 113.0, 142.0],
    [33.0, 144.0, 141.0],
    [39.0, 173.0, 129.0],
    [92.0, 200.0, 99.0],
    [170.0, 220.0, 50.0],
    [253.0, 231.0, 37.0],
];

pub fn ramp(t: f64) -> [f64; 3] {
    let t = t.clamp(0.0, 1.0) * (RAMP.len() - 1) as f64;
    let i = (t.floor() as usize).min(RAMP.len() - 2);
    let f = t - i as f64;
    let (a, b) = (RAMP[i], RAMP[i + 1]);
    [
        a[0] + (b[0] - a[0]) * f,
        a[1] + (b[1] - a[1]) * f,
        a[2] + (b[2] - a[2]) * f,
    ]
}

/// The light direction of a hillshade from azimuth 315° (north-west), altitude 45°.
const AZIMUTH_DEG: f64 = 315.0;
const ALTITUDE_DEG: f64 = 45.0;

/// 2nd and 98th percentile of z (a sample of at most a million), so a few outliers (birds,
/// noise) do not flatten the colours.
fn z_limits(z: &[f64]) -> [f64; 2] {
    if z.is_empty() {
        return [0.0, 1.0];
    }
    let step = (z.len() / 1_000_000).max(1);
    let mut s: Vec<f64> = z.iter().step_by(step).copied().collect();
    s.sort_unstable_by(f64::total_cmp);
    let q = |p: f64| s[((s.len() - 1) as f64 * p).round() as usize];
    let (lo, hi) = (q(0.02), q(0.98));
    if hi > lo {
        [lo, hi]
    } else {
        [lo - 0.5, lo + 0.5]
    }
}

/// 1, 2 or 5 times a power of ten, at most `x`.
fn nice_below(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    for m in [5.0, 2.0, 1.0] {
        if m * p <= x {
            return m * p;
        }
    }
    p
}

/// Tick values covering `[lo, hi]` with about `n` nice steps.
fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let step = nice_below((hi - lo) / n as f64 * 1.5).max(f64::MIN_POSITIVE);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + step * 1e-9 && out.len() < 50 {
        out.push(if t.abs() < step * 1e-9 { 0.0 } else { t });
        t += step;
    }
    out
}

/// Formats a number with just enough decimals for `step`.
pub fn label(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    format!("{v:.decimals$}")
}

const SS: usize = 2;
const MARGIN: u32 = 24;
const TOP: u32 = 56;
const BOTTOM: u32 = 84;
const PANEL: u32 = 190;

/// Renders `mesh` with `style`.
pub fn render(mesh: &MeshView<'_>, style: &Style) -> Rendered {
    let mut bb = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    let mut used = vec![false; mesh.xy.len()];
    for &v in mesh.triangles {
        used[v as usize] = true;
    }
    let mut zs = Vec::new();
    for (i, p) in mesh.xy.iter().enumerate() {
        if used[i] {
            bb = [
                bb[0].min(p[0]),
                bb[1].min(p[1]),
                bb[2].max(p[0]),
                bb[3].max(p[1]),
            ];
            zs.push(mesh.z[i]);
        }
    }
    drop(used);
    let (dx, dy) = (
        (bb[2] - bb[0]).max(f64::MIN_POSITIVE),
        (bb[3] - bb[1]).max(f64::MIN_POSITIVE),
    );
    let width = style.width.max(PANEL + 2 * MARGIN + 100);
    let mut map_w = width - PANEL - 2 * MARGIN;
    let mut map_h = ((map_w as f64) * dy / dx).round().max(1.0) as u32;
    let max_h = map_w * 2;
    if map_h > max_h {
        map_h = max_h;
        map_w = ((map_h as f64) * dx / dy).round().max(1.0) as u32;
    }
    let map_h = map_h.max(300.min(map_h.max(1)));
    let height = TOP + map_h + BOTTOM;
    let scale = map_w as f64 / dx; // final pixels per unit
    let z_range = z_limits(&zs);
    drop(zs);

    // Supersampled map. Vertices are renumbered in order of first use by the triangles: the
    // triangle list is spatially coherent but the input order often is not (interleaved scan
    // lines), and random vertex reads would dominate the time on big meshes.
    let (sw, sh) = (map_w as usize * SS, map_h as usize * SS);
    let s = scale * SS as f64;
    let mut first_use = vec![u32::MAX; mesh.xy.len()];
    let mut verts: Vec<[f64; 3]> = Vec::with_capacity(mesh.xy.len());
    let mut tris: Vec<u32> = Vec::with_capacity(mesh.triangles.len());
    for &v in mesh.triangles {
        let slot = &mut first_use[v as usize];
        if *slot == u32::MAX {
            *slot = verts.len() as u32;
            let p = mesh.xy[v as usize];
            verts.push([(p[0] - bb[0]) * s, (bb[3] - p[1]) * s, mesh.z[v as usize]]);
        }
        tris.push(*slot);
    }
    drop(first_use);
    let mut big = vec![[255u8; 3]; sw * sh];
    let az = AZIMUTH_DEG.to_radians();
    let alt = ALTITUDE_DEG.to_radians();
    let light = [alt.cos() * az.sin(), alt.cos() * az.cos(), alt.sin()];
    // Pixel units to map units; the pixel y axis points south.
    let zf = style.z_factor * s;
    let inv_range = 1.0 / (z_range[1] - z_range[0]);
    let mut mask = if style.min_edge_px.is_finite() {
        vec![0u8; sw * sh]
    } else {
        Vec::new()
    };
    let min_len2 = (style.min_edge_px * SS as f64).powi(2);
    let mut seen: HashSet<(u32, u32)> = HashSet::new();
    let mut edges_drawn = 0;
    for t in tris.chunks_exact(3) {
        let (a, b, c) = (
            verts[t[0] as usize],
            verts[t[1] as usize],
            verts[t[2] as usize],
        );
        // Flat-shaded normal in (east, north, up), all in pixel units.
        let u = [b[0] - a[0], a[1] - b[1], (b[2] - a[2]) * zf];
        let v = [c[0] - a[0], a[1] - c[1], (c[2] - a[2]) * zf];
        let mut n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        if n[2] < 0.0 {
            n = [-n[0], -n[1], -n[2]];
        }
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let shade = if len > 0.0 {
            ((n[0] * light[0] + n[1] * light[1] + n[2] * light[2]) / len).max(0.0)
        } else {
            light[2]
        };
        // Flat ground keeps the ramp colour; slopes towards the light get brighter, away darker.
        let factor = (0.3 + 0.7 * shade / light[2]).clamp(0.0, 1.25);
        fill_triangle(
            &mut big,
            sw,
            sh,
            [[a[0], a[1]], [b[0], b[1]], [c[0], c[1]]],
            [a[2], b[2], c[2]],
            |z| {
                let col = ramp((z - z_range[0]) * inv_range);
                [
                    (col[0] * factor).min(255.0) as u8,
                    (col[1] * factor).min(255.0) as u8,
                    (col[2] * factor).min(255.0) as u8,
                ]
            },
        );
        // Edges long enough to be seen.
        if !mask.is_empty() {
            for k in 0..3 {
                let (i, j) = (t[k], t[(k + 1) % 3]);
                let (p, q) = (verts[i as usize], verts[j as usize]);
                let l2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
                if l2 >= min_len2 && seen.insert((i.min(j), i.max(j))) {
                    draw_line(&mut mask, sw, sh, [p[0], p[1]], [q[0], q[1]]);
                    edges_drawn += 1;
                }
            }
        }
    }
    drop(tris);
    drop(verts);
    for (px, &m) in big.iter_mut().zip(&mask) {
        if m > 0 {
            let a = 0.35 * m as f64 / 255.0;
            for c in px.iter_mut() {
                *c = (*c as f64 * (1.0 - a) + 25.0 * a) as u8;
            }
        }
    }
    drop(mask);

    // 2×2 box filter down to the final size.
    let mut map = Image::new(map_w, map_h, [255, 255, 255]);
    for y in 0..map_h as usize {
        for x in 0..map_w as usize {
            let mut acc = [0u32; 3];
            for yy in 0..SS {
                for xx in 0..SS {
                    let p = big[(y * SS + yy) * sw + x * SS + xx];
                    for (a, &v) in acc.iter_mut().zip(&p) {
                        *a += v as u32;
                    }
                }
            }
            let i = (y * map_w as usize + x) * 3;
            for (px, a) in map.rgb[i..i + 3].iter_mut().zip(acc) {
                *px = ((a + 2) / (SS * SS) as u32) as u8;
            }
        }
    }
    drop(big);

    // Compose the picture.
    let mut picture = Image::new(width, height, [255, 255, 255]);
    let (map_x, map_y) = (MARGIN, TOP);
    for y in 0..map_h as usize {
        let src = &map.rgb[y * map_w as usize * 3..(y + 1) * map_w as usize * 3];
        let dst = ((map_y as usize + y) * width as usize + map_x as usize) * 3;
        picture.rgb[dst..dst + src.len()].copy_from_slice(src);
    }
    let grey = [120, 120, 120];
    let (mx, my, mw, mh) = (map_x as i64, map_y as i64, map_w as i64, map_h as i64);
    picture.fill_rect(mx - 1, my - 1, mw + 2, 1, grey);
    picture.fill_rect(mx - 1, my + mh, mw + 2, 1, grey);
    picture.fill_rect(mx - 1, my - 1, 1, mh + 2, grey);
    picture.fill_rect(mx + mw, my - 1, 1, mh + 2, grey);
    let ink = [20, 20, 20];
    glyphs::draw_text(&mut picture, MARGIN as i64, 16, &style.title, 2, ink);

    // Legend: a vertical colour bar with ticks.
    let bar_x = map_x + map_w + 36;
    let bar_y = map_y + 34;
    let bar_h = (map_h.saturating_sub(60)).clamp(60, 360);
    let bar_w = 22;
    let z_title = if style.unit == "m" { "z (m)" } else { "z" };
    glyphs::draw_text(
        &mut picture,
        bar_x as i64 - 8,
        map_y as i64 + 4,
        z_title,
        2,
        ink,
    );
    for yy in 0..bar_h {
        let t = 1.0 - yy as f64 / (bar_h - 1) as f64;
        let c = ramp(t);
        picture.fill_rect(
            bar_x as i64,
            (bar_y + yy) as i64,
            bar_w as i64,
            1,
            [c[0] as u8, c[1] as u8, c[2] as u8],
        );
    }
    let legend_ticks = ticks(z_range[0], z_range[1], 5);
    let step = if legend_ticks.len() > 1 {
        legend_ticks[1] - legend_ticks[0]
    } else {
        1.0
    };
    for &v in &legend_ticks {
        let t = (v - z_range[0]) / (z_range[1] - z_range[0]);
        let y = bar_y as i64 + ((1.0 - t) * (bar_h - 1) as f64).round() as i64;
        picture.fill_rect(bar_x as i64 + bar_w as i64, y, 6, 1, ink);
        glyphs::draw_text(
            &mut picture,
            bar_x as i64 + bar_w as i64 + 10,
            y - 8,
            &label(v, step),
            2,
            ink,
        );
    }
    let note_y = (bar_y + bar_h + 18) as i64;
    glyphs::draw_text(
        &mut picture,
        bar_x as i64 - 8,
        note_y,
        "hillshade",
        1,
        [90, 90, 90],
    );
    glyphs::draw_text(
        &mut picture,
        bar_x as i64 - 8,
        note_y + 12,
        "az 315, alt 45",
        1,
        [90, 90, 90],
    );
    if style.z_factor != 1.0 {
        glyphs::draw_text(
            &mut picture,
            bar_x as i64 - 8,
            note_y + 24,
            &format!("z x{}", style.z_factor),
            1,
            [90, 90, 90],
        );
    }

    // Scale bar: a nice length near a fifth of the map width, in four segments.
    let scale_length = nice_below(dx / 4.0);
    let bar_px = (scale_length * scale).round().max(4.0) as u32;
    let sb_x = map_x;
    let sb_y = map_y + map_h + 24;
    for k in 0..4u32 {
        let x0 = sb_x + k * bar_px / 4;
        let x1 = sb_x + (k + 1) * bar_px / 4;
        let c = if k % 2 == 0 { ink } else { [255, 255, 255] };
        picture.fill_rect(x0 as i64, sb_y as i64, (x1 - x0) as i64, 8, c);
    }
    picture.fill_rect(sb_x as i64, sb_y as i64, bar_px as i64, 1, ink);
    picture.fill_rect(sb_x as i64, sb_y as i64 + 7, bar_px as i64, 1, ink);
    picture.fill_rect(sb_x as i64, sb_y as i64, 1, 8, ink);
    picture.fill_rect((sb_x + bar_px) as i64 - 1, sb_y as i64, 1, 8, ink);
    let unit = if style.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", style.unit)
    };
    glyphs::draw_text(&mut picture, sb_x as i64 - 4, sb_y as i64 + 16, "0", 2, ink);
    let len_label = format!("{}{unit}", label(scale_length, scale_length));
    glyphs::draw_text(
        &mut picture,
        (sb_x + bar_px) as i64 - glyphs::text_width(&len_label, 2) / 2,
        sb_y as i64 + 16,
        &len_label,
        2,
        ink,
    );
    // North arrow.
    let nx = (map_x + map_w) as i64 - 14;
    let ny = sb_y as i64 - 4;
    for i in 0..14i64 {
        picture.fill_rect(nx - i / 2, ny + i, i + 1, 1, ink);
    }
    glyphs::draw_text(&mut picture, nx - 7, ny + 18, "N", 2, ink);

    Rendered {
        picture,
        map,
        map_x,
        map_y,
        z_range,
        legend_bar: [bar_x, bar_y, bar_w, bar_h],
        legend_ticks,
        scale_bar: [sb_x, sb_y, bar_px],
        scale_length,
        style: style.clone(),
        edges_drawn,
        origin: [bb[0], bb[3]],
        scale,
    }
}

/// Two pictures side by side on white, top-aligned, `gap` pixels apart (the demo's plain and
/// constrained TINs).
pub fn side_by_side(left: &Image, right: &Image, gap: u32) -> Image {
    let width = left.width + gap + right.width;
    let height = left.height.max(right.height);
    let mut out = Image::new(width, height, [255, 255, 255]);
    for (img, x0) in [(left, 0usize), (right, (left.width + gap) as usize)] {
        let w = img.width as usize;
        for y in 0..img.height as usize {
            let dst = (y * width as usize + x0) * 3;
            out.rgb[dst..dst + 3 * w].copy_from_slice(&img.rgb[y * w * 3..(y + 1) * w * 3]);
        }
    }
    out
}

impl Rendered {
    /// Draws polylines (map coordinates) over the map, in the picture and in the map image:
    /// contour lines, in `colour`, one pixel wide with a soft edge.
    pub fn overlay_lines(&mut self, lines: &[Vec<[f64; 2]>], colour: [u8; 3]) {
        let (o, s) = (self.origin, self.scale);
        let (mx, my) = (self.map_x as i64, self.map_y as i64);
        let (mw, mh) = (self.map.width as i64, self.map.height as i64);
        for line in lines {
            for seg in line.windows(2) {
                let a = [(seg[0][0] - o[0]) * s, (o[1] - seg[0][1]) * s];
                let b = [(seg[1][0] - o[0]) * s, (o[1] - seg[1][1]) * s];
                let steps = ((b[0] - a[0]).abs().max((b[1] - a[1]).abs()).ceil() as usize).max(1);
                for k in 0..=steps {
                    let t = k as f64 / steps as f64;
                    let (x, y) = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
                    let (px, py) = (x.floor() as i64, y.floor() as i64);
                    if px < 0 || py < 0 || px >= mw || py >= mh {
                        continue;
                    }
                    self.map.put(px, py, colour, 0.85);
                    self.picture.put(mx + px, my + py, colour, 0.85);
                }
            }
        }
    }
}

/// Fills a triangle (pixel coordinates, y down) with a colour from the z interpolated at each
/// pixel centre. Top-left fill rule, so shared edges are filled exactly once.
fn fill_triangle(
    buf: &mut [[u8; 3]],
    w: usize,
    h: usize,
    p: [[f64; 2]; 3],
    z: [f64; 3],
    colour: impl Fn(f64) -> [u8; 3],
) {
    let area =
        (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
    if area == 0.0 || !area.is_finite() {
        return;
    }
    // Orient so the edge functions are positive inside.
    let (p, z) = if area < 0.0 {
        ([p[0], p[2], p[1]], [z[0], z[2], z[1]])
    } else {
        (p, z)
    };
    let area = area.abs();
    let xmin = p[0][0].min(p[1][0]).min(p[2][0]).floor().max(0.0) as usize;
    let ymin = p[0][1].min(p[1][1]).min(p[2][1]).floor().max(0.0) as usize;
    let xmax = (p[0][0].max(p[1][0]).max(p[2][0]).ceil() as usize).min(w);
    let ymax = (p[0][1].max(p[1][1]).max(p[2][1]).ceil() as usize).min(h);
    let edge = |a: [f64; 2], b: [f64; 2], x: f64, y: f64| {
        (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0])
    };
    // Top-left rule in y-down coordinates with this orientation.
    let bias = |a: [f64; 2], b: [f64; 2]| {
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        if (ey == 0.0 && ex < 0.0) || ey > 0.0 {
            0.0
        } else {
            f64::MIN_POSITIVE
        }
    };
    let biases = [bias(p[1], p[2]), bias(p[2], p[0]), bias(p[0], p[1])];
    for y in ymin..ymax {
        let cy = y as f64 + 0.5;
        for x in xmin..xmax {
            let cx = x as f64 + 0.5;
            let w0 = edge(p[1], p[2], cx, cy);
            let w1 = edge(p[2], p[0], cx, cy);
            let w2 = edge(p[0], p[1], cx, cy);
            if w0 >= biases[0] && w1 >= biases[1] && w2 >= biases[2] {
                let zz = (w0 * z[0] + w1 * z[1] + w2 * z[2]) / area;
                buf[y * w + x] = colour(zz);
            }
        }
    }
}

/// Marks a 2-pixel-wide line (1 pixel after downsampling) in `mask`.
fn draw_line(mask: &mut [u8], w: usize, h: usize, a: [f64; 2], b: [f64; 2]) {
    let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
    let steps = (len * 2.0).ceil().max(1.0) as usize;
    for i in 0..=steps {
        let t = i as f64 / steps as f64;
        let x = a[0] + (b[0] - a[0]) * t - 0.5;
        let y = a[1] + (b[1] - a[1]) * t - 0.5;
        for (dx, dy) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
            let (px, py) = ((x + dx).floor(), (y + dy).floor());
            if px >= 0.0 && py >= 0.0 && (px as usize) < w && (py as usize) < h {
                mask[py as usize * w + px as usize] = 255;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shared_edges_are_filled_once_and_the_square_is_covered() {
        // Two triangles covering a 10×10 pixel square: every pixel is painted exactly once.
        let (w, h) = (10, 10);
        let mut count = vec![[0u8; 3]; w * h];
        let sq = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
        let tris = [[0, 1, 2], [0, 2, 3]];
        for t in tris {
            let mut buf = vec![[0u8; 3]; w * h];
            fill_triangle(
                &mut buf,
                w,
                h,
                [sq[t[0]], sq[t[1]], sq[t[2]]],
                [0.0; 3],
                |_| [1, 0, 0],
            );
            for (c, b) in count.iter_mut().zip(&buf) {
                c[0] += b[0];
            }
        }
        assert!(
            count.iter().all(|c| c[0] == 1),
            "{:?}",
            count.iter().map(|c| c[0]).collect::<Vec<_>>()
        );
    }

    #[test]
    fn ticks_are_nice_and_inside() {
        let t = ticks(-0.57, 15.97, 5);
        assert!(t.iter().all(|&v| (-0.57..=15.97).contains(&v)));
        assert!(t.len() >= 3);
        assert_eq!(nice_below(37.0), 20.0);
        assert_eq!(nice_below(0.7), 0.5);
    }
}
