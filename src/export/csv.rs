//! A [`Table`] as a CSV file through the `csv` crate: a header of the column names, one
//! record per row, fields quoted where they need it (a sentence with a comma).

use std::io::Write;

use super::table::Table;
use super::EncodeError;

/// Writes `t` to `w` as CSV; `w` back, to be flushed.
pub fn write<W: Write>(t: &Table, w: W) -> Result<W, EncodeError> {
    let mut out = csv::Writer::from_writer(w);
    out.write_record(t.columns.iter().map(|c| c.name))?;
    let mut record = Vec::with_capacity(t.columns.len());
    for i in 0..t.rows() {
        record.clear();
        record.extend(t.columns.iter().map(|c| c.values.text(i)));
        out.write_record(&record)?;
    }
    out.into_inner()
        .map_err(|e| EncodeError::Csv(csv::Error::from(e.into_error())))
}
