//! `--vary KEY=V1,V2,…`: a key of the scene file named as its errors name it
//! (`bomb[1].duration`, `ground.friction`), and the values it takes. A variant's scene
//! is the base scene's TOML document with the values set at their paths; the scene's
//! own loader then parses and validates it, so every rule of the format applies as
//! written there (docs/decisions.md, "Wedges").

use toml::{Table, Value};

/// The most variants one wedge may expand to: far above a supervisor's grid, low
/// enough that a typo in a product (`--vary` of three 50-value lists) is caught.
pub const MAX_VARIANTS: usize = 10_000;

/// One step of a key path: a table's key, with an index when it names an array of
/// tables (`bomb[0]`).
#[derive(Clone, Debug, PartialEq, Eq)]
struct Segment {
    name: String,
    index: Option<usize>,
}

/// One `--vary`: the key and its values.
#[derive(Clone, Debug)]
pub struct Vary {
    /// The key as given, e.g. `bomb[0].c`.
    pub key: String,
    path: Vec<Segment>,
    /// Each value as typed (trimmed), for labels and folder names, and as TOML.
    pub values: Vec<(String, Value)>,
}

impl Vary {
    /// Parses `KEY=V1,V2,…`; the error says what is wrong (the caller names the flag).
    pub fn parse(spec: &str) -> Result<Vary, String> {
        let (key, list) = spec
            .split_once('=')
            .ok_or("expected KEY=V1,V2,… such as bomb[0].c=0.02,0.05")?;
        let key = key.trim();
        let path = parse_key(key)?;
        let mut values: Vec<(String, Value)> = Vec::new();
        for text in split_list(list)? {
            let value = parse_value(&text)?;
            if values.iter().any(|(t, _)| *t == text) {
                return Err(format!("the value {text} is given twice"));
            }
            values.push((text, value));
        }
        Ok(Vary {
            key: key.to_owned(),
            path,
            values,
        })
    }

    /// Sets value `i` in `doc`, creating a missing table on the way (`[ground]`,
    /// `[physics]`); an array of tables must already hold the index.
    pub fn apply(&self, doc: &mut Table, i: usize) -> Result<(), String> {
        let (last, init) = self.path.split_last().ok_or("an empty key")?;
        let mut table = doc;
        let mut at = String::new();
        for seg in init {
            table = step(table, seg, &mut at)?;
        }
        if last.index.is_some() {
            return Err(format!(
                "{}: name a field of the table, e.g. {}.c",
                self.key, self.key
            ));
        }
        let value = self.values.get(i).ok_or("no such value")?.1.clone();
        table.insert(last.name.clone(), value);
        Ok(())
    }
}

/// Descends from `table` into `seg`; `at` is the path so far, for errors.
fn step<'a>(table: &'a mut Table, seg: &Segment, at: &mut String) -> Result<&'a mut Table, String> {
    let here = if at.is_empty() {
        seg.name.clone()
    } else {
        format!("{at}.{}", seg.name)
    };
    let next = match seg.index {
        Some(i) => {
            let count = match table.get(&seg.name) {
                None => 0,
                Some(Value::Array(items)) => items.len(),
                Some(_) => return Err(format!("{here} is not an array of tables")),
            };
            if i >= count {
                return Err(format!(
                    "{here}[{i}]: index out of range: the scene has {count} [[{here}]] table{}",
                    if count == 1 { "" } else { "s" }
                ));
            }
            match table.get_mut(&seg.name).and_then(|v| v.get_mut(i)) {
                Some(Value::Table(t)) => t,
                _ => return Err(format!("{here}[{i}] is not a table")),
            }
        }
        None => match table
            .entry(seg.name.clone())
            .or_insert_with(|| Value::Table(Table::new()))
        {
            Value::Table(t) => t,
            _ => return Err(format!("{here} is not a table")),
        },
    };
    *at = match seg.index {
        Some(i) => format!("{here}[{i}]"),
        None => here,
    };
    Ok(next)
}

/// `bomb[0].c` → `[bomb[0], c]`.
fn parse_key(key: &str) -> Result<Vec<Segment>, String> {
    let bad = || {
        format!(
            "{key:?} is not a key: expected the scene's path to it, such as bomb[0].c, \
             ground.friction or mesh.subdivision"
        )
    };
    let mut path = Vec::new();
    for part in key.split('.') {
        let (name, index) = match part.split_once('[') {
            None => (part, None),
            Some((name, rest)) => {
                let digits = rest.strip_suffix(']').ok_or_else(bad)?;
                if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
                    return Err(bad());
                }
                (name, Some(digits.parse::<usize>().map_err(|_| bad())?))
            }
        };
        let name_ok = !name.is_empty()
            && name
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
        if !name_ok {
            return Err(bad());
        }
        path.push(Segment {
            name: name.to_owned(),
            index,
        });
    }
    Ok(path)
}

/// Splits a value list on the commas outside brackets, braces and quotes, so that
/// `[0, 1, 0],[1, 0, 0]` is two arrays.
fn split_list(list: &str) -> Result<Vec<String>, String> {
    let mut items = Vec::new();
    let (mut depth, mut quote, mut cur) = (0i32, None::<char>, String::new());
    for ch in list.chars() {
        match (quote, ch) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(ch),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                items.push(std::mem::take(&mut cur));
                continue;
            }
            (None, _) => {}
        }
        cur.push(ch);
    }
    items.push(cur);
    let items: Vec<String> = items.into_iter().map(|s| s.trim().to_owned()).collect();
    if items.iter().all(String::is_empty) {
        return Err("an empty list of values".into());
    }
    if items.iter().any(String::is_empty) {
        return Err("an empty value in the list (two commas in a row, or one at an end)".into());
    }
    Ok(items)
}

/// A TOML value (`0.05`, `inf`, `true`, `"area"`, `[0.0, 1.0, 0.0]`); a bare word
/// such as `area`, `adaptive` or `meshes/rock.obj` is taken as the string it spells.
fn parse_value(text: &str) -> Result<Value, String> {
    if let Ok(mut t) = toml::from_str::<Table>(&format!("v = {text}"))
        && t.len() == 1
        && let Some(v) = t.remove("v")
    {
        return Ok(v);
    }
    // Paths too (`meshes/rock.obj`, `../bunny.obj`); not a leading digit or sign, so a
    // mistyped number (`0.1.2`) is refused as one.
    let bare = text.starts_with(|c: char| c.is_ascii_alphabetic() || matches!(c, '.' | '/' | '_'))
        && text
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'_' | b'-' | b'.' | b'/'));
    if bare {
        return Ok(Value::String(text.to_owned()));
    }
    Err(format!(
        "{text} is not a value: expected a number, true or false, a word or \"string\", \
         or an [array]"
    ))
}

/// The variants of `varies`: for each, the index of its value in every list. A
/// Cartesian product in the order given, the last key fastest; or with `zip` the
/// lists side by side (all of one length).
pub fn expand(varies: &[Vary], zip: bool) -> Result<Vec<Vec<usize>>, String> {
    let lens: Vec<usize> = varies.iter().map(|v| v.values.len()).collect();
    if zip {
        let n = lens.first().copied().unwrap_or(0);
        if let Some(v) = varies.iter().find(|v| v.values.len() != n) {
            return Err(format!(
                "--zip pairs the lists, so they must be of one length: {} has {n} values, {} has {}",
                varies[0].key,
                v.key,
                v.values.len()
            ));
        }
        return Ok((0..n).map(|i| vec![i; varies.len()]).collect());
    }
    let total = lens
        .iter()
        .try_fold(1usize, |acc, &n| acc.checked_mul(n))
        .filter(|&t| t <= MAX_VARIANTS)
        .ok_or_else(|| {
            format!(
                "the lists' product has more than {MAX_VARIANTS} variants ({})",
                lens.iter()
                    .map(usize::to_string)
                    .collect::<Vec<_>>()
                    .join(" × ")
            )
        })?;
    let mut out = Vec::with_capacity(total);
    let mut idx = vec![0usize; lens.len()];
    for _ in 0..total {
        out.push(idx.clone());
        // The odometer: the last key turns fastest.
        for (d, len) in idx.iter_mut().zip(&lens).rev() {
            *d += 1;
            if *d < *len {
                break;
            }
            *d = 0;
        }
    }
    Ok(out)
}

/// A variant's folder name: `key=value` per key joined by `_`, the key without its
/// brackets (`bomb0.c=0.05`), each run of characters outside `[A-Za-z0-9.+-]` in a
/// value written as one `-` (`[0, 1, 0]` → `0-1-0`).
pub fn folder_name(pairs: &[(&str, &str)]) -> String {
    pairs
        .iter()
        .map(|(key, value)| {
            let key: String = key.chars().filter(|c| !matches!(c, '[' | ']')).collect();
            format!("{key}={}", safe_value(value))
        })
        .collect::<Vec<_>>()
        .join("_")
}

fn safe_value(value: &str) -> String {
    let mut out = String::new();
    let mut gap = false;
    for c in value.chars() {
        if c.is_ascii_alphanumeric() || matches!(c, '.' | '+' | '-') {
            if gap && !out.is_empty() {
                out.push('-');
            }
            gap = false;
            out.push(c);
        } else {
            gap = true;
        }
    }
    if out.is_empty() { "-".into() } else { out }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    fn doc(text: &str) -> Table {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn keys_values_and_lists_parse() {
        let v = Vary::parse("bomb[1].position=[0, 1, 0], [1,0,0] ,inf").unwrap();
        assert_eq!(v.key, "bomb[1].position");
        let texts: Vec<&str> = v.values.iter().map(|(t, _)| t.as_str()).collect();
        assert_eq!(texts, ["[0, 1, 0]", "[1,0,0]", "inf"]);
        assert_eq!(v.values[2].1, Value::Float(f64::INFINITY));
        let m = Vary::parse("physics.mass=area,\"uniform\"").unwrap();
        assert_eq!(m.values[0].1, Value::String("area".into()));
        assert_eq!(m.values[1].1, Value::String("uniform".into()));
        let p = Vary::parse("mesh.path=../bunny.obj,meshes/a_b-c.glb").unwrap();
        assert_eq!(p.values[0].1, Value::String("../bunny.obj".into()));
        assert_eq!(p.values[1].1, Value::String("meshes/a_b-c.glb".into()));
        for bad in ["bomb[0].c", "bomb[0].c=", "bomb[0].c= , ", "bomb[0].c=1,,2"] {
            assert!(Vary::parse(bad).is_err(), "{bad}");
        }
        for bad in ["bomb[x].c=1", "bomb[0.c=1", ".c=1", "bomb[0]c=1", "a b=1"] {
            assert!(Vary::parse(bad).unwrap_err().contains("not a key"), "{bad}");
        }
        assert!(Vary::parse("g.f=0.1,0.1").unwrap_err().contains("twice"));
        assert!(
            Vary::parse("g.f=0.1.2")
                .unwrap_err()
                .contains("not a value")
        );
        assert!(Vary::parse("g.f=1\nx = 2").is_err());
    }

    #[test]
    fn values_are_set_at_their_paths_and_missing_tables_made() {
        let mut d = doc("[[bomb]]\nc = 0.1\n[[bomb]]\nc = 0.2\n");
        Vary::parse("bomb[1].c=0.5")
            .unwrap()
            .apply(&mut d, 0)
            .unwrap();
        Vary::parse("ground.friction=0.7")
            .unwrap()
            .apply(&mut d, 0)
            .unwrap();
        assert_eq!(
            d,
            doc("[[bomb]]\nc = 0.1\n[[bomb]]\nc = 0.5\n[ground]\nfriction = 0.7\n")
        );
        let e = Vary::parse("bomb[2].c=1")
            .unwrap()
            .apply(&mut d, 0)
            .unwrap_err();
        assert!(
            e.contains("index out of range: the scene has 2 [[bomb]] tables"),
            "{e}"
        );
        let e = Vary::parse("collider[0].k=1")
            .unwrap()
            .apply(&mut d, 0)
            .unwrap_err();
        assert!(e.contains("has 0 [[collider]] tables"), "{e}");
        let e = Vary::parse("bomb[0].c.x=1")
            .unwrap()
            .apply(&mut d, 0)
            .unwrap_err();
        assert!(e.contains("bomb[0].c is not a table"), "{e}");
        let e = Vary::parse("bomb[0]=1")
            .unwrap()
            .apply(&mut d, 0)
            .unwrap_err();
        assert!(e.contains("name a field"), "{e}");
    }

    #[test]
    fn products_turn_the_last_key_fastest_and_zips_pair() {
        let a = Vary::parse("a.x=1,2").unwrap();
        let b = Vary::parse("a.y=1,2,3").unwrap();
        let p = expand(&[a.clone(), b.clone()], false).unwrap();
        assert_eq!(
            p,
            [[0, 0], [0, 1], [0, 2], [1, 0], [1, 1], [1, 2]].map(Vec::from)
        );
        let e = expand(&[a.clone(), b], true).unwrap_err();
        assert!(e.contains("a.x has 2 values, a.y has 3"), "{e}");
        let c = Vary::parse("a.z=5,6").unwrap();
        assert_eq!(
            expand(&[a, c], true).unwrap(),
            [[0, 0], [1, 1]].map(Vec::from)
        );
    }

    #[test]
    fn folder_names_are_filesystem_safe() {
        assert_eq!(folder_name(&[("bomb[0].c", "0.05")]), "bomb0.c=0.05");
        assert_eq!(
            folder_name(&[
                ("bomb[1].position", "[0, -1, 2.5]"),
                ("physics.mass", "\"area\"")
            ]),
            "bomb1.position=0--1-2.5_physics.mass=area"
        );
        assert_eq!(folder_name(&[("a.b", "\"\"")]), "a.b=-");
    }
}
