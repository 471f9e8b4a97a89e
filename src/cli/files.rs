//! The files a verb reads, found the one way (`crate::config::search`): a flag's path as
//! given, a name (the defaults are names) through `$ADINS_CONFIG`, `./`,
//! `$XDG_CONFIG_HOME/adins`, `/etc/adins`, then the files built into the binary.

use crate::config::search::{FileArg, Found, Kind, SearchPath};
use crate::config::{ConfigError, ConfigSource};
use crate::engine::config::GatewayConfig;
use crate::nav::params::ErrorSources;
use crate::sim::scenario::Scenario;
use crate::sim::scenario_file;
use std::path::Path;

/// Where `arg` leads, and its text.
pub fn read(arg: &FileArg, kind: Kind) -> Result<(ConfigSource, Found), ConfigError> {
    let found = SearchPath::from_env().find(arg, kind)?;
    Ok((ConfigSource::load(&found.origin)?, found))
}

/// A gateway configuration (`--config`, `--gateway-config`; default `gateway`).
pub fn gateway(arg: &FileArg) -> Result<GatewayConfig, ConfigError> {
    GatewayConfig::from_source(read(arg, Kind::Config)?.0)
}

/// Error-source parameters (`--nav-config`; default `nav`).
pub fn nav(arg: &FileArg) -> Result<ErrorSources, ConfigError> {
    ErrorSources::from_source(&read(arg, Kind::Config)?.0)
}

/// A scenario (`--scenario`; a name is `config/scenarios/NAME.toml`).
pub fn scenario(arg: &FileArg) -> Result<Scenario, ConfigError> {
    scenario_file::parse(&read(arg, Kind::Scenario)?.0)
}

/// The DBC set `adins decode` reads without `--dbc`: the `dbc/` directory of the first root
/// that has one (the built-in tree has).
pub fn default_dbc_dir() -> Result<Found, ConfigError> {
    let found = SearchPath::from_env().find_rel(Path::new("dbc"), true)?;
    found.ok_or_else(|| ConfigError::new("dbc/", "", "no dbc/ directory on the search path"))
}

/// The log to read: a file, or stdin for `-`.
pub fn open_log(path: &Path) -> anyhow::Result<Box<dyn std::io::BufRead>> {
    use anyhow::Context as _;
    Ok(if path.as_os_str() == "-" {
        Box::new(std::io::stdin().lock())
    } else {
        let f = std::fs::File::open(path).with_context(|| format!("opening {}", path.display()))?;
        Box::new(std::io::BufReader::with_capacity(1 << 20, f))
    })
}
