//! `adins completions SHELL` and `adins man [--out DIR]`: shell completions and man pages,
//! generated from the same clap definition that parses the command line, so they never drift.

use anyhow::{Context, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct CompletionsArgs {
    /// Shell to write the completion script for (to stdout).
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

#[derive(clap::Args, Debug)]
pub struct ManArgs {
    /// Write adins.1 and one page per subcommand (adins-sim.1, …) into DIR (created with its
    /// parents if it does not exist) instead of printing adins.1 to stdout.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Writes the completion script for `args.shell` to stdout.
pub fn completions(mut cmd: clap::Command, args: CompletionsArgs) -> Result<ExitCode> {
    let name = cmd.get_name().to_string();
    // Into memory first: clap_complete panics on a failed write (e.g. `| head`); ours is an error.
    let mut buf = Vec::new();
    clap_complete::generate(args.shell, &mut cmd, name, &mut buf);
    write_stdout(&buf)?;
    Ok(ExitCode::SUCCESS)
}

/// Prints the top-level page, or writes every page into `args.out` and lists the files written.
pub fn man(cmd: clap::Command, args: ManArgs) -> Result<ExitCode> {
    let mut cmd = cmd.disable_help_subcommand(true);
    // Built once so that subcommands carry their full names ("adins-sim") for their own pages.
    cmd.build();
    match args.out {
        None => {
            let mut buf = Vec::new();
            page(cmd).render(&mut buf)?;
            write_stdout(&buf)?;
        }
        Some(dir) => {
            // A packaging script writes into a fresh staging tree: make it, as `mkdir -p` does.
            std::fs::create_dir_all(&dir)
                .with_context(|| format!("--out {}: creating the directory", dir.display()))?;
            let mut written = Vec::new();
            write_pages(&cmd, &dir, &mut written)?;
            let mut text = String::new();
            for p in written {
                text.push_str(&format!("{}\n", p.display()));
            }
            write_stdout(text.as_bytes())?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn page(cmd: clap::Command) -> clap_mangen::Man {
    clap_mangen::Man::new(cmd).source(format!("adins {}", env!("CARGO_PKG_VERSION")))
}

fn write_pages(cmd: &clap::Command, dir: &Path, written: &mut Vec<PathBuf>) -> Result<()> {
    let path = page(cmd.clone())
        .generate_to(dir)
        .with_context(|| format!("writing a man page into {}", dir.display()))?;
    written.push(path);
    for sub in cmd.get_subcommands().filter(|s| !s.is_hide_set()) {
        write_pages(sub, dir, written)?;
    }
    Ok(())
}

fn write_stdout(bytes: &[u8]) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(bytes)
        .and_then(|()| out.flush())
        .context("writing to stdout")
}
