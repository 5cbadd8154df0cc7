//! `--export FILE.parquet`: every pixel of every slice as one row of a Parquet table, for
//! pandas, polars or any Arrow reader. [`fields`] is the one definition of its columns (the
//! README's "Parquet export" lists them, and a test holds the two together).
//!
//! Rows go design by design (where there are several), slice by slice in the order swept,
//! and within a slice by pixel index
//! `row * P + col`, every pixel of the P x P raster included: a slice's column reshapes to
//! its map. Values are the sweep's own, in degrees and in f64 (the recording's maps are f32).
//! No I/O of its own: [`ParquetExport`] writes into any writer it is given.

use crate::sweep::description::Parameters;
use crate::sweep::{Extremum, Pixel, Slice};
use arrow_array::builder::{Float64Builder, Int64Builder, StringBuilder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{ArrowError, DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::errors::ParquetError;
use std::io::Write;
use std::sync::Arc;

/// The key of the schema metadata that holds the run's parameters, as the summary's
/// `parameters` object in JSON.
pub const PARAMETERS_KEY: &str = "rotacc.parameters";

/// The status of a pixel: `outside`, `singular`, or for a valid one `certified`,
/// `singular_in_box` or `unresolved` (certifying methods) or `sampled` (grid, corners).
pub fn status(p: &Pixel) -> &'static str {
    match p {
        Pixel::Outside => "outside",
        Pixel::Singular => "singular",
        Pixel::Unreachable => "unreachable",
        Pixel::Valid(m) => m.status.map_or("sampled", |s| s.name()),
    }
}

/// The columns of one measure, `m` = `alpha` or `beta`, in table order.
fn measure_fields(m: &str) -> Vec<Field> {
    let float = |name: String| Field::new(name, DataType::Float64, true);
    vec![
        float(format!("{m}_deg")),
        float(format!("{m}_upper_deg")),
        Field::new(format!("{m}_location"), DataType::Utf8, true),
        float(format!("{m}_offset1_deg")),
        float(format!("{m}_offset2_deg")),
        float(format!("{m}_offset3_deg")),
    ]
}

/// The table's columns, in order.
pub fn fields() -> Vec<Field> {
    let mut fields = vec![
        Field::new("sigma_deg", DataType::Int64, false),
        Field::new("row", DataType::Int64, false),
        Field::new("col", DataType::Int64, false),
        Field::new("pixel", DataType::Int64, false),
        Field::new("phi_deg", DataType::Float64, true),
        Field::new("theta_deg", DataType::Float64, true),
        Field::new("status", DataType::Utf8, false),
    ];
    fields.extend(measure_fields("alpha"));
    fields.extend(measure_fields("beta"));
    fields.push(Field::new("evaluations", DataType::Int64, true));
    fields.push(Field::new("robot", DataType::Utf8, false));
    fields
}

/// The columns of one measure, built pixel by pixel; null where the pixel has no value.
#[derive(Default)]
struct MeasureColumns {
    value: Float64Builder,
    upper: Float64Builder,
    location: StringBuilder,
    offsets: [Float64Builder; 3],
}

impl MeasureColumns {
    fn push(&mut self, e: Option<&Extremum>) {
        self.value.append_option(e.map(|e| e.value.to_degrees()));
        self.upper.append_option(e.and_then(|e| e.upper).map(f64::to_degrees));
        self.location.append_option(e.map(|e| e.location.name()));
        for (j, column) in self.offsets.iter_mut().enumerate() {
            column.append_option(e.map(|e| e.offsets[j].to_degrees()));
        }
    }

    /// In the order of [`measure_fields`].
    fn finish(&mut self) -> Vec<ArrayRef> {
        let mut out: Vec<ArrayRef> =
            vec![Arc::new(self.value.finish()), Arc::new(self.upper.finish()), Arc::new(self.location.finish())];
        out.extend(self.offsets.iter_mut().map(|c| Arc::new(c.finish()) as ArrayRef));
        out
    }
}

/// The columns of one slice.
#[derive(Default)]
struct SliceColumns {
    sigma: Int64Builder,
    row: Int64Builder,
    col: Int64Builder,
    pixel: Int64Builder,
    phi: Float64Builder,
    theta: Float64Builder,
    status: StringBuilder,
    alpha: MeasureColumns,
    beta: MeasureColumns,
    evaluations: Int64Builder,
    robot: StringBuilder,
}

impl SliceColumns {
    fn of(slice: &Slice, robot: &str) -> Self {
        let mut c = SliceColumns::default();
        let p = slice.raster.pixels;
        for (index, pixel) in slice.pixels.iter().enumerate() {
            c.sigma.append_value(slice.sigma_deg);
            c.row.append_value((index / p) as i64);
            c.col.append_value((index % p) as i64);
            c.pixel.append_value(index as i64);
            let angles = slice.raster.phi_theta_at(index);
            c.phi.append_option(angles.map(|(phi, _)| phi.to_degrees()));
            c.theta.append_option(angles.map(|(_, theta)| theta.to_degrees()));
            c.status.append_value(status(pixel));
            let m = match pixel {
                Pixel::Valid(m) => Some(m),
                _ => None,
            };
            c.alpha.push(m.map(|m| &m.alpha));
            c.beta.push(m.map(|m| &m.beta));
            c.evaluations.append_option(m.map(|m| m.evaluations as i64));
            c.robot.append_value(robot);
        }
        c
    }

    /// In the order of [`fields`].
    fn finish(mut self) -> Vec<ArrayRef> {
        let mut out: Vec<ArrayRef> = vec![
            Arc::new(self.sigma.finish()),
            Arc::new(self.row.finish()),
            Arc::new(self.col.finish()),
            Arc::new(self.pixel.finish()),
            Arc::new(self.phi.finish()),
            Arc::new(self.theta.finish()),
            Arc::new(self.status.finish()),
        ];
        out.extend(self.alpha.finish());
        out.extend(self.beta.finish());
        out.push(Arc::new(self.evaluations.finish()));
        out.push(Arc::new(self.robot.finish()));
        out
    }
}

/// One slice of the design `robot` as a record batch of the table's schema.
pub fn slice_batch(schema: SchemaRef, slice: &Slice, robot: &str) -> Result<RecordBatch, ArrowError> {
    RecordBatch::try_new(schema, SliceColumns::of(slice, robot).finish())
}

/// The table being written: slices in, a Parquet file out on `W`.
pub struct ParquetExport<W: Write + Send> {
    schema: SchemaRef,
    writer: ArrowWriter<W>,
}

impl<W: Write + Send> ParquetExport<W> {
    /// Starts the table on `out`, the run's `parameters` in its schema's metadata.
    pub fn new(out: W, parameters: &Parameters) -> Result<Self, ParquetError> {
        let json = serde_json::to_string(parameters).map_err(|e| ParquetError::External(Box::new(e)))?;
        let metadata = [(PARAMETERS_KEY.to_owned(), json)].into();
        let schema = Arc::new(Schema::new_with_metadata(fields(), metadata));
        let writer = ArrowWriter::try_new(out, schema.clone(), None)?;
        Ok(ParquetExport { schema, writer })
    }

    /// Appends the rows of `slice`, a slice of the design `robot`.
    pub fn write_slice(&mut self, slice: &Slice, robot: &str) -> Result<(), ParquetError> {
        self.writer.write(&slice_batch(self.schema.clone(), slice, robot)?)
    }

    /// Writes the file's footer; the writer, flushed.
    pub fn finish(self) -> Result<W, ParquetError> {
        self.writer.into_inner()
    }
}
