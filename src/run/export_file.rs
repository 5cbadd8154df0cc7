//! `--export`: the Parquet table written slice by slice into a staged file, moved onto its
//! target once the footer is written (see [`super::staged`]).

use super::staged::Staged;
use crate::export::ParquetExport;
use crate::options::Parameters;
use crate::sweep::Slice;
use anyhow::{Context, Result};
use std::fs::File;
use std::path::Path;

/// The table and the file it is staged in.
pub(super) struct ExportFile {
    table: ParquetExport<File>,
    file: Staged,
}

impl ExportFile {
    /// Starts the table for `target`.
    pub(super) fn create(target: &Path, parameters: &Parameters) -> Result<Self> {
        let file = Staged::new(target)?;
        let temp = File::create(file.temp()).with_context(|| format!("cannot create {}", file.temp().display()))?;
        let table =
            ParquetExport::new(temp, parameters).with_context(|| format!("cannot start {}", target.display()))?;
        Ok(ExportFile { table, file })
    }

    /// Appends the rows of `slice`.
    pub(super) fn write(&mut self, slice: &Slice) -> Result<()> {
        self.table.write_slice(slice).with_context(|| format!("cannot write {}", self.file.temp().display()))
    }

    /// Completes the table and moves it onto the target.
    pub(super) fn commit(self) -> Result<()> {
        let context = || format!("cannot write {}", self.file.temp().display());
        let temp = self.table.finish().with_context(context)?;
        temp.sync_all().with_context(context)?;
        self.file.commit()
    }
}
