//! `file://` URIs ↔ paths. `lsp-types` 0.97 carries URIs as text (`fluent-uri`) and, unlike
//! the `url` crate it replaced, does not convert them to paths; a `.task` file's DMP and model
//! paths are relative to its folder, so the server needs the path. Percent-encoding is
//! decoded and encoded here (RFC 3986: every byte outside the unreserved set and `/`).

use std::path::{Path, PathBuf};

use lsp_types::Uri;

/// The path of a `file:` URI (`file:///home/a/b%20c.task` → `/home/a/b c.task`); `None` for
/// another scheme or a URI with a host other than `localhost`.
pub fn to_path(uri: &Uri) -> Option<PathBuf> {
    let rest = uri.as_str().strip_prefix("file://")?;
    let path = if rest.starts_with('/') {
        rest
    } else {
        rest.strip_prefix("localhost")?
    };
    let path = path.split(['?', '#']).next().unwrap_or(path);
    let bytes = decode(path)?;
    let text = String::from_utf8(bytes).ok()?;
    // `file:///C:/x` on Windows.
    #[cfg(windows)]
    let text = text.strip_prefix('/').map_or(text.clone(), str::to_string);
    Some(PathBuf::from(text))
}

/// The `file:` URI of an absolute `path`.
pub fn from_path(path: &Path) -> Option<Uri> {
    let text = path.to_str()?;
    let mut out = String::from("file://");
    if !text.starts_with('/') {
        out.push('/');
    }
    for b in text.bytes() {
        let plain = b.is_ascii_alphanumeric() || b"-._~/".contains(&b);
        #[cfg(windows)]
        let plain = plain || b == b':' || b == b'\\';
        if plain {
            out.push(if b == b'\\' { '/' } else { char::from(b) });
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out.parse().ok()
}

/// `s` with `%XX` decoded; `None` for a malformed escape.
fn decode(s: &str) -> Option<Vec<u8>> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = s.get(i + 1..i + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_survive_the_round_trip_through_a_uri() {
        let path = Path::new("/tmp/a b/é #1.task");
        let uri = from_path(path);
        assert_eq!(
            uri.as_ref().map(|u| u.as_str()),
            Some("file:///tmp/a%20b/%C3%A9%20%231.task")
        );
        assert_eq!(uri.as_ref().and_then(to_path).as_deref(), Some(path));
        let local: Option<Uri> = "file://localhost/x/y.task".parse().ok();
        assert_eq!(
            local.as_ref().and_then(to_path),
            Some(PathBuf::from("/x/y.task"))
        );
        let other: Option<Uri> = "untitled:Untitled-1".parse().ok();
        assert_eq!(other.as_ref().and_then(to_path), None);
        let bad: Option<Uri> = "file:///x%2".parse().ok();
        assert_eq!(bad.as_ref().and_then(to_path), None);
    }
}
