//! FMUs for several platforms in one: `attitude fmu --add-binaries DIR` merges the
//! binaries of FMUs built elsewhere into the FMUs (and the SSP packages' FMUs) it
//! writes, after checking that their model descriptions are this build's. Only Linux
//! on x86_64 is built here, so the other platforms' FMUs are this build's with their
//! binary copied under the other platforms' names (macOS: `darwin64` and
//! `aarch64-darwin`, `.dylib`; Windows: `win64` and `x86_64-windows`, `.dll`), which
//! is what the merge sees of them: names, bytes and descriptions. Every refusal is
//! one line `attitude: ...` and a nonzero status.

mod support;

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use support::sentence::assert_sentence;
use support::{attitude, fmu_library, python};

/// A fresh scratch folder.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("attitude-platforms-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Every entry of an archive: (name, bytes).
fn entries(path: &Path) -> Vec<Entry> {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    (0..zip.len())
        .map(|i| {
            let mut f = zip.by_index(i).unwrap();
            let mut bytes = Vec::new();
            f.read_to_end(&mut bytes).unwrap();
            (f.name().unwrap().to_string(), bytes)
        })
        .collect()
}

fn write_archive(path: &Path, entries: &[Entry]) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), zip::write::SimpleFileOptions::default())
            .unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
}

/// An archive entry: its name and bytes.
type Entry = (String, Vec<u8>);

/// What happens to each entry of model `M` when FMUs are copied: `edit(M, name,
/// bytes)` is the entry to write, None drops it.
type Edit<'a> = &'a dyn Fn(&str, String, Vec<u8>) -> Option<Entry>;

/// Copies every FMU under `from` to `to` (same relative paths), each entry through `edit`.
fn copy_fmus(from: &Path, to: &Path, edit: Edit) {
    for version in ["fmi2", "fmi3"] {
        std::fs::create_dir_all(to.join(version)).unwrap();
        for file in std::fs::read_dir(from.join(version)).unwrap().flatten() {
            let model = file.path().file_stem().unwrap().to_string_lossy().into_owned();
            let kept: Vec<_> = entries(&file.path())
                .into_iter()
                .filter_map(|(name, bytes)| edit(&model, name, bytes))
                .collect();
            write_archive(&to.join(version).join(file.file_name()), &kept);
        }
    }
}

/// This build's FMUs as another platform's build of the same sources would be: the
/// binary under that platform's names.
fn as_built_on(from: &Path, to: &Path, fmi2: &'static str, fmi3: &'static str, extension: &'static str) {
    copy_fmus(from, to, &move |model, name, bytes| {
        let renamed = name
            .replace(
                &format!("binaries/linux64/{model}.so"),
                &format!("binaries/{fmi2}/{model}.{extension}"),
            )
            .replace(
                &format!("binaries/x86_64-linux/{model}.so"),
                &format!("binaries/{fmi3}/{model}.{extension}"),
            );
        Some((renamed, bytes))
    });
}

fn package(out: &Path, extra: &[&str]) -> (bool, String, String) {
    let lib = fmu_library();
    let mut args = vec![
        "fmu",
        "--fmi",
        "all",
        "--out",
        out.to_str().unwrap(),
        "--lib",
        lib.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    attitude(&args)
}

fn names(path: &Path) -> Vec<String> {
    let mut n: Vec<String> = entries(path).into_iter().map(|(name, _)| name).collect();
    n.sort();
    n
}

/// The refusal of a merge: one line naming what `parts` name.
fn refused(result: (bool, String, String), parts: &[&str]) {
    let (ok, _, err) = result;
    assert!(!ok, "the merge was accepted");
    let line = err.trim_end();
    assert!(line.starts_with("attitude: "), "{err}");
    assert_sentence("merge refusal", line);
    for p in parts {
        assert!(line.contains(p), "{line:?} should name {p:?}");
    }
}

#[test]
fn fmus_built_on_other_platforms_merge_into_one_with_every_binary() {
    let root = temp_dir("merge");
    let here = root.join("linux");
    let (ok, _, err) = package(&here, &[]);
    assert!(ok, "{err}");
    let (mac, windows) = (root.join("mac"), root.join("windows"));
    as_built_on(&here, &mac, "darwin64", "aarch64-darwin", "dylib");
    as_built_on(&here, &windows, "win64", "x86_64-windows", "dll");
    let merged = root.join("merged");
    let systems = root.join("ssp");
    let (ok, _, err) = package(
        &merged,
        &[
            "--add-binaries",
            mac.to_str().unwrap(),
            "--add-binaries",
            windows.to_str().unwrap(),
            "--system",
            systems.to_str().unwrap(),
        ],
    );
    assert!(ok, "{err}");
    let library = std::fs::read(fmu_library()).unwrap();
    for e in attitude_fmu::catalog::entries() {
        let m = e.description.name;
        for (version, folders) in [
            ("fmi2", ["linux64", "darwin64", "win64"]),
            ("fmi3", ["x86_64-linux", "aarch64-darwin", "x86_64-windows"]),
        ] {
            let fmu = merged.join(version).join(format!("{m}.fmu"));
            let mut expected: Vec<String> = folders
                .iter()
                .zip(["so", "dylib", "dll"])
                .map(|(f, x)| format!("binaries/{f}/{m}.{x}"))
                .collect();
            expected.extend([
                "documentation/index.html".to_string(),
                "modelDescription.xml".to_string(),
            ]);
            expected.sort();
            assert_eq!(names(&fmu), expected, "{}", fmu.display());
            // The description is this build's, and every binary the one built.
            let xml = |p: &Path| {
                entries(p)
                    .into_iter()
                    .find(|(n, _)| n == "modelDescription.xml")
                    .unwrap()
                    .1
            };
            assert_eq!(xml(&fmu), xml(&here.join(version).join(format!("{m}.fmu"))));
            for (name, bytes) in entries(&fmu).into_iter().filter(|(n, _)| n.starts_with("binaries/")) {
                assert_eq!(bytes, library, "{name}");
            }
        }
    }
    // FMPy validates the merged FMUs and runs them, with this platform's binary.
    let script = "import sys\nfrom fmpy import simulate_fmu\nfrom fmpy.validation import validate_fmu\n\
        for f in sys.argv[1:]:\n    assert not validate_fmu(f), validate_fmu(f)\n    \
        r = simulate_fmu(f, stop_time=0.1, output_interval=0.01)\n    print(f, len(r))\n";
    let fmus = ["fmi2", "fmi3"].map(|v| merged.join(v).join("RigidSpacecraft.fmu"));
    let run = std::process::Command::new(python())
        .arg("-c")
        .arg(script)
        .args(&fmus)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    // The SSP packages' FMUs are merged too.
    let ssp = std::fs::read_dir(&systems)
        .unwrap()
        .flatten()
        .next()
        .expect("a package")
        .path();
    let inner = entries(&ssp)
        .into_iter()
        .find(|(n, _)| n.starts_with("resources/") && n.ends_with(".fmu"))
        .unwrap();
    let unpacked = root.join("inner.fmu");
    std::fs::write(&unpacked, inner.1).unwrap();
    let binaries: Vec<String> = names(&unpacked)
        .into_iter()
        .filter(|n| n.starts_with("binaries/"))
        .collect();
    assert_eq!(binaries.len(), 3, "{binaries:?}");
    std::fs::remove_dir_all(&root).ok();
}

#[test]
fn a_merge_of_fmus_that_do_not_match_is_refused_with_a_sentence() {
    // One model is enough to be refused for (and quicker to package).
    let root = temp_dir("refusals");
    let here = root.join("linux");
    let (ok, _, err) = package(&here, &["--model", "RigidSpacecraft"]);
    assert!(ok, "{err}");
    let out = root.join("out");
    let merge = |dir: &Path| {
        package(
            &out,
            &["--model", "RigidSpacecraft", "--add-binaries", dir.to_str().unwrap()],
        )
    };
    let rename = |model: &str, name: String| {
        name.replace(&format!("linux64/{model}.so"), &format!("darwin64/{model}.dylib"))
            .replace(
                &format!("x86_64-linux/{model}.so"),
                &format!("aarch64-darwin/{model}.dylib"),
            )
    };

    // Another GUID: built from other sources or another version.
    let other_guid = root.join("other-guid");
    copy_fmus(&here, &other_guid, &|model, name, bytes| {
        let bytes = if name == "modelDescription.xml" && model == "RigidSpacecraft" {
            let xml = String::from_utf8(bytes).unwrap();
            let at = xml
                .find("guid=\"{")
                .or_else(|| xml.find("instantiationToken=\"{"))
                .unwrap();
            let brace = at + xml[at..].find('{').unwrap() + 1;
            let mut changed = xml.into_bytes();
            changed[brace] = if changed[brace] == b'0' { b'1' } else { b'0' };
            changed
        } else {
            bytes
        };
        Some((rename(model, name), bytes))
    });
    refused(
        merge(&other_guid),
        &["RigidSpacecraft.fmu", "GUID", "but this build's is"],
    );

    // The same GUID over another description.
    let other_xml = root.join("other-description");
    copy_fmus(&here, &other_xml, &|model, name, bytes| {
        let bytes = if name == "modelDescription.xml" && model == "RigidSpacecraft" {
            String::from_utf8(bytes)
                .unwrap()
                .replace("Body rate", "Rate of the body")
                .into_bytes()
        } else {
            bytes
        };
        Some((rename(model, name), bytes))
    });
    refused(
        merge(&other_xml),
        &["RigidSpacecraft.fmu", "differs from this build's from line"],
    );

    // A model missing.
    let missing = root.join("missing");
    copy_fmus(&here, &missing, &|model, name, bytes| {
        Some((rename(model, name), bytes))
    });
    std::fs::remove_file(missing.join("fmi2/RigidSpacecraft.fmu")).unwrap();
    refused(
        merge(&missing),
        &["RigidSpacecraft.fmu (FMI 2)", "holds no FMI 2 FMU of it"],
    );

    // A second build for this very platform, with other bytes.
    let twice = root.join("twice");
    copy_fmus(&here, &twice, &|_, name, mut bytes| {
        if name.starts_with("binaries/") {
            bytes.push(0);
        }
        Some((name, bytes))
    });
    refused(merge(&twice), &["two builds for one platform", "binaries/linux64/"]);

    // Not an FMU at all, and one without binaries.
    let broken = root.join("broken");
    copy_fmus(&here, &broken, &|model, name, bytes| Some((rename(model, name), bytes)));
    std::fs::write(broken.join("fmi2/RigidSpacecraft.fmu"), b"not a zip").unwrap();
    refused(merge(&broken), &["RigidSpacecraft.fmu", "not a ZIP archive"]);
    let bare = root.join("bare");
    copy_fmus(&here, &bare, &|_, name, bytes| {
        (!name.starts_with("binaries/")).then_some((name, bytes))
    });
    refused(merge(&bare), &["has no binaries"]);
    std::fs::remove_dir_all(&root).ok();
}
