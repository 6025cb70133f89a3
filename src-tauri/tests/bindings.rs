//! The committed TypeScript bindings (`ui/src/bindings/`) must be what the Rust types give.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn files(dir: &Path) -> BTreeMap<PathBuf, String> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display())) {
            let p = e.expect("entry").path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "ts") {
                let text = std::fs::read_to_string(&p).expect("utf-8");
                out.insert(p.strip_prefix(dir).expect("inside").to_path_buf(), text);
            }
        }
    }
    out
}

#[test]
fn generated_typescript_bindings_are_current() {
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("../ui/src/bindings");
    let fresh = tempfile::tempdir().expect("temp dir");
    recontour_desktop::bindings::export_to(fresh.path()).expect("export");
    if std::env::var_os("RECONTOUR_BLESS").is_some() {
        let _ = std::fs::remove_dir_all(&committed);
        recontour_desktop::bindings::export_to(&committed).expect("write bindings");
        return;
    }
    let (want, have) = (files(fresh.path()), files(&committed));
    assert!(want.len() > 20, "the export wrote only {} files", want.len());
    let stale: Vec<String> = want
        .iter()
        .filter(|(p, t)| have.get(*p) != Some(*t))
        .map(|(p, _)| p.display().to_string())
        .chain(have.keys().filter(|p| !want.contains_key(*p)).map(|p| format!("{} (no longer generated)", p.display())))
        .collect();
    assert!(
        stale.is_empty(),
        "ui/src/bindings is stale ({}); regenerate with RECONTOUR_BLESS=1 cargo test -p recontour-desktop --test bindings",
        stale.join(", ")
    );
}
