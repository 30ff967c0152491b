//! runs.parquet: one row per run (run index, pass, failed, reason, the dispersed
//! values, the metrics, and one `meets_<requirement>` column per requirement),
//! written with the Apache parquet crate's column writers, uncompressed, in row
//! groups of [`ROW_GROUP`] runs. Nothing in it depends on when or where it was
//! written, so equal campaigns write equal files.

use std::path::Path;
use std::sync::Arc;

use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

use crate::record::RunRecord;
use crate::spec::Campaign;
use crate::summary::{passes, reason};

/// Runs per row group.
pub const ROW_GROUP: usize = 65_536;

/// A column's name and type.
fn field(name: &str, physical: Physical) -> Result<Arc<Type>, parquet::errors::ParquetError> {
    let logical = (physical == Physical::BYTE_ARRAY).then_some(LogicalType::String);
    Ok(Arc::new(
        Type::primitive_type_builder(name, physical)
            .with_repetition(Repetition::REQUIRED)
            .with_logical_type(logical)
            .build()?,
    ))
}

/// The requirement column of requirement `name`.
pub fn requirement_column(name: &str) -> String {
    format!("meets_{name}")
}

fn schema(c: &Campaign) -> Result<Arc<Type>, parquet::errors::ParquetError> {
    let mut fields = vec![
        field("run", Physical::INT64)?,
        field("pass", Physical::BOOLEAN)?,
        field("failed", Physical::BOOLEAN)?,
        field("reason", Physical::BYTE_ARRAY)?,
    ];
    for name in c.plan.columns.iter().chain(c.metrics.iter().map(|m| &m.name)) {
        fields.push(field(name, Physical::DOUBLE)?);
    }
    for r in &c.requirements {
        fields.push(field(&requirement_column(&r.name), Physical::BOOLEAN)?);
    }
    Ok(Arc::new(Type::group_type_builder("runs").with_fields(fields).build()?))
}

/// One row group's columns, in schema order.
enum Column {
    Int(Vec<i64>),
    Bool(Vec<bool>),
    Text(Vec<ByteArray>),
    Double(Vec<f64>),
}

fn columns(c: &Campaign, rows: &[RunRecord]) -> Vec<Column> {
    let mut out = vec![
        Column::Int(rows.iter().map(|r| r.run as i64).collect()),
        Column::Bool(rows.iter().map(|r| passes(c, r)).collect()),
        Column::Bool(rows.iter().map(|r| r.failure.is_some()).collect()),
        Column::Text(rows.iter().map(|r| ByteArray::from(reason(c, r).as_str())).collect()),
    ];
    for i in 0..c.plan.columns.len() {
        out.push(Column::Double(rows.iter().map(|r| r.values[i]).collect()));
    }
    for m in 0..c.metrics.len() {
        out.push(Column::Double(rows.iter().map(|r| r.metrics[m]).collect()));
    }
    for q in &c.requirements {
        out.push(Column::Bool(
            rows.iter()
                .map(|r| r.failure.is_none() && q.met_by(r.metrics[q.metric]))
                .collect(),
        ));
    }
    out
}

/// Writes `records` (sorted by run) of campaign `c` to `path`.
pub fn write_runs(c: &Campaign, records: &[RunRecord], path: &Path) -> Result<(), String> {
    let fail = |e: parquet::errors::ParquetError| format!("cannot write {}: {e}", path.display());
    let file = std::fs::File::create(path).map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    let properties = WriterProperties::builder()
        .set_created_by("attitude-campaign".into())
        .build();
    let mut writer = SerializedFileWriter::new(file, schema(c).map_err(fail)?, Arc::new(properties)).map_err(fail)?;
    for rows in records.chunks(ROW_GROUP) {
        let mut group = writer.next_row_group().map_err(fail)?;
        for column in columns(c, rows) {
            let mut w = group
                .next_column()
                .map_err(fail)?
                .ok_or("the schema has fewer columns than a row")?;
            match &column {
                Column::Int(v) => w.typed::<Int64Type>().write_batch(v, None, None),
                Column::Bool(v) => w.typed::<BoolType>().write_batch(v, None, None),
                Column::Text(v) => w.typed::<ByteArrayType>().write_batch(v, None, None),
                Column::Double(v) => w.typed::<DoubleType>().write_batch(v, None, None),
            }
            .map_err(fail)?;
            w.close().map_err(fail)?;
        }
        group.close().map_err(fail)?;
    }
    writer.close().map_err(fail)?;
    Ok(())
}
