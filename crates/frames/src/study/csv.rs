//! A CSV file written a block of rows at a time ([`CsvAppender`]).

use super::Table;
use crate::{FrameError, WriteOptions};
use polars::prelude::*;
use std::fs::File;
use std::path::{Path, PathBuf};

/// A CSV file written a block of rows at a time (the header with the
/// first), atomically: it appears at [`CsvAppender::finish`].
pub struct CsvAppender {
    path: PathBuf,
    tmp: PathBuf,
    file: Option<crate::Sink>,
    header: bool,
    opts: WriteOptions,
}

impl CsvAppender {
    /// A CSV file to be written to `path`.
    pub fn create(path: &Path) -> Result<Self, FrameError> {
        Self::create_with(path, WriteOptions::default())
    }

    /// [`CsvAppender::create`] with `opts` (e.g. a checksum sidecar).
    pub fn create_with(path: &Path, opts: WriteOptions) -> Result<Self, FrameError> {
        let tmp = crate::tmp::tmp_path(path);
        let file = File::create(&tmp).map_err(|source| FrameError::Io {
            file: tmp.clone(),
            source,
        })?;
        Ok(CsvAppender {
            path: path.to_path_buf(),
            tmp,
            file: Some(crate::checksum::HashingWriter::new(
                file,
                opts.fail_after_bytes,
            )),
            header: true,
            opts,
        })
    }

    /// Appends the rows of `t` (the same columns every time).
    pub fn write(&mut self, t: &Table) -> Result<(), FrameError> {
        let mut df = t.to_frame()?;
        let file = self.file.as_mut().expect("open until finished");
        CsvWriter::new(file)
            .include_header(self.header)
            .finish(&mut df)
            .map_err(|e| FrameError::Polars {
                file: self.path.clone(),
                message: e.to_string(),
            })?;
        self.header = false;
        Ok(())
    }

    /// Moves the file into place (after its sidecar, if asked for).
    pub fn finish(mut self) -> Result<(), FrameError> {
        let sink = self.file.take().expect("open until finished");
        let hash = sink.digest();
        let file = sink.into_inner();
        let done = file
            .sync_all()
            .map_err(|source| FrameError::Io {
                file: self.tmp.clone(),
                source,
            })
            .and_then(|()| {
                drop(file);
                if self.opts.checksum {
                    crate::write_sidecar(&self.path, hash)
                } else {
                    Ok(())
                }
            })
            .and_then(|()| {
                std::fs::rename(&self.tmp, &self.path).map_err(|source| FrameError::Io {
                    file: self.path.clone(),
                    source,
                })
            });
        if done.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        done
    }
}

impl Drop for CsvAppender {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}
