//! Why a candump line could not be read: the reason, and the reason with its line number.

/// Why a line is not a valid candump frame line.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ParseError {
    #[error("timestamp: {0}")]
    Timestamp(&'static str),
    #[error("missing interface name")]
    NoIface,
    #[error("interface name is not UTF-8")]
    IfaceUtf8,
    #[error("interface name of {0} bytes is longer than 15 (IFNAMSIZ)")]
    IfaceLong(usize),
    #[error("missing '#' between CAN ID and data")]
    NoHash,
    #[error("CAN ID must have 3 (standard) or 8 (extended/error) hex digits, found {0}")]
    IdDigits(usize),
    #[error("CAN ID: '{0}' is not a hex digit")]
    IdHex(char),
    #[error("standard CAN ID 0x{0:X} out of range (max 0x7FF)")]
    SffRange(u32),
    #[error("extended CAN ID 0x{0:X} out of range (max 0x1FFFFFFF, or 0x20000000 error flag)")]
    EffRange(u32),
    #[error("data: '{0}' is not a hex digit")]
    DataHex(char),
    #[error("data: odd number of hex digits")]
    OddHex,
    #[error("classic frame with more than 8 data bytes (use '##' for CAN FD)")]
    ClassicTooLong,
    #[error("CAN FD frame with more than 64 data bytes")]
    FdTooLong,
    #[error("CAN FD flags: '{0}' is not a hex digit")]
    FdFlags(char),
    #[error("remote frame length '{0}' is not 0..=8")]
    RtrLen(char),
    #[error("raw DLC '_{0}' invalid: needs 8 data bytes and a value 9..=F")]
    Len8Dlc(char),
    #[error("error frames cannot be remote or CAN FD")]
    ErrorKind,
    #[error("unexpected text after the frame: '{0}'")]
    Trailing(String),
    #[error("line longer than {0} bytes")]
    TooLong(usize),
    #[error("candump screen output: missing or bad '[length]' column")]
    PlainLength,
    #[error("candump screen output: '[{want}]' but {got} data bytes")]
    PlainBytes { want: usize, got: usize },
    /// A candump view that does not show the frame's bytes as hex pairs: not read at all.
    #[error("candump screen output with {0} cannot be read; record the bus with `candump -L`")]
    Unsupported(&'static str),
}

/// A malformed line: its 1-based number and the reason.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {reason}")]
pub struct LineError {
    pub line: u64,
    pub reason: ParseError,
}
