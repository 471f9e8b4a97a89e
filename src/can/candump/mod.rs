//! candump `-L` logs, as can-utils writes and reads them:
//!
//! ```text
//! (1436509052.249713) vcan0 123#DEADBEEF          classic, 3-digit standard ID
//! (1436509052.249713123) can1 1F334455#1122 T      9-digit fraction (-N), direction (-x)
//! (1436509052.249713) vcan0 123##5001122           FD: flag nibble (BRS|FDF), then data
//! (1436509052.249713) vcan0 123#R  123#R8  123#R8_F  remote: requested length, raw DLC
//! (1436509052.249713) vcan0 123#0011223344556677_C  classic 8 bytes with raw DLC 12
//! (1436509052.249713) vcan0 20000080#0000000000000000  error frame (CAN_ERR_FLAG in the ID)
//! ```
//!
//! The reader goes line by line over a `BufRead`, reusing one buffer, so a multi-GB log takes
//! constant memory. Blank lines, `#` comments and `WORD:` notices (candump's `DROPCOUNT:`) are
//! skipped and counted; a malformed line becomes a [`LineError`] with its number and reason and
//! the read goes on. candump's screen output (`candump vcan0`, without `-L`) is read too, line
//! by line, except views that hide the bytes (`-tA`, `-b`, `-S`, `-8`): the first such line
//! ends the read with [`ReadError::Unsupported`]. The writer reproduces candump's `-L` output
//! byte for byte.
//!
//! ```
//! use adins::can::candump::{LogReader, LogWriter, ReadError};
//!
//! let log = "(1436509052.249713) vcan0 123#DEADBEEF\nDROPCOUNT: dropped 1 CAN frame\n\
//!            (1436509052.249714) vcan0 12#0\n(1436509052.250000) vcan0 123##5AA\n";
//! let mut reader = LogReader::new(log.as_bytes());
//! let mut writer = LogWriter::new(Vec::new());
//! loop {
//!     match reader.next_record() {
//!         Ok(Some(rec)) => writer.write(rec)?,
//!         Ok(None) => break,
//!         Err(ReadError::Line(e)) => assert_eq!(e.line, 3), // reported, reading goes on
//!         Err(e) => return Err(e.into()),
//!     }
//! }
//! let out = String::from_utf8(writer.into_inner())?;
//! assert_eq!(out, "(1436509052.249713) vcan0 123#DEADBEEF\n(1436509052.250000) vcan0 123##5AA\n");
//! assert_eq!(reader.stats().skipped, 1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod error;
mod lex;
mod parse;
mod plain;
mod reader;
mod record;
mod writer;

pub use error::{LineError, ParseError};
pub use parse::{Line, parse_frame, parse_frame_into, parse_line, parse_line_into};
pub use plain::NO_TIME;
pub use reader::{LogReader, MAX_LINE, ReadError, ReadStats};
pub use record::{Direction, Iface, LogRecord, Timestamp};
pub use writer::{LogWriter, format_frame, format_line};

#[cfg(test)]
mod tests;
