//! `docs/equipment.md` lists every field a gateway configuration can map, as the code defines
//! them: the table between its `fields` markers is `adins::wire::group::reference_table()`.

#[test]
fn the_field_reference_in_the_docs_is_the_codes() {
    // Joined, not concatenated: "/docs/…" would read as a path outside the repository to
    // tests/repo_references.rs.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/equipment.md");
    let doc = std::fs::read_to_string(&path).unwrap();
    let (begin, end) = ("<!-- fields:begin -->\n", "<!-- fields:end -->");
    let from = doc.find(begin).expect("fields:begin marker") + begin.len();
    let to = doc.find(end).expect("fields:end marker");
    let want = adins::wire::group::reference_table();
    if std::env::var_os("ADINS_BLESS").is_some() {
        let text = format!("{}{want}{}", &doc[..from], &doc[to..]);
        std::fs::write(&path, text).unwrap();
        return;
    }
    assert!(
        doc[from..to] == want,
        "docs/equipment.md's field table is not the code's (ADINS_BLESS=1 cargo test --test \
         docs_fields rewrites it):\n{want}"
    );
}
