//! The layering rule of `src/lib.rs`, held by reading the source: every `use crate::…`,
//! `use super::…`, `use self::…` and relative `use` of `src/**/*.rs`, every `crate::…`,
//! `super::…` path in code, and every path into an OS crate (tokio, socketcan). Comments
//! and string literals are not read.
//!
//! Two rules:
//! - **Layers** ([`LAYERS`]): a module imports nothing above it, and a pure module (`nav`,
//!   `sim`) nothing of the crate but what its row allows, and no OS crate.
//! - **No file cycle**: files are nodes; a path is an edge from the file it is written in to
//!   the file of the deepest module it names (`crate::a::b::C` goes to `a/b.rs` or
//!   `a/b/mod.rs` if there is one, else to `a.rs` or `a/mod.rs`). A `mod.rs` re-export is an
//!   edge of that `mod.rs` only: importing `crate::a::X` depends on `a/mod.rs`, not on the
//!   file `X` is defined in. `mod x;` declarations are not edges.
//!
//! Today's exceptions, if any, are listed (with why) in [`LAYER_EXCEPTIONS`] and
//! [`CYCLE_EXCEPTIONS`]; an exception that no longer occurs fails the test too, so the
//! lists only shrink. `src/main.rs` is another crate (the binary, on top of all) and is not
//! read.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// One row of the layer table: a top-level module of `src/`, its level (0 at the bottom),
/// and, for a pure module, the only modules of the crate it may import.
struct Layer {
    module: &'static str,
    level: u8,
    only: Option<&'static [&'static str]>,
}

const fn layer(module: &'static str, level: u8) -> Layer {
    Layer {
        module,
        level,
        only: None,
    }
}

const fn pure(module: &'static str, level: u8, only: &'static [&'static str]) -> Layer {
    Layer {
        module,
        level,
        only: Some(only),
    }
}

/// Bottom to top. A module may import its own level and those below, never one above. A
/// module listed here that does not exist is fine (`review` is being made from `replay` and
/// parts of `cli`, at the same level); one that exists and is not listed fails the test.
const LAYERS: &[Layer] = &[
    layer("can", 0),
    layer("codec", 1),
    layer("config", 2),
    layer("wire", 3),
    pure("nav", 4, &["config"]),
    pure("sim", 5, &["config", "nav"]),
    layer("engine", 6),
    layer("rig", 7),
    layer("review", 8),
    layer("replay", 8),
    layer("driver", 9),
    layer("cli", 10),
];

/// Crates that do I/O: a pure module names none of them.
const OS_CRATES: &[&str] = &["tokio", "socketcan"];

/// Imports that break the layer rule today, as (file, module or crate it imports), each with
/// why. Empty: the tree keeps the rule.
const LAYER_EXCEPTIONS: &[(&str, &str)] = &[];

/// File cycles found today, each as its files in name order, each with why. To be opened
/// (then removed from here), not added to.
const CYCLE_EXCEPTIONS: &[&[&str]] = &[];

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

// ---------------------------------------------------------------------------------------
// Reading the source.

/// `text` with comments, string and character literals blanked (newlines kept, so lines
/// still count), leaving only code to look for paths in.
fn code_only(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let blank = |out: &mut String, ch: char| out.push(if ch == '\n' { '\n' } else { ' ' });
    let is_ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    let mut i = 0;
    while i < c.len() {
        let prev_ident = i > 0 && is_ident(c[i - 1]);
        match c[i] {
            '/' if c.get(i + 1) == Some(&'/') => {
                while i < c.len() && c[i] != '\n' {
                    blank(&mut out, c[i]);
                    i += 1;
                }
            }
            '/' if c.get(i + 1) == Some(&'*') => {
                let mut depth = 0;
                while i < c.len() {
                    if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                        depth += 1;
                        out.push_str("  ");
                        i += 2;
                    } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                        depth -= 1;
                        out.push_str("  ");
                        i += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        blank(&mut out, c[i]);
                        i += 1;
                    }
                }
            }
            // A raw string: r"…", r#"…"#, br"…" (the `r` not the end of another word).
            'r' if (!prev_ident || (c[i - 1] == 'b' && (i < 2 || !is_ident(c[i - 2]))))
                && matches!(c.get(i + 1), Some('"' | '#')) =>
            {
                let hashes = c[i + 1..].iter().take_while(|&&ch| ch == '#').count();
                if c.get(i + 1 + hashes) != Some(&'"') {
                    out.push(c[i]);
                    i += 1;
                    continue;
                }
                let end: Vec<char> = std::iter::once('"')
                    .chain(std::iter::repeat_n('#', hashes))
                    .collect();
                let mut j = i + 2 + hashes;
                while j < c.len() && !c[j..].starts_with(&end) {
                    j += 1;
                }
                let stop = (j + end.len()).min(c.len());
                for &ch in &c[i..stop] {
                    blank(&mut out, ch);
                }
                i = stop;
            }
            '"' => {
                blank(&mut out, '"');
                i += 1;
                while i < c.len() && c[i] != '"' {
                    if c[i] == '\\' && i + 1 < c.len() {
                        blank(&mut out, c[i]);
                        i += 1;
                    }
                    blank(&mut out, c[i]);
                    i += 1;
                }
                if i < c.len() {
                    blank(&mut out, '"');
                    i += 1;
                }
            }
            // A character literal ('x', '\n', '\u{2192}'), not a lifetime ('a).
            '\'' if c.get(i + 1) == Some(&'\\') || c.get(i + 2) == Some(&'\'') => {
                let mut j = i + 1;
                if c[j] == '\\' {
                    j += 2;
                }
                while j < c.len() && c[j] != '\'' {
                    j += 1;
                }
                let stop = (j + 1).min(c.len());
                for &ch in &c[i..stop] {
                    blank(&mut out, ch);
                }
                i = stop;
            }
            ch => {
                out.push(ch);
                i += 1;
            }
        }
    }
    out
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    /// `::`
    Sep,
    Punct(char),
}

/// Identifiers, `::` and single punctuation, each with its 1-based line.
fn tokens(code: &str) -> Vec<(Tok, usize)> {
    let c: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    while i < c.len() {
        let ch = c[i];
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch.is_alphanumeric() || ch == '_' {
            let start = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push((Tok::Ident(c[start..i].iter().collect()), line));
        } else if ch == ':' && c.get(i + 1) == Some(&':') {
            out.push((Tok::Sep, line));
            i += 2;
        } else {
            out.push((Tok::Punct(ch), line));
            i += 1;
        }
    }
    out
}

/// A `use` tree from `toks[*at]` on, expanded into its paths (`a::{b, c::*}` → `a::b`, `a::c`;
/// a glob names its module, `self` in braces the prefix, `as` renames nothing that matters).
fn use_tree(toks: &[(Tok, usize)], at: &mut usize, prefix: &[String]) -> Vec<Vec<String>> {
    let mut path = prefix.to_vec();
    if toks.get(*at).map(|t| &t.0) == Some(&Tok::Sep) {
        *at += 1;
    }
    loop {
        match toks.get(*at).map(|t| &t.0) {
            Some(Tok::Punct('{')) => {
                *at += 1;
                let mut all = Vec::new();
                while let Some((t, _)) = toks.get(*at) {
                    match t {
                        Tok::Punct('}') => {
                            *at += 1;
                            break;
                        }
                        Tok::Punct(',') => *at += 1,
                        _ => {
                            let before = *at;
                            all.extend(use_tree(toks, at, &path));
                            if *at == before {
                                *at += 1; // not a tree: step over it
                            }
                        }
                    }
                }
                return all;
            }
            Some(Tok::Punct('*')) => {
                *at += 1;
                return vec![path];
            }
            Some(Tok::Ident(s)) if s != "as" => {
                if s != "self" || path.is_empty() {
                    path.push(s.clone());
                }
                *at += 1;
                if toks.get(*at).map(|t| &t.0) == Some(&Tok::Sep) {
                    *at += 1;
                    continue;
                }
                break;
            }
            _ => break,
        }
    }
    if toks.get(*at).map(|t| &t.0) == Some(&Tok::Ident("as".into())) {
        *at += 2;
    }
    vec![path]
}

/// What a path written in a file points at.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Target {
    /// A file of the crate (relative to the repository, `src/…`).
    File(String),
    /// Another crate, by name.
    Crate(String),
}

#[derive(Clone, Debug)]
struct Import {
    from: String,
    line: usize,
    /// The path as written, `::`-joined.
    written: String,
    target: Target,
}

/// The files of a crate and the module path of each.
struct Tree {
    /// Module path (`["can", "candump"]`) → file (`src/can/candump/mod.rs`).
    files: BTreeMap<Vec<String>, String>,
}

impl Tree {
    /// Module paths by the file layout, then `#[path = "…"] mod x;` where a file says so.
    fn new(sources: &BTreeMap<String, String>) -> Tree {
        let mut by_file: BTreeMap<String, Vec<String>> = sources
            .keys()
            .map(|f| (f.clone(), module_of_file(f)))
            .collect();
        for (f, text) in sources {
            let mut rest = text.as_str();
            while let Some(at) = rest.find("#[path = \"") {
                rest = &rest[at + 10..];
                let Some(end) = rest.find('"') else { break };
                let target = rest[..end].to_string();
                let Some(m) = rest.find("mod ") else { break };
                let name: String = rest[m + 4..]
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                let dir = Path::new(f).parent().unwrap_or(Path::new(""));
                let file = dir.join(&target).to_string_lossy().replace('\\', "/");
                let mut module = by_file[f].clone();
                module.push(name);
                by_file.insert(file, module);
            }
        }
        Tree {
            files: by_file.into_iter().map(|(f, m)| (m, f)).collect(),
        }
    }

    fn module_of(&self, file: &str) -> Vec<String> {
        self.files
            .iter()
            .find(|(_, f)| *f == file)
            .map(|(m, _)| m.clone())
            .unwrap_or_default()
    }

    /// The file of the deepest module `path` names (the crate root when none).
    fn file_of(&self, path: &[String]) -> Option<&String> {
        (0..=path.len())
            .rev()
            .find_map(|n| self.files.get(&path[..n]))
    }
}

/// `src/a/b.rs` → `[a, b]`; `src/a/mod.rs` → `[a]`; `src/lib.rs` → `[]`.
fn module_of_file(file: &str) -> Vec<String> {
    let rel = file.strip_prefix("src/").unwrap_or(file);
    if rel == "lib.rs" {
        return Vec::new();
    }
    let rel = rel.strip_suffix(".rs").unwrap_or(rel);
    let mut parts: Vec<String> = rel.split('/').map(str::to_string).collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts
}

/// Every path of the crate's files that leaves the file it is written in.
fn imports(sources: &BTreeMap<String, String>, tree: &Tree) -> Vec<Import> {
    let mut out = Vec::new();
    for (file, text) in sources {
        let module = tree.module_of(file);
        let toks = tokens(&code_only(text));
        // Inline modules (`mod tests { … }`) open here: their name and the depth they close at.
        let mut inline: Vec<(String, usize)> = Vec::new();
        let mut depth = 0;
        let mut i = 0;
        while i < toks.len() {
            let here: Vec<String> = module
                .iter()
                .cloned()
                .chain(inline.iter().map(|(n, _)| n.clone()))
                .collect();
            let (tok, line) = &toks[i];
            let next = toks.get(i + 1).map(|t| &t.0);
            let after_sep = i > 0 && toks[i - 1].0 == Tok::Sep;
            match tok {
                Tok::Punct('{') => depth += 1,
                Tok::Punct('}') => {
                    depth -= 1;
                    if inline.last().is_some_and(|(_, d)| *d == depth) {
                        inline.pop();
                    }
                }
                Tok::Ident(kw)
                    if kw == "mod" && toks.get(i + 2).map(|t| &t.0) == Some(&Tok::Punct('{')) =>
                {
                    if let Some(Tok::Ident(name)) = next {
                        inline.push((name.clone(), depth));
                    }
                }
                Tok::Ident(kw)
                    if kw == "use"
                        && !after_sep
                        && matches!(
                            next,
                            Some(Tok::Ident(_) | Tok::Sep | Tok::Punct('{' | '*'))
                        ) =>
                {
                    let mut at = i + 1;
                    for path in use_tree(&toks, &mut at, &[]) {
                        if let Some(target) = resolve(tree, &here, &path, true) {
                            out.push(Import {
                                from: file.clone(),
                                line: *line,
                                written: path.join("::"),
                                target,
                            });
                        }
                    }
                    i = at.max(i + 1);
                    continue;
                }
                Tok::Ident(first)
                    if !after_sep
                        && next == Some(&Tok::Sep)
                        && (["crate", "super", "self"].contains(&first.as_str())
                            || OS_CRATES.contains(&first.as_str())) =>
                {
                    let mut path = vec![first.clone()];
                    let mut j = i + 1;
                    while toks.get(j).map(|t| &t.0) == Some(&Tok::Sep) {
                        match toks.get(j + 1).map(|t| &t.0) {
                            Some(Tok::Ident(s)) => path.push(s.clone()),
                            _ => break,
                        }
                        j += 2;
                    }
                    if let Some(target) = resolve(tree, &here, &path, false) {
                        out.push(Import {
                            from: file.clone(),
                            line: *line,
                            written: path.join("::"),
                            target,
                        });
                    }
                    i = j;
                    continue;
                }
                _ => {}
            }
            i += 1;
        }
    }
    out
}

/// Where `path`, written in module `here`, leads: a file of the crate, another crate, or
/// nowhere worth an edge (the same file, std).
fn resolve(tree: &Tree, here: &[String], path: &[String], in_use: bool) -> Option<Target> {
    let first = path.first()?;
    let absolute: Vec<String> = match first.as_str() {
        "crate" => path[1..].to_vec(),
        "self" => here.iter().chain(&path[1..]).cloned().collect(),
        "super" => {
            let ups = path.iter().take_while(|s| *s == "super").count();
            let base = &here[..here.len().saturating_sub(ups)];
            base.iter().chain(&path[ups..]).cloned().collect()
        }
        "std" | "core" | "alloc" => return None,
        // A relative `use` (edition 2018) names a child of this module; else it is a crate.
        _ if in_use => {
            let child: Vec<String> = here.iter().chain(path.iter()).cloned().collect();
            let first_child: Vec<String> = here.iter().chain([first]).cloned().collect();
            if tree.files.contains_key(&first_child) {
                child
            } else {
                return Some(Target::Crate(first.clone()));
            }
        }
        _ => return Some(Target::Crate(first.clone())),
    };
    tree.file_of(&absolute).map(|f| Target::File(f.clone()))
}

// ---------------------------------------------------------------------------------------
// The rules.

/// The top-level module of a file (`None` for the crate root).
fn top(file: &str) -> Option<String> {
    module_of_file(file).into_iter().next()
}

/// Imports that break the layer rule, as (file, what it imports, how: `line: path`); and
/// top-level modules missing from [`LAYERS`].
fn layer_violations(
    tree: &Tree,
    imports: &[Import],
) -> (BTreeMap<(String, String), String>, BTreeSet<String>) {
    let row = |m: &str| LAYERS.iter().find(|l| l.module == m);
    let mut unknown = BTreeSet::new();
    for m in tree.files.keys().filter_map(|m| m.first()) {
        if row(m).is_none() {
            unknown.insert(m.clone());
        }
    }
    let mut bad = BTreeMap::new();
    for imp in imports {
        let Some(from) = top(&imp.from).and_then(|m| row(&m)) else {
            continue;
        };
        let what = match &imp.target {
            Target::File(f) => {
                let Some(to) = top(f) else { continue };
                if to == from.module {
                    continue;
                }
                let Some(to_row) = row(&to) else { continue };
                let above = to_row.level > from.level;
                let not_allowed = from.only.is_some_and(|ok| !ok.contains(&to.as_str()));
                if !(above || not_allowed) {
                    continue;
                }
                to
            }
            Target::Crate(c) if from.only.is_some() && OS_CRATES.contains(&c.as_str()) => c.clone(),
            Target::Crate(_) => continue,
        };
        bad.entry((imp.from.clone(), what))
            .or_insert_with(|| format!("{}: {}", imp.line, imp.written));
    }
    (bad, unknown)
}

/// File edges (no self edges), from → to → the first `line: path` that makes it.
fn edges(imports: &[Import]) -> BTreeMap<String, BTreeMap<String, String>> {
    let mut g: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    for imp in imports {
        if let Target::File(to) = &imp.target
            && *to != imp.from
        {
            g.entry(imp.from.clone())
                .or_default()
                .entry(to.clone())
                .or_insert_with(|| format!("{}: {}", imp.line, imp.written));
        }
    }
    g
}

/// The strongly connected components of more than one file (Tarjan), each in name order.
fn cycles(g: &BTreeMap<String, BTreeMap<String, String>>) -> Vec<Vec<String>> {
    struct St<'a> {
        g: &'a BTreeMap<String, BTreeMap<String, String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(s: &mut St<'a>, v: &'a str) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on.insert(v);
        for w in s.g.get(v).into_iter().flat_map(|m| m.keys()) {
            let w = w.as_str();
            if !s.index.contains_key(w) {
                visit(s, w);
                let lw = s.low[w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if s.on.contains(w) {
                let iw = s.index[w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if s.low[v] == s.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on.remove(w);
                comp.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                s.out.push(comp);
            }
        }
    }
    let mut s = St {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in g.keys() {
        if !s.index.contains_key(v.as_str()) {
            visit(&mut s, v);
        }
    }
    s.out.sort();
    s.out
}

/// What the rules find in a set of files (path relative to the repository → text).
struct Findings {
    layers: BTreeMap<(String, String), String>,
    unknown_modules: BTreeSet<String>,
    cycles: Vec<Vec<String>>,
    edges: BTreeMap<String, BTreeMap<String, String>>,
}

fn check(sources: &BTreeMap<String, String>) -> Findings {
    let tree = Tree::new(sources);
    let imports = imports(sources, &tree);
    let (layers, unknown_modules) = layer_violations(&tree, &imports);
    let edges = edges(&imports);
    Findings {
        layers,
        unknown_modules,
        cycles: cycles(&edges),
        edges,
    }
}

/// Every `src/**/*.rs` but the binary's `src/main.rs`.
fn crate_sources() -> BTreeMap<String, String> {
    fn walk(dir: &Path, out: &mut BTreeMap<String, String>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p
                    .strip_prefix(ROOT)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                out.insert(rel, std::fs::read_to_string(&p).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(&Path::new(ROOT).join("src"), &mut out);
    out.remove("src/main.rs");
    out.retain(|f, _| !f.starts_with("src/bin/"));
    out
}

// ---------------------------------------------------------------------------------------
// The tests.

#[test]
fn modules_keep_their_layers() {
    let found = check(&crate_sources());
    assert!(
        found.unknown_modules.is_empty(),
        "modules of src/ missing from LAYERS (give each its level): {:?}",
        found.unknown_modules
    );
    let allowed: BTreeSet<(String, String)> = LAYER_EXCEPTIONS
        .iter()
        .map(|(f, m)| (f.to_string(), m.to_string()))
        .collect();
    let new: Vec<String> = found
        .layers
        .iter()
        .filter(|(k, _)| !allowed.contains(*k))
        .map(|((f, m), how)| format!("{f}:{how} (imports {m})"))
        .collect();
    assert!(
        new.is_empty(),
        "imports against LAYERS:\n{}",
        new.join("\n")
    );
    let stale: Vec<_> = allowed
        .iter()
        .filter(|k| !found.layers.contains_key(*k))
        .collect();
    assert!(
        stale.is_empty(),
        "LAYER_EXCEPTIONS that no longer occur (remove them): {stale:?}"
    );
}

#[test]
fn no_file_imports_itself_round_a_cycle() {
    let found = check(&crate_sources());
    let known: Vec<Vec<String>> = CYCLE_EXCEPTIONS
        .iter()
        .map(|c| c.iter().map(|f| f.to_string()).collect())
        .collect();
    let show = |c: &Vec<String>| {
        let mut s = String::new();
        for f in c {
            for (to, how) in found.edges.get(f).into_iter().flatten() {
                if c.contains(to) {
                    s.push_str(&format!("\n  {f}:{how} -> {to}"));
                }
            }
        }
        s
    };
    let new: Vec<String> = found
        .cycles
        .iter()
        .filter(|c| !known.contains(c))
        .map(show)
        .collect();
    assert!(
        new.is_empty(),
        "import cycles between files (move the shared piece to a leaf):{}",
        new.join("\n")
    );
    let stale: Vec<_> = known.iter().filter(|c| !found.cycles.contains(c)).collect();
    assert!(
        stale.is_empty(),
        "CYCLE_EXCEPTIONS that no longer occur (remove them): {stale:?}"
    );
}

/// The checks can fail: a small made-up crate with a cycle, an upward import and an OS crate
/// in a pure module is reported, and what is not code (comments, strings, a test module's
/// `use super::*`) is not.
#[test]
fn a_made_up_crate_with_a_cycle_and_an_upward_import_is_reported() {
    let files: BTreeMap<String, String> = [
        ("src/lib.rs", "pub mod can;\npub mod nav;\npub mod cli;\n"),
        ("src/can/mod.rs", "mod a;\nmod b;\npub use a::Y;\n"),
        (
            "src/can/a.rs",
            "use super::b::X;\npub struct Y;\n// use crate::cli::run;\n\
             const S: &str = \"crate::cli::run\";\n\
             #[cfg(test)]\nmod tests {\n    use super::*;\n}\n",
        ),
        ("src/can/b.rs", "use crate::can::a::Y;\npub struct X;\n"),
        (
            "src/nav/mod.rs",
            "use crate::config::positive;\npub fn f() {\n    crate::cli::run();\n    \
             tokio::spawn(async {});\n}\n",
        ),
        (
            "src/cli/mod.rs",
            "use crate::{can::Y, can::a};\npub fn run() {}\n",
        ),
    ]
    .into_iter()
    .map(|(f, t)| (f.to_string(), t.to_string()))
    .collect();
    let found = check(&files);
    assert_eq!(
        found.cycles,
        vec![vec!["src/can/a.rs".to_string(), "src/can/b.rs".to_string()]]
    );
    let bad: Vec<(&str, &str)> = found
        .layers
        .keys()
        .map(|(f, m)| (f.as_str(), m.as_str()))
        .collect();
    assert_eq!(
        bad,
        [("src/nav/mod.rs", "cli"), ("src/nav/mod.rs", "tokio")],
        "{:?}",
        found.layers
    );
    let from_a: Vec<&String> = found.edges["src/can/a.rs"].keys().collect();
    assert_eq!(from_a, ["src/can/b.rs"]);
    let from_cli: Vec<&String> = found.edges["src/cli/mod.rs"].keys().collect();
    assert_eq!(from_cli, ["src/can/a.rs", "src/can/mod.rs"]);
    assert_eq!(
        found.edges["src/can/mod.rs"].keys().collect::<Vec<_>>(),
        ["src/can/a.rs"]
    );
}

#[test]
fn use_trees_expand_into_their_paths() {
    let toks = tokens("crate::a::{self, b::{C, D as E}, f::*};");
    let mut at = 0;
    let paths: Vec<String> = use_tree(&toks, &mut at, &[])
        .into_iter()
        .map(|p| p.join("::"))
        .collect();
    assert_eq!(
        paths,
        [
            "crate::a",
            "crate::a::b::C",
            "crate::a::b::D",
            "crate::a::f"
        ]
    );
    assert_eq!(toks[at].0, Tok::Punct(';'));
    let code = code_only("a /* b /* c */ d */ e 'x' '\\'' r#\"f\"# \"g\\\"h\" 'a i");
    let words: Vec<&str> = code.split_whitespace().collect();
    assert_eq!(words, ["a", "e", "'a", "i"]);
}
