//! `attitude fmu --add-binaries DIR`: one FMU for several platforms. A team builds the
//! FMUs on each platform it needs (each build writes its own platform's binary) and
//! merges them on one: every FMU written here also gets the binaries of the FMU of
//! the same model and standard in each DIR.
//!
//! An FMU's binaries must all implement its one modelDescription.xml, so each FMU
//! built elsewhere is checked before anything is taken from it: its description
//! must be this build's byte for byte (the same GUID / instantiation token, which an
//! importer checks at instantiation, and the same variables and structure), else
//! the merge is refused with a sentence naming the file and the difference. A
//! binary for a platform that is already in the FMU with other bytes (this build's
//! own, or one from another DIR) is refused too: two builds for one platform.

use std::io::Read;
use std::path::{Path, PathBuf};

/// The directories of FMUs built elsewhere.
#[derive(Debug, Clone, Default)]
pub struct Elsewhere {
    dirs: Vec<PathBuf>,
}

/// A file of an FMU: its path in the archive and its bytes.
pub type Entry = (String, Vec<u8>);

impl Elsewhere {
    /// FMUs built elsewhere, in `dirs` (none: nothing is added).
    pub fn new(dirs: Vec<PathBuf>) -> Self {
        Elsewhere { dirs }
    }

    /// The binaries to add to the FMU of `model` in FMI `version` whose description
    /// is `xml` and which already holds `own`: every file under `binaries/` of the
    /// matching FMU of each directory, after the checks of the module docs.
    pub fn binaries(&self, model: &str, version: u32, xml: &str, own: &[Entry]) -> Result<Vec<Entry>, String> {
        let mut added: Vec<Entry> = Vec::new();
        for dir in &self.dirs {
            let path = find(dir, model, version)?;
            let refuse = |why: String| format!("cannot add the binaries of {}: {why}", path.display());
            let mut archive = open(&path).map_err(refuse)?;
            let theirs = read(&mut archive, "modelDescription.xml").map_err(refuse)?;
            same_description(xml, &String::from_utf8_lossy(&theirs)).map_err(refuse)?;
            for entry in binaries(&mut archive).map_err(refuse)? {
                match own.iter().chain(&added).find(|(name, _)| *name == entry.0) {
                    Some((_, bytes)) if *bytes == entry.1 => {}
                    Some((name, _)) => {
                        return Err(refuse(format!(
                            "it holds {name} with other bytes than the FMU already has (two builds for one platform)"
                        )));
                    }
                    None => added.push(entry),
                }
            }
        }
        Ok(added)
    }
}

/// The FMU of `model` in FMI `version` in `dir`: `fmi<version>/<model>.fmu` (as
/// `attitude fmu --fmi all` writes them) or `<model>.fmu`.
fn find(dir: &Path, model: &str, version: u32) -> Result<PathBuf, String> {
    let candidates = [
        dir.join(format!("fmi{version}/{model}.fmu")),
        dir.join(format!("{model}.fmu")),
    ];
    for path in &candidates {
        if path.is_file() && fmi_version(path)? == Some(version) {
            return Ok(path.clone());
        }
    }
    Err(format!(
        "cannot add binaries to {model}.fmu (FMI {version}): {} holds no FMI {version} FMU of it (looked for {} and {})",
        dir.display(),
        candidates[0].display(),
        candidates[1].display()
    ))
}

/// The major FMI version a `.fmu`'s description declares, if it has one.
fn fmi_version(path: &Path) -> Result<Option<u32>, String> {
    let refuse = |why: String| format!("cannot add the binaries of {}: {why}", path.display());
    let xml = read(&mut open(path).map_err(refuse)?, "modelDescription.xml").map_err(refuse)?;
    let xml = String::from_utf8_lossy(&xml);
    Ok(attribute(&xml, "fmiVersion").and_then(|v| v.split('.').next()?.parse().ok()))
}

fn open(path: &Path) -> Result<zip::ZipArchive<std::fs::File>, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("it cannot be opened ({e})"))?;
    zip::ZipArchive::new(file).map_err(|e| format!("it is not a ZIP archive ({e})"))
}

fn read(archive: &mut zip::ZipArchive<std::fs::File>, name: &str) -> Result<Vec<u8>, String> {
    let mut file = archive.by_name(name).map_err(|_| format!("it has no {name}"))?;
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes)
        .map_err(|e| format!("its {name} cannot be read ({e})"))?;
    Ok(bytes)
}

/// Every file under `binaries/` of an archive.
fn binaries(archive: &mut zip::ZipArchive<std::fs::File>) -> Result<Vec<Entry>, String> {
    let names: Vec<String> = archive
        .file_names()
        .filter_map(Result::ok)
        .filter(|n| n.starts_with("binaries/") && !n.ends_with('/'))
        .map(|n| n.into_owned())
        .collect();
    if names.is_empty() {
        return Err("it has no binaries".to_string());
    }
    names
        .into_iter()
        .map(|name| Ok((name.clone(), read(archive, &name)?)))
        .collect()
}

/// The value of the first attribute `name="..."` of an XML text.
fn attribute<'a>(xml: &'a str, name: &str) -> Option<&'a str> {
    let start = xml.find(&format!(" {name}=\""))? + name.len() + 3;
    xml[start..].split('"').next()
}

/// The GUID (FMI 2.0) or instantiation token (FMI 3.0) of a description.
fn token(xml: &str) -> Option<&str> {
    attribute(xml, "guid").or_else(|| attribute(xml, "instantiationToken"))
}

/// `theirs` is `ours` byte for byte; else the sentence says how it differs.
fn same_description(ours: &str, theirs: &str) -> Result<(), String> {
    if ours == theirs {
        return Ok(());
    }
    let (a, b) = (token(ours).unwrap_or("none"), token(theirs).unwrap_or("none"));
    if a != b {
        return Err(format!(
            "its GUID / instantiation token is {b} but this build's is {a} (it was built from other sources or another version; build every platform from the same sources)"
        ));
    }
    let line = ours
        .lines()
        .zip(theirs.lines())
        .position(|(x, y)| x != y)
        .unwrap_or_else(|| ours.lines().count().min(theirs.lines().count()));
    Err(format!(
        "its modelDescription.xml has this build's GUID / instantiation token {a} but differs from this build's from line {} on (an FMU's binaries must all implement its one description)",
        line + 1
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn descriptions_differ_by_token_or_by_line() {
        let ours = "<?xml?>\n<fmiModelDescription fmiVersion=\"2.0\" guid=\"{a}\">\n  <x/>\n</fmiModelDescription>\n";
        assert!(same_description(ours, ours).is_ok());
        let other = ours.replace("{a}", "{b}");
        let e = same_description(ours, &other).unwrap_err();
        assert!(e.contains("is {b} but this build's is {a}"), "{e}");
        let changed = ours.replace("<x/>", "<y/>");
        let e = same_description(ours, &changed).unwrap_err();
        assert!(e.contains("from line 3 on"), "{e}");
        let token3 = "<fmiModelDescription fmiVersion=\"3.0\" instantiationToken=\"{t}\">";
        assert_eq!(token(token3), Some("{t}"));
        assert_eq!(attribute(token3, "fmiVersion"), Some("3.0"));
    }
}
