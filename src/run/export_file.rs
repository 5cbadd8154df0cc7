//! `--export`: the Parquet table written slice by slice into its staged output (see
//! [`super::staged`]), its footer written once the last slice is in; the output is synced
//! and put in place with the others.

use super::staged::Staged;
use crate::export::ParquetExport;
use crate::sweep::Slice;
use crate::sweep::description::Parameters;
use anyhow::{Context, Result};
use std::fs::File;
use std::path::PathBuf;

/// The table being written, and the output's name as given (for messages).
pub(super) struct ExportTable {
    table: ParquetExport<File>,
    name: PathBuf,
}

impl ExportTable {
    /// Starts the table in the staged output `file`.
    pub(super) fn create(file: &Staged, parameters: &Parameters) -> Result<Self> {
        let name = file.name().to_path_buf();
        let table =
            ParquetExport::new(file.file()?, parameters).with_context(|| format!("cannot start {}", name.display()))?;
        Ok(ExportTable { table, name })
    }

    /// Appends the rows of `slice`, a slice of the design `robot`.
    pub(super) fn write(&mut self, slice: &Slice, robot: &str) -> Result<()> {
        self.table.write_slice(slice, robot).with_context(|| format!("cannot write {}", self.name.display()))
    }

    /// Writes the footer: the table is complete.
    pub(super) fn finish(self) -> Result<()> {
        let name = self.name;
        self.table.finish().map(drop).with_context(|| format!("cannot write {}", name.display()))
    }
}
