//! The frame catalog: every message of a set of DBC files, compiled once at start-up.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use can_dbc::Dbc;

use super::compile::{compile_message, parse_error};
// Kept under `codec::catalog::` too, where callers have always found them.
use super::error::err;
pub use super::error::{CatalogError, ENCODING_ATTRIBUTE};
use super::message::{DecodeError, DecodeReport, EncodeError, EncodeReport, MessageDef};
use super::signal::{Payload, SignalCodec};
use crate::can::frame::{CANFD_MAX_DLEN, CanId, Frame, SFF_MAX};

/// A config asked for a message or signal the catalog does not have.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LookupError {
    #[error("no message {message} in {files}")]
    NoMessage { message: String, files: String },
    #[error("{file}: message {message} has no signal {signal}")]
    NoSignal {
        file: String,
        message: String,
        signal: String,
    },
}

/// Index of a message in the catalog.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MsgIndex(pub u32);

/// A resolved signal, for code that reads a few named signals straight from frames.
#[derive(Clone, Copy, Debug)]
pub struct SignalRef {
    pub message: MsgIndex,
    pub id: CanId,
    pub slot: usize,
    pub codec: SignalCodec,
}

impl SignalRef {
    /// The physical value from a payload (bytes beyond the payload read as zero).
    #[inline]
    pub fn decode(&self, data: &[u8]) -> f64 {
        self.codec.decode(&Payload::new(data))
    }
}

#[derive(Clone, Debug, Default)]
pub struct Catalog {
    files: Vec<PathBuf>,
    messages: Vec<MessageDef>,
    /// Standard IDs index straight into this table (u32::MAX = none).
    standard: Vec<u32>,
    extended: HashMap<u32, u32>,
    by_name: HashMap<String, u32>,
}

impl Catalog {
    /// Every `*.dbc` in `dir`, in name order.
    pub fn load_dir(dir: impl AsRef<Path>) -> Result<Self, CatalogError> {
        let dir = dir.as_ref();
        let rd = std::fs::read_dir(dir).map_err(|e| err(dir, format!("cannot list: {e}")))?;
        let mut files = Vec::new();
        for entry in rd {
            let p = entry.map_err(|e| err(dir, e.to_string()))?.path();
            if p.extension().is_some_and(|x| x.eq_ignore_ascii_case("dbc")) {
                files.push(p);
            }
        }
        files.sort();
        if files.is_empty() {
            return Err(err(dir, "no .dbc files"));
        }
        Self::load_files(&files)
    }

    pub fn load_files<P: AsRef<Path>>(files: &[P]) -> Result<Self, CatalogError> {
        let mut cat = Catalog {
            standard: vec![u32::MAX; SFF_MAX as usize + 1],
            ..Default::default()
        };
        for f in files {
            let f = f.as_ref();
            let bytes = std::fs::read(f).map_err(|e| err(f, format!("cannot read: {e}")))?;
            cat.add_bytes(f, &bytes)?;
        }
        Ok(cat)
    }

    /// Adds one DBC given as text; `file` names it in errors.
    pub fn add_text(&mut self, file: impl AsRef<Path>, text: &str) -> Result<(), CatalogError> {
        self.add_bytes(file.as_ref(), text.as_bytes())
    }

    /// Adds one DBC given as bytes (UTF-8 text); `file` names it in errors.
    pub fn add_bytes(&mut self, file: &Path, bytes: &[u8]) -> Result<(), CatalogError> {
        if self.standard.is_empty() {
            self.standard = vec![u32::MAX; SFF_MAX as usize + 1];
        }
        let text = std::str::from_utf8(bytes).map_err(|e| {
            let line = bytes[..e.valid_up_to()]
                .iter()
                .filter(|&&b| b == b'\n')
                .count()
                + 1;
            CatalogError {
                line: Some(line),
                ..err(file, "not UTF-8 text")
            }
        })?;
        let dbc = Dbc::try_from(text).map_err(|e| parse_error(file, text, &e))?;
        let index = self.files.len();
        self.files.push(file.to_path_buf());
        for m in &dbc.messages {
            let def = compile_message(file, index, &dbc, m, text)?;
            self.insert(file, def)?;
        }
        Ok(())
    }

    fn insert(&mut self, file: &Path, mut def: MessageDef) -> Result<(), CatalogError> {
        let i = self.messages.len() as u32;
        def.index = i;
        let at = |reason: String| CatalogError {
            message: Some(def.name.clone()),
            ..err(file, reason)
        };
        let clash = match def.id {
            CanId::Standard(id) => self.standard[usize::from(id)],
            CanId::Extended(id) => self.extended.get(&id).copied().unwrap_or(u32::MAX),
        };
        if let Some(other) = self.messages.get(clash as usize) {
            return Err(at(format!(
                "ID {} already used by {} in {}",
                def.id,
                other.name,
                self.files[other.file].display()
            )));
        }
        if let Some(&other) = self.by_name.get(&def.name) {
            let other = &self.messages[other as usize];
            return Err(at(format!(
                "name already used in {}",
                self.files[other.file].display()
            )));
        }
        match def.id {
            CanId::Standard(id) => self.standard[usize::from(id)] = i,
            CanId::Extended(id) => {
                self.extended.insert(id, i);
            }
        }
        self.by_name.insert(def.name.clone(), i);
        self.messages.push(def);
        Ok(())
    }

    pub fn files(&self) -> &[PathBuf] {
        &self.files
    }

    pub fn messages(&self) -> &[MessageDef] {
        &self.messages
    }

    pub fn get(&self, m: MsgIndex) -> Option<&MessageDef> {
        self.messages.get(m.0 as usize)
    }

    /// Most signals of any message: the slot buffer size that fits every decode.
    pub fn max_signals(&self) -> usize {
        self.messages
            .iter()
            .map(|m| m.signals.len())
            .max()
            .unwrap_or(0)
    }

    #[inline]
    pub fn lookup(&self, id: CanId) -> Option<MsgIndex> {
        let i = match id {
            CanId::Standard(id) => *self.standard.get(usize::from(id))?,
            CanId::Extended(id) => *self.extended.get(&id)?,
        };
        (i != u32::MAX).then_some(MsgIndex(i))
    }

    pub fn message(&self, name: &str) -> Result<MsgIndex, LookupError> {
        self.by_name
            .get(name)
            .map(|&i| MsgIndex(i))
            .ok_or_else(|| LookupError::NoMessage {
                message: name.to_string(),
                files: self.file_list(),
            })
    }

    fn file_list(&self) -> String {
        let v: Vec<String> = self.files.iter().map(|f| f.display().to_string()).collect();
        if v.is_empty() {
            "an empty catalog".into()
        } else {
            v.join(", ")
        }
    }

    /// Resolves `message.signal` for config-driven code.
    pub fn signal(&self, message: &str, signal: &str) -> Result<SignalRef, LookupError> {
        let mi = self.message(message)?;
        let m = &self.messages[mi.0 as usize];
        let slot = m.slot(signal).ok_or_else(|| LookupError::NoSignal {
            file: self.files[m.file].display().to_string(),
            message: message.to_string(),
            signal: signal.to_string(),
        })?;
        Ok(SignalRef {
            message: mi,
            id: m.id,
            slot,
            codec: m.signals[slot].codec,
        })
    }

    /// Decodes a frame into `out` (one slot per signal of its message, see
    /// [`max_signals`](Self::max_signals)); the report names the message. No allocation.
    #[inline]
    pub fn decode(&self, frame: &Frame, out: &mut [f64]) -> Result<DecodeReport, DecodeError> {
        if !frame.is_data() {
            return Err(DecodeError::NotData);
        }
        let m = self
            .lookup(frame.id())
            .and_then(|mi| self.messages.get(mi.0 as usize))
            .ok_or(DecodeError::UnknownId(frame.id()))?;
        m.decode(frame.data(), out)
    }

    /// Encodes physical values (one per signal slot) into a frame, generating ARINC parity.
    /// Start from [`MessageDef::defaults`] to get labels and SSM right.
    pub fn encode(
        &self,
        m: MsgIndex,
        values: &[f64],
    ) -> Result<(Frame, EncodeReport), EncodeError> {
        let def = self
            .messages
            .get(m.0 as usize)
            .ok_or(EncodeError::UnknownMessage(m.0))?;
        let mut buf = [0u8; CANFD_MAX_DLEN];
        let (len, report) = def.encode(values, &mut buf)?;
        let frame = if len <= 8 {
            Frame::classic(def.id, &buf[..len])
        } else {
            Frame::fd(def.id, crate::can::frame::CANFD_FDF, &buf[..len])
        };
        // The catalog only admits messages of 0..=64 bytes, so both constructors succeed.
        frame.map(|f| (f, report)).map_err(|e| EncodeError::Frame {
            message: def.name.clone(),
            reason: e.to_string(),
        })
    }
}

#[cfg(test)]
#[path = "catalog_tests.rs"]
mod tests;
