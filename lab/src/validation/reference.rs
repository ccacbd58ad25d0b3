//! The experimental reference data under `data/validation/`, compiled in: CSV files whose `#`
//! lines give the source and definitions, then one header row, then numbers. Two-column
//! files (optionally with a leading `series` column that names several curves in one file)
//! are read as curves ([`parse`]); files with more columns as tables ([`parse_table`]).

use mps::error::Error;

/// `(file name, contents)` of every reference file.
pub const FILES: [(&str, &str); 7] = [
    (
        "martin_moyce_1952_n2_2_front_table2.csv",
        include_str!("../../../data/validation/martin_moyce_1952_n2_2_front_table2.csv"),
    ),
    (
        "martin_moyce_1952_n2_2_height_table6.csv",
        include_str!("../../../data/validation/martin_moyce_1952_n2_2_height_table6.csv"),
    ),
    (
        "martin_moyce_1952_n2_1_front_table1.csv",
        include_str!("../../../data/validation/martin_moyce_1952_n2_1_front_table1.csv"),
    ),
    (
        "martin_moyce_1952_n2_2_front_fig3_digitized_pysph.csv",
        include_str!(
            "../../../data/validation/martin_moyce_1952_n2_2_front_fig3_digitized_pysph.csv"
        ),
    ),
    (
        "koshizuka_oka_1996_front.csv",
        include_str!("../../../data/validation/koshizuka_oka_1996_front.csv"),
    ),
    (
        "lobovsky2014_H300_sensor2_percentiles_1kHz.csv",
        include_str!("../../../data/validation/lobovsky2014_H300_sensor2_percentiles_1kHz.csv"),
    ),
    (
        "lobovsky2014_H300_peak_statistics.csv",
        include_str!("../../../data/validation/lobovsky2014_H300_peak_statistics.csv"),
    ),
];

/// One curve of a reference file, as (abscissa, ordinate) pairs in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    pub series: Option<String>,
    pub points: Vec<(f64, f64)>,
}

/// Why a reference file could not be used.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DataError {
    pub line: usize,
    pub reason: String,
}

impl std::fmt::Display for DataError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}: {}", self.line, self.reason)
    }
}

impl std::error::Error for DataError {}

/// A reference file of named numeric columns.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// The values of column `name`, in file order.
    pub fn column(&self, name: &str) -> Result<Vec<f64>, Error> {
        let k = self
            .columns
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| Error::Data(format!("no column '{name}' in {:?}", self.columns)))?;
        Ok(self.rows.iter().map(|r| r[k]).collect())
    }
}

/// A data row: its line number and its fields.
type Record<'a> = (usize, Vec<&'a str>);

/// The header and the data rows (with their line numbers) of a reference CSV: `#` lines and
/// blank lines are skipped, the first other line is the header, and every row must have as
/// many fields as it.
fn records(text: &str) -> Result<(Vec<&str>, Vec<Record<'_>>), DataError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (_, header) = lines.next().ok_or(DataError {
        line: 0,
        reason: "no header row".into(),
    })?;
    let columns: Vec<&str> = header.split(',').map(str::trim).collect();
    let rows = lines
        .map(|(line, row)| {
            let fields: Vec<&str> = row.split(',').map(str::trim).collect();
            if fields.len() == columns.len() {
                Ok((line, fields))
            } else {
                Err(DataError {
                    line,
                    reason: format!("{} fields, header has {}", fields.len(), columns.len()),
                })
            }
        })
        .collect::<Result<_, _>>()?;
    Ok((columns, rows))
}

/// `field` of data line `line` as a number.
fn number(line: usize, field: &str) -> Result<f64, DataError> {
    field.parse::<f64>().map_err(|_| DataError {
        line,
        reason: format!("'{field}' is not a number"),
    })
}

/// Parses a reference CSV of numbers under one header row (`#` lines and blank lines
/// skipped).
pub fn parse_table(text: &str) -> Result<Table, DataError> {
    let (columns, records) = records(text)?;
    let rows = records
        .iter()
        .map(|(line, fields)| fields.iter().map(|f| number(*line, f)).collect())
        .collect::<Result<_, _>>()?;
    Ok(Table {
        columns: columns.into_iter().map(String::from).collect(),
        rows,
    })
}

/// The built-in reference file `file` as a table.
pub fn table(file: &str) -> Result<Table, Error> {
    let text = text_of(file)?;
    parse_table(text).map_err(|e| Error::Data(format!("{file}: {e}")))
}

fn text_of(file: &str) -> Result<&'static str, Error> {
    FILES
        .iter()
        .find(|(name, _)| *name == file)
        .map(|(_, text)| *text)
        .ok_or_else(|| Error::Data(format!("no reference file {file}")))
}

/// Parses a reference CSV: `#` lines and blank lines are skipped, the first other line is the
/// header; the last two columns are the abscissa and ordinate, a leading `series` column
/// (if any) splits the rows into curves.
pub fn parse(text: &str) -> Result<Vec<Curve>, DataError> {
    let (columns, records) = records(text)?;
    let has_series = columns.first() == Some(&"series");
    let numeric = if has_series { 1 } else { 0 };
    if columns.len() != numeric + 2 {
        return Err(DataError {
            line: 1,
            reason: format!(
                "expected two numeric columns, header is '{}'",
                columns.join(",")
            ),
        });
    }
    let mut curves: Vec<Curve> = Vec::new();
    for (line, fields) in records {
        let point = (
            number(line, fields[numeric])?,
            number(line, fields[numeric + 1])?,
        );
        let series = has_series.then(|| fields[0].to_string());
        match curves.last_mut() {
            Some(curve) if curve.series == series => curve.points.push(point),
            _ => curves.push(Curve {
                series,
                points: vec![point],
            }),
        }
    }
    Ok(curves)
}

/// The curve called `series` (or the only curve of a file without series).
pub fn curve<'a>(curves: &'a [Curve], series: Option<&str>) -> Option<&'a Curve> {
    curves.iter().find(|c| c.series.as_deref() == series)
}

/// The curve `series` of the built-in reference file `file`.
pub fn reference(file: &str, series: Option<&str>) -> Result<Curve, Error> {
    let curves = parse(text_of(file)?).map_err(|e| Error::Data(format!("{file}: {e}")))?;
    curve(&curves, series)
        .cloned()
        .ok_or_else(|| Error::Data(format!("{file}: no series {series:?}")))
}
