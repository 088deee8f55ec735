//! Command-line overrides of deck fields by dotted path (`time.cfl=0.4`).
//!
//! The value's raw text replaces the text at that path in the deck, which is then parsed
//! again into the typed structs: the value is checked by the same rules as the deck and
//! enum variants keep their spelling. A path ends at a struct field (inserted if the
//! deck leaves it to its default), a list or tuple index, or a map key. An enum variant
//! with fields (`Euler(...)`) is looked through: `physics.materials` names its field.

use crate::ron_text::{parse, Kind};

/// `text` with the value at dotted path `key` replaced by (or set to) `value`.
pub fn apply_override(text: &str, key: &str, value: &str) -> Result<String, String> {
    let root = parse(text)?;
    let path: Vec<&str> = key.split('.').collect();
    if path.iter().any(|s| s.is_empty()) {
        return Err("empty path segment".into());
    }
    let mut node = &root;
    for (n, seg) in path.iter().enumerate() {
        let here = path[..n].join(".");
        match &node.kind {
            Kind::Struct { fields, close } => match fields.iter().find(|f| f.name == *seg) {
                Some(field) => node = &field.value,
                None => {
                    // A field the deck leaves to its default: insert it, with the
                    // structs that lead to it (`amr.max_grid_size=32` adds
                    // `amr: (max_grid_size: 32)` where the deck has no `amr`).
                    let mut nested = value.to_string();
                    for inner in path[n + 1..].iter().rev() {
                        nested = format!("({inner}: {nested})");
                    }
                    let before = text[..*close].trim_end();
                    let sep = if fields.is_empty() || before.ends_with(',') {
                        " "
                    } else {
                        ", "
                    };
                    let at = before.len();
                    return Ok(format!("{}{sep}{seg}: {nested}{}", &text[..at], &text[at..]));
                }
            },
            Kind::List(items) | Kind::Tuple(items) => {
                let idx: usize = seg
                    .parse()
                    .map_err(|_| format!("`{here}` is a list: `{seg}` is not an index"))?;
                node = items
                    .get(idx)
                    .ok_or_else(|| format!("`{here}` has {} entries, no index {idx}", items.len()))?;
            }
            Kind::Map(entries) => {
                node = entries
                    .iter()
                    .find(|(k, _)| k.trim_matches('"') == *seg)
                    .map(|(_, v)| v)
                    .ok_or_else(|| format!("`{here}` has no key `{seg}`"))?;
            }
            Kind::Scalar => return Err(format!("`{here}` is a single value, it has no `{seg}`")),
        }
    }
    Ok(format!("{}{value}{}", &text[..node.start], &text[node.end..]))
}

#[cfg(test)]
mod tests {
    use super::*;

    const DECK: &str = r#"(
    time: (final_time: 0.2, cfl: 0.5), // comment (with parens
    physics: Euler(materials: {"gas": (gamma: 1.4)}),
    geometry: (cells: [200, 100]),
    name: "a)b",
)"#;

    #[test]
    fn replaces_fields_indices_and_map_entries() {
        let out = apply_override(DECK, "time.cfl", "0.4").unwrap();
        assert!(out.contains("cfl: 0.4)"));
        let out = apply_override(DECK, "geometry.cells.1", "64").unwrap();
        assert!(out.contains("[200, 64]"));
        let out = apply_override(DECK, "physics.materials.gas.gamma", "1.67").unwrap();
        assert!(out.contains("(gamma: 1.67)"));
        let out = apply_override(DECK, "name", "\"x\"").unwrap();
        assert!(out.contains("name: \"x\","));
    }

    #[test]
    fn inserts_a_field_the_deck_leaves_to_its_default() {
        let out = apply_override(DECK, "time.max_steps", "10").unwrap();
        assert!(out.contains("(final_time: 0.2, cfl: 0.5, max_steps: 10)"), "{out}");
    }

    #[test]
    fn inserts_a_whole_section_the_deck_leaves_out() {
        let out = apply_override(DECK, "amr.max_grid_size", "32").unwrap();
        assert!(out.contains("name: \"a)b\", amr: (max_grid_size: 32)"), "{out}");
    }

    #[test]
    fn names_the_missing_part_of_a_path() {
        let err = apply_override(DECK, "geometry.cells.5", "1").unwrap_err();
        assert!(err.contains("no index 5"), "{err}");
        let err = apply_override(DECK, "time.cfl.x", "1").unwrap_err();
        assert!(err.contains("`time.cfl` is a single value"), "{err}");
    }
}
