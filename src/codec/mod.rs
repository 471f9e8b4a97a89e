//! The wire: ARINC 429 words carried in CAN frames, and the DBC-driven frame codec.
//!
//! Load a [`Catalog`] once (from `dbc/`), then per frame call [`Catalog::decode`] into a
//! caller-owned slot buffer of [`Catalog::max_signals`] values, or resolve the few signals a
//! consumer needs with [`Catalog::signal`]. [`Catalog::encode`] turns physical values into a
//! frame with ARINC parity generated.
//!
//! ```
//! use adins::codec::{Catalog, MsgIndex};
//!
//! let cat = Catalog::load_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/dbc"))?;
//! // Encode a platform reset component with its sequence number.
//! let mi = cat.message("GW_RST_DVE")?;
//! let m = cat.get(mi).unwrap();
//! let mut v = vec![0.0; m.signals.len()];
//! m.defaults(&mut v); // expected labels, SSM normal
//! v[m.slot("DVE_DATA").unwrap()] = 0.25; // m/s
//! v[m.slot("SEQ_SEQ").unwrap()] = 42.0;
//! let (frame, report) = cat.encode(mi, &v)?;
//! assert_eq!(report.saturated, 0);
//!
//! // Decode it back into caller-owned slots: no allocation per frame.
//! let mut slots = vec![0.0; cat.max_signals()];
//! let r = cat.decode(&frame, &mut slots)?;
//! assert!(r.all_usable()); // parity, label and SSM all good
//! assert_eq!(r.message, mi.0);
//! assert_eq!(slots[m.slot("SEQ_SEQ").unwrap()], 42.0);
//!
//! // Config-driven code resolves a signal once and reads it from payloads.
//! let dve = cat.signal("GW_RST_DVE", "DVE_DATA")?;
//! assert!((dve.decode(frame.data()) - 0.25).abs() < 1e-3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod arinc429;
pub mod catalog;
mod compile;
mod error;
pub mod message;
pub mod signal;
pub mod units;
pub mod writer;

pub use catalog::{Catalog, CatalogError, LookupError, MsgIndex, SignalRef};
pub use message::{
    DecodeError, DecodeReport, EncodeError, EncodeReport, MessageDef, MuxRole, SignalDef, WordDef,
    WordStatus,
};
