//! `--set KEY=VALUE`: changes to a scenario's TOML document before it is read. Keys are the dotted
//! paths of [`super::keys::SCENARIO_KEYS`] with an index for
//! arrays of tables (`input[1].value`); values are TOML values, or strings when they do not
//! parse as one.

use super::keys::{self, Shape};
use crate::error::Param;
use crate::error::{Error, Result};

/// One override `KEY=VALUE`.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The key path as written (`controller.pid.kp`, `input[0].at`).
    pub key: String,
    /// The value: a TOML value, or the text as a string.
    pub value: toml::Value,
}

impl Override {
    /// Parses `KEY=VALUE`: VALUE as a TOML value (`60`, `[-1,-2,-3]`, `{re = -2, im = 1}`,
    /// `"text"`), otherwise as the string itself (`1/(s-1)`, `pid`).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`--set`) without `=` or with an empty key.
    ///
    /// # Example
    /// ```
    /// use delaystab::sim::scenario::Override;
    /// let o = Override::parse("controller.poles=[-1,-2.5]")?;
    /// assert_eq!(o.key, "controller.poles");
    /// assert_eq!(o.value.as_array().map(|a| a.len()), Some(2));
    /// let s = Override::parse("plant.transfer=1/(s-1)")?;
    /// assert_eq!(s.value.as_str(), Some("1/(s-1)"));
    /// # Ok::<(), delaystab::Error>(())
    /// ```
    pub fn parse(text: &str) -> Result<Override> {
        let (key, raw) = text.split_once('=').ok_or_else(|| {
            Error::invalid(
                Param::Override,
                format!("expected KEY=VALUE (e.g. simulation.t_end=60), got {text:?}"),
            )
        })?;
        let key = key.trim();
        if key.is_empty() {
            return Err(Error::invalid(
                Param::Override,
                format!("empty key in {text:?}"),
            ));
        }
        let raw = raw.trim();
        let value = toml::from_str::<toml::Table>(&format!("v = {raw}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(raw.to_string()));
        Ok(Override {
            key: key.to_string(),
            value,
        })
    }
}

impl std::str::FromStr for Override {
    type Err = Error;
    fn from_str(s: &str) -> Result<Override> {
        Override::parse(s)
    }
}

/// One segment of a key path: a name and an optional index.
fn segments(key: &str) -> Result<Vec<(&str, Option<usize>)>> {
    let bad = |why: &str| Error::scenario(key, format!("bad key path in --set: {why}"));
    key.split('.')
        .map(|seg| match seg.split_once('[') {
            None if seg.is_empty() => Err(bad("empty segment")),
            None => Ok((seg, None)),
            Some((name, rest)) => {
                let idx = rest
                    .strip_suffix(']')
                    .and_then(|i| i.parse::<usize>().ok())
                    .ok_or_else(|| bad("an index is written [N], e.g. input[0].at"))?;
                Ok((name, Some(idx)))
            }
        })
        .collect()
}

/// Applies one override to a document, creating missing tables (and appending an entry
/// `input[N]` when N is the number of entries).
///
/// # Errors
/// [`Error::Scenario`] naming the key: not a scenario key (the message lists the keys
/// allowed there), an index on a key that is not an array of tables or missing on one that
/// is, an index past the end, or a path through a value that is not a table.
pub fn apply(doc: &mut toml::Table, o: &Override) -> Result<()> {
    let segs = segments(&o.key)?;
    let mut pattern = String::new();
    let mut cur = doc;
    for (n, &(name, idx)) in segs.iter().enumerate() {
        let parent = pattern.clone();
        pattern = if parent.is_empty() {
            name.to_string()
        } else {
            format!("{parent}.{name}")
        };
        let Some(row) = keys::lookup(&pattern) else {
            let known: Vec<&str> = keys::children(&parent)
                .map(|d| d.key.rsplit('.').next().unwrap_or(d.key))
                .collect();
            let place = match keys::lookup(&parent).map(|d| d.shape) {
                None => "top-level tables".to_string(),
                Some(Shape::ArrayOfTables) => format!("keys in [[{parent}]]"),
                Some(_) => format!("keys in [{parent}]"),
            };
            return Err(Error::scenario(
                &o.key,
                format!(
                    "unknown scenario key in --set; the {place} are: {} (docs/scenario.md)",
                    known.join(", ")
                ),
            ));
        };
        let last = n + 1 == segs.len();
        match (row.shape, idx) {
            (Shape::ArrayOfTables, None) if !last => {
                return Err(Error::scenario(
                    &o.key,
                    format!("[[{pattern}]] is a list: give the entry, e.g. {name}[0]"),
                ));
            }
            (Shape::ArrayOfTables, _) => {}
            (_, Some(_)) => {
                return Err(Error::scenario(
                    &o.key,
                    format!("`{pattern}` is not a list of tables: no [index]"),
                ));
            }
            _ => {}
        }
        if last {
            match idx {
                None => {
                    cur.insert(name.to_string(), o.value.clone());
                }
                Some(i) => {
                    let arr = array_at(cur, name, &o.key)?;
                    let n = arr.len();
                    if i < n {
                        arr[i] = o.value.clone();
                    } else if i == n {
                        arr.push(o.value.clone());
                    } else {
                        return Err(past_end(&o.key, name, i, n));
                    }
                }
            }
            return Ok(());
        }
        let next = match idx {
            None => cur
                .entry(name.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new())),
            Some(i) => {
                let arr = array_at(cur, name, &o.key)?;
                let n = arr.len();
                if i == n {
                    arr.push(toml::Value::Table(toml::Table::new()));
                } else if i > n {
                    return Err(past_end(&o.key, name, i, n));
                }
                &mut arr[i]
            }
        };
        cur = match next {
            toml::Value::Table(t) => t,
            _ => {
                return Err(Error::scenario(
                    &o.key,
                    format!("`{pattern}` is not a table in the scenario"),
                ));
            }
        };
    }
    Ok(())
}

fn array_at<'a>(t: &'a mut toml::Table, name: &str, key: &str) -> Result<&'a mut Vec<toml::Value>> {
    match t
        .entry(name.to_string())
        .or_insert_with(|| toml::Value::Array(Vec::new()))
    {
        toml::Value::Array(a) => Ok(a),
        _ => Err(Error::scenario(
            key,
            format!("`{name}` is not a list in the scenario"),
        )),
    }
}

fn past_end(key: &str, name: &str, i: usize, n: usize) -> Error {
    Error::scenario(
        key,
        format!("the scenario has {n} [[{name}]] entries: index {i} is past the end (use 0..={n})"),
    )
}
