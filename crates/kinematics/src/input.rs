//! Reading input files with bounds: only regular files (a FIFO or a device would block or
//! never end), at most a given size, UTF-8 text with an optional byte-order mark removed.

use crate::{Error, Result};
use std::io::Read;
use std::path::Path;

/// The largest text input (URDF, TOML, CSV) the crates read: 64 MiB.
pub const MAX_TEXT_BYTES: u64 = 64 << 20;

/// Reads the regular file at `path` as UTF-8 text of at most `max_bytes` bytes; a leading
/// byte-order mark is dropped.
///
/// # Errors
/// [`Error::Input`] naming the file when it is not a regular file, is larger than
/// `max_bytes` or is not UTF-8; [`Error::Io`] when the operating system refuses.
///
/// # Examples
/// ```
/// let dir = std::env::temp_dir().join("kinematics-input-doc");
/// std::fs::create_dir_all(&dir).unwrap();
/// let file = dir.join("a.csv");
/// std::fs::write(&file, "\u{feff}x,y\n").unwrap();
/// assert_eq!(kinematics::input::read_text(&file, 1024).unwrap(), "x,y\n");
/// assert!(kinematics::input::read_text(&dir, 1024).is_err()); // a folder
/// ```
pub fn read_text(path: &Path, max_bytes: u64) -> Result<String> {
    let bytes = read_bytes(path, max_bytes)?;
    let text = String::from_utf8(bytes).map_err(|e| Error::Input {
        path: path.to_path_buf(),
        reason: format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ),
    })?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

/// Reads the regular file at `path`, at most `max_bytes` bytes (see [`read_text`]).
pub fn read_bytes(path: &Path, max_bytes: u64) -> Result<Vec<u8>> {
    let io = |source: std::io::Error| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(Error::Input {
            path: path.to_path_buf(),
            reason: if meta.is_dir() {
                "is a folder, not a file".into()
            } else {
                "is not a regular file (a device, pipe or socket)".into()
            },
        });
    }
    let too_large = || Error::Input {
        path: path.to_path_buf(),
        reason: format!("larger than the limit of {max_bytes} bytes"),
    };
    if meta.len() > max_bytes {
        return Err(too_large());
    }
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    // Bounded even if the file grows while it is read.
    file.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_large());
    }
    Ok(bytes)
}

#[cfg(feature = "serde")]
/// Deserialises exactly `N` numbers: a list with more or fewer is an error (a TOML list of
/// three under a two-value key would otherwise be cut short silently).
///
/// Use with `#[serde(deserialize_with = "kinematics::input::exact_array")]`.
pub fn exact_array<'de, D, const N: usize>(d: D) -> std::result::Result<[f64; N], D::Error>
where
    D: serde::Deserializer<'de>,
{
    use serde::de::Error as _;
    let v: Vec<f64> = serde::Deserialize::deserialize(d)?;
    let len = v.len();
    v.try_into()
        .map_err(|_| D::Error::custom(format!("expected a list of {N} numbers, got {len}")))
}

#[cfg(feature = "serde")]
/// [`exact_array`] for an optional field (`None` when the key is absent; needs
/// `#[serde(default)]`).
pub fn exact_array_opt<'de, D, const N: usize>(
    d: D,
) -> std::result::Result<Option<[f64; N]>, D::Error>
where
    D: serde::Deserializer<'de>,
{
    exact_array(d).map(Some)
}

#[cfg(feature = "presets")]
/// A TOML parse error of `text` as one line: `line L, column C: message` (the parser's own
/// text spans several lines with a drawing of the place).
pub fn toml_error(e: &toml::de::Error, text: &str) -> String {
    match e.span() {
        Some(span) => {
            let upto = &text[..span.start.min(text.len())];
            let line = upto.matches('\n').count() + 1;
            let column = upto.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            format!("line {line}, column {column}: {}", e.message().trim())
        }
        None => e.message().trim().to_string(),
    }
}
