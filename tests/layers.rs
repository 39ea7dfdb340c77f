//! The library's layers (DESIGN.md): no module imports a module of a higher layer.
//!
//! ```text
//! num → poly → lti → models → stability → freq → design → sim → analysis → plot → report
//! ```
//!
//! (`error` sits below everything; the CLI is a separate crate above `report`.) `freq` and
//! `stability` are siblings with one direction: `freq::margins` reads the exact gain set of
//! `stability::gains`, so `freq` sits just above `stability`, and `stability` never imports
//! `freq` (the phase of `G(jω)e^(−jωτ)` that both need lives in `lti`). Importing within the
//! same layer is allowed.
//!
//! Every `src/**/*.rs` is read; each `crate::…` path outside comments (in `use` items, braced
//! groups `crate::{a, b}`, and inline paths) is mapped to its top-level module.

use std::path::{Path, PathBuf};

/// Layer rank of each top-level module of the library.
const LAYERS: &[(&str, usize)] = &[
    ("error", 0),
    ("num", 1),
    ("poly", 2),
    ("lti", 3),
    ("models", 4),
    ("stability", 5),
    ("freq", 6),
    ("design", 7),
    ("sim", 8),
    ("analysis", 9),
    ("plot", 10),
    ("report", 11),
];

/// Upward imports tolerated until the branch that removes them is merged: `(file, imported
/// module)`. *The lead empties this list after merging the "loop" branch*, which moves
/// `stability::robust` to `analysis/` (it analyses simulated loops, so it imports `sim`), the
/// sweep to `analysis/` and the CSTR to `models/cstr/`. An entry that no longer matches an
/// import fails the test, so the list cannot go stale.
const PENDING: &[(&str, &str)] = &[];

fn rank(module: &str) -> Option<usize> {
    LAYERS.iter().find(|l| l.0 == module).map(|l| l.1)
}

/// Top-level module a source file belongs to (`None` for the crate root).
fn module_of(rel: &str) -> Option<String> {
    let rest = rel.strip_prefix("src/")?;
    if rest == "lib.rs" {
        return None;
    }
    let first = rest.split('/').next()?;
    Some(first.trim_end_matches(".rs").to_string())
}

/// Source without comments (line comments and doc comments; block comments are not used).
fn strip_comments(src: &str) -> String {
    src.lines()
        .map(|l| {
            // A `//` inside a string literal is rare in this crate; URLs live in doc comments.
            match l.find("//") {
                Some(i) if !l[..i].contains('"') => &l[..i],
                Some(_) => l,
                None => l,
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn ident(s: &str) -> String {
    s.trim_start()
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

/// Top-level modules named by `crate::…` paths in `src`.
fn imported_modules(src: &str) -> Vec<String> {
    let code = strip_comments(src);
    let mut out = Vec::new();
    let mut rest = code.as_str();
    while let Some(i) = rest.find("crate::") {
        // `delaystab::…` or `my_crate::…` are not this crate's paths.
        let before = rest[..i].chars().last();
        let after = &rest[i + "crate::".len()..];
        rest = after;
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let after_ws = after.trim_start();
        if let Some(group) = after_ws.strip_prefix('{') {
            // Braced group: the first identifier of each top-level item.
            let mut depth = 0usize;
            let mut item = String::new();
            for c in group.chars() {
                match c {
                    '{' => {
                        depth += 1;
                        item.push(c);
                    }
                    '}' if depth == 0 => break,
                    '}' => {
                        depth -= 1;
                        item.push(c);
                    }
                    ',' if depth == 0 => {
                        out.push(ident(&item));
                        item.clear();
                    }
                    _ => item.push(c),
                }
            }
            out.push(ident(&item));
        } else {
            out.push(ident(after_ws));
        }
    }
    out.retain(|m| !m.is_empty() && m != "self");
    out.sort();
    out.dedup();
    out
}

/// `(file, module, imported)` for every import against the layer order.
fn violations(files: &[(String, String)]) -> Vec<(String, String, String)> {
    let mut bad = Vec::new();
    for (rel, src) in files {
        let Some(module) = module_of(rel) else {
            continue;
        };
        let Some(own) = rank(&module) else {
            bad.push((
                rel.clone(),
                module.clone(),
                "<module without a layer>".into(),
            ));
            continue;
        };
        for m in imported_modules(src) {
            match rank(&m) {
                Some(r) if r <= own => {}
                // `Error`, `Result` at the crate root belong to the `error` layer.
                None if m == "Error" || m == "Result" => {}
                _ => bad.push((rel.clone(), module.clone(), m)),
            }
        }
    }
    bad
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

fn library_sources() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut paths = Vec::new();
    rust_files(&root.join("src"), &mut paths);
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let rel = p
                .strip_prefix(root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            (rel, std::fs::read_to_string(&p).unwrap())
        })
        .collect()
}

#[test]
fn no_module_imports_a_higher_layer() {
    let files = library_sources();
    assert!(files.len() > 20, "found only {} source files", files.len());
    let all = violations(&files);
    let unexpected: Vec<_> = all
        .iter()
        .filter(|(f, _, m)| !PENDING.contains(&(f.as_str(), m.as_str())))
        .collect();
    assert!(
        unexpected.is_empty(),
        "imports against the layer order (file, its module, imported module): {unexpected:#?}"
    );
    let stale: Vec<_> = PENDING
        .iter()
        .filter(|(f, m)| !all.iter().any(|(g, _, n)| g == f && n == m))
        .collect();
    assert!(
        stale.is_empty(),
        "PENDING entries that no longer occur (remove them): {stale:?}"
    );
}

/// The checker itself catches an upward import, in every syntax it reads, and ignores
/// comments and other crates' paths.
#[test]
fn checker_catches_upward_imports() {
    let f = |path: &str, src: &str| vec![(path.to_string(), src.to_string())];
    let up = violations(&f("src/num/x.rs", "use crate::plot::Foo;\n"));
    assert_eq!(
        up,
        vec![("src/num/x.rs".into(), "num".into(), "plot".into())]
    );
    let braced = violations(&f(
        "src/stability/x/y.rs",
        "use crate::{error::Result, lti::{Plant, ss}, sim::closed_loop};\n",
    ));
    assert_eq!(braced.len(), 1);
    assert_eq!(braced[0].2, "sim");
    let inline = violations(&f("src/lti/x.rs", "fn f() { crate::design::pid::g(); }\n"));
    assert_eq!(inline.len(), 1);
    assert!(
        violations(&f(
            "src/lti/x.rs",
            "/// See [`crate::report::figures`].\nuse delaystab::plot::Foo;\nuse crate::poly::Poly;\n"
        ))
        .is_empty()
    );
    // stability must not import freq (one direction between the siblings).
    assert_eq!(
        violations(&f("src/stability/x.rs", "use crate::freq::margins;\n")).len(),
        1
    );
    assert!(violations(&f("src/freq/x.rs", "use crate::stability::gains;\n")).is_empty());
}
