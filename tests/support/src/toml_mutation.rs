//! Seeded mutations of TOML text, for the property tests of the file loaders (model files,
//! scenario files): [`mutate`] turns a valid file into a plausible wrong one, the same one
//! for the same seed.
//!
//! Each mutant carries one to three edits, drawn from two kinds:
//! - structural edits on the parsed document, written back as TOML (comments are lost):
//!   delete a key, rename one, add an unknown one, give a value another type, replace a
//!   number (0, negated, scaled up or down, huge, tiny, NaN, ±inf, a number as a string),
//!   change an array's length, swap two arrays;
//! - textual edits, which need not leave TOML: duplicate a table, delete, duplicate or
//!   swap lines, truncate the text, insert junk characters, replace one character.
//!
//! A structural edit on text that no longer parses falls back to a textual one.

use std::collections::BTreeSet;

use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use toml::{Table, Value};

/// `base` with one to three seeded edits.
pub fn mutate(base: &str, seed: u64) -> String {
    mutate_logged(base, seed).0
}

/// [`mutate`], and a description of each edit (for a failing case's message).
pub fn mutate_logged(base: &str, seed: u64) -> (String, Vec<String>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut text = base.to_owned();
    let mut log = Vec::new();
    // One edit in half the mutants, two in 30 %, three in 20 %: a single edit is more
    // likely to get past the parser, to the loader's own checks.
    let edits = *[1, 1, 1, 1, 1, 2, 2, 2, 3, 3]
        .choose(&mut rng)
        .unwrap_or(&1);
    for _ in 0..edits {
        let structural = rng.random_bool(0.7);
        let edited = match text.parse::<Table>() {
            Ok(mut doc) if structural => structural_edit(&mut doc, &mut rng).and_then(|edit| {
                let written = toml::to_string(&doc).ok()?;
                Some((written, edit))
            }),
            _ => None,
        };
        let (next, edit) = edited.unwrap_or_else(|| textual_edit(&text, &mut rng));
        text = next;
        log.push(edit);
    }
    (text, log)
}

/// Every dotted path of a table or key in the TOML `text` (`bodies`, `bodies.distal`,
/// `bodies.distal.mass_kg`, …); array elements are not listed. Empty if `text` is not TOML.
pub fn key_paths(text: &str) -> BTreeSet<String> {
    fn walk(table: &Table, prefix: &str, out: &mut BTreeSet<String>) {
        for (key, value) in table {
            let path = if prefix.is_empty() {
                key.clone()
            } else {
                format!("{prefix}.{key}")
            };
            if let Value::Table(inner) = value {
                walk(inner, &path, out);
            }
            out.insert(path);
        }
    }
    let mut out = BTreeSet::new();
    if let Ok(doc) = text.parse::<Table>() {
        walk(&doc, "", &mut out);
    }
    out
}

/// A step into a TOML value: a key of a table or an index of an array.
#[derive(Debug, Clone)]
enum Step {
    Key(String),
    Index(usize),
}

type Path = Vec<Step>;

fn show(path: &[Step]) -> String {
    let mut out = String::new();
    for step in path {
        match step {
            Step::Key(k) if out.is_empty() => out.push_str(k),
            Step::Key(k) => {
                out.push('.');
                out.push_str(k);
            }
            Step::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

/// Every path in `doc`, with its value, depth first.
fn paths(doc: &Table) -> Vec<(Path, Value)> {
    fn walk(value: &Value, path: &mut Path, out: &mut Vec<(Path, Value)>) {
        out.push((path.clone(), value.clone()));
        match value {
            Value::Table(t) => {
                for (k, v) in t {
                    path.push(Step::Key(k.clone()));
                    walk(v, path, out);
                    path.pop();
                }
            }
            Value::Array(a) => {
                for (i, v) in a.iter().enumerate() {
                    path.push(Step::Index(i));
                    walk(v, path, out);
                    path.pop();
                }
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    let root = Value::Table(doc.clone());
    walk(&root, &mut Vec::new(), &mut out);
    // The root itself is not a place to edit.
    out.remove(0);
    out
}

fn get_mut<'a>(doc: &'a mut Table, path: &[Step]) -> Option<&'a mut Value> {
    let (first, rest) = path.split_first()?;
    let Step::Key(k) = first else { return None };
    let mut value = doc.get_mut(k)?;
    for step in rest {
        value = match (step, value) {
            (Step::Key(k), Value::Table(t)) => t.get_mut(k)?,
            (Step::Index(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(value)
}

/// The table holding `path`'s last key (the document itself for a top-level key), and
/// the key; `None` if the path ends in an array index.
fn table_of<'a>(doc: &'a mut Table, path: &[Step]) -> Option<(&'a mut Table, String)> {
    let (Step::Key(key), parent) = path.split_last()? else {
        return None;
    };
    if parent.is_empty() {
        return Some((doc, key.clone()));
    }
    match get_mut(doc, parent)? {
        Value::Table(t) => Some((t, key.clone())),
        _ => None,
    }
}

/// A number to put where `old` was: zero, extremes, NaN and infinities, `old` negated,
/// scaled or nudged, an integer, or a number written as a string.
fn number(old: f64, rng: &mut ChaCha8Rng) -> Value {
    let choices = [
        0.0,
        -0.0,
        -old,
        old * 1e3,
        old * 1e-3,
        old * 1e9,
        old + 1e-12,
        1e308,
        -1e308,
        1e-308,
        5e-324,
        f64::MAX,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        -1.0,
        1.0,
        rng.random_range(-1000.0..1000.0),
        rng.random_range(-1.0..1.0),
    ];
    match rng.random_range(0..10) {
        // An integer where a float was, or the reverse.
        0 => Value::Integer(*[0, 1, -1, 3, i64::MAX, i64::MIN].choose(rng).unwrap()),
        // A number written as a string.
        1 => Value::String(
            ["nan", "inf", "1e3", "", "0.5", "-", "NaN"]
                .choose(rng)
                .unwrap()
                .to_string(),
        ),
        _ => Value::Float(*choices.choose(rng).unwrap()),
    }
}

/// A value of a random kind.
fn other_value(rng: &mut ChaCha8Rng) -> Value {
    match rng.random_range(0..8) {
        0 => Value::String("x".into()),
        1 => Value::Boolean(true),
        2 => Value::Integer(7),
        3 => Value::Float(1.5),
        4 => Value::Array(Vec::new()),
        5 => Value::Array(vec![Value::String("a".into()); 3]),
        6 => Value::Table(Table::new()),
        _ => Value::Datetime("1979-05-27T07:32:00Z".parse().unwrap()),
    }
}

/// One structural edit of `doc`, described; `None` if the document offers no place for it.
fn structural_edit(doc: &mut Table, rng: &mut ChaCha8Rng) -> Option<String> {
    let all = paths(doc);
    let of_kind = |number: bool| -> Vec<&(Path, Value)> {
        all.iter()
            .filter(|(_, v)| match v {
                Value::Float(_) | Value::Integer(_) => number,
                Value::Array(_) => !number,
                _ => false,
            })
            .collect()
    };
    let (path, value) = all.choose(rng)?;
    let at = show(path);
    // Numbers most often: their values are what validation judges.
    match rng.random_range(0..10) {
        0 => {
            // Delete the key or the array element.
            match path.last()? {
                Step::Index(i) => match get_mut(doc, &path[..path.len() - 1])? {
                    Value::Array(a) => {
                        a.remove(*i);
                    }
                    _ => return None,
                },
                Step::Key(_) => {
                    let (table, key) = table_of(doc, path)?;
                    table.remove(&key);
                }
            }
            Some(format!("delete {at}"))
        }
        1 => {
            let new = other_value(rng);
            *get_mut(doc, path)? = new.clone();
            Some(format!("{at} = {new}"))
        }
        2..=5 => {
            let (path, old) = of_kind(true).choose(rng).copied()?;
            let old = match old {
                Value::Float(f) => *f,
                Value::Integer(i) => *i as f64,
                _ => 0.0,
            };
            let new = number(old, rng);
            *get_mut(doc, path)? = new.clone();
            Some(format!("{} = {new}", show(path)))
        }
        6 => {
            let (path, _) = of_kind(false).choose(rng).copied()?;
            let Value::Array(a) = get_mut(doc, path)? else {
                return None;
            };
            let how = match rng.random_range(0..4) {
                0 if !a.is_empty() => {
                    a.pop();
                    "drop the last element of"
                }
                1 if !a.is_empty() => {
                    a.push(a[0].clone());
                    "repeat the first element of"
                }
                2 => {
                    a.clear();
                    "empty"
                }
                _ => {
                    let inner = Value::Array(std::mem::take(a));
                    a.push(inner);
                    "nest one level deeper"
                }
            };
            Some(format!("{how} {}", show(path)))
        }
        7 => {
            let arrays = of_kind(false);
            let (p, a) = arrays.choose(rng).copied()?;
            let (q, b) = arrays.choose(rng).copied()?;
            // `q` may lie inside `p` (a row of a matrix): write the outer one first.
            let (a, b) = (a.clone(), b.clone());
            *get_mut(doc, p)? = b;
            if let Some(slot) = get_mut(doc, q) {
                *slot = a;
            }
            Some(format!("swap {} and {}", show(p), show(q)))
        }
        8 => {
            let (table, key) = table_of(doc, path)?;
            let value = table.remove(&key)?;
            let renamed = rename(&key, rng);
            table.insert(renamed.clone(), value);
            Some(format!("rename {at} to {renamed}"))
        }
        _ => {
            // An unknown (or a repeated) key in this table, or beside this key.
            let key = ["extra", "mass_g", "com_mm", "form", "schema"]
                .choose(rng)?
                .to_string();
            let new = other_value(rng);
            let target = match (value, path.last()?) {
                (Value::Table(_), _) => &path[..],
                (_, Step::Key(_)) => &path[..path.len() - 1],
                (_, Step::Index(_)) => return None,
            };
            let table = if target.is_empty() {
                doc
            } else {
                match get_mut(doc, target)? {
                    Value::Table(t) => t,
                    _ => return None,
                }
            };
            table.insert(key.clone(), new.clone());
            Some(format!("add {key} = {new} in {}", show(target)))
        }
    }
}

fn rename(key: &str, rng: &mut ChaCha8Rng) -> String {
    match rng.random_range(0..3) {
        0 => format!("{key}_x"),
        1 => key.to_uppercase(),
        _ => key.chars().rev().collect(),
    }
}

/// Characters and strings that break TOML or the values in it.
const JUNK: &[&str] = &[
    "\0",
    "\u{7f}",
    "\u{feff}",
    "\u{1b}[0m",
    "\"",
    "'",
    "[",
    "]",
    "[[",
    "=",
    "#",
    "\n",
    "\r",
    "\\",
    "{",
    "}",
    ",",
    ".",
    "-",
    "+",
    "e",
    "nan",
    "inf",
    "1e999",
    "0x1F",
    "é",
    "Ω",
    "🦀",
    "\u{202e}",
    "\t",
    "\"\"\"",
    "= =",
    "[bodies]\n",
];

/// Whether `line` is a table header, `[a.b]` or `[[a.b]]` (not a row of an array).
fn is_header(line: &str) -> bool {
    let line = line.trim_end();
    line.starts_with('[')
        && line.ends_with(']')
        && line
            .trim_matches(['[', ']'])
            .chars()
            .all(|c| c.is_alphanumeric() || "._-\"' ".contains(c))
}

/// One textual edit of `text`, described.
fn textual_edit(text: &str, rng: &mut ChaCha8Rng) -> (String, String) {
    let lines: Vec<&str> = text.lines().collect();
    let line = |rng: &mut ChaCha8Rng| rng.random_range(0..lines.len().max(1));
    let joined = |lines: &[&str]| lines.join("\n") + "\n";
    match rng.random_range(0..7) {
        0 => {
            // Duplicate a table: its header and body again at the end.
            let headers: Vec<usize> = (0..lines.len()).filter(|&i| is_header(lines[i])).collect();
            if let Some(&start) = headers.choose(rng) {
                let end = headers
                    .iter()
                    .copied()
                    .find(|&h| h > start)
                    .unwrap_or(lines.len());
                let mut out = lines.clone();
                out.extend_from_slice(&lines[start..end]);
                return (
                    joined(&out),
                    format!("duplicate the table at line {}", start + 1),
                );
            }
            (text.to_owned(), "no table to duplicate".into())
        }
        1 if !lines.is_empty() => {
            let i = line(rng);
            let mut out = lines.clone();
            out.remove(i);
            (joined(&out), format!("delete line {}", i + 1))
        }
        2 if !lines.is_empty() => {
            let i = line(rng);
            let mut out = lines.clone();
            out.insert(i, lines[i]);
            (joined(&out), format!("duplicate line {}", i + 1))
        }
        3 if !lines.is_empty() => {
            let (i, j) = (line(rng), line(rng));
            let mut out = lines.clone();
            out.swap(i, j);
            (joined(&out), format!("swap lines {} and {}", i + 1, j + 1))
        }
        4 => {
            let at = text.floor_char_boundary(rng.random_range(0..=text.len()));
            (text[..at].to_owned(), format!("truncate at byte {at}"))
        }
        5 => {
            let at = text.floor_char_boundary(rng.random_range(0..=text.len()));
            let junk = JUNK.choose(rng).unwrap();
            let mut out = text.to_owned();
            out.insert_str(at, junk);
            (out, format!("insert {junk:?} at byte {at}"))
        }
        _ => {
            let at = text.floor_char_boundary(rng.random_range(0..text.len().max(1)));
            let mut out = text.to_owned();
            let c = char::from_u32(rng.random_range(0..0x80)).unwrap_or('?');
            if let Some(old) = out[at..].chars().next() {
                out.replace_range(at..at + old.len_utf8(), &c.to_string());
            }
            (out, format!("replace the character at byte {at} by {c:?}"))
        }
    }
}

/// How a loader treated one mutant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Loaded (and, as the judge checked, usable).
    Accepted,
    /// Refused by the parser or the typed schema, at a line and column.
    Parse,
    /// Refused by validation, naming its fields.
    Invalid,
}

/// The property test of a file loader: `count` mutants of the `bases` (name, text), each
/// through `judge`, which says how the loader treated it or why that was wrong. Fails
/// listing the first wrong cases and panics, and unless every outcome is reached by at
/// least 5 % of the mutants (so that the test keeps testing each). Returns the counts of
/// accepted, parse-refused and validation-refused mutants.
pub fn check_loader(
    what: &str,
    bases: &[(&str, String)],
    count: u64,
    judge: impl Fn(&str) -> Result<Verdict, String>,
) -> (u64, u64, u64) {
    let (mut accepted, mut parse, mut invalid) = (0u64, 0u64, 0u64);
    let mut failures = Vec::new();
    for seed in 0..count {
        let (name, base) = &bases[(seed % bases.len() as u64) as usize];
        let (text, edits) = mutate_logged(base, seed);
        match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| judge(&text))) {
            Ok(Ok(Verdict::Accepted)) => accepted += 1,
            Ok(Ok(Verdict::Parse)) => parse += 1,
            Ok(Ok(Verdict::Invalid)) => invalid += 1,
            Ok(Err(why)) => failures.push(format!("seed {seed}, {name}, {edits:?}: {why}")),
            Err(_) => failures.push(format!("seed {seed}, {name}, {edits:?}: panicked")),
        }
    }
    eprintln!(
        "{count} mutated {what}: {accepted} accepted, {} refused \
         ({parse} by the TOML parser or the typed schema, {invalid} by validation)",
        parse + invalid
    );
    assert!(
        failures.is_empty(),
        "{} of {count} mutants failed; the first: {:#?}",
        failures.len(),
        &failures[..failures.len().min(5)]
    );
    for (n, outcome) in [
        (accepted, "accepted"),
        (parse, "refused by the parser"),
        (invalid, "refused by validation"),
    ] {
        assert!(n >= count / 20, "only {n} mutants {outcome}");
    }
    (accepted, parse, invalid)
}
