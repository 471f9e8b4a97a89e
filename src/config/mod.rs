//! Reading configuration files, one way for all of them (`config/gateway.toml`,
//! `config/nav.toml`, scenarios): a file's text and origin ([`ConfigSource`]) are read by one
//! function, deserialized by serde derives ([`from_toml`]: unknown keys refused, missing keys
//! named), then validated by the owner of the type, which returns [`Invalid`] (key path +
//! reason) for the loader to locate. Every error is a [`ConfigError`]: file, dotted key path,
//! line of that key, reason.
//!
//! Loaders take a [`ConfigSource`] rather than a path, so that where the text comes from (a
//! flag, the search path of [`search`], the defaults built into the binary, [`builtin`]) is
//! decided in one place; paths written inside a file (DBC files, `nav_config`) are resolved
//! against the file's directory, in the same tree, by [`ConfigSource::resolve`], and read by
//! [`Origin::read`], the one place configuration bytes are read.

pub mod builtin;
mod error;
pub mod locate;
pub mod search;

pub use error::{ConfigError, Invalid};

use serde::de::DeserializeOwned;
use std::borrow::Cow;
use std::fmt;
use std::path::{Path, PathBuf};

/// `v` must be a finite number above zero (an interval, a time constant, a scale): the one
/// check of it, so that every file refuses such a value in the same words.
pub fn positive(key: &str, v: f64) -> Result<(), Invalid> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Invalid::new(
            key,
            format!("must be a positive number, got {v}"),
        ))
    }
}

/// Where a configuration file (TOML or DBC) is: on disk, or in the tree built into the binary.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    File(PathBuf),
    /// A path of the built-in tree, canonical and `/`-separated (`dbc/adc.dbc`).
    BuiltIn(PathBuf),
}

/// How a built-in file is shown (errors, `adins check`): not a path that exists on disk.
pub const BUILTIN_PREFIX: &str = "<built-in>/";

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::File(p) => write!(f, "{}", p.display()),
            Origin::BuiltIn(p) => write!(f, "{BUILTIN_PREFIX}{}", p.display()),
        }
    }
}

impl Origin {
    /// A path written in the file at this origin: relative to the file's directory, in the same
    /// tree (a built-in file names built-in files), unless absolute (always on disk).
    pub fn resolve(&self, path: &Path) -> Origin {
        match self {
            _ if path.is_absolute() => Origin::File(path.to_path_buf()),
            Origin::File(p) => Origin::File(match p.parent() {
                Some(dir) => dir.join(path),
                None => path.to_path_buf(),
            }),
            Origin::BuiltIn(p) => {
                let joined = p.parent().unwrap_or(Path::new("")).join(path);
                // A path climbing out of the tree is kept as written: reading it fails.
                Origin::BuiltIn(builtin::normalise(&joined).unwrap_or(joined))
            }
        }
    }

    /// The file's bytes. The only place configuration files are read from disk.
    pub fn read(&self) -> Result<Cow<'static, [u8]>, ConfigError> {
        let fail = |reason: String| ConfigError::new(self.to_string(), "", reason);
        match self {
            Origin::File(p) => std::fs::read(p)
                .map(Cow::Owned)
                .map_err(|e| fail(format!("cannot read: {e}"))),
            Origin::BuiltIn(p) => builtin::file(p)
                .map(Cow::Borrowed)
                .ok_or_else(|| fail("no such built-in file".into())),
        }
    }

    /// True if this names a directory.
    pub fn is_dir(&self) -> bool {
        match self {
            Origin::File(p) => p.is_dir(),
            Origin::BuiltIn(p) => builtin::is_dir(p),
        }
    }

    /// The files directly in this directory whose extension is `ext` (any case), in name order.
    pub fn files_in(&self, ext: &str) -> Result<Vec<Origin>, ConfigError> {
        let has_ext = |p: &Path| p.extension().is_some_and(|x| x.eq_ignore_ascii_case(ext));
        let mut files: Vec<Origin> = match self {
            Origin::File(dir) => {
                let fail = |e: std::io::Error| {
                    ConfigError::new(self.to_string(), "", format!("cannot list: {e}"))
                };
                let mut v = Vec::new();
                for entry in std::fs::read_dir(dir).map_err(fail)? {
                    let p = entry.map_err(fail)?.path();
                    if has_ext(&p) && !p.is_dir() {
                        v.push(Origin::File(p));
                    }
                }
                v
            }
            Origin::BuiltIn(dir) => {
                if !builtin::is_dir(dir) {
                    return Err(ConfigError::new(
                        self.to_string(),
                        "",
                        "no such built-in directory",
                    ));
                }
                builtin::files_in(dir)
                    .into_iter()
                    .filter(|p| has_ext(p))
                    .map(Origin::BuiltIn)
                    .collect()
            }
        };
        files.sort_by_key(|o| o.to_string());
        Ok(files)
    }
}

/// The text of a configuration file and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigSource {
    /// Where the text was read from; errors name it and relative paths inside the text are
    /// relative to its directory, in the same tree.
    pub origin: Origin,
    pub text: String,
}

impl ConfigSource {
    /// A text that did not come from disk (tests, defaults), with the file errors will name
    /// and relative paths in it resolve against.
    pub fn new(origin: impl Into<PathBuf>, text: impl Into<String>) -> Self {
        ConfigSource {
            origin: Origin::File(origin.into()),
            text: text.into(),
        }
    }

    /// Reads a configuration file from disk.
    pub fn read(path: &Path) -> Result<Self, ConfigError> {
        Self::load(&Origin::File(path.to_path_buf()))
    }

    /// Reads a configuration file from where it is (disk or the built-in tree).
    pub fn load(origin: &Origin) -> Result<Self, ConfigError> {
        let bytes = origin.read()?;
        let text = String::from_utf8(bytes.into_owned()).map_err(|e| {
            let line = e.as_bytes()[..e.utf8_error().valid_up_to()]
                .iter()
                .filter(|&&b| b == b'\n')
                .count()
                + 1;
            ConfigError {
                line: Some(line),
                ..ConfigError::new(origin.to_string(), "", "not UTF-8 text")
            }
        })?;
        Ok(ConfigSource {
            origin: origin.clone(),
            text,
        })
    }

    /// The origin as errors show it.
    pub fn file(&self) -> String {
        self.origin.to_string()
    }

    /// The text deserialized as `T` (see [`from_toml`]).
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T, ConfigError> {
        from_toml(&self.text, &self.file())
    }

    /// A path written in this file, relative to the file's directory unless absolute.
    pub fn resolve(&self, path: &Path) -> Origin {
        self.origin.resolve(path)
    }

    /// An error about `key` of this file, with the key's line.
    pub fn error(&self, key: &str, reason: impl Into<String>) -> ConfigError {
        ConfigError {
            file: self.file(),
            key: key.to_string(),
            line: locate::line_of(&self.text, key),
            reason: reason.into(),
        }
    }

    /// A validation failure located in this file.
    pub fn invalid(&self, e: Invalid) -> ConfigError {
        self.error(&e.key, e.reason)
    }
}

/// A DBC catalog of these files, in this order (disk or built in); a file that cannot be read
/// is a [`CatalogError`](crate::codec::catalog::CatalogError) naming it, like a DBC error.
pub fn catalog(
    files: &[Origin],
) -> Result<crate::codec::Catalog, crate::codec::catalog::CatalogError> {
    let mut cat = crate::codec::Catalog::default();
    for f in files {
        let name = PathBuf::from(f.to_string());
        let bytes = f.read().map_err(|e| crate::codec::catalog::CatalogError {
            file: name.clone(),
            line: None,
            message: None,
            signal: None,
            reason: e.reason,
        })?;
        cat.add_bytes(&name, &bytes)?;
    }
    Ok(cat)
}

/// Deserializes a TOML text as `T`, every error a [`ConfigError`] naming `origin`, the dotted
/// key path (from `serde_path_to_error`) and its line.
///
/// serde names a missing field in the message (`missing field `x``) with the path of the table
/// that lacks it; the field is appended to the key path so the key is the one to add. The same
/// holds for a type converted with `#[serde(try_from)]` whose error names a field that way.
pub fn from_toml<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T, ConfigError> {
    let de = toml::de::Deserializer::parse(text).map_err(|e| ConfigError {
        file: origin.to_string(),
        key: String::new(),
        line: e.span().map(|s| locate::line_at(text, s.start)),
        reason: match e.span() {
            Some(s) => format!(
                "TOML syntax error at column {}: {}",
                locate::column_at(text, s.start),
                e.message()
            ),
            None => format!("TOML syntax error: {}", e.message()),
        },
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let reason = e.inner().message().to_string();
        let key = key_path(e.path(), &reason);
        // toml's own span as a fallback; an empty one (the document's, for a missing
        // top-level key) points nowhere.
        let line = locate::line_of(text, &key).or_else(|| {
            let span = e.inner().span().filter(|s| !s.is_empty())?;
            Some(locate::line_at(text, span.start))
        });
        ConfigError {
            file: origin.to_string(),
            key,
            line,
            reason,
        }
    })
}

/// The dotted key path of a serde error (`segments[3].load_factor`), with the field a
/// "missing/unknown field `x`" message names appended when the path stops at its table.
fn key_path(path: &serde_path_to_error::Path, message: &str) -> String {
    use serde_path_to_error::Segment;
    let mut key = String::new();
    let mut last = "";
    for seg in path {
        match seg {
            Segment::Seq { index } => key.push_str(&format!("[{index}]")),
            Segment::Map { key: k } => {
                if !key.is_empty() {
                    key.push('.');
                }
                key.push_str(k);
                last = k;
            }
            Segment::Enum { .. } => {}
            Segment::Unknown => key.push_str(if key.is_empty() { "?" } else { ".?" }),
        }
    }
    let named = ["missing field `", "unknown field `"]
        .iter()
        .find_map(|p| message.strip_prefix(p))
        .and_then(|m| m.split('`').next());
    if let Some(field) = named
        && (field != last || key.ends_with(']'))
    {
        if !key.is_empty() {
            key.push('.');
        }
        key.push_str(field);
    }
    key
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[test]
    fn positive_takes_finite_values_above_zero_only() {
        assert_eq!(positive("a.b", 1e-300), Ok(()));
        for (v, shown) in [
            (0.0, "0"),
            (-2.5, "-2.5"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
        ] {
            assert_eq!(
                positive("a.b", v),
                Err(Invalid::new(
                    "a.b",
                    format!("must be a positive number, got {shown}")
                ))
            );
        }
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Doc {
        name: String,
        inner: Inner,
        items: Vec<Inner>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        a: f64,
        b: Option<u32>,
    }

    const TEXT: &str =
        "name = \"x\"\n\n[inner]\na = 1.0\nb = 2\n\n[[items]]\na = 1.0\n\n[[items]]\na = 2.0\n";

    fn refused(text: &str) -> ConfigError {
        from_toml::<Doc>(text, "t.toml").expect_err("must be refused")
    }

    #[test]
    fn the_text_parses() {
        let d: Doc = from_toml(TEXT, "t.toml").unwrap();
        assert_eq!(d.items.len(), 2);
    }

    #[test]
    fn wrong_type_names_key_and_line() {
        let e = refused(&TEXT.replace("b = 2", "b = \"2\""));
        assert_eq!((e.key.as_str(), e.line), ("inner.b", Some(5)));
        assert!(e.reason.contains("invalid type: string \"2\""), "{e}");
        assert_eq!(
            e.to_string(),
            "t.toml:5: key `inner.b`: invalid type: string \"2\", expected u32"
        );
        let e = refused(&TEXT.replace("a = 2.0", "a = true"));
        assert_eq!((e.key.as_str(), e.line), ("items[1].a", Some(11)));
    }

    #[test]
    fn unknown_key_lists_the_valid_ones() {
        let e = refused(&TEXT.replace("b = 2", "b = 2\nc = 3"));
        assert_eq!((e.key.as_str(), e.line), ("inner.c", Some(6)));
        assert!(e.reason.contains("expected `a` or `b`"), "{e}");
        let e = refused(&TEXT.replace("[inner]", "[innr]"));
        assert_eq!((e.key.as_str(), e.line), ("innr", Some(3)));
    }

    #[test]
    fn missing_key_is_named_at_its_table() {
        let e = refused(&TEXT.replace("a = 1.0\nb = 2\n", ""));
        assert_eq!((e.key.as_str(), e.line), ("inner.a", Some(3)));
        assert_eq!(e.reason, "missing field `a`");
        let e = refused(&TEXT.replace("a = 2.0\n", ""));
        assert_eq!((e.key.as_str(), e.line), ("items[1].a", Some(10)));
        let e = refused(&TEXT.replace("name = \"x\"\n", ""));
        assert_eq!((e.key.as_str(), e.line), ("name", None));
    }

    #[test]
    fn syntax_error_has_a_line() {
        let e = refused(&TEXT.replace("a = 2.0", "a = "));
        assert_eq!((e.key.as_str(), e.line), ("", Some(11)));
        assert!(e.reason.starts_with("TOML syntax error"), "{e}");
    }

    #[test]
    fn built_in_files_name_built_in_files() {
        let gw = ConfigSource::load(&Origin::BuiltIn("config/gateway.toml".into())).unwrap();
        assert_eq!(gw.file(), "<built-in>/config/gateway.toml");
        let dbc = gw.resolve(Path::new("../dbc/adc.dbc"));
        assert_eq!(dbc, Origin::BuiltIn("dbc/adc.dbc".into()));
        assert!(dbc.read().unwrap().starts_with(b"VERSION"));
        // Absolute paths are on disk; a path out of the tree is no built-in file.
        assert_eq!(
            gw.resolve(Path::new("/etc/x.dbc")),
            Origin::File("/etc/x.dbc".into())
        );
        let e = gw.resolve(Path::new("../../x.dbc")).read().unwrap_err();
        assert_eq!(
            e.to_string(),
            "<built-in>/config/../../x.dbc: no such built-in file"
        );
        let scenarios = Origin::BuiltIn("config/scenarios".into());
        assert!(scenarios.is_dir());
        let files = scenarios.files_in("toml").unwrap();
        assert!(files.contains(&Origin::BuiltIn("config/scenarios/short.toml".into())));
        assert!(Origin::BuiltIn("nope".into()).files_in("toml").is_err());
    }

    #[test]
    fn sources_resolve_paths_and_locate_errors() {
        let src = ConfigSource::new("/etc/adins/gateway.toml", TEXT);
        let file = |p: &str| Origin::File(PathBuf::from(p));
        assert_eq!(
            src.resolve(Path::new("../dbc/a.dbc")),
            file("/etc/adins/../dbc/a.dbc")
        );
        assert_eq!(src.resolve(Path::new("/x.dbc")), file("/x.dbc"));
        let e = src.invalid(Invalid::new("inner.a", "must be > 0"));
        assert_eq!(
            e.to_string(),
            "/etc/adins/gateway.toml:4: key `inner.a`: must be > 0"
        );
        let e = ConfigSource::read(Path::new("/nonexistent/a.toml")).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("/nonexistent/a.toml: cannot read"),
            "{e}"
        );
    }
}
