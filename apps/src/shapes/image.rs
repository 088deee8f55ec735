//! Reading segmented images: PNG (8- or 16-bit grey, 8-bit indexed) and TIFF (8- or
//! 16-bit grey or palette, first page) into one raster of pixel values, a stack of
//! slices for 3-D. The kind is told by the file's first bytes, not its name.

use super::Refusal;
use std::io::Read;
use std::path::{Path, PathBuf};

/// Pixel values of an image or a stack of slices, x fastest, then y upwards (the
/// file's last row first), then z (the first slice first).
pub(crate) struct Raster {
    /// Pixels per axis (1 on the axes the image does not have).
    pub size: [usize; 3],
    pub values: Vec<u16>,
}

/// One slice as read: width, height, and values row by row as the file stores them
/// (top row first).
struct Slice {
    width: usize,
    height: usize,
    values: Vec<u16>,
}

/// Reads the slices in order into one raster (one slice in 2-D). A refusal names the
/// file by its place in the list (`files.N`).
pub(crate) fn read_stack(paths: &[PathBuf], dim: usize) -> Result<Raster, Refusal> {
    let mut size = [0, 0, 1];
    let mut values = Vec::new();
    for (n, path) in paths.iter().enumerate() {
        let refuse = |reason: String| Refusal {
            field: format!("files.{n}"),
            reason,
        };
        let slice = read_slice(path).map_err(refuse)?;
        if n == 0 {
            size = [slice.width, slice.height, if dim == 3 { paths.len() } else { 1 }];
        } else if [slice.width, slice.height] != [size[0], size[1]] {
            return Err(refuse(format!(
                "`{}` is {} x {} pixels, the first slice {} x {}",
                path.display(),
                slice.width,
                slice.height,
                size[0],
                size[1]
            )));
        }
        // Rows bottom up: y grows upwards.
        for row in slice.values.chunks(slice.width).rev() {
            values.extend_from_slice(row);
        }
    }
    Ok(Raster { size, values })
}

fn read_slice(path: &Path) -> Result<Slice, String> {
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|mut f| f.read_to_end(&mut bytes))
        .map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    let slice = if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        read_png(&bytes)
    } else if bytes.starts_with(b"II*\0") || bytes.starts_with(b"MM\0*") {
        read_tiff(&bytes)
    } else {
        Err("is neither a PNG nor a TIFF image".into())
    };
    let slice = slice.map_err(|e| format!("`{}`: {e}", path.display()))?;
    if slice.width == 0 || slice.height == 0 {
        return Err(format!("`{}` has no pixels", path.display()));
    }
    Ok(slice)
}

const KINDS: &str = "a segmented image must be 8- or 16-bit grey, or 8-bit indexed (labels)";

fn read_png(bytes: &[u8]) -> Result<Slice, String> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    // Raw samples: a palette image's indices are its labels.
    decoder.set_transformations(png::Transformations::IDENTITY);
    let mut reader = decoder.read_info().map_err(|e| format!("not a readable PNG: {e}"))?;
    let (color, depth) = reader.output_color_type();
    let (width, height) = (reader.info().width as usize, reader.info().height as usize);
    let sixteen = match (color, depth) {
        (png::ColorType::Grayscale, png::BitDepth::Sixteen) => true,
        (png::ColorType::Grayscale | png::ColorType::Indexed, png::BitDepth::Eight) => false,
        _ => return Err(format!("is a {color:?} PNG of {depth:?} bits; {KINDS}")),
    };
    let mut buf = vec![0; reader.output_buffer_size().ok_or("is too large")?];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| format!("not a readable PNG: {e}"))?;
    let mut values = Vec::with_capacity(width * height);
    for row in buf.chunks(info.line_size).take(height) {
        if sixteen {
            values.extend(
                row.chunks_exact(2)
                    .take(width)
                    .map(|b| u16::from_be_bytes([b[0], b[1]])),
            );
        } else {
            values.extend(row.iter().take(width).map(|&b| b as u16));
        }
    }
    Ok(Slice { width, height, values })
}

fn read_tiff(bytes: &[u8]) -> Result<Slice, String> {
    use tiff::decoder::{Decoder, DecodingResult};
    let unreadable = |e: tiff::TiffError| format!("not a readable TIFF: {e}");
    let mut decoder = Decoder::new(std::io::Cursor::new(bytes)).map_err(unreadable)?;
    let (width, height) = decoder.dimensions().map_err(unreadable)?;
    match decoder.colortype().map_err(unreadable)? {
        tiff::ColorType::Gray(8 | 16) | tiff::ColorType::Palette(8) => {}
        other => return Err(format!("is a {other:?} TIFF; {KINDS}")),
    }
    let values = match decoder.read_image().map_err(unreadable)? {
        DecodingResult::U8(v) => v.into_iter().map(u16::from).collect(),
        DecodingResult::U16(v) => v,
        _ => return Err(format!("has samples of another type; {KINDS}")),
    };
    let (width, height) = (width as usize, height as usize);
    if values.len() != width * height {
        return Err(format!(
            "holds {} samples for {width} x {height} pixels; {KINDS}",
            values.len()
        ));
    }
    Ok(Slice { width, height, values })
}
