//! ROS `map_server` maps: the YAML metadata and the image (PGM/PPM P2, P3, P5, P6, or PNG),
//! turned into `nav_msgs/OccupancyGrid` values by the rules of nav2_map_server's `map_io.cpp`:
//! shade = mean of the channels (in trinary mode with an alpha channel, the alpha too) on
//! [0, 1]; occ = negate ? shade : 1 − shade; trinary: occ > occupied_thresh → 100,
//! occ < free_thresh → 0, else −1; scale: a pixel not fully opaque → −1, then as trinary but
//! between the thresholds `rint(100 (occ − free) / (occupied − free))`; raw: `round(255 shade)`
//! if at most 100, else −1. Image row 0 is the top of the map.
//!
//! The YAML is read by a strict parser of the subset map files use (`key: value`, flow or block
//! lists of scalars, comments); anchors, tags, block scalars and nested mappings are refused, so
//! no object is ever constructed from a tag.

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

use super::{FREE, OCCUPIED, UNKNOWN};
use crate::error::{Error, Result};

/// How image values become occupancy values (`mode` in the YAML).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapMode {
    Trinary,
    Scale,
    Raw,
}

impl MapMode {
    pub fn as_str(self) -> &'static str {
        match self {
            MapMode::Trinary => "trinary",
            MapMode::Scale => "scale",
            MapMode::Raw => "raw",
        }
    }
}

/// The metadata of a map YAML file.
#[derive(Debug, Clone, PartialEq)]
pub struct MapYaml {
    /// The image path, resolved against the YAML file's folder when relative.
    pub image: PathBuf,
    pub resolution: f64,
    /// `[x, y, yaw]`: the pose of the lower-left pixel in the map frame.
    pub origin: [f64; 3],
    pub negate: bool,
    pub occupied_thresh: f64,
    pub free_thresh: f64,
    pub mode: MapMode,
}

/// A parsed YAML value of the subset: a scalar or a list of scalars.
#[derive(Debug, Clone, PartialEq)]
enum Value {
    Scalar(String),
    List(Vec<String>),
}

fn unquote(s: &str, file: &Path, key: &str) -> Result<String> {
    let bad = |why: &str| Error::file(file, key, why.to_string());
    if let Some(rest) = s.strip_prefix('\'') {
        let inner = rest
            .strip_suffix('\'')
            .ok_or_else(|| bad("unterminated single-quoted string"))?;
        return Ok(inner.replace("''", "'"));
    }
    if let Some(rest) = s.strip_prefix('"') {
        let inner = rest
            .strip_suffix('"')
            .ok_or_else(|| bad("unterminated double-quoted string"))?;
        let mut out = String::new();
        let mut chars = inner.chars();
        while let Some(c) = chars.next() {
            if c == '\\' {
                match chars.next() {
                    Some('\\') => out.push('\\'),
                    Some('"') => out.push('"'),
                    Some('/') => out.push('/'),
                    _ => return Err(bad("unsupported escape in a double-quoted string")),
                }
            } else {
                out.push(c);
            }
        }
        return Ok(out);
    }
    if let Some(c) = s.chars().next() {
        if "&*!|>{%@`".contains(c) {
            return Err(bad(
                "unsupported YAML (anchors, aliases, tags, block scalars and mappings are not read)",
            ));
        }
    }
    Ok(s.to_string())
}

/// Strips a trailing ` # comment` outside quotes.
fn strip_comment(line: &str) -> &str {
    let (mut single, mut double) = (false, false);
    let bytes = line.as_bytes();
    for (i, &b) in bytes.iter().enumerate() {
        match b {
            b'\'' if !double => single = !single,
            b'"' if !single => double = !double,
            b'#' if !single
                && !double
                && (i == 0 || bytes[i - 1] == b' ' || bytes[i - 1] == b'\t') =>
            {
                return &line[..i];
            }
            _ => {}
        }
    }
    line
}

fn split_flow(inner: &str, file: &Path, key: &str) -> Result<Vec<String>> {
    if inner.trim().is_empty() {
        return Ok(Vec::new());
    }
    inner
        .split(',')
        .map(|item| {
            let t = item.trim();
            if t.is_empty() || t.contains('[') || t.contains(']') {
                return Err(Error::file(file, key, "malformed list"));
            }
            unquote(t, file, key)
        })
        .collect()
}

/// Parses the `key: value` subset.
fn parse_subset(text: &str, file: &Path) -> Result<Vec<(String, Value)>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut out: Vec<(String, Value)> = Vec::new();
    let mut open_list: Option<usize> = None;
    let mut started = false;
    for (n, raw) in text.lines().enumerate() {
        let line_no = n + 1;
        let line = strip_comment(raw).trim_end();
        if line.trim().is_empty() {
            continue;
        }
        let field = format!("line {line_no}");
        if line.contains('\t') && line.trim_start() != line && line.starts_with('\t') {
            return Err(Error::file(
                file,
                &field,
                "tabs are not allowed for indentation",
            ));
        }
        if !started && line == "---" {
            started = true;
            continue;
        }
        started = true;
        if line == "..." {
            break;
        }
        if line.starts_with(' ') {
            let item = line.trim_start();
            let (Some(idx), Some(rest)) = (open_list, item.strip_prefix('-')) else {
                return Err(Error::file(
                    file,
                    &field,
                    "unexpected indentation (only lists of scalars may be indented)",
                ));
            };
            let key = out[idx].0.clone();
            let v = unquote(rest.trim(), file, &key)?;
            match &mut out[idx].1 {
                Value::List(items) => items.push(v),
                Value::Scalar(_) => out[idx].1 = Value::List(vec![v]),
            }
            continue;
        }
        let Some((key, value)) = line.split_once(':') else {
            return Err(Error::file(
                file,
                &field,
                format!("expected 'key: value', got {line:?}"),
            ));
        };
        let key = key.trim();
        if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(Error::file(file, &field, format!("invalid key {key:?}")));
        }
        if out.iter().any(|(k, _)| k == key) {
            return Err(Error::file(file, key, "given twice"));
        }
        let value = value.trim();
        open_list = None;
        let v = if value.is_empty() {
            open_list = Some(out.len());
            Value::Scalar(String::new())
        } else if let Some(inner) = value.strip_prefix('[') {
            let inner = inner
                .strip_suffix(']')
                .ok_or_else(|| Error::file(file, key, "unterminated list"))?;
            Value::List(split_flow(inner, file, key)?)
        } else {
            Value::Scalar(unquote(value, file, key)?)
        };
        out.push((key.to_string(), v));
    }
    Ok(out)
}

/// A YAML number (`1`, `-0.5`, `.5`, `1e-3`; `.inf` and `.nan` are refused as not finite).
fn number(s: &str) -> Option<f64> {
    let t = s.strip_prefix(['+', '-']).unwrap_or(s);
    let ok = !t.is_empty()
        && t.chars().all(|c| c.is_ascii_digit() || "eE+-.".contains(c))
        && t.chars()
            .next()
            .is_some_and(|c| c.is_ascii_digit() || c == '.');
    if !ok {
        return None;
    }
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}

fn integer(s: &str) -> Option<i64> {
    let t = s.strip_prefix(['+', '-']).unwrap_or(s);
    (!t.is_empty() && t.chars().all(|c| c.is_ascii_digit()))
        .then(|| s.parse::<i64>().ok())
        .flatten()
}

fn boolean(s: &str) -> Option<bool> {
    match s {
        "true" | "True" | "TRUE" | "yes" | "Yes" | "YES" | "on" | "On" | "ON" | "y" | "Y" => {
            Some(true)
        }
        "false" | "False" | "FALSE" | "no" | "No" | "NO" | "off" | "Off" | "OFF" | "n" | "N" => {
            Some(false)
        }
        _ => None,
    }
}

/// Parses a map YAML text; `file` names it in errors and anchors a relative `image`.
pub fn parse_yaml(text: &str, file: &Path) -> Result<MapYaml> {
    let fields = parse_subset(text, file)?;
    let get = |key: &str| fields.iter().find(|(k, _)| k == key).map(|(_, v)| v);
    let scalar = |key: &str| -> Result<&str> {
        match get(key) {
            None => Err(Error::file(file, key, "missing")),
            Some(Value::Scalar(s)) if !s.is_empty() => Ok(s.as_str()),
            Some(Value::Scalar(_)) => Err(Error::file(file, key, "empty")),
            Some(Value::List(_)) => Err(Error::file(file, key, "expected a scalar, got a list")),
        }
    };
    let num = |key: &str| -> Result<f64> {
        let s = scalar(key)?;
        number(s)
            .ok_or_else(|| Error::file(file, key, format!("expected a finite number, got {s:?}")))
    };
    let image = scalar("image")?;
    let resolution = num("resolution")?;
    if resolution <= 0.0 {
        return Err(Error::file(
            file,
            "resolution",
            format!("expected a number > 0, got {resolution}"),
        ));
    }
    let origin = match get("origin") {
        None => return Err(Error::file(file, "origin", "missing")),
        Some(Value::Scalar(s)) => {
            return Err(Error::file(
                file,
                "origin",
                format!("expected a list [x, y, yaw], got {s:?}"),
            ))
        }
        Some(Value::List(items)) => {
            if items.len() != 3 {
                return Err(Error::file(
                    file,
                    "origin",
                    format!("expected 3 elements [x, y, yaw], got {}", items.len()),
                ));
            }
            let mut o = [0.0; 3];
            for (k, s) in items.iter().enumerate() {
                o[k] = number(s).ok_or_else(|| {
                    Error::file(
                        file,
                        &format!("origin[{k}]"),
                        format!("expected a finite number, got {s:?}"),
                    )
                })?;
            }
            o
        }
    };
    let free_thresh = num("free_thresh")?;
    let occupied_thresh = num("occupied_thresh")?;
    for (key, v) in [
        ("free_thresh", free_thresh),
        ("occupied_thresh", occupied_thresh),
    ] {
        if !(0.0..=1.0).contains(&v) {
            return Err(Error::file(
                file,
                key,
                format!("expected a number in [0, 1], got {v}"),
            ));
        }
    }
    if free_thresh >= occupied_thresh {
        return Err(Error::file(
            file,
            "free_thresh",
            format!(
                "expected free_thresh < occupied_thresh, got {free_thresh} >= {occupied_thresh}"
            ),
        ));
    }
    let mode = match get("mode") {
        None => MapMode::Trinary,
        Some(_) => match scalar("mode")? {
            "trinary" => MapMode::Trinary,
            "scale" => MapMode::Scale,
            "raw" => MapMode::Raw,
            s => {
                return Err(Error::file(
                    file,
                    "mode",
                    format!("expected trinary, scale or raw, got {s:?}"),
                ))
            }
        },
    };
    let neg = scalar("negate")?;
    let negate = integer(neg)
        .map(|i| i != 0)
        .or_else(|| boolean(neg))
        .ok_or_else(|| {
            Error::file(
                file,
                "negate",
                format!("expected 0, 1, true or false, got {neg:?}"),
            )
        })?;
    let folder = file.parent().unwrap_or(Path::new(""));
    let img = PathBuf::from(image);
    let image = if img.is_absolute() {
        img
    } else {
        folder.join(img)
    };
    Ok(MapYaml {
        image,
        resolution,
        origin,
        negate,
        occupied_thresh,
        free_thresh,
        mode,
    })
}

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

/// The `OccupancyGrid` value of each pixel by the map_server rules (module docs), row-major with
/// row 0 at the *bottom* (the image flipped).
pub fn occupancy(img: &Image, meta: &MapYaml) -> Vec<i8> {
    let (w, h, c) = (img.width, img.height, img.channels);
    let max = img.maxval as f64;
    let has_alpha = c == 2 || c == 4;
    let mut data = vec![0i8; w * h];
    for y in 0..h {
        for x in 0..w {
            let px = &img.samples[(y * w + x) * c..(y * w + x + 1) * c];
            let (rgb, alpha) = match c {
                1 => ([px[0]; 3], None),
                2 => ([px[0]; 3], Some(px[1])),
                3 => ([px[0], px[1], px[2]], None),
                _ => ([px[0], px[1], px[2]], Some(px[3])),
            };
            let mut sum: f64 = rgb.iter().map(|&v| v as f64).sum();
            let mut count = 3.0;
            if meta.mode == MapMode::Trinary {
                if let Some(a) = alpha {
                    sum += a as f64;
                    count = 4.0;
                }
            }
            let shade = sum / count / max;
            let occ = if meta.negate { shade } else { 1.0 - shade };
            let v: i8 = match meta.mode {
                MapMode::Trinary => {
                    if meta.occupied_thresh < occ {
                        100
                    } else if occ < meta.free_thresh {
                        0
                    } else {
                        -1
                    }
                }
                MapMode::Scale => {
                    if has_alpha && alpha != Some(img.maxval as u16) {
                        -1
                    } else if meta.occupied_thresh < occ {
                        100
                    } else if occ < meta.free_thresh {
                        0
                    } else {
                        let q = (occ - meta.free_thresh)
                            / (meta.occupied_thresh - meta.free_thresh)
                            * 100.0;
                        q.round_ties_even() as i8
                    }
                }
                MapMode::Raw => {
                    let p = (shade * 255.0).round();
                    if (0.0..=100.0).contains(&p) {
                        p as i8
                    } else {
                        -1
                    }
                }
            };
            let _ = has_alpha;
            data[(h - y - 1) * w + x] = v;
        }
    }
    data
}

/// Pixel classes of `OccupancyGrid` values: 0 → free, 100 → occupied, anything else (−1 and the
/// intermediate 1..99 of scale and raw modes) → unknown.
pub fn classes(data: &[i8]) -> Vec<u8> {
    data.iter()
        .map(|&v| match v {
            0 => FREE,
            100 => OCCUPIED,
            _ => UNKNOWN,
        })
        .collect()
}

/// A loaded map: its metadata and its `OccupancyGrid` values (row 0 at the bottom).
#[derive(Debug, Clone)]
pub struct RosMap {
    pub meta: MapYaml,
    pub width: usize,
    pub height: usize,
    pub data: Vec<i8>,
}

/// Loads a map YAML and its image. A non-zero yaw is refused (the free space is kept axis-aligned
/// with the map frame); rotate the image instead.
pub fn load(yaml: &Path, max_pixels: u128) -> Result<RosMap> {
    let mut text = String::new();
    let f = File::open(yaml).map_err(|e| Error::io(yaml, &e))?;
    // A map YAML is a few hundred bytes; refuse anything large before reading it.
    let len = f.metadata().map(|m| m.len()).unwrap_or(0);
    if len > 1 << 20 {
        return Err(Error::file(
            yaml,
            "size",
            format!("{len} bytes: a map YAML is expected to be under 1 MiB"),
        ));
    }
    f.take(1 << 20)
        .read_to_string(&mut text)
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::InvalidData => Error::file(yaml, "text", "not UTF-8 text"),
            _ => Error::io(yaml, &e),
        })?;
    let meta = parse_yaml(&text, yaml)?;
    if meta.origin[2] != 0.0 {
        return Err(Error::file(
            yaml,
            "origin[2]",
            format!(
                "yaw = {} is not supported: expected 0 (rotate the map image so that its rows run along the map frame's x axis)",
                meta.origin[2]
            ),
        ));
    }
    let img = read_image(&meta.image, max_pixels)?;
    let data = occupancy(&img, &meta);
    Ok(RosMap {
        width: img.width,
        height: img.height,
        data,
        meta,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn meta(mode: MapMode, negate: bool) -> MapYaml {
        MapYaml {
            image: PathBuf::from("x.pgm"),
            resolution: 0.05,
            origin: [0.0; 3],
            negate,
            occupied_thresh: 0.65,
            free_thresh: 0.196,
            mode,
        }
    }

    #[test]
    fn yaml_subset_reads_map_server_files() {
        let f = Path::new("/maps/m.yaml");
        let text = "image: map.pgm  # the image\nresolution: 0.050000\norigin: [-15.0, -15.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
        let m = parse_yaml(text, f).unwrap();
        assert_eq!(m.image, PathBuf::from("/maps/map.pgm"));
        assert_eq!(m.origin, [-15.0, -15.0, 0.0]);
        assert_eq!(m.mode, MapMode::Trinary);
        assert!(!m.negate);
        let block = "---\nimage: '/abs/m.png'\nresolution: 1\norigin:\n  - 1\n  - 2\n  - 0\nnegate: true\noccupied_thresh: 0.6\nfree_thresh: 0.1\nmode: scale\n";
        let m = parse_yaml(block, f).unwrap();
        assert_eq!(m.image, PathBuf::from("/abs/m.png"));
        assert_eq!(m.origin, [1.0, 2.0, 0.0]);
        assert!(m.negate);
        assert_eq!(m.mode, MapMode::Scale);
    }

    #[test]
    fn yaml_errors_name_the_field() {
        let f = Path::new("m.yaml");
        let good = "image: a.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
        let cases = [
            ("resolution: 0.05\n", "resolution: -1\n", "resolution"),
            ("resolution: 0.05\n", "resolution: abc\n", "resolution"),
            ("resolution: 0.05\n", "resolution: .nan\n", "resolution"),
            ("origin: [0, 0, 0]\n", "origin: [0, 0]\n", "origin"),
            ("origin: [0, 0, 0]\n", "origin: [0, x, 0]\n", "origin[1]"),
            ("free_thresh: 0.196\n", "free_thresh: 0.7\n", "free_thresh"),
            ("free_thresh: 0.196\n", "free_thresh: -0.1\n", "free_thresh"),
            (
                "occupied_thresh: 0.65\n",
                "occupied_thresh: 1.5\n",
                "occupied_thresh",
            ),
            ("negate: 0\n", "negate: maybe\n", "negate"),
            ("negate: 0\n", "", "negate"),
            (
                "image: a.pgm\n",
                "image: !!python/object:os.system x\n",
                "image",
            ),
            ("image: a.pgm\n", "image: &a x\n", "image"),
            ("image: a.pgm\n", "image: a.pgm\nimage: b.pgm\n", "image"),
        ];
        for (from, to, field) in cases {
            let text = good.replace(from, to);
            match parse_yaml(&text, f) {
                Err(Error::InvalidFile {
                    field: got, file, ..
                }) => {
                    assert_eq!(got, field, "{to:?}");
                    assert_eq!(file, "m.yaml");
                }
                other => panic!("{to:?}: {other:?}"),
            }
        }
        let mode = format!("{good}mode: fancy\n");
        assert!(
            matches!(parse_yaml(&mode, f), Err(Error::InvalidFile { field, .. }) if field == "mode")
        );
    }

    fn gray(values: &[u16], maxval: u32, alpha: Option<&[u16]>) -> Image {
        let mut samples = Vec::new();
        for (i, &v) in values.iter().enumerate() {
            samples.push(v);
            if let Some(a) = alpha {
                samples.push(a[i]);
            }
        }
        Image {
            width: values.len(),
            height: 1,
            channels: if alpha.is_some() { 2 } else { 1 },
            maxval,
            samples,
        }
    }

    #[test]
    fn trinary_thresholds_and_negate() {
        // occ = 1 - v/255: 254 -> 0.0039 free; 0 -> 1 occupied; 205 -> 0.196 unknown (not <);
        // 206 -> 0.1922 free; 89 -> 0.6510 occupied; 90 -> 0.647 unknown.
        let img = gray(&[254, 0, 205, 206, 89, 90], 255, None);
        assert_eq!(
            occupancy(&img, &meta(MapMode::Trinary, false)),
            vec![0, 100, -1, 0, 100, -1]
        );
        // negate: occ = v/255.
        assert_eq!(
            occupancy(&img, &meta(MapMode::Trinary, true)),
            vec![100, 0, 100, 100, -1, -1]
        );
    }

    #[test]
    fn alpha_counts_in_trinary_and_makes_scale_unknown() {
        // Gray 255 with alpha 0: shade = (3 * 255 + 0) / 4 / 255 = 0.75, occ = 0.25: unknown.
        let img = gray(&[255, 255], 255, Some(&[0, 255]));
        assert_eq!(occupancy(&img, &meta(MapMode::Trinary, false)), vec![-1, 0]);
        assert_eq!(occupancy(&img, &meta(MapMode::Scale, false)), vec![-1, 0]);
    }

    #[test]
    fn scale_and_raw_values() {
        // Scale: occ = 1 - 128/255 = 0.498; (0.498 - 0.196) / (0.65 - 0.196) * 100 = 66.5 -> 67.
        let img = gray(&[128, 0, 255], 255, None);
        let occ: f64 = 1.0 - 128.0 / 255.0;
        let q = ((occ - 0.196) / (0.65 - 0.196) * 100.0).round_ties_even() as i8;
        assert_eq!(
            occupancy(&img, &meta(MapMode::Scale, false)),
            vec![q, 100, 0]
        );
        // Raw: round(255 * shade) if <= 100; negate ignored.
        let img = gray(&[0, 100, 101, 255], 255, None);
        assert_eq!(
            occupancy(&img, &meta(MapMode::Raw, false)),
            vec![0, 100, -1, -1]
        );
        assert_eq!(
            occupancy(&img, &meta(MapMode::Raw, true)),
            vec![0, 100, -1, -1]
        );
    }

    #[test]
    fn rows_are_flipped() {
        let img = Image {
            width: 1,
            height: 2,
            channels: 1,
            maxval: 255,
            samples: vec![0, 255],
        };
        // Image row 0 (top) is occupied: it becomes the last row of the grid.
        assert_eq!(
            occupancy(&img, &meta(MapMode::Trinary, false)),
            vec![0, 100]
        );
    }
}
