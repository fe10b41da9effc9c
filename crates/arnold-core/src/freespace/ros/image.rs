//! The map image: PGM/PPM (P2, P3, P5, P6) or PNG, refused from its header when too large.

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use crate::error::{Error, Result};

/// A decoded image: `channels` samples per pixel (1 gray, 2 gray + alpha, 3 RGB, 4 RGBA), row 0
/// at the top, each sample in `0..=maxval`.
#[derive(Debug, Clone)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub channels: usize,
    pub maxval: u32,
    pub samples: Vec<u16>,
}

fn check_size(file: &Path, w: u64, h: u64, max_pixels: u128) -> Result<()> {
    if w == 0 || h == 0 {
        return Err(Error::file(
            file,
            "image size",
            format!("{w} x {h} pixels: expected at least one pixel"),
        ));
    }
    if (w as u128) * (h as u128) > max_pixels {
        return Err(Error::TooLarge {
            what: "map pixels",
            requested: (w as u128) * (h as u128),
            limit: max_pixels,
        });
    }
    Ok(())
}

/// Reads a netpbm header token (skipping whitespace and `#` comments).
fn pnm_token(r: &mut impl BufRead, file: &Path, what: &str) -> Result<u64> {
    let mut tok = String::new();
    let mut byte = [0u8; 1];
    loop {
        match r.read(&mut byte) {
            Ok(0) => break,
            Ok(_) => {}
            Err(e) => return Err(Error::io(file, &e)),
        }
        let c = byte[0];
        if c == b'#' && tok.is_empty() {
            let mut skip = Vec::new();
            r.read_until(b'\n', &mut skip)
                .map_err(|e| Error::io(file, &e))?;
            continue;
        }
        if c.is_ascii_whitespace() {
            if tok.is_empty() {
                continue;
            }
            break;
        }
        if !c.is_ascii_digit() || tok.len() > 12 {
            return Err(Error::file(
                file,
                what,
                "expected a decimal number in the header",
            ));
        }
        tok.push(c as char);
    }
    tok.parse()
        .map_err(|_| Error::file(file, what, "missing (truncated header)"))
}

fn read_pnm(file: &Path, mut r: BufReader<File>, magic: u8, max_pixels: u128) -> Result<Image> {
    let w = pnm_token(&mut r, file, "width")?;
    let h = pnm_token(&mut r, file, "height")?;
    check_size(file, w, h, max_pixels)?;
    let maxval = pnm_token(&mut r, file, "maxval")?;
    if !(1..=65535).contains(&maxval) {
        return Err(Error::file(
            file,
            "maxval",
            format!("expected 1..65535, got {maxval}"),
        ));
    }
    let channels = if magic == b'2' || magic == b'5' { 1 } else { 3 };
    let n = (w * h) as usize * channels;
    let mut samples = vec![0u16; n];
    if magic == b'5' || magic == b'6' {
        let wide = maxval > 255;
        let mut buf = vec![0u8; if wide { 2 * n } else { n }];
        r.read_exact(&mut buf).map_err(|e| {
            if e.kind() == std::io::ErrorKind::UnexpectedEof {
                Error::file(
                    file,
                    "pixel data",
                    format!("truncated: expected {} bytes", buf.len()),
                )
            } else {
                Error::io(file, &e)
            }
        })?;
        for (i, s) in samples.iter_mut().enumerate() {
            *s = if wide {
                u16::from_be_bytes([buf[2 * i], buf[2 * i + 1]])
            } else {
                buf[i] as u16
            };
        }
    } else {
        for (i, s) in samples.iter_mut().enumerate() {
            let v = pnm_token(&mut r, file, &format!("pixel {i}")).map_err(|_| {
                Error::file(
                    file,
                    "pixel data",
                    format!("truncated or malformed at sample {i} of {n}"),
                )
            })?;
            *s = v.min(65535) as u16;
        }
    }
    if let Some(i) = samples.iter().position(|&s| s as u64 > maxval) {
        return Err(Error::file(
            file,
            "pixel data",
            format!("sample {i} = {} exceeds maxval {maxval}", samples[i]),
        ));
    }
    Ok(Image {
        width: w as usize,
        height: h as usize,
        channels,
        maxval: maxval as u32,
        samples,
    })
}

fn read_png(file: &Path, r: BufReader<File>, max_pixels: u128) -> Result<Image> {
    let bad = |e: png::DecodingError| match e {
        png::DecodingError::IoError(e) if e.kind() != std::io::ErrorKind::UnexpectedEof => {
            Error::io(file, &e)
        }
        e => Error::file(file, "PNG data", e.to_string()),
    };
    let mut dec = png::Decoder::new(r);
    let info = dec.read_header_info().map_err(bad)?;
    check_size(file, info.width as u64, info.height as u64, max_pixels)?;
    dec.set_transformations(png::Transformations::EXPAND);
    let mut reader = dec.read_info().map_err(bad)?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| Error::file(file, "PNG data", "image too large"))?;
    let mut buf = vec![0u8; size];
    let frame = reader.next_frame(&mut buf).map_err(bad)?;
    let (w, h) = (frame.width as usize, frame.height as usize);
    let channels = match frame.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::Indexed => {
            return Err(Error::file(file, "PNG data", "palette not expanded"))
        }
    };
    let wide = frame.bit_depth == png::BitDepth::Sixteen;
    let maxval = if wide {
        65535
    } else {
        (1u32 << (frame.bit_depth as u8)) - 1
    };
    let n = w * h * channels;
    let mut samples = vec![0u16; n];
    let line = frame.line_size;
    for y in 0..h {
        let row = &buf[y * line..(y + 1) * line];
        for k in 0..w * channels {
            samples[y * w * channels + k] = if wide {
                u16::from_be_bytes([row[2 * k], row[2 * k + 1]])
            } else {
                row[k] as u16
            };
        }
    }
    Ok(Image {
        width: w,
        height: h,
        channels,
        maxval,
        samples,
    })
}

/// Reads a PGM/PPM (P2, P3, P5, P6) or PNG image, recognised by its first bytes; an image of more
/// than `max_pixels` pixels is refused from its header, before the pixels are read.
pub fn read_image(file: &Path, max_pixels: u128) -> Result<Image> {
    let f = File::open(file).map_err(|e| Error::io(file, &e))?;
    if f.metadata().map(|m| m.is_dir()).unwrap_or(false) {
        return Err(Error::file(file, "image", "is a folder, not an image file"));
    }
    let mut r = BufReader::new(f);
    let head = r.fill_buf().map_err(|e| Error::io(file, &e))?;
    if head.starts_with(b"\x89PNG\r\n\x1a\n") {
        return read_png(file, r, max_pixels);
    }
    if head.len() >= 2 && head[0] == b'P' && b"2356".contains(&head[1]) {
        let magic = head[1];
        r.consume(2);
        return read_pnm(file, r, magic, max_pixels);
    }
    Err(Error::file(
        file,
        "image",
        "not a PGM/PPM (P2, P3, P5, P6) or PNG image (unrecognised first bytes)",
    ))
}
