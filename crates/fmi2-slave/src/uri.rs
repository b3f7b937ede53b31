//! Decoding of the `fmuResourceLocation` URI handed to `fmi2Instantiate`.
//!
//! Masters differ: `file:///C:/x/resources`, `file:/tmp/x/resources/`,
//! `file://localhost/tmp/x%20y/resources`, and a few hand over a plain path. All of them are
//! turned into a filesystem path without a trailing slash.

use std::path::PathBuf;

/// Why a resource location could not be decoded.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum UriError {
    /// The location was empty.
    #[error("the resource location is empty")]
    Empty,
    /// A scheme other than `file`.
    #[error("unsupported URI scheme in resource location '{0}' (only file: is supported)")]
    UnsupportedScheme(String),
    /// `file://host/...` with a host other than `localhost`.
    #[error("resource location '{0}' names a remote host")]
    RemoteHost(String),
    /// A `%` not followed by two hex digits.
    #[error("invalid percent-encoding in resource location '{0}'")]
    BadPercentEncoding(String),
}

/// Decodes `%XX` escapes into raw bytes.
pub fn percent_decode(s: &str) -> Option<Vec<u8>> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = |b: u8| (b as char).to_digit(16);
            let hi = bytes.get(i + 1).copied().and_then(hex)?;
            let lo = bytes.get(i + 2).copied().and_then(hex)?;
            // Both digits are < 16, so the value fits in a byte.
            out.push((hi * 16 + lo) as u8);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Some(out)
}

/// Turns a resource location URI into a directory path (no trailing slash).
///
/// Accepted forms: `file:///abs/path`, `file:/abs/path`, `file://localhost/abs/path`, each
/// with percent-encoding and with or without a trailing slash; a Windows drive path
/// (`file:///C:/dir`) loses the leading slash; a string without a scheme is taken as a plain
/// path (some masters pass one).
pub fn resource_location_to_path(uri: &str) -> Result<PathBuf, UriError> {
    let uri = uri.trim();
    if uri.is_empty() {
        return Err(UriError::Empty);
    }
    let path_part: &str = match uri.find(':') {
        Some(colon)
            if colon > 1
                && uri[..colon]
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c)) =>
        {
            let scheme = &uri[..colon];
            if !scheme.eq_ignore_ascii_case("file") {
                return Err(UriError::UnsupportedScheme(uri.to_owned()));
            }
            let rest = &uri[colon + 1..];
            if let Some(after) = rest.strip_prefix("//") {
                // authority form: file://host/path
                let slash = after.find('/').unwrap_or(after.len());
                let host = &after[..slash];
                if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
                    return Err(UriError::RemoteHost(uri.to_owned()));
                }
                &after[slash..]
            } else {
                rest
            }
        }
        _ => {
            // No scheme: a plain path. Do not percent-decode it.
            let mut p = uri.to_owned();
            while p.len() > 1 && (p.ends_with('/') || p.ends_with('\\')) {
                p.pop();
            }
            return Ok(PathBuf::from(p));
        }
    };
    let mut bytes =
        percent_decode(path_part).ok_or_else(|| UriError::BadPercentEncoding(uri.to_owned()))?;
    // "/C:/dir" -> "C:/dir"
    if bytes.len() >= 3 && bytes[0] == b'/' && bytes[1].is_ascii_alphabetic() && bytes[2] == b':' {
        bytes.remove(0);
    }
    while bytes.len() > 1 && bytes.last() == Some(&b'/') {
        bytes.pop();
    }
    if bytes.is_empty() {
        bytes.push(b'/');
    }
    Ok(bytes_to_path(bytes))
}

#[cfg(unix)]
fn bytes_to_path(bytes: Vec<u8>) -> PathBuf {
    use std::os::unix::ffi::OsStringExt;
    PathBuf::from(std::ffi::OsString::from_vec(bytes))
}

#[cfg(not(unix))]
fn bytes_to_path(bytes: Vec<u8>) -> PathBuf {
    PathBuf::from(String::from_utf8_lossy(&bytes).into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(s: &str) -> PathBuf {
        PathBuf::from(s)
    }

    #[test]
    fn file_forms() {
        let want = p("/tmp/fmu/resources");
        for uri in [
            "file:///tmp/fmu/resources",
            "file:///tmp/fmu/resources/",
            "file:/tmp/fmu/resources",
            "file:/tmp/fmu/resources/",
            "file://localhost/tmp/fmu/resources",
            "FILE:///tmp/fmu/resources//",
            "file:///tmp/%66mu/resources",
        ] {
            assert_eq!(resource_location_to_path(uri), Ok(want.clone()), "{uri}");
        }
    }

    #[test]
    fn percent_encoding() {
        assert_eq!(
            resource_location_to_path("file:///tmp/a%20b/%C3%A4%25/resources/"),
            Ok(p("/tmp/a b/ä%/resources"))
        );
        assert_eq!(
            resource_location_to_path("file:///tmp/a%2"),
            Err(UriError::BadPercentEncoding("file:///tmp/a%2".into()))
        );
        assert!(matches!(
            resource_location_to_path("file:///tmp/%zz"),
            Err(UriError::BadPercentEncoding(_))
        ));
    }

    #[test]
    fn windows_drive_and_plain_paths() {
        assert_eq!(
            resource_location_to_path("file:///C:/Temp/x/resources"),
            Ok(p("C:/Temp/x/resources"))
        );
        assert_eq!(
            resource_location_to_path("/plain/path/"),
            Ok(p("/plain/path"))
        );
        assert_eq!(resource_location_to_path("file:///"), Ok(p("/")));
    }

    #[test]
    fn rejects_other_schemes_and_hosts() {
        assert!(matches!(
            resource_location_to_path("http://example.org/x"),
            Err(UriError::UnsupportedScheme(_))
        ));
        assert!(matches!(
            resource_location_to_path("file://server/share"),
            Err(UriError::RemoteHost(_))
        ));
        assert_eq!(resource_location_to_path("  "), Err(UriError::Empty));
    }
}
