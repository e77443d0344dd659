//! Identifiers made from names in the model files. Names reach generated code only as
//! these sanitised identifiers or as escaped string literals.

/// Turn arbitrary text into a snake_case identifier fragment (`[a-z0-9_]`, never empty,
/// never starting with a digit).
pub fn sanitize(s: &str) -> String {
    let mut out = String::new();
    let mut last_us = true;
    for ch in s.chars() {
        let c = ch.to_ascii_lowercase();
        if c.is_ascii_alphanumeric() {
            out.push(c);
            last_us = false;
        } else if !last_us {
            out.push('_');
            last_us = true;
        }
    }
    while out.ends_with('_') {
        out.pop();
    }
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert_str(0, "m_");
    }
    out
}

/// A module identifier for a model name: sanitized, and not a Rust keyword.
pub fn module_ident(name: &str) -> String {
    let s = sanitize(name);
    if syn::parse_str::<syn::Ident>(&s).is_ok() && s != "self" && s != "super" && s != "crate" {
        s
    } else {
        format!("{s}_model")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sanitize_makes_identifiers() {
        assert_eq!(sanitize("Link 1\"; drop(x); //"), "link_1_drop_x");
        assert_eq!(sanitize("9lives"), "m_9lives");
        assert_eq!(sanitize("---"), "m_");
        assert_eq!(module_ident("type"), "type_model");
        assert_eq!(module_ident("paper_robot"), "paper_robot");
    }
}
