//! A campaign's rows as one table: the union of their columns, in the order they first
//! appear (a row without a column, a refused run's figures, is empty there), written as CSV or
//! Parquet.

use std::io::Write;
use std::sync::Arc;

use parquet::basic::{IntType, LogicalType, Repetition, Type as Physical};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::errors::ParquetError;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

use super::row::{Cell, Row};

/// The columns of `rows`, in the order they first appear.
pub fn columns(rows: &[Row]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for row in rows {
        for (name, _) in row {
            if !names.contains(name) {
                names.push(name.clone());
            }
        }
    }
    names
}

/// Writes `rows` as CSV (RFC 4180: a header line, then one line per row; text quoted when it
/// holds a comma, a quote or a line break; a missing cell, NaN and no text are empty).
pub fn write_csv(rows: &[Row], out: &mut dyn Write) -> std::io::Result<()> {
    let names = columns(rows);
    let line: Vec<String> = names.iter().map(|n| quoted(n)).collect();
    writeln!(out, "{}", line.join(","))?;
    for row in rows {
        let line: Vec<String> = names
            .iter()
            .map(
                |name| match row.iter().find(|(n, _)| n == name).map(|(_, c)| c) {
                    Some(Cell::Int(i)) => i.to_string(),
                    Some(Cell::UInt(u)) => u.to_string(),
                    Some(Cell::Float(x)) if x.is_nan() => String::new(),
                    // Shortest text that reads back to the same f64.
                    Some(Cell::Float(x)) => format!("{x:?}"),
                    Some(Cell::Text(Some(s))) => quoted(s),
                    Some(Cell::Text(None)) | None => String::new(),
                },
            )
            .collect();
        writeln!(out, "{}", line.join(","))?;
    }
    Ok(())
}

/// The type of a Parquet column: the widest of its cells'.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Int,
    UInt,
    Float,
    Text,
}

/// The kind of column `name` of `rows`: text if any cell is text, else a float if any is one,
/// else an integer (unsigned if every one is).
fn kind(rows: &[Row], name: &str) -> Kind {
    let cells = rows
        .iter()
        .filter_map(|r| r.iter().find(|(n, _)| n == name).map(|(_, c)| c));
    let mut kind = None;
    for c in cells {
        let k = match c {
            Cell::Int(_) => Kind::Int,
            Cell::UInt(_) => Kind::UInt,
            Cell::Float(_) => Kind::Float,
            Cell::Text(_) => Kind::Text,
        };
        kind = Some(match (kind, k) {
            (None, k) => k,
            (Some(Kind::Text), _) | (_, Kind::Text) => Kind::Text,
            (Some(Kind::Float), _) | (_, Kind::Float) => Kind::Float,
            (Some(a), b) if a == b => a,
            _ => Kind::Float, // signed and unsigned: as floats
        });
    }
    kind.unwrap_or(Kind::Text)
}

/// Writes `rows` as a Parquet file (one row group, no compression): integer columns as INT64
/// (the seed as unsigned), figures as DOUBLE (NaN as null), text as UTF-8 strings; every
/// column optional (null where a row has no cell).
pub fn write_parquet(rows: &[Row], out: impl Write + Send) -> Result<(), ParquetError> {
    let names = columns(rows);
    let kinds: Vec<Kind> = names.iter().map(|n| kind(rows, n)).collect();
    let fields = names
        .iter()
        .zip(&kinds)
        .map(|(name, kind)| {
            let (physical, logical) = match kind {
                Kind::Int => (Physical::INT64, None),
                Kind::UInt => (
                    Physical::INT64,
                    Some(LogicalType::Integer(IntType {
                        bit_width: 64,
                        is_signed: false,
                    })),
                ),
                Kind::Float => (Physical::DOUBLE, None),
                Kind::Text => (Physical::BYTE_ARRAY, Some(LogicalType::String)),
            };
            Type::primitive_type_builder(name, physical)
                .with_repetition(Repetition::OPTIONAL)
                .with_logical_type(logical)
                .build()
                .map(Arc::new)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let schema = Type::group_type_builder("campaign")
        .with_fields(fields)
        .build()?;
    let props = Arc::new(WriterProperties::builder().build());
    let mut writer = SerializedFileWriter::new(out, Arc::new(schema), props)?;
    let mut group = writer.next_row_group()?;
    let mut k = 0;
    while let Some(mut column) = group.next_column()? {
        let (name, kind) = (&names[k], kinds[k]);
        let cells: Vec<Option<&Cell>> = rows
            .iter()
            .map(|r| r.iter().find(|(n, _)| n == name).map(|(_, c)| c))
            .collect();
        let mut levels = Vec::with_capacity(cells.len());
        match kind {
            Kind::Int | Kind::UInt => {
                let mut values = Vec::new();
                for c in &cells {
                    let v = match c {
                        Some(Cell::Int(i)) => Some(*i),
                        // The bits of the u64, as Parquet stores an unsigned INT64.
                        Some(Cell::UInt(u)) => Some(i64::from_ne_bytes(u.to_ne_bytes())),
                        _ => None,
                    };
                    levels.push(i16::from(v.is_some()));
                    values.extend(v);
                }
                column
                    .typed::<Int64Type>()
                    .write_batch(&values, Some(&levels), None)?;
            }
            Kind::Float => {
                let mut values = Vec::new();
                for c in &cells {
                    let v = match c {
                        Some(Cell::Float(x)) if !x.is_nan() => Some(*x),
                        Some(Cell::Int(i)) => Some(*i as f64),
                        Some(Cell::UInt(u)) => Some(*u as f64),
                        _ => None,
                    };
                    levels.push(i16::from(v.is_some()));
                    values.extend(v);
                }
                column
                    .typed::<DoubleType>()
                    .write_batch(&values, Some(&levels), None)?;
            }
            Kind::Text => {
                let mut values = Vec::new();
                for c in &cells {
                    let v = match c {
                        Some(Cell::Text(Some(s))) => Some(s.clone()),
                        Some(Cell::Int(i)) => Some(i.to_string()),
                        Some(Cell::UInt(u)) => Some(u.to_string()),
                        Some(Cell::Float(x)) if !x.is_nan() => Some(format!("{x:?}")),
                        _ => None,
                    };
                    levels.push(i16::from(v.is_some()));
                    values.extend(v.map(|s| ByteArray::from(s.into_bytes())));
                }
                column
                    .typed::<ByteArrayType>()
                    .write_batch(&values, Some(&levels), None)?;
            }
        }
        column.close()?;
        k += 1;
    }
    group.close()?;
    writer.close()?;
    Ok(())
}

/// `s` as a CSV field.
fn quoted(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_with_other_columns_share_one_header() {
        let rows = vec![
            vec![
                ("index".to_owned(), Cell::Int(0)),
                ("error".to_owned(), Cell::Text(Some("a, \"b\"".into()))),
            ],
            vec![
                ("index".to_owned(), Cell::Int(1)),
                ("x".to_owned(), Cell::Float(0.1)),
                ("error".to_owned(), Cell::Text(None)),
            ],
        ];
        let mut out = Vec::new();
        write_csv(&rows, &mut out).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "index,error,x\n0,\"a, \"\"b\"\"\",\n1,,0.1\n"
        );
    }
}
