//! What the model and scenario readers share about reading TOML: tables that refuse to be
//! read from arrays ([`Table`]), and the TOML reader's type errors reworded to say what the
//! file has and what the key needs ([`message`]).

use core::fmt;
use core::ops::Deref;

use serde::de::{Deserialize, Deserializer, MapAccess, Visitor};
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// A table of the file (`[x]`, an item of `[[x]]`, or `{ … }`), read into `T`.
///
/// serde's derived structs also accept an array of their fields in declaration order; a file
/// has no use for that, and it makes `[[control]]` read as `control`'s first field (`invalid
/// type: map, expected f64`). `Table` refuses anything but a table: ``invalid type: an array,
/// expected a table``.
#[derive(Debug, Default)]
pub(crate) struct Table<T>(pub T);

impl<T> Deref for Table<T> {
    type Target = T;

    fn deref(&self) -> &T {
        &self.0
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Table<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        T::deserialize(TablesOnly(deserializer)).map(Table)
    }
}

/// A deserializer that hands its visitor tables only.
struct TablesOnly<D>(D);

impl<'de, D: Deserializer<'de>> Deserializer<'de> for TablesOnly<D> {
    type Error = D::Error;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, D::Error> {
        self.0.deserialize_any(MapsOnly(visitor))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, D::Error> {
        self.0.deserialize_struct(name, fields, MapsOnly(visitor))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
        ignored_any
    }
}

/// A visitor that passes maps on to the one it wraps and refuses everything else.
struct MapsOnly<V>(V);

impl<'de, V: Visitor<'de>> Visitor<'de> for MapsOnly<V> {
    type Value = V::Value;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a table")
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<V::Value, A::Error> {
        self.0.visit_map(map)
    }
}

/// The TOML reader's message for `error` in `text`, in the file's terms: what serde calls a
/// `map` is a table (or a date-time, which the reader hands over as one), a `sequence` an
/// array, `f64` a number, an integer beyond 64 bits says so, and a name given as something
/// else than a string says what is expected.
pub(crate) fn message(text: &str, error: &toml::de::Error) -> String {
    let message = error.message();
    let Some(rest) = message.strip_prefix("invalid type: ") else {
        return match message {
            "floating-point number overflowed" => {
                "the number overflows a 64-bit float (beyond ±1.8e308)".to_owned()
            }
            "integer number overflowed" => "the integer overflows 128 bits".to_owned(),
            // A key that takes one of a list of names was given something else.
            "wanted string or table" => "invalid type: expected a name (a string)".to_owned(),
            _ => message.to_owned(),
        };
    };
    let (found, expected) = rest.split_once(", expected ").unwrap_or((rest, ""));
    let found = match found {
        "map" => match error.span().and_then(|s| datetime_at(text, s.start)) {
            Some(datetime) => format!("a date-time `{datetime}`"),
            None => "a table".to_owned(),
        },
        "sequence" => "an array".to_owned(),
        other => match other
            .split_once(" as i128")
            .or(other.split_once(" as u128"))
        {
            Some((integer, _)) => format!("{integer}, beyond the 64-bit range"),
            None => other.to_owned(),
        },
    };
    let expected = match expected {
        "f64" => "a number",
        "i64" | "u64" | "usize" => "an integer",
        "a sequence" => "an array",
        other => other,
    };
    format!("invalid type: {found}, expected {expected}")
}

/// The date-time written at byte `offset` of `text`, if there is one.
fn datetime_at(text: &str, offset: usize) -> Option<String> {
    let root = DeTable::parse_recoverable(text).0;
    let mut found = None;
    leaves(root.get_ref(), &mut |value| {
        if value.span().start == offset
            && let DeValue::Datetime(d) = value.get_ref()
        {
            found = Some(d.to_string());
        }
    });
    found
}

/// Calls `f` with every leaf value under `table`.
fn leaves(table: &DeTable<'_>, f: &mut dyn FnMut(&Spanned<DeValue<'_>>)) {
    fn value(v: &Spanned<DeValue<'_>>, f: &mut dyn FnMut(&Spanned<DeValue<'_>>)) {
        match v.get_ref() {
            DeValue::Table(t) => leaves(t, f),
            DeValue::Array(items) => items.iter().for_each(|item| value(item, f)),
            _ => f(v),
        }
    }
    table.values().for_each(|v| value(v, f));
}

/// The top-level keys of `text` as the TOML reader sees them before converting any value
/// (so a number that overflows does not hide them), as much of the file as it can read.
pub(crate) fn top_level_keys(text: &str) -> Vec<String> {
    let root = DeTable::parse_recoverable(text).0;
    root.get_ref()
        .keys()
        .map(|k| k.get_ref().to_string())
        .collect()
}

#[cfg(test)]
mod tests {
    use serde::Deserialize;

    use super::{Table, message};

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Inner {
        rate: Option<f64>,
    }

    #[derive(Debug, Deserialize)]
    struct Outer {
        log: Option<Table<Inner>>,
        mass: Option<f64>,
    }

    fn refusal(text: &str) -> String {
        let error = toml::from_str::<Outer>(text).unwrap_err();
        message(text, &error)
    }

    /// A table is read; an array of tables, or an array of the fields, is refused.
    #[test]
    fn tables_only() {
        let ok: Outer = toml::from_str("[log]\nrate = 2.0\n").unwrap();
        assert_eq!((ok.log.unwrap().rate, ok.mass), (Some(2.0), None));
        for text in ["[[log]]\nrate = 2.0\n", "log = [2.0]\n"] {
            let m = refusal(text);
            assert_eq!(m, "invalid type: an array, expected a table", "{text}");
        }
    }

    /// The top-level keys of a file the TOML reader refuses, before and after the error.
    #[test]
    fn keys_of_a_broken_file() {
        let keys = super::top_level_keys("name = = 1\nmass = 1e400\n[[body]]\nname = \"b\"\n");
        assert!(keys.iter().any(|k| k == "body"), "{keys:?}");
    }

    /// A date-time, an inline table and a huge integer where a number is expected.
    #[test]
    fn type_errors_say_what_was_found() {
        let m = refusal("mass = 1979-05-27T07:32:00Z\n");
        assert_eq!(
            m,
            "invalid type: a date-time `1979-05-27T07:32:00Z`, expected a number"
        );
        let m = refusal("mass = { a = 1 }\n");
        assert_eq!(m, "invalid type: a table, expected a number");
        let m = refusal("mass = 12345678901234567890123\n");
        assert_eq!(
            m,
            "invalid type: integer `12345678901234567890123`, beyond the 64-bit range, \
             expected a number"
        );
        assert!(refusal("mass = 1e400\n").contains("overflows a 64-bit float"));
    }
}
