//! Embeds the default configuration tree in the binary: every `*.toml` under `config/` and
//! every `*.dbc` under `dbc/`, listed here so that a file added to either tree is built in
//! without touching code. The generated table (`$OUT_DIR/builtin_files.rs`) maps each file's
//! path in the tree (`config/gateway.toml`, `dbc/merged/adins.dbc`) to its bytes. Each
//! `include_bytes!` names its file relative to `CARGO_MANIFEST_DIR`, expanded when the crate is
//! compiled: a checkout moved, or a second clone sharing a `CARGO_TARGET_DIR`, reads its own
//! files rather than those of the checkout that first ran this script.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The trees and the one extension embedded from each (generators and notes stay out).
const TREES: [(&str, &str); 2] = [("config", "toml"), ("dbc", "dbc")];

fn walk(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for entry in entries {
        let path = entry
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .path();
        if path.is_dir() {
            walk(&path, ext, out);
        } else if path.extension().is_some_and(|x| x == ext) {
            out.push(path);
        }
    }
}

fn main() {
    let root = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let mut files = Vec::new();
    for (tree, ext) in TREES {
        // A directory here makes cargo rerun this script when any file below it changes,
        // is added or is removed.
        println!("cargo::rerun-if-changed={tree}");
        walk(&root.join(tree), ext, &mut files);
    }
    files.sort();
    let mut code = String::from(
        "/// Every built-in file: its path in the tree (`/`-separated), its bytes. Sorted.\n\
         pub static FILES: &[(&str, &[u8])] = &[\n",
    );
    for abs in &files {
        let rel = abs.strip_prefix(&root).expect("under the crate");
        let rel: Vec<&str> = rel
            .components()
            .map(|c| c.as_os_str().to_str().expect("UTF-8 file names"))
            .collect();
        let rel = rel.join("/");
        writeln!(
            code,
            "    ({rel:?}, include_bytes!(concat!(env!(\"CARGO_MANIFEST_DIR\"), \"/\", {rel:?}))),"
        )
        .unwrap();
    }
    code.push_str("];\n");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("set by cargo"));
    std::fs::write(out.join("builtin_files.rs"), code).expect("writing the built-in table");
}
