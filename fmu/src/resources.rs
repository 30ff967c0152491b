//! Where the extracted FMU's `resources/` folder is, from what the importer passes:
//! FMI 2.0 a URI (`file:///abs/path`, `file:/abs/path`, `file://localhost/abs/path`,
//! percent-encoded, or none), FMI 3.0 a plain absolute path (with or without the
//! trailing separator the standard asks for, or NULL).
//!
//! The models read no resources, so a location that cannot be parsed does not fail
//! instantiation: the caller logs the sentence as a warning and goes on without one.

use std::path::PathBuf;

/// The folder of an FMI 2.0 `fmuResourceLocation`; None for a missing (NULL or
/// empty) location; the error is the sentence to log.
pub fn from_fmi2_uri(uri: Option<&str>) -> Result<Option<PathBuf>, String> {
    let Some(uri) = uri.filter(|u| !u.is_empty()) else {
        return Ok(None);
    };
    let Some(rest) = strip_scheme(uri) else {
        return Err(format!(
            "the resource location {uri:?} is not a file URI, so no resources are read"
        ));
    };
    // file:///p and file://localhost/p name /p on this host; file:/p is the short form.
    let path = if let Some(p) = rest.strip_prefix("//") {
        let (host, p) = p.find('/').map_or((p, ""), |i| (&p[..i], &p[i..]));
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(format!(
                "the resource location {uri:?} names the host {host:?}, so no resources are read"
            ));
        }
        p
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(format!(
            "the resource location {uri:?} is not an absolute file URI, so no resources are read"
        ));
    }
    let decoded = percent_decode(path).ok_or_else(|| {
        format!("the resource location {uri:?} has a malformed percent escape, so no resources are read")
    })?;
    Ok(Some(PathBuf::from(decoded)))
}

/// The folder of an FMI 3.0 `resourcePath` (a trailing separator is optional).
pub fn from_fmi3_path(path: Option<&str>) -> Option<PathBuf> {
    path.filter(|p| !p.is_empty()).map(|p| {
        let trimmed = p.trim_end_matches('/');
        PathBuf::from(if trimmed.is_empty() { "/" } else { trimmed })
    })
}

fn strip_scheme(uri: &str) -> Option<&str> {
    let (scheme, rest) = uri.split_once(':')?;
    scheme.eq_ignore_ascii_case("file").then_some(rest)
}

/// `%XX` escapes decoded as bytes; None for a malformed escape or non-UTF-8 result.
fn percent_decode(s: &str) -> Option<String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(uri: &str) -> PathBuf {
        from_fmi2_uri(Some(uri)).unwrap().unwrap()
    }

    #[test]
    fn every_file_uri_form_names_the_same_folder() {
        let expected = PathBuf::from("/tmp/My FMU/resources");
        for uri in [
            "file:///tmp/My%20FMU/resources",
            "file:/tmp/My%20FMU/resources",
            "file://localhost/tmp/My%20FMU/resources",
            "FILE:///tmp/My%20FMU/resources",
            "file:///tmp/My FMU/resources",
        ] {
            assert_eq!(ok(uri), expected, "{uri}");
        }
        assert_eq!(ok("file:///tmp/r%C3%A9sum%C3%A9/"), PathBuf::from("/tmp/résumé/"));
        assert_eq!(ok("file:///tmp/100%25/resources"), PathBuf::from("/tmp/100%/resources"));
    }

    #[test]
    fn a_missing_location_is_none_and_a_bad_one_says_why() {
        assert_eq!(from_fmi2_uri(None), Ok(None));
        assert_eq!(from_fmi2_uri(Some("")), Ok(None));
        for (uri, needle) in [
            ("http://example.org/r", "not a file URI"),
            ("file://server/share/r", "names the host"),
            ("file:relative/r", "not an absolute"),
            ("file:///tmp/%zz", "percent escape"),
            ("file:///tmp/%4", "percent escape"),
            ("/tmp/plain/path", "not a file URI"),
        ] {
            let e = crate::log::sentence(&from_fmi2_uri(Some(uri)).unwrap_err());
            assert!(e.contains(needle) && e.ends_with('.'), "{uri}: {e}");
        }
    }

    #[test]
    fn an_fmi3_path_with_or_without_a_trailing_separator_is_the_same_folder() {
        assert_eq!(
            from_fmi3_path(Some("/tmp/x/resources/")),
            Some(PathBuf::from("/tmp/x/resources"))
        );
        assert_eq!(
            from_fmi3_path(Some("/tmp/x/resources")),
            Some(PathBuf::from("/tmp/x/resources"))
        );
        assert_eq!(from_fmi3_path(Some("/")), Some(PathBuf::from("/")));
        assert_eq!(from_fmi3_path(None), None);
        assert_eq!(from_fmi3_path(Some("")), None);
    }
}
