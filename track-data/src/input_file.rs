//! Reading an input file with a cap on its size, so that `/dev/zero`, a FIFO
//! or a mistyped huge file ends in an error instead of an endless read or an
//! exhausted memory.
//!
//! The caps: [`MAX_TOML_BYTES`] = 64 MiB for parameter files (scenario,
//! vehicle, track parameters, sweep; the largest built-in file is a few kB) and
//! [`MAX_CSV_BYTES`] = 2 GiB for tables (a measured track of 1000 km at
//! 0.25 m spacing is ≈ 250 MB of CSV).

use std::io::Read;
use std::path::Path;

/// Largest parameter (TOML) file, bytes.
pub const MAX_TOML_BYTES: u64 = 64 << 20;
/// Largest table (CSV) file, bytes.
pub const MAX_CSV_BYTES: u64 = 2 << 30;

/// The text of `path`, at most `max_bytes` long; a longer file is an
/// `InvalidData` error stating the cap, a non-UTF-8 file one saying so.
pub fn read_text_capped(path: &Path, max_bytes: u64) -> std::io::Result<String> {
    let f = std::fs::File::open(path)?;
    let mut buf = Vec::new();
    f.take(max_bytes.saturating_add(1)).read_to_end(&mut buf)?;
    if buf.len() as u64 > max_bytes {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "larger than {} MiB, the limit for this kind of file",
                max_bytes >> 20
            ),
        ));
    }
    String::from_utf8(buf).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text ({e})"),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_endless_file_is_refused_at_the_cap() {
        let e = read_text_capped(Path::new("/dev/zero"), 1 << 20).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::InvalidData);
        assert!(e.to_string().contains("1 MiB"), "{e}");
    }

    #[test]
    fn a_small_file_is_read_whole() {
        let dir = std::env::temp_dir().join(format!("railtwin-input-file-{}", std::process::id()));
        std::fs::write(&dir, "a = 1\n").unwrap();
        assert_eq!(read_text_capped(&dir, 6).unwrap(), "a = 1\n");
        assert!(read_text_capped(&dir, 5).is_err());
        std::fs::remove_file(&dir).unwrap();
    }
}
