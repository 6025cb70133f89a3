//! `recontour verify`: does a report still say what its run says?
//!
//! The attachments are read back, their hashes compared with the manifest and with the hashes
//! printed on the pages, and the attached scenario is simulated again with this engine: the new
//! result must be the attached one, byte for byte (the engine is deterministic); where it is not,
//! the first differing JSON path is named.

use lopdf::Object;
use serde_json::Value;

use crate::{MANIFEST_ATTACHMENT, Manifest, RESULT_ATTACHMENT, SCENARIO_ATTACHMENT};

/// One check and what it found.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Check {
    pub name: String,
    pub ok: bool,
    pub detail: String,
}

#[derive(Clone, Debug, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Verification {
    pub manifest: Manifest,
    pub checks: Vec<Check>,
}

impl Verification {
    pub fn ok(&self) -> bool {
        self.checks.iter().all(|c| c.ok)
    }
}

fn name_of(o: &Object) -> String {
    match o {
        Object::String(b, _) if b.starts_with(&[0xFE, 0xFF]) => {
            let u: Vec<u16> =
                b[2..].chunks(2).filter(|c| c.len() == 2).map(|c| u16::from_be_bytes([c[0], c[1]])).collect();
            String::from_utf16_lossy(&u)
        }
        Object::String(b, _) => String::from_utf8_lossy(b).into_owned(),
        _ => String::new(),
    }
}

/// Deepest name tree followed: a report's has one level, and a tree whose kids lead back to
/// themselves (a loop in a crafted file) overflowed the stack, which aborts the program.
const MAX_NAME_TREE_DEPTH: usize = 32;

/// Collects the attached files under `node`; `seen` holds the tree's nodes visited so far, each
/// of which may be visited once (a node listed twice as a kid at every level repeats its files
/// 2^depth times without a loop).
fn collect(
    doc: &lopdf::Document,
    node: &lopdf::Dictionary,
    depth: usize,
    seen: &mut std::collections::BTreeSet<lopdf::ObjectId>,
    out: &mut Vec<(String, Vec<u8>)>,
) -> Result<(), String> {
    let pdf = |e: lopdf::Error| format!("an attachment cannot be read: {e}");
    if depth > MAX_NAME_TREE_DEPTH {
        return Err(format!("the tree of attached files is nested deeper than {MAX_NAME_TREE_DEPTH} (or loops)"));
    }
    if let Ok(arr) = node.get_deref(b"Names", doc).and_then(Object::as_array) {
        for pair in arr.chunks(2) {
            if pair.len() < 2 {
                continue;
            }
            let file = || -> lopdf::Result<Vec<u8>> {
                let fs = doc.dereference(&pair[1])?.1.as_dict()?;
                let ef = fs.get_deref(b"EF", doc)?.as_dict()?;
                ef.get_deref(b"UF", doc).or_else(|_| ef.get_deref(b"F", doc))?.as_stream()?.get_plain_content()
            };
            out.push((name_of(&pair[0]), file().map_err(pdf)?));
        }
    }
    if let Ok(kids) = node.get_deref(b"Kids", doc).and_then(Object::as_array) {
        for k in kids {
            let (id, kid) = doc.dereference(k).map_err(pdf)?;
            if let Some(id) = id
                && !seen.insert(id)
            {
                return Err(format!(
                    "the tree of attached files lists its node {} {} twice (a loop or a repeat)",
                    id.0, id.1
                ));
            }
            collect(doc, kid.as_dict().map_err(pdf)?, depth + 1, seen, out)?;
        }
    }
    Ok(())
}

/// The files attached to a PDF, by name.
pub fn attachments(pdf: &[u8]) -> Result<Vec<(String, Vec<u8>)>, String> {
    let doc = guarded(|| lopdf::Document::load_mem(pdf))?.map_err(|e| format!("not a readable PDF: {e}"))?;
    let tree = doc
        .catalog()
        .and_then(|c| c.get_deref(b"Names", &doc))
        .and_then(Object::as_dict)
        .and_then(|n| n.get_deref(b"EmbeddedFiles", &doc))
        .and_then(Object::as_dict)
        .map_err(|_| {
            "the PDF has no attached files (not a Recontour report, or its attachments were removed)".to_string()
        })?;
    let mut out = Vec::new();
    collect(&doc, tree, 0, &mut Default::default(), &mut out)?;
    Ok(out)
}

/// `f`, with a panic of the PDF readers (lopdf and printpdf's parser, on crafted files) turned
/// into an error: the file is the user's, and a report that cannot be read is a finding, not a
/// crash. (The DXF import guards its parser the same way.)
fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
        .map_err(|_| "not a readable PDF (its structure made the PDF reader fail)".to_string())
}

/// The text of every page, concatenated (printpdf's parser decodes the embedded font's ToUnicode).
fn page_text(pdf: &[u8]) -> Result<String, String> {
    let mut w = Vec::new();
    let doc = guarded(|| printpdf::PdfDocument::parse(pdf, &printpdf::PdfParseOptions::default(), &mut w))?
        .map_err(|e| format!("the pages cannot be read: {e}"))?;
    Ok(doc.extract_text().into_iter().flatten().collect::<Vec<_>>().join(""))
}

/// The first place where two JSON values differ, as a path, with both values.
pub fn first_difference(a: &Value, b: &Value, path: &str) -> Option<String> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, v) in x {
                let p = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
                match y.get(k) {
                    Some(w) => {
                        if let Some(d) = first_difference(v, w, &p) {
                            return Some(d);
                        }
                    }
                    None => return Some(format!("{p}: only in the attached result")),
                }
            }
            y.keys().find(|k| !x.contains_key(*k)).map(|k| format!("{path}.{k}: only in the re-run"))
        }
        (Value::Array(x), Value::Array(y)) => {
            for (i, (v, w)) in x.iter().zip(y).enumerate() {
                if let Some(d) = first_difference(v, w, &format!("{path}[{i}]")) {
                    return Some(d);
                }
            }
            (x.len() != y.len()).then(|| format!("{path}: {} entries attached, {} in the re-run", x.len(), y.len()))
        }
        _ => (a != b).then(|| format!("{path}: attached {a}, re-run gives {b}")),
    }
}

/// Verifies a report's bytes.
pub fn verify(pdf: &[u8]) -> Result<Verification, String> {
    let files = attachments(pdf)?;
    let get = |n: &str| files.iter().find(|(k, _)| k == n).map(|(_, v)| v.as_slice());
    let missing: Vec<&str> = [MANIFEST_ATTACHMENT, SCENARIO_ATTACHMENT, RESULT_ATTACHMENT]
        .into_iter()
        .filter(|n| get(n).is_none())
        .collect();
    if !missing.is_empty() {
        return Err(format!("the attachment(s) {} are missing", missing.join(", ")));
    }
    let (m, s, r) = (
        get(MANIFEST_ATTACHMENT).unwrap_or(&[]),
        get(SCENARIO_ATTACHMENT).unwrap_or(&[]),
        get(RESULT_ATTACHMENT).unwrap_or(&[]),
    );
    let manifest: Manifest =
        serde_json::from_slice(m).map_err(|e| format!("{MANIFEST_ATTACHMENT} cannot be read: {e}"))?;
    let mut checks = Vec::new();
    let mut hash_check = |name: &str, bytes: &[u8], want: &str| {
        let got = recontour_store::sha256_hex(bytes);
        checks.push(Check {
            name: format!("{name} matches the manifest"),
            ok: got == want,
            detail: if got == want { got } else { format!("SHA-256 {got}, the manifest says {want}") },
        });
    };
    hash_check(SCENARIO_ATTACHMENT, s, &manifest.scenario_file_sha256);
    hash_check(RESULT_ATTACHMENT, r, &manifest.result_file_sha256);

    match page_text(pdf) {
        Ok(text) => {
            let squashed: String = text.chars().filter(|c| !c.is_whitespace()).collect();
            for (what, h) in [
                ("scenario.json SHA-256", &manifest.scenario_file_sha256),
                ("result.json SHA-256", &manifest.result_file_sha256),
                ("canonical scenario SHA-256", &manifest.scenario_sha256),
            ] {
                let ok = squashed.contains(h.as_str());
                checks.push(Check {
                    name: format!("the {what} is printed in the report"),
                    ok,
                    detail: if ok { h.clone() } else { format!("{h} is not on any page") },
                });
            }
        }
        Err(e) => checks.push(Check { name: "the printed hashes".into(), ok: false, detail: e }),
    }

    let rerun = (|| -> Result<(String, String), String> {
        let text = std::str::from_utf8(s).map_err(|_| "scenario.json is not UTF-8".to_string())?;
        let scenario = recontour_engine::json::parse_scenario(text)
            .map_err(|es| es.iter().map(|e| format!("scenario.json: {e}")).collect::<Vec<_>>().join("; "))?;
        let result = recontour_engine::simulate(
            &scenario,
            &recontour_engine::RunOptions { history: manifest.history },
            &mut recontour_engine::NoObserver,
        )
        .map_err(|e| format!("the attached scenario does not run: {e}"))?;
        let json = serde_json::to_string(&result).map_err(|e| e.to_string())?;
        Ok((json, result.scenario_sha256))
    })();
    match rerun {
        Ok((json, canonical)) => {
            let same = json.as_bytes() == r;
            let detail = if same {
                format!("{} {} gives the attached result, byte for byte", manifest.engine, env!("CARGO_PKG_VERSION"))
            } else {
                let a: Result<Value, _> = serde_json::from_slice(r);
                let b: Result<Value, _> = serde_json::from_str(&json);
                match (a, b) {
                    (Ok(a), Ok(b)) => {
                        first_difference(&a, &b, "").unwrap_or_else(|| "the same values written differently".into())
                    }
                    _ => "result.json is not valid JSON".into(),
                }
            };
            checks.push(Check {
                name: "re-running the attached scenario gives the attached result".into(),
                ok: same,
                detail,
            });
            checks.push(Check {
                name: "the canonical scenario hash".into(),
                ok: canonical == manifest.scenario_sha256,
                detail: if canonical == manifest.scenario_sha256 {
                    canonical
                } else {
                    format!(
                        "the attached scenario hashes to {canonical}, the manifest says {}",
                        manifest.scenario_sha256
                    )
                },
            });
        }
        Err(e) => checks.push(Check { name: "re-running the attached scenario".into(), ok: false, detail: e }),
    }
    Ok(Verification { manifest, checks })
}

#[cfg(test)]
mod tests {
    use super::*;
    use lopdf::{Dictionary, Document, Object, Stream, dictionary};

    /// `doc` saved with `tree` as its catalog's tree of attached files (and no pages).
    fn saved_with_files(mut doc: Document, tree: lopdf::ObjectId) -> Vec<u8> {
        let pages = doc.add_object(dictionary! { "Type" => "Pages", "Kids" => vec![], "Count" => 0 });
        let names = dictionary! { "EmbeddedFiles" => tree };
        let catalog = doc.add_object(dictionary! { "Type" => "Catalog", "Pages" => pages, "Names" => names });
        doc.trailer.set("Root", catalog);
        let mut bytes = Vec::new();
        doc.save_to(&mut bytes).expect("save");
        bytes
    }

    /// A PDF whose tree of attached files has a kid that is the tree itself: refused with the
    /// reason (it recursed until the stack overflowed), and one level of the same tree is read.
    /// (Nodes that are not references cannot repeat: they nest, finitely, in the file; the depth
    /// limit bounds them.)
    #[test]
    fn a_looping_tree_of_attachments_is_refused_not_a_stack_overflow() {
        let build = |looped: bool| {
            let mut doc = Document::with_version("1.7");
            let file = doc.add_object(Stream::new(dictionary! {}, b"{}".to_vec()));
            let spec = doc.add_object(dictionary! { "Type" => "Filespec", "EF" => dictionary! { "F" => file } });
            let tree = doc.new_object_id();
            let mut node = Dictionary::new();
            node.set("Names", vec![Object::string_literal("a.json"), Object::Reference(spec)]);
            if looped {
                node.set("Kids", vec![Object::Reference(tree)]);
            }
            doc.objects.insert(tree, Object::Dictionary(node));
            saved_with_files(doc, tree)
        };
        let one = attachments(&build(false)).expect("read");
        assert_eq!(one, vec![("a.json".to_string(), b"{}".to_vec())]);
        let e = attachments(&build(true)).expect_err("refused");
        assert!(e.contains("twice"), "{e}");
    }

    /// Thirty levels that each list the next node twice visit it 2^30 times without a loop:
    /// refused at the first repeat, in no time.
    #[test]
    fn a_tree_that_lists_a_node_twice_is_refused() {
        let mut doc = Document::with_version("1.7");
        let mut below = doc.add_object(dictionary! { "Names" => vec![] });
        for _ in 0..30 {
            let kids = vec![Object::Reference(below), Object::Reference(below)];
            below = doc.add_object(dictionary! { "Kids" => kids });
        }
        let e = attachments(&saved_with_files(doc, below)).expect_err("refused");
        assert!(e.contains("twice"), "{e}");
    }
}
