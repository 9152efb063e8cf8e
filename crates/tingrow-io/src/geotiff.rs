//! Single-band `float32` GeoTIFF output, written strip by strip.
//!
//! The TIFF structure (header, image file directory, BigTIFF's 64-bit offsets) comes from the
//! `tiff` crate's low-level directory encoder; the strips are DEFLATE-compressed here with
//! `flate2` (zlib streams, TIFF compression 8, as GDAL writes them) after TIFF's
//! floating-point predictor (Predictor 3, GDAL's `PREDICTOR=3`). The high-level
//! `tiff::encoder::ImageEncoder::write_strip` of tiff 0.11 does not compress (only its
//! whole-image `write_data` does), so it cannot stream a compressed raster.
//!
//! Georeferencing (GeoTIFF 1.1, OGC 19-008r4) is added by hand: `ModelPixelScaleTag`
//! (33550), `ModelTiepointTag` (33922) tying pixel corner (0, 0) to the raster's top-left
//! corner, and `GeoKeyDirectoryTag` (34735) with `GTModelTypeGeoKey`, `GTRasterTypeGeoKey` =
//! PixelIsArea, `ProjectedCSTypeGeoKey` or `GeographicTypeGeoKey`, and `VerticalCSTypeGeoKey`
//! for compound systems. The nodata value goes in GDAL's `GDAL_NODATA` tag (42113, ASCII).
//!
//! Rows are north-up: row 0 is the northernmost. A caller fills one strip of rows at a time
//! ([`write_geotiff`]), so only one strip (and its compressed bytes) is in memory. The file is
//! BigTIFF when the uncompressed raster plus overhead could pass 4 GiB, since the compressed
//! size is not known in advance (the rule GDAL's `BIGTIFF=IF_NEEDED` follows). It is written
//! to a temporary file and renamed when complete.

use std::io::{Seek, Write};
use std::path::Path;

use tiff::encoder::{DirectoryEncoder, TiffEncoder, TiffKind, TiffKindBig, TiffKindStandard};
use tiff::tags::Tag;

use crate::crs::Crs;
use crate::error::{IoError, IoErrorKind};
use crate::output::PendingFile;

/// Raw bytes of a strip (about): strips hold `max(1, STRIP_BYTES / (4 · width))` rows.
pub const STRIP_BYTES: usize = 1 << 20;

/// zlib level of the strips. With the floating-point predictor a DEM compresses to about
/// two thirds of its raw size at any level (measured on the 1M-point LiDAR-like tile at 0.5 m:
/// 0.68 at level 1, 0.65 at level 6, against 0.92 without the predictor at level 6), and
/// level 1 is the fastest.
const DEFLATE_LEVEL: u32 = 1;

/// Appends one row of samples with TIFF's floating-point predictor (Predictor = 3, Adobe
/// Photoshop TIFF Technical Note 3, as libtiff's `fpDiff`): the row's bytes regrouped into
/// planes, most significant byte of every sample first, then each byte replaced by its
/// difference (mod 256) from the byte before it in the row. Readers undo both per row.
fn float_predictor_row(row: &[f32], out: &mut Vec<u8>) {
    let start = out.len();
    for plane in 0..4 {
        out.extend(row.iter().map(|v| v.to_be_bytes()[plane]));
    }
    let planes = &mut out[start..];
    for i in (1..planes.len()).rev() {
        planes[i] = planes[i].wrapping_sub(planes[i - 1]);
    }
}

/// The grid of a raster: size, top-left corner and cell size.
#[derive(Clone, Debug, PartialEq)]
pub struct RasterSpec<'a> {
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// x of the left edge of column 0.
    pub x_min: f64,
    /// y of the top edge of row 0 (north-up: the largest y).
    pub y_max: f64,
    /// Cell width and height (square cells: the same value).
    pub cell_size: [f64; 2],
    /// The value that marks empty cells (written as `GDAL_NODATA`), if any.
    pub nodata: Option<f64>,
    /// The coordinate reference system, if known.
    pub crs: Option<&'a Crs>,
}

impl RasterSpec<'_> {
    /// Rows in each strip (the last may have fewer).
    pub fn rows_per_strip(&self) -> u32 {
        let rows = STRIP_BYTES / (4 * self.width.max(1) as usize);
        (rows.max(1) as u32).min(self.height.max(1))
    }

    /// True when the file will be a BigTIFF.
    pub fn needs_bigtiff(&self) -> bool {
        let raw = self.width as u64 * self.height as u64 * 4;
        let strips = (self.height as u64).div_ceil(self.rows_per_strip() as u64);
        // DEFLATE's stored blocks add 5 bytes per 64 KiB; zlib adds 6 per stream; the
        // directory, tags and strip tables are far below 1 MiB + 16 bytes per strip.
        let bound = raw + raw / 8192 + strips * 32 + (1 << 20);
        bound > u32::MAX as u64
    }
}

/// Writes a float32 GeoTIFF. `fill(first_row, rows)` is called for each strip, in order,
/// with a buffer of `rows.len() = width × strip rows` values to fill (row-major, north-up).
///
/// ```
/// use tingrow_io::{write_geotiff, Crs, RasterSpec};
/// # fn main() -> Result<(), tingrow_io::IoError> {
/// # let dir = tempfile::tempdir().unwrap();
/// let crs = Crs::from_epsg(28992);
/// let spec = RasterSpec {
///     width: 4, height: 3, x_min: 1000.0, y_max: 2000.0, cell_size: [0.5, 0.5],
///     nodata: Some(-9999.0), crs: Some(&crs),
/// };
/// write_geotiff(&dir.path().join("dem.tif"), &spec, |row0, rows| {
///     for (i, v) in rows.iter_mut().enumerate() {
///         *v = (row0 as usize * 4 + i) as f32;
///     }
///     Ok(())
/// })?;
/// # Ok(()) }
/// ```
pub fn write_geotiff(
    path: &Path,
    spec: &RasterSpec<'_>,
    fill: impl FnMut(u32, &mut [f32]) -> Result<(), IoError>,
) -> Result<(), IoError> {
    if spec.width == 0 || spec.height == 0 {
        return Err(IoError::new(
            IoErrorKind::InvalidOption,
            path,
            format!(
                "a raster needs at least one cell, got {} × {}",
                spec.width, spec.height
            ),
        ));
    }
    if !(spec.cell_size.iter().all(|c| c.is_finite() && *c > 0.0)
        && spec.x_min.is_finite()
        && spec.y_max.is_finite())
    {
        return Err(IoError::new(
            IoErrorKind::InvalidOption,
            path,
            "the raster's corner and cell size must be finite, the cell size positive",
        ));
    }
    let pending = PendingFile::create(path)?;
    // TIFF needs a seekable file (its directory is written after the strips): no `-o -`.
    let mut w = std::io::BufWriter::with_capacity(1 << 20, pending.file()?);
    if spec.needs_bigtiff() {
        write_kind::<_, TiffKindBig>(&mut w, path, spec, fill)?;
    } else {
        write_kind::<_, TiffKindStandard>(&mut w, path, spec, fill)?;
    }
    w.flush().map_err(|e| IoError::from_io(path, e))?;
    drop(w);
    pending.commit()
}

fn tiff_err(path: &Path) -> impl Fn(tiff::TiffError) -> IoError + '_ {
    move |e| match e {
        tiff::TiffError::IoError(e) => IoError::from_io(path, e),
        other => IoError::new(IoErrorKind::Io, path, format!("TIFF encoding: {other}")),
    }
}

fn write_kind<W: Write + Seek, K: TiffKind>(
    w: &mut W,
    path: &Path,
    spec: &RasterSpec<'_>,
    mut fill: impl FnMut(u32, &mut [f32]) -> Result<(), IoError>,
) -> Result<(), IoError>
where
    K::OffsetType: TryFrom<u64>,
    [K::OffsetType]: tiff::encoder::TiffValue,
{
    let err = tiff_err(path);
    let mut encoder = TiffEncoder::<_, K>::new_generic(w).map_err(&err)?;
    let mut dir: DirectoryEncoder<'_, _, K> = encoder.image_directory().map_err(&err)?;
    let rows_per_strip = spec.rows_per_strip();
    let width = spec.width as usize;
    let mut values = vec![0f32; width * rows_per_strip as usize];
    let mut bytes: Vec<u8> = Vec::with_capacity(values.len() * 4);
    let mut compressed: Vec<u8> = Vec::new();
    let mut offsets: Vec<K::OffsetType> = Vec::new();
    let mut counts: Vec<K::OffsetType> = Vec::new();
    let to_offset = |v: u64| {
        K::OffsetType::try_from(v).map_err(|_| {
            IoError::new(
                IoErrorKind::Io,
                path,
                "the file outgrew TIFF's 4 GiB offsets (a BigTIFF was not expected)",
            )
        })
    };
    let mut row = 0u32;
    while row < spec.height {
        let rows = rows_per_strip.min(spec.height - row);
        let buf = &mut values[..width * rows as usize];
        fill(row, buf)?;
        bytes.clear();
        for r in buf.chunks_exact(width) {
            float_predictor_row(r, &mut bytes);
        }
        compressed.clear();
        let mut z = flate2::write::ZlibEncoder::new(
            &mut compressed,
            flate2::Compression::new(DEFLATE_LEVEL),
        );
        z.write_all(&bytes).map_err(|e| IoError::from_io(path, e))?;
        z.finish().map_err(|e| IoError::from_io(path, e))?;
        let offset = dir.write_data(&compressed[..]).map_err(&err)?;
        offsets.push(to_offset(offset)?);
        counts.push(to_offset(compressed.len() as u64)?);
        row += rows;
    }
    drop(values);
    drop(bytes);
    dir.write_tag(Tag::ImageWidth, spec.width).map_err(&err)?;
    dir.write_tag(Tag::ImageLength, spec.height).map_err(&err)?;
    dir.write_tag(Tag::BitsPerSample, 32u16).map_err(&err)?;
    dir.write_tag(Tag::Compression, 8u16).map_err(&err)?; // Adobe DEFLATE
    dir.write_tag(Tag::PhotometricInterpretation, 1u16) // BlackIsZero
        .map_err(&err)?;
    dir.write_tag(Tag::SamplesPerPixel, 1u16).map_err(&err)?;
    dir.write_tag(Tag::RowsPerStrip, rows_per_strip)
        .map_err(&err)?;
    dir.write_tag(Tag::PlanarConfiguration, 1u16)
        .map_err(&err)?;
    dir.write_tag(Tag::SampleFormat, 3u16).map_err(&err)?; // IEEE floating point
    dir.write_tag(Tag::Predictor, 3u16).map_err(&err)?; // floating point (TIFF Technote 3)
    dir.write_tag(Tag::StripOffsets, &offsets[..])
        .map_err(&err)?;
    dir.write_tag(Tag::StripByteCounts, &counts[..])
        .map_err(&err)?;
    dir.write_tag(
        Tag::ModelPixelScaleTag,
        &[spec.cell_size[0], spec.cell_size[1], 0.0][..],
    )
    .map_err(&err)?;
    dir.write_tag(
        Tag::ModelTiepointTag,
        &[0.0, 0.0, 0.0, spec.x_min, spec.y_max, 0.0][..],
    )
    .map_err(&err)?;
    dir.write_tag(Tag::GeoKeyDirectoryTag, &geokeys(spec.crs)[..])
        .map_err(&err)?;
    if let Some(nodata) = spec.nodata {
        dir.write_tag(Tag::GdalNodata, nodata_text(nodata).as_str())
            .map_err(&err)?;
    }
    dir.finish().map_err(&err)?;
    Ok(())
}

/// `GDAL_NODATA` text: the shortest decimal that reads back as the same `f32` cell value
/// (`nan`, `inf`, `-inf` as GDAL spells them).
fn nodata_text(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{}", v as f32)
    }
}

/// The GeoKey directory (GeoTIFF 1.1 header 1.1.1, then sorted keys).
fn geokeys(crs: Option<&Crs>) -> Vec<u16> {
    const MODEL_TYPE: u16 = 1024;
    const RASTER_TYPE: u16 = 1025;
    const GEOGRAPHIC_TYPE: u16 = 2048;
    const PROJECTED_TYPE: u16 = 3072;
    const VERTICAL_TYPE: u16 = 4096;
    let mut keys: Vec<[u16; 4]> = Vec::new();
    let parts = crs.map(Crs::geokey_parts).unwrap_or_default();
    // GeoKey values are SHORTs: EPSG codes above 65535 cannot be written as keys.
    let horizontal = parts.horizontal.and_then(|c| u16::try_from(c).ok());
    let vertical = parts.vertical.and_then(|c| u16::try_from(c).ok());
    if horizontal.is_some() {
        keys.push([MODEL_TYPE, 0, 1, if parts.geographic { 2 } else { 1 }]);
    }
    keys.push([RASTER_TYPE, 0, 1, 1]); // RasterPixelIsArea
    if let Some(code) = horizontal {
        let key = if parts.geographic {
            GEOGRAPHIC_TYPE
        } else {
            PROJECTED_TYPE
        };
        keys.push([key, 0, 1, code]);
    }
    if let Some(code) = vertical {
        keys.push([VERTICAL_TYPE, 0, 1, code]);
    }
    let mut out = vec![1, 1, 1, keys.len() as u16];
    for k in keys {
        out.extend_from_slice(&k);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compound_wkt_gives_projected_and_vertical_keys() {
        let crs = Crs::from_wkt(
            r#"COMPD_CS["x",PROJCS["Amersfoort / RD New",AUTHORITY["EPSG","28992"]],VERT_CS["NAP height",AUTHORITY["EPSG","5709"]],AUTHORITY["EPSG","7415"]]"#,
        );
        let keys = geokeys(Some(&crs));
        assert_eq!(keys[3], 4);
        assert_eq!(&keys[4..8], &[1024, 0, 1, 1]);
        assert_eq!(&keys[12..16], &[3072, 0, 1, 28992]);
        assert_eq!(&keys[16..20], &[4096, 0, 1, 5709]);
        let geo = geokeys(Some(&Crs::from_epsg(4326)));
        assert_eq!(&geo[4..8], &[1024, 0, 1, 2]);
        assert_eq!(&geo[12..16], &[2048, 0, 1, 4326]);
        assert_eq!(geokeys(None), vec![1, 1, 1, 1, 1025, 0, 1, 1]);
    }

    /// The strips (floating-point predictor, DEFLATE) decode to the very same bits in the
    /// `tiff` crate's decoder, an implementation of the predictor apart from ours.
    #[test]
    fn strips_decode_bit_for_bit() {
        let (width, height) = (300u32, 2000u32); // 873 rows a strip: three strips
        let value = |i: usize| -> f32 {
            match i % 97 {
                0 => -9999.0,
                1 => -0.0,
                2 => f32::MIN_POSITIVE / 4.0, // subnormal
                _ => (i as f32 * 0.001).sin() * 40.0 + 100.0,
            }
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("dem.tif");
        let spec = RasterSpec {
            width,
            height,
            x_min: 0.0,
            y_max: 0.0,
            cell_size: [1.0, 1.0],
            nodata: Some(-9999.0),
            crs: None,
        };
        write_geotiff(&path, &spec, |row0, rows| {
            let start = row0 as usize * width as usize;
            for (i, v) in rows.iter_mut().enumerate() {
                *v = value(start + i);
            }
            Ok(())
        })
        .unwrap();
        let mut decoder = tiff::decoder::Decoder::new(std::io::BufReader::new(
            std::fs::File::open(&path).unwrap(),
        ))
        .unwrap();
        assert_eq!(decoder.dimensions().unwrap(), (width, height));
        let tiff::decoder::DecodingResult::F32(cells) = decoder.read_image().unwrap() else {
            panic!("not float32");
        };
        assert_eq!(cells.len(), (width * height) as usize);
        for (i, c) in cells.iter().enumerate() {
            assert_eq!(c.to_bits(), value(i).to_bits(), "cell {i}");
        }
    }

    #[test]
    fn bigtiff_only_past_four_gib() {
        let spec = |w: u32, h: u32| RasterSpec {
            width: w,
            height: h,
            x_min: 0.0,
            y_max: 0.0,
            cell_size: [1.0, 1.0],
            nodata: None,
            crs: None,
        };
        assert!(!spec(1000, 1000).needs_bigtiff());
        assert!(!spec(30_000, 30_000).needs_bigtiff()); // 3.6 GB
        assert!(spec(40_000, 30_000).needs_bigtiff()); // 4.8 GB
    }
}
