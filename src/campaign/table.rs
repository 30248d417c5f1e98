//! A campaign's rows as one table: the union of their columns, in the order they first
//! appear (a row without a column, a refused run's figures, is empty there), written as CSV.

use std::io::Write;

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
