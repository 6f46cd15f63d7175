//! `${NAME}` references in file names: environment variables and `${NSIDIR}`.
//!
//! Only the braced form is expanded. A bare `$NAME` is left alone because `$` is an ordinary
//! character in file names, and guessing where a bare name ends would rewrite paths that
//! never meant to name a variable. A reference nobody answers stays as written, so that the
//! "cannot open" error shows the unexpanded `${NAME}` and the user sees what is missing.

use std::borrow::Cow;

/// Replaces every `${NAME}` that `lookup` answers. `NAME` is `[A-Za-z_][A-Za-z0-9_]*`;
/// anything else after `${` (or a missing `}`) is kept literally.
pub fn expand_with<'a>(
    input: &'a [u8],
    mut lookup: impl FnMut(&str) -> Option<Vec<u8>>,
) -> Cow<'a, [u8]> {
    if memchr::memmem::find(input, b"${").is_none() {
        return Cow::Borrowed(input);
    }
    let mut out = Vec::with_capacity(input.len() + 32);
    let mut rest = input;
    while let Some(at) = memchr::memmem::find(rest, b"${") {
        out.extend_from_slice(&rest[..at]);
        let after = &rest[at + 2..];
        match reference_name(after) {
            Some(name) => {
                let whole = 2 + name.len() + 1;
                match lookup(name) {
                    Some(value) => out.extend_from_slice(&value),
                    None => out.extend_from_slice(&rest[at..at + whole]),
                }
                rest = &rest[at + whole..];
            }
            None => {
                out.extend_from_slice(b"${");
                rest = after;
            }
        }
    }
    out.extend_from_slice(rest);
    Cow::Owned(out)
}

/// The name of a `${NAME}` reference, given the bytes after `${`, if it is well-formed.
fn reference_name(after: &[u8]) -> Option<&str> {
    let end = after.iter().position(|&b| b == b'}')?;
    let name = &after[..end];
    let (first, tail) = name.split_first()?;
    let valid = (first.is_ascii_alphabetic() || *first == b'_')
        && tail.iter().all(|b| b.is_ascii_alphanumeric() || *b == b'_');
    if valid {
        std::str::from_utf8(name).ok()
    } else {
        None
    }
}

/// Expands `${NAME}` from the process environment. Unset variables stay literal.
pub fn expand_env(input: &[u8]) -> Cow<'_, [u8]> {
    expand_with(input, |name| {
        std::env::var_os(name).map(|v| v.into_encoded_bytes())
    })
}

/// Replaces `${NSIDIR}` only, by `dir`. Used on the strings of an evaluated stream, where
/// other variables belong to whoever reads the value (a shader path may name `${DELIGHT}`).
pub fn replace_nsidir<'a>(input: &'a [u8], dir: &[u8]) -> Cow<'a, [u8]> {
    expand_with(input, |name| (name == "NSIDIR").then(|| dir.to_vec()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vars(name: &str) -> Option<Vec<u8>> {
        match name {
            "HOME" => Some(b"/home/me".to_vec()),
            "EMPTY" => Some(Vec::new()),
            _ => None,
        }
    }

    fn ex(s: &str) -> String {
        String::from_utf8(expand_with(s.as_bytes(), vars).into_owned()).unwrap()
    }

    #[test]
    fn braced_names_expand() {
        assert_eq!(ex("${HOME}/a.nsi"), "/home/me/a.nsi");
        assert_eq!(ex("x${EMPTY}y${HOME}"), "xy/home/me");
    }

    #[test]
    fn unset_and_malformed_stay_literal() {
        assert_eq!(ex("${NOPE}/a.nsi"), "${NOPE}/a.nsi");
        assert_eq!(ex("$HOME/a"), "$HOME/a");
        assert_eq!(ex("${HOME"), "${HOME");
        assert_eq!(ex("${1X}${}${A-B}"), "${1X}${}${A-B}");
        assert_eq!(ex("$${HOME}"), "$/home/me");
    }

    #[test]
    fn nothing_to_expand_borrows() {
        assert!(matches!(
            expand_with(b"plain/path", vars),
            Cow::Borrowed(b"plain/path")
        ));
    }

    #[test]
    fn nsidir_only_touches_nsidir() {
        let out = replace_nsidir(b"${NSIDIR}/tex/${DELIGHT}.tdl", b"/scenes");
        assert_eq!(&*out, b"/scenes/tex/${DELIGHT}.tdl");
    }
}
