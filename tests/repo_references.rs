//! The repository is self-contained: every document a tracked file names (`something.md`)
//! is in the repository, found from the root, from the naming file's folder, or (a bare file
//! name, as code joining paths writes it) anywhere in the tree.

use std::path::Path;
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Words ending in `.md` (path characters only) in `text`.
fn cited_documents(text: &str) -> Vec<&str> {
    let is_path = |c: char| c.is_ascii_alphanumeric() || "_./-".contains(c);
    let mut out = Vec::new();
    for (at, _) in text.match_indices(".md") {
        let end = at + 3;
        if text[end..].chars().next().is_some_and(is_path) {
            continue;
        }
        let start = text[..at]
            .char_indices()
            .rev()
            .take_while(|(_, c)| is_path(*c))
            .last()
            .map_or(at, |(i, _)| i);
        if start < at {
            out.push(text[start..end].trim_start_matches("./"));
        }
    }
    out
}

#[test]
fn every_cited_document_is_in_the_repository() {
    let out = Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(ROOT)
        .output()
        .expect("git ls-files");
    assert!(out.status.success());
    let files: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .split('\0')
        .filter(|f| !f.is_empty())
        .map(str::to_string)
        .collect();
    assert!(files.iter().any(|f| f == "docs/wire.md"), "{files:?}");
    let mut missing = Vec::new();
    for f in files.iter().filter(|f| *f != "tests/repo_references.rs") {
        let Ok(text) = std::fs::read_to_string(Path::new(ROOT).join(f)) else {
            continue; // binary
        };
        let dir = Path::new(f).parent().unwrap_or(Path::new(""));
        for doc in cited_documents(&text) {
            // `concat!(env!("CARGO_MANIFEST_DIR"), "/docs/x.md")` names it from the root.
            let doc = doc.trim_start_matches('/');
            let found = Path::new(ROOT).join(doc).exists()
                || Path::new(ROOT).join(dir).join(doc).exists()
                || (!doc.contains('/') && files.iter().any(|t| t.ends_with(&format!("/{doc}"))));
            if !found {
                missing.push(format!("{f}: {doc}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "documents cited but not in the repository: {missing:?}"
    );
}

#[test]
fn citations_are_found() {
    assert_eq!(
        cited_documents("see NOTES.md, and [x](docs/wire.md). not a.mdx"),
        vec!["NOTES.md", "docs/wire.md"]
    );
}

/// The two commands the README opens with, as its first lines after the title.
const README_OPENING: [&str; 6] = [
    "# adins",
    "",
    "```sh",
    "cargo run --release -- sim        # the paper's flight end to end (no CAN hardware needed)",
    "./vcan-scripts/test-all           # the whole test suite, vcan suite included (QEMU guest if no kernel CAN)",
    "```",
];

/// The README is the product page: it opens with the two commands, stays short, and sends the
/// reader on to every document in `docs/`, where the reference and the results live; the
/// module map is written once, in `src/lib.rs`.
#[test]
fn the_readme_opens_with_the_two_commands_and_links_every_document() {
    let read = |f: &str| std::fs::read_to_string(Path::new(ROOT).join(f)).unwrap();
    let readme = read("README.md");
    let opening: Vec<&str> = readme.lines().take(README_OPENING.len()).collect();
    assert_eq!(
        opening, README_OPENING,
        "README.md does not open with the two commands"
    );
    let n = readme.lines().count();
    assert!(
        n <= 250,
        "README.md has {n} lines; the reference belongs in docs/"
    );
    let mut docs: Vec<String> = std::fs::read_dir(Path::new(ROOT).join("docs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".md"))
        .collect();
    docs.sort();
    assert!(docs.iter().any(|d| d == "results.md"), "{docs:?}");
    for d in &docs {
        assert!(
            readme.contains(&format!("](docs/{d})")),
            "README.md does not link docs/{d}"
        );
    }
    assert!(
        !readme.contains("## Layout") && read("src/lib.rs").contains("//! # Layout"),
        "the module map is kept in src/lib.rs only"
    );
}
