//! Seeded mutations of a command line's numeric flags: the values of `--flag v` (one
//! number or a comma-separated list) replaced by extremes, the way a script with a bad
//! variable or a pasted value produces them.
//!
//! Each mutant changes one or two flag values: one item of a list, or the whole value,
//! becomes one of [`ARG_EXTREMES`] (the numbers of [`crate::EXTREMES`] plus empty
//! values, text, Unicode and list-shape errors); or an item is duplicated or dropped
//! (a list of the wrong length).

use crate::Rng;

/// Replacements for a flag's value or one of its items.
pub const ARG_EXTREMES: &[&str] = &[
    "nan",
    "NaN",
    "inf",
    "-inf",
    "infinity",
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
    "-1",
    "",
    " ",
    "abc",
    "1,5,",
    ",",
    "0x10",
    "1e",
    "--1",
    "é",
    "💥",
    "\u{202e}1",
    "１",
    "1_000",
];

/// One mutated command line.
#[derive(Clone, Debug)]
pub struct ArgMutant {
    /// The seed that made it.
    pub seed: u64,
    /// What was done, e.g. `--q item 1 "0.2" -> "nan"`.
    pub description: String,
    /// The arguments (without the program).
    pub args: Vec<String>,
}

/// The mutant of `args` for `seed`: the values of the flags named in `numeric` (e.g.
/// `["--q", "--qd"]`) are mutated; other arguments are kept.
pub fn mutate_args(args: &[&str], numeric: &[&str], seed: u64) -> ArgMutant {
    let mut rng = Rng::new(seed);
    let mut out: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    let slots: Vec<usize> = (0..out.len().saturating_sub(1))
        .filter(|&i| numeric.contains(&out[i].as_str()))
        .map(|i| i + 1)
        .collect();
    let mut steps = Vec::new();
    for _ in 0..1 + rng.below(2) {
        let Some(&k) = rng.pick(&slots) else { break };
        let flag = out[k - 1].clone();
        let (value, what) = mutate_value(&out[k], &mut rng);
        steps.push(format!("{flag} {what}"));
        out[k] = value;
    }
    ArgMutant {
        seed,
        description: if steps.is_empty() {
            "unchanged".into()
        } else {
            steps.join("; ")
        },
        args: out,
    }
}

fn mutate_value(v: &str, rng: &mut Rng) -> (String, String) {
    let mut items: Vec<String> = v.split(',').map(str::to_string).collect();
    let by = *rng.pick(ARG_EXTREMES).unwrap_or(&"nan");
    match rng.below(8) {
        0 => (by.to_string(), format!("{v:?} -> {by:?}")),
        1 if items.len() > 1 => {
            let i = rng.below(items.len());
            items.remove(i);
            (items.join(","), format!("item {i} dropped"))
        }
        2 => {
            let i = rng.below(items.len());
            let it = items[i].clone();
            items.insert(i, it);
            (items.join(","), format!("item {i} duplicated"))
        }
        _ => {
            let i = rng.below(items.len());
            let old = std::mem::replace(&mut items[i], by.to_string());
            (items.join(","), format!("item {i} {old:?} -> {by:?}"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_numeric_flags_change_and_mutants_replay() {
        let args = ["dynamics", "--model", "paper_robot", "--q", "0.1,0.2,0.3"];
        let mut changed = 0;
        for seed in 0..200 {
            let m = mutate_args(&args, &["--q"], seed);
            assert_eq!(m.args[..4], args[..4], "seed {seed}: {}", m.description);
            assert_eq!(m.args, mutate_args(&args, &["--q"], seed).args);
            changed += usize::from(m.args[4] != args[4]);
        }
        assert!(changed > 150, "only {changed} of 200 changed");
        assert_eq!(mutate_args(&args, &["--qd"], 1).description, "unchanged");
    }
}
