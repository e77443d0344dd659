//! Input files, read once. A [`Source`] says where an input comes from (a file, or text
//! such as a Python dict written as TOML); [`Source::read`] reads it into a [`Loaded`],
//! which keeps the text, its SHA-256 and its label with the value parsed from it, so that
//! what is parsed, what runs and what a certificate hashes are the same bytes.

use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// Where an input (a scenario or a gain file) comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// A file.
    File(PathBuf),
    /// Text given directly; `label` names it in messages and reports.
    Text {
        /// How messages and reports name it, e.g. `gains (dict)`.
        label: String,
        /// The TOML text.
        text: String,
    },
}

impl Source {
    /// How messages and reports name the input: the path as given, or the label.
    pub fn label(&self) -> String {
        match self {
            Source::File(p) => p.display().to_string(),
            Source::Text { label, .. } => label.clone(),
        }
    }

    /// The file, if the input is one.
    pub fn path(&self) -> Option<&Path> {
        match self {
            Source::File(p) => Some(p),
            Source::Text { .. } => None,
        }
    }

    /// Reads the input once.
    pub fn read(&self) -> std::io::Result<Loaded<()>> {
        let text = match self {
            Source::File(p) => std::fs::read_to_string(p)?,
            Source::Text { text, .. } => text.clone(),
        };
        Ok(Loaded {
            label: self.label(),
            path: self.path().map(Path::to_path_buf),
            sha256: sha256_hex(text.as_bytes()),
            text,
            value: (),
        })
    }
}

/// An input read once: its text, the SHA-256 of its bytes, its label and file, and the
/// value parsed from that text.
#[derive(Clone, Debug, PartialEq)]
pub struct Loaded<T> {
    /// How messages and reports name it.
    pub label: String,
    /// The file it was read from (none for text given directly).
    pub path: Option<PathBuf>,
    /// The text as read.
    pub text: String,
    /// SHA-256 of the text's bytes (lower-case hex).
    pub sha256: String,
    /// The parsed value.
    pub value: T,
}

impl Loaded<()> {
    /// The same input with `f` applied to its text.
    pub fn parse<T, E>(self, f: impl FnOnce(&str, &str) -> Result<T, E>) -> Result<Loaded<T>, E> {
        let value = f(&self.text, &self.label)?;
        Ok(Loaded {
            label: self.label,
            path: self.path,
            text: self.text,
            sha256: self.sha256,
            value,
        })
    }
}

/// SHA-256 of `bytes`, lower-case hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}
