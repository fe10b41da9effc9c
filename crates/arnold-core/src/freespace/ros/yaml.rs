//! The strict parser of the YAML subset map files use (`key: value`, flow or block lists of
//! scalars, comments); anchors, tags, block scalars and nested mappings are refused.

use std::path::{Path, PathBuf};

use super::{MapMode, MapYaml};
use crate::error::{Error, Result};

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
