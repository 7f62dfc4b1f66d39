//! A [`Table`] as a Parquet file: one Arrow record batch, zstd-compressed column chunks,
//! typed columns (booleans, unsigned integers, doubles, UTF-8 strings; nullable where the
//! value can be missing).

use std::io::Write;
use std::sync::Arc;

use arrow_array::{
    ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array,
    UInt8Array,
};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::properties::WriterProperties;

use super::table::{Table, Values};
use super::EncodeError;

/// The zstd level of the column chunks (the `zstd` crate's default level).
const ZSTD_LEVEL: i32 = 3;

/// The Arrow array of a column and whether it can hold nulls.
fn array(v: &Values) -> (ArrayRef, bool) {
    match v {
        Values::Bool(v) => (Arc::new(BooleanArray::from(v.clone())), false),
        Values::U8(v) => (Arc::new(UInt8Array::from(v.clone())), false),
        Values::U32(v) => (Arc::new(UInt32Array::from(v.clone())), false),
        Values::OptU32(v) => (Arc::new(UInt32Array::from(v.clone())), true),
        Values::U64(v) => (Arc::new(UInt64Array::from(v.clone())), false),
        Values::OptU64(v) => (Arc::new(UInt64Array::from(v.clone())), true),
        Values::F64(v) => (Arc::new(Float64Array::from(v.clone())), false),
        Values::OptF64(v) => (Arc::new(Float64Array::from(v.clone())), true),
        Values::Str(v) => (Arc::new(StringArray::from_iter_values(v)), false),
        Values::OptStr(v) => (Arc::new(StringArray::from(v.clone())), true),
    }
}

/// The table as one Arrow record batch.
pub fn record_batch(t: &Table) -> Result<RecordBatch, arrow_schema::ArrowError> {
    let mut fields = Vec::with_capacity(t.columns.len());
    let mut arrays = Vec::with_capacity(t.columns.len());
    for c in &t.columns {
        let (a, nullable) = array(&c.values);
        let data_type: DataType = a.data_type().clone();
        fields.push(Field::new(c.name, data_type, nullable));
        arrays.push(a);
    }
    RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays)
}

/// Writes `t` to `w` as a Parquet file; `w` back, to be flushed.
pub fn write<W: Write + Send>(t: &Table, w: W) -> Result<W, EncodeError> {
    let batch = record_batch(t)?;
    let props = WriterProperties::builder()
        .set_compression(Compression::ZSTD(ZstdLevel::try_new(ZSTD_LEVEL)?))
        .build();
    let mut writer = ArrowWriter::try_new(w, batch.schema(), Some(props))?;
    writer.write(&batch)?;
    Ok(writer.into_inner()?)
}
