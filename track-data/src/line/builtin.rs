//! Built-in lines by name (TOML files in `track-data/data/lines/`), and
//! [`load`]: a built-in name, a TOML line file or a survey CSV.

use std::path::Path;

use super::{Line, LineSpec};
use crate::error::{Error, Result};

/// (name, TOML text) of the built-in lines.
pub const BUILTIN: &[(&str, &str)] = &[(
    "beijing-tianjin-like",
    include_str!("../../data/lines/beijing-tianjin-like.toml"),
)];

/// The names of the built-in lines.
pub fn names() -> Vec<&'static str> {
    BUILTIN.iter().map(|(n, _)| *n).collect()
}

/// A built-in line by name, or a `.toml` line file, or a `.csv` survey file
/// (standard rail-centre distance and the default cant limit).
pub fn load(name_or_path: &str) -> Result<Line> {
    if let Some((name, text)) = BUILTIN.iter().find(|(n, _)| *n == name_or_path) {
        let source = format!("built-in line {name:?}");
        return LineSpec::from_toml_str(text, &source)?.build(&source);
    }
    let path = Path::new(name_or_path);
    let is_csv = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    if is_csv {
        return super::survey::read_survey_csv(
            path,
            super::STANDARD_RAIL_CENTRES_M,
            super::DEFAULT_MAX_CANT_M,
        );
    }
    if path
        .extension()
        .is_none_or(|e| !e.eq_ignore_ascii_case("toml"))
    {
        return Err(Error::invalid(
            "line",
            format!("{name_or_path:?}"),
            format!(
                "a built-in line ({}), a .toml line file or a .csv survey file",
                names().join(", ")
            ),
        ));
    }
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    LineSpec::from_toml_str(&text, name_or_path)?.build(name_or_path)
}
