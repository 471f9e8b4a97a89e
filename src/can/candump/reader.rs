//! Streaming reader: constant memory, in-place parsing, bad lines reported and skipped.

use std::io::{self, BufRead};

use super::error::{LineError, ParseError};
use super::parse::parse_line_into;
use super::record::{EMPTY_RECORD, LogRecord};

/// Longest line kept: a 64-byte FD frame line with a 19-digit timestamp is under 200 bytes.
pub const MAX_LINE: usize = 4096;

/// Counts of what the reader has seen so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadStats {
    pub lines: u64,
    pub frames: u64,
    pub skipped: u64,
    pub malformed: u64,
}

/// Failure to read: I/O stops the read, a bad line does not.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("read error after line {line}: {source}")]
    Io { line: u64, source: io::Error },
    #[error(transparent)]
    Line(#[from] LineError),
    /// A line in a candump view the reader does not read (e.g. `-tA` dates): the read stops
    /// here rather than reporting every line of the file.
    #[error("{0}")]
    Unsupported(LineError),
}

/// Streaming candump reader over any `BufRead`. Lines are parsed in place in the reader's
/// buffer when they fit (no copy), into a record the reader owns and lends out; a line split
/// across buffer refills goes through one reused `Vec`. Memory stays constant however long
/// the log.
pub struct LogReader<R> {
    input: R,
    buf: Vec<u8>,
    rec: LogRecord,
    stats: ReadStats,
}

impl<R: BufRead> LogReader<R> {
    /// Collects a line that spans buffer refills into `self.buf` (without its newline).
    /// Returns false for a line over [`MAX_LINE`] bytes, which is consumed but not kept, so
    /// a log without newlines cannot grow memory.
    fn read_split_line(&mut self) -> io::Result<bool> {
        self.buf.clear();
        let mut fits = true;
        loop {
            let avail = match self.input.fill_buf() {
                Ok(a) => a,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            };
            if avail.is_empty() {
                return Ok(fits);
            }
            let (chunk, used, done) = match memchr::memchr(b'\n', avail) {
                Some(pos) => (&avail[..pos], pos + 1, true),
                None => (avail, avail.len(), false),
            };
            if fits && self.buf.len() + chunk.len() <= MAX_LINE {
                self.buf.extend_from_slice(chunk);
            } else {
                fits = false;
                self.buf.clear();
            }
            self.input.consume(used);
            if done {
                return Ok(fits);
            }
        }
    }

    pub fn new(input: R) -> Self {
        LogReader {
            input,
            buf: Vec::with_capacity(256),
            rec: EMPTY_RECORD,
            stats: ReadStats::default(),
        }
    }

    /// Capacity of the split-line buffer, for the constant-memory test.
    #[cfg(test)]
    pub(super) fn buffered_capacity(&self) -> usize {
        self.buf.capacity()
    }

    /// The input, e.g. to see whether a `BufReader` has bytes left before its next read.
    pub fn input(&self) -> &R {
        &self.input
    }

    pub fn stats(&self) -> ReadStats {
        self.stats
    }

    /// The next frame, `Ok(None)` at end of input. A [`ReadError::Line`] reports one bad line;
    /// call again to continue after it.
    pub fn next_record(&mut self) -> Result<Option<&LogRecord>, ReadError> {
        loop {
            let line_no = self.stats.lines;
            let io_err = |source| ReadError::Io {
                line: line_no,
                source,
            };
            let avail = self.input.fill_buf().map_err(io_err)?;
            if avail.is_empty() {
                return Ok(None);
            }
            let parsed = match memchr::memchr(b'\n', avail) {
                Some(pos) => {
                    let r = parse_line_into(&avail[..pos], &mut self.rec);
                    self.input.consume(pos + 1);
                    r
                }
                None => {
                    // Line split over refills (or unterminated last line): assemble it.
                    if self.read_split_line().map_err(io_err)? {
                        parse_line_into(&self.buf, &mut self.rec)
                    } else {
                        Err(ParseError::TooLong(MAX_LINE))
                    }
                }
            };
            self.stats.lines += 1;
            match parsed {
                Ok(true) => {
                    self.stats.frames += 1;
                    return Ok(Some(&self.rec));
                }
                Ok(false) => self.stats.skipped += 1,
                Err(reason) => {
                    self.stats.malformed += 1;
                    let e = LineError {
                        line: self.stats.lines,
                        reason,
                    };
                    return Err(match e.reason {
                        ParseError::Unsupported(_) => ReadError::Unsupported(e),
                        _ => ReadError::Line(e),
                    });
                }
            }
        }
    }
}
