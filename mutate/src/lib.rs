//! # fxt-mutate
//!
//! Seeded mutations of FXT's text inputs (URDF, manifests, gain files, scenarios), for
//! the hostile-input corpora in the tests: what a careless export or a typo produces.
//!
//! A [`Mutant`] is determined by the original text, the [`Format`] and a seed, so a
//! failing case is named by `(file, seed)` and replayed exactly (the corpora keep a list
//! of the mutants that once failed). Each mutant applies one to three operators:
//!
//! - a number replaced by an extreme ([`EXTREMES`]: `nan`, `inf`, `1e308`, `-0`,
//!   subnormals, `1e200`, an empty string, text);
//! - a span deleted, a line duplicated, two lines swapped, Unicode garbage inserted;
//! - a quoted string swapped with another of the file (names swapped);
//! - XML only: an element duplicated, two elements reordered, a joint type changed,
//!   a joint's parent and child swapped;
//! - TOML only: a value replaced by a value of another type, a key renamed.
//!
//! [`args`] mutates a command line's numeric flags the same way.
//!
//! [`harness`] runs a corpus: a time limit per case, panics caught, outcomes counted,
//! and the committed regression list parsed. No dependencies.

pub mod args;
pub mod harness;

/// Which operators apply.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// URDF and other XML.
    Xml,
    /// Manifests, gain files and scenarios.
    Toml,
}

/// One mutated input.
#[derive(Clone, Debug)]
pub struct Mutant {
    pub seed: u64,
    /// What was done, e.g. `number 0.076 at byte 8811 -> 1e200; line 12 deleted`.
    pub description: String,
    pub text: String,
}

/// Replacements for a number.
pub const EXTREMES: &[&str] = &[
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e400",
    "-0",
    "-0.0",
    "5e-324",
    "2.2250738585072014e-308",
    "1e-300",
    "1e200",
    "-1e200",
    "1e16",
    "0",
    "",
    "abc",
    "1,5",
    "0x10",
    "1e",
    "--1",
];

/// Unicode and control garbage.
const GARBAGE: &[&str] = &[
    "\u{feff}", "\u{202e}", "é", "💥", "\u{0}", "\u{fffd}", "\r", "\t", "\"", "<", "&amp;", "&#0;",
    "]]>", "=", "[[", "\\u0000", "𝑥",
];

/// The mutant of `text` (of `format`) for `seed`.
pub fn mutate(text: &str, format: Format, seed: u64) -> Mutant {
    let mut rng = Rng::new(seed);
    let mut out = text.to_string();
    let mut steps = Vec::new();
    let count = 1 + rng.below(3) * usize::from(rng.below(2) == 0);
    for _ in 0..count {
        // Numbers are the most common target (the issue's corpus), then structure.
        for _attempt in 0..8 {
            let op = rng.below(if format == Format::Xml { 12 } else { 10 });
            if let Some((t, what)) = apply(op, &out, format, &mut rng) {
                out = t;
                steps.push(what);
                break;
            }
        }
    }
    Mutant {
        seed,
        description: if steps.is_empty() {
            "unchanged".into()
        } else {
            steps.join("; ")
        },
        text: out,
    }
}

fn apply(op: usize, text: &str, format: Format, rng: &mut Rng) -> Option<(String, String)> {
    match (op, format) {
        (0..=3, _) => extreme_number(text, rng),
        (4, _) => delete_span(text, rng),
        (5, _) => duplicate_line(text, rng),
        (6, _) => swap_lines(text, rng),
        (7, _) => garbage(text, rng),
        (8, _) => swap_strings(text, rng),
        (9, Format::Toml) => toml_value(text, rng),
        (9, Format::Xml) => duplicate_element(text, rng),
        (10, _) => reorder_elements(text, rng),
        _ => joint_type_or_parent(text, rng),
    }
}

/// Byte ranges of the numbers in `text` (`-`? digits, `.` digits, exponent).
pub fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if !starts {
            i += 1;
            continue;
        }
        let start = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
        let mut j = i;
        while j < b.len() && (b[j].is_ascii_digit() || b[j] == b'.') {
            j += 1;
        }
        if j < b.len() && (b[j] == b'e' || b[j] == b'E') {
            let mut k = j + 1;
            if k < b.len() && (b[k] == b'-' || b[k] == b'+') {
                k += 1;
            }
            if k < b.len() && b[k].is_ascii_digit() {
                while k < b.len() && b[k].is_ascii_digit() {
                    k += 1;
                }
                j = k;
            }
        }
        out.push((start, j));
        i = j.max(i + 1);
    }
    out
}

fn extreme_number(text: &str, rng: &mut Rng) -> Option<(String, String)> {
    let spans = numbers(text);
    let &(a, b) = rng.pick(&spans)?;
    let by = *rng.pick(EXTREMES)?;
    Some((
        format!("{}{by}{}", &text[..a], &text[b..]),
        format!("number {} at byte {a} -> {by:?}", &text[a..b]),
    ))
}

/// A char boundary at or after `i`.
fn boundary(text: &str, mut i: usize) -> usize {
    i = i.min(text.len());
    while !text.is_char_boundary(i) {
        i += 1;
    }
    i
}

fn delete_span(text: &str, rng: &mut Rng) -> Option<(String, String)> {
    if text.is_empty() {
        return None;
    }
    let a = boundary(text, rng.below(text.len()));
    let len = [1, 2, 5, 20, 100, 1000][rng.below(6)];
    let b = boundary(text, a + len);
    Some((
        format!("{}{}", &text[..a], &text[b..]),
        format!("bytes {a}..{b} deleted"),
    ))
}

fn lines(text: &str) -> Vec<&str> {
    text.split_inclusive('\n').collect()
}

fn duplicate_line(text: &str, rng: &mut Rng) -> Option<(String, String)> {
    let mut l = lines(text);
    let i = rng.below(l.len().max(1));
    let line = *l.get(i)?;
    l.insert(i, line);
    Some((l.concat(), format!("line {} duplicated", i + 1)))
}

fn swap_lines(text: &str, rng: &mut Rng) -> Option<(String, String)> {
    let mut l = lines(text);
    if l.len() < 2 {
        return None;
    }
    let (i, j) = (rng.below(l.len()), rng.below(l.len()));
    l.swap(i, j);
    Some((l.concat(), format!("lines {} and {} swapped", i + 1, j + 1)))
}

fn garbage(text: &str, rng: &mut Rng) -> Option<(String, String)> {
    let a = boundary(text, rng.below(text.len() + 1));
    let g = *rng.pick(GARBAGE)?;
    Some((
        format!("{}{g}{}", &text[..a], &text[a..]),
        format!("{g:?} inserted at byte {a}"),
    ))
}

/// Byte ranges of the contents of `"…"` strings.
fn quoted(text: &str) -> Vec<(usize, usize)> {
    let q: Vec<usize> = text.match_indices('"').map(|(i, _)| i).collect();
    q.chunks_exact(2).map(|p| (p[0] + 1, p[1])).collect()
}

fn swap_strings(text: &str, rng: &mut Rng) -> Option<(String, String)> {
    let s = quoted(text);
    let (&(a, b), &(c, d)) = (rng.pick(&s)?, rng.pick(&s)?);
    if a == c {
        return None;
    }
    let ((a, b), (c, d)) = if a < c {
        ((a, b), (c, d))
    } else {
        ((c, d), (a, b))
    };
    Some((
        format!(
            "{}{}{}{}{}",
            &text[..a],
            &text[c..d],
            &text[b..c],
            &text[a..b],
            &text[d..]
        ),
        format!("strings {:?} and {:?} swapped", &text[a..b], &text[c..d]),
    ))
}

fn toml_value(text: &str, rng: &mut Rng) -> Option<(String, String)> {
    let eqs: Vec<usize> = text.match_indices(" = ").map(|(i, _)| i + 3).collect();
    let &a = rng.pick(&eqs)?;
    let b = text[a..].find('\n').map_or(text.len(), |k| a + k);
    let by = *rng.pick(&[
        "\"\"",
        "true",
        "[]",
        "{}",
        "nan",
        "inf",
        "-inf",
        "1e308",
        "-0.0",
        "[nan, inf, 1e308]",
        "\"fixed\"",
        "\"free-floating\"",
        "\"../../../../etc/passwd\"",
        "\"/dev/null\"",
        "1979-05-27",
        "0",
        "-1",
        "[0.0, 0.0, -1e300]",
    ])?;
    let key_start = text[..a - 3].rfind('\n').map_or(0, |k| k + 1);
    Some((
        format!("{}{by}{}", &text[..a], &text[b..]),
        format!("value of `{}` -> {by}", &text[key_start..a - 3]),
    ))
}

/// Ranges of top-level-looking elements `<link …>…</link>` and `<joint …>…</joint>`
/// (and their self-closing forms).
fn elements(text: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for tag in [
        "link", "joint", "inertial", "origin", "axis", "limit", "mass", "inertia",
    ] {
        let open = format!("<{tag}");
        let close = format!("</{tag}>");
        let mut from = 0;
        while let Some(k) = text[from..].find(&open) {
            let a = from + k;
            let rest = &text[a..];
            let end_tag = rest.find('>').map(|e| a + e + 1);
            let end = match end_tag {
                Some(e) if text[..e].ends_with("/>") => Some(e),
                Some(_) => rest.find(&close).map(|c| a + c + close.len()),
                None => None,
            };
            match end {
                Some(e) => {
                    out.push((a, e));
                    from = a + open.len();
                }
                None => break,
            }
        }
    }
    out
}

fn duplicate_element(text: &str, rng: &mut Rng) -> Option<(String, String)> {
    let e = elements(text);
    let &(a, b) = rng.pick(&e)?;
    Some((
        format!("{}{}{}", &text[..b], &text[a..b], &text[b..]),
        format!("element at bytes {a}..{b} duplicated"),
    ))
}

fn reorder_elements(text: &str, rng: &mut Rng) -> Option<(String, String)> {
    let e = elements(text);
    let (&(a, b), &(c, d)) = (rng.pick(&e)?, rng.pick(&e)?);
    if b > c && d > a {
        return None; // overlapping or the same
    }
    let ((a, b), (c, d)) = if a < c {
        ((a, b), (c, d))
    } else {
        ((c, d), (a, b))
    };
    Some((
        format!(
            "{}{}{}{}{}",
            &text[..a],
            &text[c..d],
            &text[b..c],
            &text[a..b],
            &text[d..]
        ),
        format!("elements at bytes {a}..{b} and {c}..{d} swapped"),
    ))
}

fn joint_type_or_parent(text: &str, rng: &mut Rng) -> Option<(String, String)> {
    if rng.below(2) == 0 {
        let types: Vec<usize> = text.match_indices("type=\"").map(|(i, _)| i + 6).collect();
        let &a = rng.pick(&types)?;
        let b = a + text[a..].find('"')?;
        let by = *rng.pick(&[
            "revolute",
            "continuous",
            "prismatic",
            "fixed",
            "floating",
            "planar",
            "spherical",
            "",
            "Revolute",
        ])?;
        return Some((
            format!("{}{by}{}", &text[..a], &text[b..]),
            format!("joint type {:?} at byte {a} -> {by:?}", &text[a..b]),
        ));
    }
    let parents: Vec<usize> = text
        .match_indices("<parent link=\"")
        .map(|(i, _)| i)
        .collect();
    let &p = rng.pick(&parents)?;
    let c = p + text[p..].find("<child link=\"")?;
    let name = |at: usize| -> Option<(usize, usize)> {
        let a = at + text[at..].find('"')? + 1;
        Some((a, a + text[a..].find('"')?))
    };
    let ((a, b), (x, y)) = (name(p)?, name(c)?);
    Some((
        format!(
            "{}{}{}{}{}",
            &text[..a],
            &text[x..y],
            &text[b..x],
            &text[a..b],
            &text[y..]
        ),
        format!(
            "parent {:?} and child {:?} swapped",
            &text[a..b],
            &text[x..y]
        ),
    ))
}

/// SplitMix64 (Steele, Lea & Flood 2014): small, seeded, good enough for choosing.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n > 0`; 0 for `n = 0`).
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next_u64() % n as u64) as usize
        }
    }

    /// A random element, `None` when `items` is empty.
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> Option<&'a T> {
        if items.is_empty() {
            None
        } else {
            items.get(self.below(items.len()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const URDF: &str = "<robot name=\"r\">\n<link name=\"a\"><inertial><mass value=\"2.5\"/></inertial></link>\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><origin xyz=\"0 -1e-3 0.076\"/></joint>\n</robot>\n";

    #[test]
    fn numbers_are_found_whole() {
        let spans: Vec<&str> = numbers(URDF).iter().map(|&(a, b)| &URDF[a..b]).collect();
        assert_eq!(spans, ["2.5", "0", "-1e-3", "0.076"]);
    }

    #[test]
    fn mutants_are_deterministic_and_differ() {
        for format in [Format::Xml, Format::Toml] {
            let mut changed = 0;
            for seed in 0..500 {
                let m = mutate(URDF, format, seed);
                assert_eq!(m.text, mutate(URDF, format, seed).text, "seed {seed}");
                changed += usize::from(m.text != URDF);
            }
            assert!(changed > 450, "{format:?}: only {changed} of 500 changed");
        }
    }

    #[test]
    fn xml_operators_all_apply() {
        let mut rng = Rng::new(7);
        for op in 0..12 {
            let hit = (0..50).any(|_| apply(op, URDF, Format::Xml, &mut rng).is_some());
            assert!(hit, "operator {op} never applied");
        }
        let (t, what) = (0..50)
            .find_map(|_| {
                joint_type_or_parent(URDF, &mut rng).filter(|(_, w)| w.starts_with("parent"))
            })
            .unwrap();
        assert!(
            t.contains("<parent link=\"b\"/><child link=\"a\"/>"),
            "{what}: {t}"
        );
    }
}
