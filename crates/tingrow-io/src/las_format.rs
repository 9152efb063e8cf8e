//! LAS and LAZ through the `las` crate (with LASzip via `laz`): streaming reads in chunks,
//! class filtering while reading, CRS from the WKT or GeoTIFF records, and a guard around the
//! decoder. The `las`/`laz` decoders have panicked or silently returned garbage on corrupt
//! chunks, so decoding runs under `catch_unwind` and every point is checked against the
//! header's bounding box and the total against the header's point count.

use std::fs::File;
use std::io::{BufReader, Write};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use las::{
    Builder, LazParallelism, PointDataBuilder, Reader, ReaderOptions, Transform, Vector, Version,
    Writer,
};
use tingrow::Control;

use crate::crs::Crs;
use crate::error::{IoError, IoErrorKind, Location};
use crate::output::{write_err, PendingFile};
use crate::points::{cancelled, PointCloud, ReadOptions};

const CHUNK: u64 = 262_144;

pub(crate) fn read(
    path: &Path,
    options: &ReadOptions,
    control: &dyn Control,
) -> Result<PointCloud, IoError> {
    let guarded = || catch_unwind(AssertUnwindSafe(|| read_guarded(path, options, control)));
    // LAZ chunks decode on the rayon pool the reader runs in: a pool of `threads` for a fixed
    // count, the global one (all cores) for 0.
    let outcome = match options.threads {
        0 | 1 => guarded(),
        n => match rayon::ThreadPoolBuilder::new().num_threads(n).build() {
            Ok(pool) => pool.install(guarded),
            Err(_) => guarded(), // no threads to be had: decode on this one
        },
    };
    match outcome {
        Ok(result) => result,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown failure".to_string());
            Err(IoError::new(
                IoErrorKind::Corrupt,
                path,
                format!("the LAS/LAZ decoder failed on corrupt data ({msg})"),
            ))
        }
    }
}

fn las_error(path: &Path, err: las::Error) -> IoError {
    match err {
        las::Error::Io(e) => IoError::from_io(path, e),
        las::Error::InvalidFileSignature(sig) => IoError::new(
            IoErrorKind::Corrupt,
            path,
            format!(
                "not a LAS file (signature {:?}, expected \"LASF\")",
                String::from_utf8_lossy(&sig)
            ),
        ),
        las::Error::LasZipError(e) => {
            let text = e.to_string();
            let lower = text.to_ascii_lowercase();
            if lower.contains("fill whole buffer")
                || lower.contains("eof")
                || lower.contains("end of file")
            {
                IoError::new(
                    IoErrorKind::Truncated,
                    path,
                    "the file ends early: the compressed point data is cut off",
                )
            } else {
                IoError::new(
                    IoErrorKind::Corrupt,
                    path,
                    format!("LAZ decoding failed: {text}"),
                )
            }
        }
        other => IoError::new(
            IoErrorKind::Corrupt,
            path,
            format!("invalid LAS data: {other}"),
        ),
    }
}

fn read_guarded(
    path: &Path,
    options: &ReadOptions,
    control: &dyn Control,
) -> Result<PointCloud, IoError> {
    let file = File::open(path).map_err(|e| IoError::from_io(path, e))?;
    let file_len = file.metadata().map(|m| m.len()).unwrap_or(0);
    let open = |file: File, parallel: bool| {
        let laz = if parallel {
            LazParallelism::Yes
        } else {
            LazParallelism::No
        };
        Reader::with_options(
            BufReader::with_capacity(1 << 20, file),
            ReaderOptions::default().with_laz_parallelism(laz),
        )
    };
    let mut reader = match open(file, options.threads != 1) {
        Ok(reader) => reader,
        // The parallel decompressor needs the chunk table; without one, decode on one thread
        // (and report that reader's error, if any).
        Err(_) if options.threads != 1 => {
            let file = File::open(path).map_err(|e| IoError::from_io(path, e))?;
            open(file, false).map_err(|e| las_error(path, e))?
        }
        Err(e) => return Err(las_error(path, e)),
    };
    let header = reader.header().clone();
    let announced = header.number_of_points();
    let format = *header.point_format();
    let record_len = u64::from(format.len()).max(1);
    // A corrupt header can announce billions of points; never reserve more than the file can hold.
    let plausible = if format.is_compressed {
        file_len.saturating_mul(4)
    } else {
        file_len / record_len
    };
    if !format.is_compressed && announced > plausible + 1 {
        return Err(IoError::new(
            IoErrorKind::Truncated,
            path,
            format!(
                "the header announces {announced} points but the file can hold at most {plausible}"
            ),
        ));
    }
    let capacity = announced.min(plausible).min(1 << 32) as usize;

    let keep_class: Option<[bool; 256]> = options.classes.as_ref().map(|cs| {
        let mut k = [false; 256];
        for &c in cs {
            k[c as usize] = true;
        }
        k
    });
    let want_capacity = if keep_class.is_some() {
        capacity / 4
    } else {
        capacity
    };
    let mut cloud = PointCloud {
        xy: Vec::with_capacity(want_capacity),
        z: Vec::with_capacity(want_capacity),
        has_z: true,
        classification: Some(Vec::with_capacity(want_capacity)),
        intensity: Some(Vec::with_capacity(want_capacity)),
        crs: crs_of(&header),
        ..PointCloud::default()
    };
    cloud.source.las_version = Some(format!(
        "{}.{}",
        header.version().major,
        header.version().minor
    ));
    cloud.source.las_point_format = format.to_u8().ok();

    let bounds = header.bounds();
    let t = header.transforms();
    // Writers round the bounds to the scale; one scale step of slack on each side.
    let tol = [
        t.x.scale.abs() * 1.01 + 1e-9,
        t.y.scale.abs() * 1.01 + 1e-9,
        t.z.scale.abs() * 1.01 + 1e-9,
    ];
    let bounds_unset =
        bounds.min.x == 0.0 && bounds.max.x == 0.0 && bounds.min.y == 0.0 && bounds.max.y == 0.0;
    let check_bounds = options.check_header && !bounds_unset && announced > 0;

    let mut pd = PointDataBuilder::new().for_header(&header).build();
    let mut done: u64 = 0;
    while done < announced {
        let n = reader
            .fill_points(CHUNK.min(announced - done), &mut pd)
            .map_err(|e| las_error(path, e).at(Location::Point(done)))?;
        if n == 0 {
            break;
        }
        let xs = pd.x();
        let ys = pd.y();
        let zs = pd.z();
        let classes = pd.classification();
        let intens = pd.intensity();
        for (i, ((((x, y), z), c), it)) in xs.zip(ys).zip(zs).zip(classes).zip(intens).enumerate() {
            if check_bounds
                && (x < bounds.min.x - tol[0]
                    || x > bounds.max.x + tol[0]
                    || y < bounds.min.y - tol[1]
                    || y > bounds.max.y + tol[1]
                    || z < bounds.min.z - tol[2]
                    || z > bounds.max.z + tol[2])
            {
                return Err(IoError::new(
                    IoErrorKind::Corrupt,
                    path,
                    format!(
                        "({x}, {y}, {z}) lies outside the header's bounding box ({}, {}, {} to {}, {}, {}): corrupt data",
                        bounds.min.x, bounds.min.y, bounds.min.z, bounds.max.x, bounds.max.y, bounds.max.z
                    ),
                )
                .at(Location::Point(done + i as u64)));
            }
            if let Some(k) = &keep_class {
                if !k[c as usize] {
                    cloud.source.filtered_out += 1;
                    continue;
                }
            }
            cloud.xy.push([x, y]);
            cloud.z.push(z);
            cloud.classification.as_mut().expect("set above").push(c);
            cloud.intensity.as_mut().expect("set above").push(it);
        }
        done += n;
        if !control.keep_going(done, announced) {
            return Err(cancelled(path));
        }
    }
    if options.check_header && done < announced {
        return Err(IoError::new(
            IoErrorKind::Truncated,
            path,
            format!("the header announces {announced} points but only {done} could be read"),
        ));
    }
    cloud.source.points_in_file = done;
    cloud.xy.shrink_to_fit();
    cloud.z.shrink_to_fit();
    Ok(cloud)
}

fn crs_of(header: &las::Header) -> Option<Crs> {
    if let Some(bytes) = header.get_wkt_crs_bytes() {
        let text = String::from_utf8_lossy(bytes);
        if !text.trim_matches(char::from(0)).trim().is_empty() {
            return Some(Crs::from_wkt(&text));
        }
    }
    if let Ok(Some(geotiff)) = header.get_geotiff_crs() {
        let horizontal = geotiff
            .get_projected_crs_geo_key_value()
            .or_else(|| geotiff.get_geodetic_crs_geo_key_value());
        if let Some(code) = horizontal.filter(|&c| c > 0 && c != 32767) {
            return Some(Crs::from_epsg(u32::from(code)));
        }
    }
    None
}

/// Writes LAS 1.4 point format 6 (LAZ when `compress`), coordinates quantised to `scale`.
pub(crate) fn write(
    path: &Path,
    cloud: &PointCloud,
    compress: bool,
    scale: f64,
) -> Result<(), IoError> {
    let pending = PendingFile::create(path)?;
    let file = pending.file()?;
    let [xmin, ymin, _, _] = cloud.bbox();
    let [zmin, _] = cloud.z_range();
    let offset = |v: f64| {
        if v.is_finite() {
            (v / 1000.0).floor() * 1000.0
        } else {
            0.0
        }
    };
    // x and y: a round offset near the data (as PDAL and LAStools do); z: 0 whenever the values
    // fit, so that z = Z * scale exactly.
    let [_, zmax] = cloud.z_range();
    let fits = |v: f64| (v / scale).abs() < 2.0e9;
    let z_offset = if fits(zmin) && fits(zmax) {
        0.0
    } else {
        offset(zmin)
    };
    let mut builder = Builder::from(Version::new(1, 4));
    builder.point_format = las::point::Format::new(6).map_err(|e| las_error(path, e))?;
    builder.point_format.is_compressed = compress;
    builder.generating_software = format!("tingrow {}", env!("CARGO_PKG_VERSION"));
    builder.transforms = Vector {
        x: Transform {
            scale,
            offset: offset(xmin),
        },
        y: Transform {
            scale,
            offset: offset(ymin),
        },
        z: Transform {
            scale,
            offset: z_offset,
        },
    };
    if let Some(wkt) = cloud.crs.as_ref().and_then(|c| c.wkt.clone()) {
        builder.vlrs.push(las::Vlr {
            user_id: "LASF_Projection".to_string(),
            record_id: 2112,
            description: "OGC WKT".to_string(),
            data: wkt.into_bytes(),
        });
        builder.has_wkt_crs = true;
    }
    let header = builder.into_header().map_err(|e| las_error(path, e))?;
    let mut writer = Writer::new(std::io::BufWriter::with_capacity(1 << 20, file), header)
        .map_err(|e| las_error(path, e))?;
    for i in 0..cloud.len() {
        let [x, y] = cloud.xy[i];
        let mut point = las::Point {
            x,
            y,
            z: cloud.z[i],
            return_number: 1,
            number_of_returns: 1,
            gps_time: Some(0.0),
            ..las::Point::default()
        };
        if let Some(c) = &cloud.classification {
            point.classification =
                las::point::Classification::new(c[i]).map_err(|e| las_error(path, e))?;
        }
        if let Some(v) = &cloud.intensity {
            point.intensity = v[i];
        }
        writer
            .write_point(point)
            .map_err(|e| las_error(path, e).at(Location::Point(i as u64)))?;
    }
    let mut inner = writer.into_inner().map_err(|e| las_error(path, e))?;
    inner.flush().map_err(write_err(path))?;
    drop(inner);
    pending.commit()
}

/// The header's point count and bounding box `[xmin, ymin, xmax, ymax]`, without decoding a
/// point; `None` when the header leaves the bounds unset (all zero).
pub(crate) fn header_extent(path: &Path) -> Result<Option<(u64, [f64; 4])>, IoError> {
    let guarded = catch_unwind(AssertUnwindSafe(|| -> Result<_, IoError> {
        let file = File::open(path).map_err(|e| IoError::from_io(path, e))?;
        let reader = Reader::new(BufReader::new(file)).map_err(|e| las_error(path, e))?;
        let header = reader.header();
        let b = header.bounds();
        if b.min.x == 0.0 && b.max.x == 0.0 && b.min.y == 0.0 && b.max.y == 0.0 {
            return Ok(None);
        }
        Ok(Some((
            header.number_of_points(),
            [b.min.x, b.min.y, b.max.x, b.max.y],
        )))
    }));
    guarded.unwrap_or_else(|_| {
        Err(IoError::new(
            IoErrorKind::Corrupt,
            path,
            "the LAS header cannot be decoded",
        ))
    })
}
