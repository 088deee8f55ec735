//! Reading a deck: `KEY=VALUE` overrides, parsing, the files the physics section names
//! (a solid's material), validation.

use super::Deck;
use crate::overrides::apply_override;
use crate::ron_text::field_line;
use crate::validate::{validate, validate_criteria, Refusal};
use std::path::{Path, PathBuf};

/// Why a deck was refused.
#[derive(Debug, thiserror::Error)]
pub enum DeckError {
    #[error("{}: cannot read the deck: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{}:{line}:{column}: {message}", path.display())]
    Syntax {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{}: override `{key}`: {reason}", path.display())]
    Override { path: PathBuf, key: String, reason: String },
    /// `line` is where the deck writes the field, when it can be told.
    #[error("{}{}: `{field}` {reason}", path.display(), line.map_or(String::new(), |l| format!(":{l}")))]
    Invalid {
        path: PathBuf,
        line: Option<usize>,
        field: String,
        reason: String,
    },
}

/// Reads `path`, applies `KEY=VALUE` overrides in order, parses and validates.
/// Returns the deck and the resolved deck text (after overrides, with defaults filled).
pub fn load_deck(path: &Path, overrides: &[String]) -> Result<(Deck, String), DeckError> {
    let text = std::fs::read_to_string(path).map_err(|source| DeckError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_deck(&text, path, overrides)
}

/// Like [`load_deck`] on text already in memory (`path` names it in messages).
pub fn parse_deck(text: &str, path: &Path, overrides: &[String]) -> Result<(Deck, String), DeckError> {
    let text = apply_overrides(text, path, overrides, parse_text)?;
    let mut deck = parse_text(&text).map_err(|e| syntax_error(path, &e))?;
    // Image files are named relative to the deck's folder.
    let folder = path.parent().unwrap_or(Path::new(""));
    for shape in deck.initial.shapes_mut() {
        crate::shapes::resolve_files(shape, folder);
    }
    // A refusal's line is where the deck text after overrides writes the field.
    let invalid = |Refusal { field, reason }: Refusal| DeckError::Invalid {
        path: path.to_path_buf(),
        line: field_line(&text, &field),
        field,
        reason,
    };
    let loaded = crate::modules::of(&deck.physics).loaded();
    if let Some(physics) = loaded.map_err(invalid)? {
        deck.physics = physics;
    }
    validate(&deck).map_err(invalid)?;
    validate_criteria(&deck).map_err(invalid)?;
    let resolved = ron_options()
        .to_string_pretty(&deck, ron::ser::PrettyConfig::default())
        .expect("a parsed deck serialises");
    Ok((deck, resolved))
}

/// The RON text of a file read from `path` (a deck, a study) after the `KEY=VALUE`
/// overrides in order, each checked by parsing the text with `parse_text`: the text must
/// parse before them, and after each one. A bare word given for a string field is
/// retried quoted.
pub(crate) fn apply_overrides<T>(
    text: &str,
    path: &Path,
    overrides: &[String],
    parse_text: impl Fn(&str) -> Result<T, ron::error::SpannedError>,
) -> Result<String, DeckError> {
    let mut text = text.to_string();
    parse_text(&text).map_err(|e| syntax_error(path, &e))?;
    for item in overrides {
        let (key, value) = item.split_once('=').ok_or_else(|| DeckError::Override {
            path: path.to_path_buf(),
            key: item.clone(),
            reason: "expected KEY=VALUE".into(),
        })?;
        let override_error = |reason: String| DeckError::Override {
            path: path.to_path_buf(),
            key: key.to_string(),
            reason,
        };
        let replaced = apply_override(&text, key, value).map_err(override_error)?;
        text = match parse_text(&replaced) {
            Ok(_) => replaced,
            Err(first) => {
                // A bare word for a string field: retry quoted, keep the first error.
                let quoted = apply_override(&text, key, &format!("{value:?}")).map_err(override_error)?;
                match parse_text(&quoted) {
                    Ok(_) if !value.starts_with('"') => quoted,
                    _ => return Err(override_error(first.code.to_string())),
                }
            }
        };
    }
    Ok(text)
}

/// Decks may write an optional value bare (`fixed_dt: 1e-3`) or as `Some(1e-3)`.
pub(crate) fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

fn parse_text(text: &str) -> Result<Deck, ron::error::SpannedError> {
    ron_options().from_str(text)
}

pub(crate) fn syntax_error(path: &Path, e: &ron::error::SpannedError) -> DeckError {
    DeckError::Syntax {
        path: path.to_path_buf(),
        line: e.span.start.line,
        column: e.span.start.col,
        message: e.code.to_string(),
    }
}
