//! Loading of the plain-text TOML files (tracks, cars, runs) with errors that name the file, the
//! field and what was expected. Every file struct uses `#[serde(deny_unknown_fields)]`, so an
//! unknown key is an error, never silently ignored.

use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// An error in a configuration or data file: which file, which field, what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {}{}", file.display(), if field.is_empty() { String::new() } else { format!("field `{field}`: ") }, message)]
pub struct ConfigError {
    /// The file the value came from (or `<inline>` for text parsed from memory).
    pub file: PathBuf,
    /// Dotted path of the offending field, e.g. `segment[3] "curve12".radius_start_m`.
    pub field: String,
    /// What was expected and what was found.
    pub message: String,
}

impl ConfigError {
    pub fn new(
        file: impl Into<PathBuf>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Self { file: file.into(), field: field.into(), message: message.into() }
    }
}

/// Parses TOML text into `T`; `file` is only used for the error message.
pub fn parse_toml<T: DeserializeOwned>(text: &str, file: &Path) -> Result<T, ConfigError> {
    // toml's message says what was expected ("unknown variant `x`, expected `a` or `b`") and its
    // span gives the line; serde_path_to_error adds the field's dotted path
    let fail = |e: &toml::de::Error, field: String| {
        let span = e.span().map(|s| line_col(text, s.start));
        let msg = e.message().trim().to_string();
        let at = span.map(|(l, c)| format!(" (line {l}, column {c})")).unwrap_or_default();
        ConfigError::new(file, field, format!("invalid TOML{at}: {msg}"))
    };
    let de = toml::Deserializer::parse(text).map_err(|e| fail(&e, String::new()))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        fail(e.inner(), if path == "." { String::new() } else { path })
    })
}

/// Reads and parses a TOML file into `T`.
pub fn load_toml<T: DeserializeOwned>(path: &Path) -> Result<T, ConfigError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| ConfigError::new(path, "", format!("cannot read file: {e}")))?;
    parse_toml(&text, path)
}

/// A file type whose values are range-checked after parsing.
pub trait Validate: DeserializeOwned {
    /// Checks every value; the error names `file` and the field.
    fn validate(&self, file: &Path) -> Result<(), ConfigError>;

    /// Reads, parses and validates a file.
    fn load(path: &Path) -> Result<Self, ConfigError> {
        let v: Self = load_toml(path)?;
        v.validate(path)?;
        Ok(v)
    }

    /// Parses and validates TOML text (`file` is only used in messages).
    fn from_toml_str(text: &str, file: &Path) -> Result<Self, ConfigError> {
        let v: Self = parse_toml(text, file)?;
        v.validate(file)?;
        Ok(v)
    }

    /// Parses TOML text, sets the dotted `overrides` in it (see [`set_keys`]), then validates.
    fn from_toml_str_with(
        text: &str,
        file: &Path,
        overrides: &[(String, toml::Value)],
    ) -> Result<Self, ConfigError> {
        let mut doc: toml::Table = parse_toml(text, file)?;
        set_keys(&mut doc, overrides, file)?;
        let v: Self = from_table(doc, file)?;
        v.validate(file)?;
        Ok(v)
    }
}

/// A parsed TOML table into `T`; the error names `file` and the field's dotted path.
pub fn from_table<T: DeserializeOwned>(table: toml::Table, file: &Path) -> Result<T, ConfigError> {
    serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." { String::new() } else { path };
        ConfigError::new(file, field, e.into_inner().message().trim().to_string())
    })
}

/// Sets dotted keys (`tire.pacejka.pdy1`) of a parsed file to new values. Each key must already
/// be in the file (a misspelt key is an error that names it, never a new field) and the new value
/// must have the old one's TOML type (an integer is taken for a float).
pub fn set_keys(
    doc: &mut toml::Table,
    overrides: &[(String, toml::Value)],
    file: &Path,
) -> Result<(), ConfigError> {
    for (key, value) in overrides {
        let mut table = &mut *doc;
        let parts: Vec<&str> = key.split('.').collect();
        let (last, path) = parts.split_last().expect("split yields at least one part");
        for (i, part) in path.iter().enumerate() {
            table = match table.get_mut(*part) {
                Some(toml::Value::Table(t)) => t,
                _ => {
                    return Err(ConfigError::new(
                        file,
                        key,
                        format!("`{}` is not a table of this file", parts[..=i].join(".")),
                    ));
                }
            };
        }
        let Some(old) = table.get_mut(*last) else {
            let known: Vec<&str> = table.keys().map(String::as_str).collect();
            return Err(ConfigError::new(
                file,
                key,
                format!("no such key; expected one of: {}", known.join(", ")),
            ));
        };
        *old = match (&*old, value) {
            (toml::Value::Float(_), toml::Value::Integer(i)) => toml::Value::Float(*i as f64),
            (o, v) if o.same_type(v) => v.clone(),
            (o, v) => {
                return Err(ConfigError::new(
                    file,
                    key,
                    format!("expected a {}, got a {}", o.type_str(), v.type_str()),
                ));
            }
        };
    }
    Ok(())
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map(|l| l.chars().count()).unwrap_or(0) + 1;
    (line, col)
}

/// Helpers for range checks that produce [`ConfigError`]s.
pub struct Check<'a> {
    pub file: &'a Path,
}

impl Check<'_> {
    /// `value` must be finite and strictly positive.
    pub fn positive(&self, field: &str, value: f64) -> Result<(), ConfigError> {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(ConfigError::new(
                self.file,
                field,
                format!("expected a finite value > 0, got {value}"),
            ))
        }
    }
    /// `value` must be finite and ≥ 0.
    pub fn non_negative(&self, field: &str, value: f64) -> Result<(), ConfigError> {
        if value.is_finite() && value >= 0.0 {
            Ok(())
        } else {
            Err(ConfigError::new(
                self.file,
                field,
                format!("expected a finite value >= 0, got {value}"),
            ))
        }
    }
    /// `value` must lie in `[lo, hi]`.
    pub fn range(&self, field: &str, value: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
        if value.is_finite() && value >= lo && value <= hi {
            Ok(())
        } else {
            Err(ConfigError::new(
                self.file,
                field,
                format!("expected a value in [{lo}, {hi}], got {value}"),
            ))
        }
    }
    pub fn fail(&self, field: &str, message: impl Into<String>) -> ConfigError {
        ConfigError::new(self.file, field, message)
    }
}
