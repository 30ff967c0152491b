//! The committed reference pages are the ones the declarations generate, and the
//! repository refers to nothing outside itself.

mod support;

use attitude::models::CATALOG;
use attitude_cli::docs::{index_page, page_file_name, reference_page};
use support::workspace;

const REGENERATE: &str = "run `cargo run --release -- docs --out docs/models` and commit the result";

#[test]
fn every_reference_page_matches_its_model_declaration() {
    let dir = workspace().join("docs/models");
    for e in CATALOG {
        let path = dir.join(page_file_name(e.description));
        let committed =
            std::fs::read_to_string(&path).unwrap_or_else(|_| panic!("{} is missing: {REGENERATE}", path.display()));
        assert!(
            committed == reference_page(e.description),
            "{} is out of date: {REGENERATE}",
            path.display()
        );
    }
    let models: Vec<_> = CATALOG.iter().map(|e| e.description).collect();
    let index = std::fs::read_to_string(dir.join("README.md")).unwrap_or_default();
    assert!(
        index == index_page(&models),
        "docs/models/README.md is out of date: {REGENERATE}"
    );
    // No stale page of a model that left the catalog.
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        let known = name == "README.md" || CATALOG.iter().any(|e| page_file_name(e.description) == name);
        assert!(known, "docs/models/{name} belongs to no catalog model: delete it");
    }
}

#[test]
fn the_readme_links_every_reference_page() {
    let readme = std::fs::read_to_string(workspace().join("README.md")).unwrap();
    for e in CATALOG {
        let link = format!("docs/models/{}", page_file_name(e.description));
        assert!(readme.contains(&link), "README.md does not link {link}");
    }
}

/// Text files of the repository (tracked by git), which a user who clones it gets.
fn tracked_text_files() -> Vec<std::path::PathBuf> {
    let root = workspace();
    let out = std::process::Command::new("git")
        .arg("-C")
        .arg(root)
        .args(["ls-files", "-z"])
        .output()
        .expect("git runs");
    out.stdout
        .split(|b| *b == 0)
        .filter(|p| !p.is_empty())
        .map(|p| root.join(String::from_utf8_lossy(p).as_ref()))
        .filter(|p| {
            !matches!(
                p.extension().and_then(|e| e.to_str()),
                Some("png" | "fmu" | "so" | "lock")
            )
        })
        .collect()
}

#[test]
fn no_file_refers_outside_the_repository() {
    let outside = [
        "../shared",
        "shared/MODELS.md",
        "shared/notes",
        "shared/seed",
        "shared/bench",
    ];
    for path in tracked_text_files() {
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        for needle in outside {
            // This test names the patterns it looks for.
            if path.ends_with("cli/tests/docs_in_sync.rs") {
                continue;
            }
            assert!(
                !text.contains(needle),
                "{} refers to {needle}, which a clone of the repository does not have",
                path.display()
            );
        }
    }
}
