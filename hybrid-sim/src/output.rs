//! File output: CSV time series of a [`Trace`] and a plain-text metrics summary.

use std::io::Write;
use std::path::Path;

use thiserror::Error;

use crate::metrics::Metrics;
use crate::sim::Trace;

/// Output errors.
#[derive(Debug, Error)]
pub enum OutputError {
    /// CSV writing failed.
    #[error("writing CSV {path}: {source}")]
    Csv {
        /// File path.
        path: String,
        /// Underlying error.
        source: csv::Error,
    },
    /// Other I/O failure.
    #[error("writing {path}: {source}")]
    Io {
        /// File path.
        path: String,
        /// Underlying error.
        source: std::io::Error,
    },
}

/// Writes the trace as CSV to any writer (header = [`crate::sim::TraceRow`] field names;
/// absent α values are empty cells).
pub fn write_trace_csv<W: Write>(trace: &Trace, w: W) -> Result<(), csv::Error> {
    let mut wr = csv::Writer::from_writer(w);
    for r in &trace.rows {
        wr.serialize(r)?;
    }
    wr.flush()?;
    Ok(())
}

/// Writes the trace as a CSV file.
pub fn write_trace_csv_file(trace: &Trace, path: &Path) -> Result<(), OutputError> {
    let p = path.display().to_string();
    let file = std::fs::File::create(path).map_err(|source| OutputError::Io {
        path: p.clone(),
        source,
    })?;
    write_trace_csv(trace, std::io::BufWriter::new(file)).map_err(|source| OutputError::Csv { path: p, source })
}

/// Streams trace rows to a CSV writer as a run goes (an [`crate::sim::Observer`]): the
/// trace is never held in memory. The first write error is kept and reported by
/// [`CsvObserver::finish`]; later rows are dropped.
pub struct CsvObserver<W: Write> {
    writer: csv::Writer<W>,
    error: Option<csv::Error>,
}

impl<W: Write> CsvObserver<W> {
    /// A CSV observer on `w` (header = [`crate::sim::TraceRow`] field names).
    pub fn new(w: W) -> Self {
        Self {
            writer: csv::Writer::from_writer(w),
            error: None,
        }
    }

    /// Flushes; the first error of the run, if any.
    pub fn finish(mut self) -> Result<(), csv::Error> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.writer.flush()?;
        Ok(())
    }
}

impl<W: Write> crate::sim::Observer for CsvObserver<W> {
    fn observe(&mut self, row: &crate::sim::TraceRow) {
        if self.error.is_none() {
            if let Err(e) = self.writer.serialize(row) {
                self.error = Some(e);
            }
        }
    }
}

/// Metrics as `name = value` lines (TOML-compatible except for "none"/NaN values, which
/// are written as comments-free strings).
pub fn metrics_text(m: &Metrics) -> String {
    let mut s = String::new();
    for (k, v) in m.entries() {
        let v = if v == "none" || v.contains("NaN") {
            format!("\"{v}\"")
        } else {
            v
        };
        s.push_str(&format!("{k} = {v}\n"));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Mode;
    use crate::sim::TraceRow;

    #[test]
    fn csv_has_header_and_rows() {
        let r = TraceRow {
            t: 0.5,
            q1: 0.1,
            q2: 0.2,
            qd1: 0.0,
            qd2: 0.0,
            x: 1.0,
            y: 0.2,
            x_d: 1.0,
            y_d: 0.2,
            f: 0.0,
            f_meas: 0.0,
            f_d: 0.0,
            e_t: 0.0,
            e_f: 0.0,
            alpha_n: Some(0.5),
            alpha_t: None,
            mode: Mode::Contact,
            tau1: 1.0,
            tau2: 2.0,
            a_n: 0.0,
            a_t: 0.0,
        };
        let tr = Trace { rows: vec![r, r] };
        let mut buf = Vec::new();
        write_trace_csv(&tr, &mut buf).unwrap();
        let text = String::from_utf8(buf).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(lines[0].starts_with("t,q1,q2,qd1,qd2,x,y,x_d,y_d,f,f_meas,f_d,e_t,e_f,alpha_n,alpha_t,mode"));
        assert!(lines[1].contains(",0.5,,contact,"), "{}", lines[1]);
    }
}
