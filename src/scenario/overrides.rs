//! Overrides of a scenario's values by dotted keys (`smm run --set control.rate=500`,
//! `pydq.Scenario.with_overrides`), made on the file's TOML value tree before it is read
//! into a [`super::Scenario`]: the overridden tree is written back as TOML text and read as a
//! file is, so a value of the wrong type or out of range, or a key the format does not have,
//! is refused with the message the same value would get in a file.
//!
//! A key is a path of table keys joined by `.`; in an array of tables
//! (`[[control.tracker.allocation.barriers]]`, `[[disturbance]]`) the next part picks an item
//! by its `name`, or by its index from 0:
//! `control.tracker.allocation.barriers.w_T.condition.h_min`, `disturbance.0.amplitude`.
//! Missing tables on the way are created.

use core::fmt;

use toml::de::DeTable;
use toml::{Table, Value};

use super::ScenarioError;
use super::error::span_of;
use crate::model_file::Location;
use crate::named_settings::{Step, dotted};

/// One override: a dotted `key` and the TOML value it gets.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The dotted key (`control.tracker.end_effector_gains.k`).
    pub key: String,
    /// The value.
    pub value: Value,
}

impl Override {
    /// The override `key = value`.
    pub fn new(key: impl Into<String>, value: impl Into<Value>) -> Self {
        Self {
            key: key.into(),
            value: value.into(),
        }
    }

    /// Reads `key=value` (`smm run --set`): the value is read as a TOML value (`500`, `1e-3`,
    /// `true`, `"qp"`, `[0.5, 1.0, -0.08]`, `{ type = "hold" }`); a bare word that is not
    /// TOML (`qp`, `w_T`, `../models/x.toml`) is taken as a string.
    pub fn parse(assignment: &str) -> Result<Self, String> {
        let Some((key, value)) = assignment.split_once('=') else {
            return Err(format!(
                "`{assignment}`: an override is `key=value` (e.g. `control.rate=500`)"
            ));
        };
        let (key, value) = (key.trim(), value.trim());
        if key.is_empty() {
            return Err(format!("`{assignment}`: the key is empty"));
        }
        // A name or a path; a number (a digit or a sign first) is never taken for a string.
        let bare = value.starts_with(|c: char| c.is_ascii_alphabetic() || "_./".contains(c))
            && value
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-./".contains(c));
        match toml::from_str::<Table>(&format!("value = {value}")) {
            Ok(mut t) if t.len() == 1 && t.contains_key("value") => Ok(Self::new(
                key,
                t.remove("value").unwrap_or(Value::Boolean(false)),
            )),
            _ if bare => Ok(Self::new(key, Value::String(value.to_owned()))),
            Ok(_) => Err(format!(
                "`{assignment}`: the value is more than one TOML value"
            )),
            Err(e) => Err(format!(
                "`{assignment}`: the value is not a TOML value: {}",
                e.message()
            )),
        }
    }
}

impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}", self.key, inline(&self.value))
    }
}

/// `value` as TOML writes it inline.
fn inline(value: &Value) -> String {
    let mut t = Table::new();
    t.insert("v".into(), value.clone());
    toml::to_string(&toml::Value::Table(t))
        .ok()
        .and_then(|s| s.strip_prefix("v = ").map(|s| s.trim_end().to_owned()))
        .unwrap_or_else(|| format!("{value:?}"))
}

/// The text of `text` with every override applied, in order, and where each one landed.
pub(super) struct Applied {
    /// The overridden scenario, as TOML.
    pub text: String,
    /// Each override's resolved path in it.
    paths: Vec<Vec<Step>>,
}

/// Applies `overrides` to the scenario `text` (already known to be TOML); `origin` names it in
/// errors. Refuses a key that goes through a value that is not a table, or that names an item
/// of an array of tables it does not have.
pub(super) fn apply(
    text: &str,
    origin: &str,
    overrides: &[Override],
) -> Result<Applied, ScenarioError> {
    let mut root: Table = toml::from_str(text).map_err(|e| ScenarioError::Override {
        origin: origin.to_owned(),
        assignment: String::new(),
        message: format!("the scenario is not TOML: {e}"),
    })?;
    let mut paths = Vec::with_capacity(overrides.len());
    for o in overrides {
        let path =
            set(&mut root, &o.key, o.value.clone()).map_err(|message| ScenarioError::Override {
                origin: origin.to_owned(),
                assignment: o.to_string(),
                message,
            })?;
        paths.push(path);
    }
    let text = toml::to_string(&root).map_err(|e| ScenarioError::Override {
        origin: origin.to_owned(),
        assignment: String::new(),
        message: format!("cannot write the overridden scenario: {e}"),
    })?;
    Ok(Applied { text, paths })
}

/// Sets `key` (dotted) of `root` to `value`, creating missing tables on the way; the resolved
/// path.
fn set(root: &mut Table, key: &str, value: Value) -> Result<Vec<Step>, String> {
    let parts: Vec<&str> = key.split('.').map(str::trim).collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err("a dotted key has an empty part".to_owned());
    }
    let mut steps = Vec::new();
    let mut table = root;
    let mut k = 0;
    loop {
        let part = parts[k];
        steps.push(Step::Key(part.to_owned()));
        if k + 1 == parts.len() {
            table.insert(part.to_owned(), value);
            return Ok(steps);
        }
        let here = parts[..=k].join(".");
        let entry = table
            .entry(part.to_owned())
            .or_insert_with(|| Value::Table(Table::new()));
        let of_tables = |items: &[Value]| !items.is_empty() && items.iter().all(Value::is_table);
        match &*entry {
            Value::Table(_) => {}
            Value::Array(items) if of_tables(items) => {}
            other => {
                return Err(format!(
                    "`{here}` is {}, not a table: it has no `{}`",
                    kind(other),
                    parts[k + 1]
                ));
            }
        }
        table = match entry {
            Value::Array(items) => {
                k += 1;
                let index = item(items, parts[k], &here)?;
                steps.push(Step::Index(index));
                if k + 1 == parts.len() {
                    items[index] = value;
                    return Ok(steps);
                }
                match &mut items[index] {
                    Value::Table(t) => t,
                    _ => return Err(format!("`{here}` is not an array of tables")),
                }
            }
            Value::Table(t) => t,
            other => return Err(format!("`{here}` is {}, not a table", kind(other))),
        };
        k += 1;
    }
}

/// The index of the item of `items` (the array of tables `key`) that `part` names: by its
/// `name`, or by its index.
fn item(items: &[Value], part: &str, key: &str) -> Result<usize, String> {
    let names: Vec<&str> = items
        .iter()
        .filter_map(|t| t.get("name").and_then(Value::as_str))
        .collect();
    if let Some(i) = items
        .iter()
        .position(|t| t.get("name").and_then(Value::as_str) == Some(part))
    {
        return Ok(i);
    }
    match part.parse::<usize>() {
        Ok(i) if i < items.len() => Ok(i),
        _ => {
            let by_name = if names.is_empty() {
                String::new()
            } else {
                let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
                format!(" by name ({}) or", quoted.join(", "))
            };
            Err(format!(
                "`{key}` has no item `{part}`: its {} items are addressed{by_name} by index (0 to {})",
                items.len(),
                items.len() - 1
            ))
        }
    }
}

/// What kind of TOML value `v` is, for messages.
fn kind(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) | Value::Float(_) => "a number",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date-time",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

impl Applied {
    /// `error`, found reading [`Self::text`]: if it is located at a value an override set
    /// (or inside it), the override's error with the same message, naming `origin`;
    /// otherwise `error` itself.
    pub fn locate(
        &self,
        error: ScenarioError,
        origin: &str,
        overrides: &[Override],
    ) -> ScenarioError {
        let Some(at) = error.location().cloned() else {
            return error;
        };
        let Ok(root) = DeTable::parse(&self.text) else {
            return error;
        };
        let text = error.to_string();
        let message = text
            .strip_prefix(&format!("{at}: "))
            .unwrap_or(&text)
            .to_owned();
        // An error about a key that holds an override's value (a table the reader cannot look
        // into, such as a barrier's `condition`) carries that key.
        let about = match &error {
            ScenarioError::Invalid { key, .. } => key.as_deref(),
            _ => None,
        };
        let inside = |path: &[Step]| {
            span_of(root.get_ref(), path).is_some_and(|span| {
                let start = Location::of(&at.origin, &self.text, span.start);
                let end = Location::of(&at.origin, &self.text, span.end);
                (start.line, start.column) <= (at.line, at.column)
                    && (at.line, at.column) <= (end.line, end.column)
            })
        };
        let below = |path: &[Step]| {
            about.is_some_and(|key| {
                dotted(path)
                    .strip_prefix(key)
                    .is_some_and(|rest| rest.starts_with(['.', '[']))
            })
        };
        let pairs = || self.paths.iter().zip(overrides).rev();
        // The last override the error is located in; else the one override below its key.
        let mut under = pairs().filter(|(path, _)| below(path));
        let hit = pairs()
            .find(|(path, _)| inside(path))
            .or_else(|| under.next().filter(|_| under.next().is_none()));
        let Some((_, o)) = hit else { return error };
        ScenarioError::Override {
            origin: origin.to_owned(),
            assignment: o.to_string(),
            message,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn assignments_read_toml_values_or_strings() {
        let o = Override::parse("control.rate=500").unwrap();
        assert_eq!(
            (o.key.as_str(), &o.value),
            ("control.rate", &Value::Integer(500))
        );
        let o = Override::parse(" x = [1, 2.5] ").unwrap();
        assert_eq!(o.to_string(), "x = [1, 2.5]");
        assert_eq!(
            Override::parse("control.tracker.allocation.method=qp")
                .unwrap()
                .value,
            Value::String("qp".into())
        );
        assert_eq!(
            Override::parse("model=../models/x.toml").unwrap().value,
            Value::String("../models/x.toml".into())
        );
        // Not a way to add tables, and no number is taken for a string.
        assert!(Override::parse("duration=1\n[log]").is_err());
        let e = Override::parse("duration=1e400").unwrap_err();
        assert!(e.contains("not a TOML value"), "{e}");
        assert!(Override::parse("duration").is_err());
        assert!(Override::parse("=3").is_err());
    }

    #[test]
    fn items_of_arrays_are_addressed_by_name_or_index() {
        let mut root: Table =
            toml::from_str("[[b]]\nname = \"x\"\na = 1\n[[b]]\nname = \"y\"\na = 2\n").unwrap();
        set(&mut root, "b.y.a", Value::Integer(5)).unwrap();
        set(&mut root, "b.0.a", Value::Integer(7)).unwrap();
        let items = root["b"].as_array().unwrap();
        assert_eq!(items[0]["a"].as_integer(), Some(7));
        assert_eq!(items[1]["a"].as_integer(), Some(5));
        let e = set(&mut root, "b.z.a", Value::Integer(1)).unwrap_err();
        assert!(
            e.contains("`b` has no item `z`") && e.contains("`x`, `y`"),
            "{e}"
        );
        let e = set(&mut root, "b.x.a.c", Value::Integer(1)).unwrap_err();
        assert_eq!(e, "`b.x.a` is a number, not a table: it has no `c`");
        assert!(set(&mut root, "b..a", Value::Integer(1)).is_err());
        set(&mut root, "new.table.key", Value::Boolean(true)).unwrap();
        assert_eq!(root["new"]["table"]["key"].as_bool(), Some(true));
    }
}
