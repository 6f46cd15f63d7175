//! String literal escapes, decoded the way OSL's loader does (OIIO `Strutil::unescape_chars`):
//! `\n \t \v \b \r \f \a \\ \"` by name, 1–3 octal digits as a byte, and any other escape kept
//! verbatim with its backslash — so a printf format such as `"\%"` survives unchanged.

/// Decodes the body of a quoted string (without the quotes).
///
/// `.oso` strings are bytes (ustrings); the loader keeps text as `String`, so bytes that are
/// not UTF-8 (only reachable through octal escapes or raw high bytes) become U+FFFD rather than
/// failing the whole shader over a help string.
pub fn unescape(raw: &[u8]) -> String {
    let mut out = Vec::with_capacity(raw.len());
    let mut i = 0;
    while i < raw.len() {
        let b = raw[i];
        if b != b'\\' || i + 1 == raw.len() {
            out.push(b);
            i += 1;
            continue;
        }
        let e = raw[i + 1];
        let named = match e {
            b'n' => Some(b'\n'),
            b't' => Some(b'\t'),
            b'v' => Some(0x0b),
            b'b' => Some(0x08),
            b'r' => Some(b'\r'),
            b'f' => Some(0x0c),
            b'a' => Some(0x07),
            b'\\' => Some(b'\\'),
            b'"' => Some(b'"'),
            _ => None,
        };
        if let Some(c) = named {
            out.push(c);
            i += 2;
        } else if (b'0'..=b'7').contains(&e) {
            let mut v: u32 = 0;
            let mut j = i + 1;
            while j < raw.len() && j < i + 4 && (b'0'..=b'7').contains(&raw[j]) {
                v = v * 8 + u32::from(raw[j] - b'0');
                j += 1;
            }
            out.push((v & 0xff) as u8);
            i = j;
        } else {
            out.push(b'\\');
            i += 1;
        }
    }
    match String::from_utf8(out) {
        Ok(s) => s,
        Err(e) => String::from_utf8_lossy(e.as_bytes()).into_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::unescape;

    #[test]
    fn named_escapes() {
        assert_eq!(unescape(br#"a\"b\\c\nd\te"#), "a\"b\\c\nd\te");
        assert_eq!(unescape(br"\v\b\r\f\a"), "\x0b\x08\r\x0c\x07");
    }

    #[test]
    fn octal_takes_at_most_three_digits() {
        assert_eq!(unescape(br"\101\0618"), "A18");
        assert_eq!(unescape(br"\7x"), "\x07x");
    }

    #[test]
    fn unknown_escapes_keep_their_backslash() {
        assert_eq!(unescape(br"100\% \q"), "100\\% \\q");
        assert_eq!(unescape(br"end\"), "end\\");
    }

    #[test]
    fn percent_and_braces_are_plain_bytes() {
        assert_eq!(unescape(br"%d%% }{"), "%d%% }{");
    }

    #[test]
    fn non_utf8_bytes_are_replaced_not_rejected() {
        assert_eq!(unescape(br"\377ok"), "\u{fffd}ok");
    }
}
