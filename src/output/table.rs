//! A table defined once as a list of columns — name, unit, type, and how to read the
//! value from a row — from which both the Arrow schema and the record batches come, so
//! the two can never disagree.

use super::parquet::field;
use arrow_array::{ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt64Array};
use arrow_schema::{ArrowError, DataType, Schema, SchemaRef};
use std::sync::Arc;

/// One value of a row in a column.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A float (null if `None`).
    F64(Option<f64>),
    /// An unsigned integer.
    U64(Option<u64>),
    /// A boolean.
    Bool(Option<bool>),
    /// A string.
    Str(Option<String>),
}

/// Arrow type of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Float64.
    F64,
    /// UInt64.
    U64,
    /// Boolean.
    Bool,
    /// Utf8.
    Str,
}

/// How to read a column's value from a row.
pub type Getter<R> = Box<dyn Fn(&R) -> Cell + Send + Sync>;

/// A column: its field and its getter.
pub struct Column<R> {
    /// Column name (with its unit in it).
    pub name: String,
    /// Unit, stored as field metadata ("" for none).
    pub unit: &'static str,
    /// What the value means, for the generated reference (not stored in the file).
    pub doc: &'static str,
    /// Arrow type.
    pub kind: Kind,
    /// Whether nulls may appear.
    pub nullable: bool,
    /// Reads the value.
    pub get: Getter<R>,
}

impl<R> Column<R> {
    /// A column.
    pub fn new(
        name: impl Into<String>,
        unit: &'static str,
        kind: Kind,
        nullable: bool,
        get: Getter<R>,
    ) -> Self {
        Self { name: name.into(), unit, doc: "", kind, nullable, get }
    }

    /// The column with its meaning, as the generated reference states it.
    pub fn doc(mut self, doc: &'static str) -> Self {
        self.doc = doc;
        self
    }
}

/// A table definition: the schema and the batch builder in one.
pub struct TableDef<R> {
    /// Columns in order.
    pub columns: Vec<Column<R>>,
    schema: SchemaRef,
}

impl<R> TableDef<R> {
    /// Defines a table from its columns.
    pub fn new(columns: Vec<Column<R>>) -> Self {
        let fields: Vec<_> = columns
            .iter()
            .map(|c| {
                let dt = match c.kind {
                    Kind::F64 => DataType::Float64,
                    Kind::U64 => DataType::UInt64,
                    Kind::Bool => DataType::Boolean,
                    Kind::Str => DataType::Utf8,
                };
                field(&c.name, dt, c.nullable, c.unit)
            })
            .collect();
        Self { columns, schema: Arc::new(Schema::new(fields)) }
    }

    /// The Arrow schema.
    pub fn schema(&self) -> SchemaRef {
        self.schema.clone()
    }

    /// A record batch of `rows`.
    pub fn batch(&self, rows: &[R]) -> Result<RecordBatch, ArrowError> {
        let arrays: Vec<ArrayRef> = self
            .columns
            .iter()
            .map(|c| -> ArrayRef {
                let cells = rows.iter().map(|r| (c.get)(r));
                match c.kind {
                    Kind::F64 => Arc::new(
                        cells.map(|x| if let Cell::F64(v) = x { v } else { None }).collect::<Float64Array>(),
                    ),
                    Kind::U64 => Arc::new(
                        cells.map(|x| if let Cell::U64(v) = x { v } else { None }).collect::<UInt64Array>(),
                    ),
                    Kind::Bool => Arc::new(
                        cells.map(|x| if let Cell::Bool(v) = x { v } else { None }).collect::<BooleanArray>(),
                    ),
                    Kind::Str => Arc::new(
                        cells.map(|x| if let Cell::Str(v) = x { v } else { None }).collect::<StringArray>(),
                    ),
                }
            })
            .collect();
        RecordBatch::try_new(self.schema(), arrays)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schema_and_batch_agree() {
        let def: TableDef<(f64, Option<String>)> = TableDef::new(vec![
            Column::new(
                "x_m",
                "m",
                Kind::F64,
                false,
                Box::new(|r: &(f64, Option<String>)| Cell::F64(Some(r.0))),
            ),
            Column::new(
                "note",
                "",
                Kind::Str,
                true,
                Box::new(|r: &(f64, Option<String>)| Cell::Str(r.1.clone())),
            ),
        ]);
        let b = def.batch(&[(1.0, None), (2.5, Some("a".into()))]).unwrap();
        assert_eq!(b.num_rows(), 2);
        assert_eq!(b.schema().field(0).metadata()["unit"], "m");
        assert!(b.column(1).is_null(0));
    }
}
