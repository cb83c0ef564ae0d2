//! The README's Layout section against the tree: every path it names exists, and every module of
//! `src/` is named (a file directly, or in its folder's entry; a folder's `mod.rs` is the folder).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The Layout block's entries: path → the words of its description (its continuation lines too).
fn layout_entries(readme: &str) -> BTreeMap<String, Vec<String>> {
    let section = readme.split("## Layout").nth(1).expect("a Layout section");
    let block = section.split("```").nth(1).expect("a code block in the Layout section");
    let mut entries: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut current = String::new();
    for line in block.lines().filter(|l| !l.trim().is_empty()) {
        let mut words = line.split_whitespace();
        if !line.starts_with(' ') {
            current = words.next().unwrap().to_string();
            entries.entry(current.clone()).or_default();
        }
        let words = words.map(|w| w.trim_matches(|c: char| !(c.is_alphanumeric() || "_./-".contains(c))));
        entries.get_mut(&current).expect("a continuation after an entry").extend(words.map(str::to_string));
    }
    entries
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

#[test]
fn the_readme_layout_names_every_module_and_only_paths_that_exist() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let entries = layout_entries(&std::fs::read_to_string(root.join("README.md")).unwrap());
    assert!(entries.len() > 30, "{} entries", entries.len());
    for (path, words) in &entries {
        assert!(root.join(path).exists(), "the README's Layout names {path}, which does not exist");
        // the files a folder's description names exist in it (or from the root: assets/viewer.html)
        for w in words.iter().filter(|w| [".rs", ".py", ".wgsl", ".html", ".ttf"].iter().any(|x| w.ends_with(x))) {
            assert!(
                root.join(path).join(w).exists() || root.join(w).exists(),
                "the README's Layout names {w} under {path}, which does not exist"
            );
        }
    }
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    assert!(files.len() > 60);
    for f in files {
        let rel = f.strip_prefix(root).unwrap().to_string_lossy().into_owned();
        let (dir, name) = rel.rsplit_once('/').unwrap();
        let stem = name.trim_end_matches(".rs");
        let named = entries.contains_key(&rel)
            || entries.get(&format!("{dir}/")).is_some_and(|w| name == "mod.rs" || w.iter().any(|x| x == name || x == stem))
            // a file in a subfolder named from its parent's entry (lanes/: vector/x86.rs)
            || dir.rsplit_once('/').is_some_and(|(parent, sub)| {
                entries.get(&format!("{parent}/")).is_some_and(|w| w.iter().any(|x| *x == format!("{sub}/{name}")))
            });
        assert!(named, "{rel} is not named in the README's Layout");
    }
}
