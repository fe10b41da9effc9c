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
//!
//! [`yaml`] reads the metadata, [`image`] the image; this module turns them into occupancy.

mod image;
mod yaml;

use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

use super::{FREE, OCCUPIED, UNKNOWN};
use crate::error::{Error, Result};
pub use image::{read_image, Image};
pub use yaml::parse_yaml;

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
mod tests;
