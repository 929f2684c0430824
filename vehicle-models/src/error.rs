//! The error type of this crate: every failure names the vehicle source (file
//! or built-in name), the field and what was expected.

use thiserror::Error;

/// Errors from loading, validating and assembling a vehicle model.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum VehicleError {
    /// The TOML text could not be parsed (the message carries line and column).
    #[error("{source_name}: cannot parse vehicle TOML: {message}")]
    Parse {
        /// File path or built-in name.
        source_name: String,
        /// The parser's message, with line and column.
        message: String,
    },
    /// A field has a value the schema does not allow.
    #[error("{source_name}: {field}: {message}")]
    Invalid {
        /// File path or built-in name.
        source_name: String,
        /// Path of the offending field, e.g. `body "ws1".mass`.
        field: String,
        /// What was expected and what was found.
        message: String,
    },
    /// No built-in vehicle with this name.
    #[error("unknown built-in vehicle {name:?}{also} (available: {available})")]
    UnknownVehicle {
        /// The name asked for.
        name: String,
        /// What else was tried (e.g. ", and not an existing file either"), or empty.
        also: String,
        /// Comma-separated list of the built-in names.
        available: String,
    },
    /// A file could not be read.
    #[error("cannot read vehicle file {path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// A request to a model builder that the model cannot satisfy.
    #[error("{0}")]
    Model(String),
    /// A numerical step failed (singular matrix, non-converging eigensolver).
    #[error("numerical failure: {0}")]
    Numerical(String),
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, VehicleError>;
