//! Opening a stream source: plain ASCII, or gzip detected by its magic bytes (`1f 8b`).
//! Binary NSI (magic `cc`) is recognised and reported until its reader exists.

use std::io::{self, BufRead, BufReader, Read};

/// The encoding found in a stream's first bytes.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Encoding {
    Ascii,
    Gzip,
    Binary,
}

/// Looks at the first bytes without consuming them. Only what `r` has buffered is seen:
/// the first two bytes must be in its buffer (as [`decompressed`] ensures).
pub fn sniff<R: BufRead>(r: &mut R) -> io::Result<Encoding> {
    let head = r.fill_buf()?;
    Ok(match head {
        [0x1f, 0x8b, ..] => Encoding::Gzip,
        [0xcc, ..] => Encoding::Binary,
        _ => Encoding::Ascii,
    })
}

/// Wraps `r` so that gzip input reads decompressed. Concatenated gzip members are read
/// whole, as `gzip` itself does.
const BOM: [u8; 3] = [0xef, 0xbb, 0xbf];

pub fn decompressed<'a, R: Read + 'a>(mut r: R) -> io::Result<(Encoding, Box<dyn Read + 'a>)> {
    // A source may hand out one byte per read, so that one `fill_buf` could show `1f`
    // without its `8b`: the magic is read whole first, then put back in front. Three
    // bytes, so that a UTF-8 byte order mark (which editors on Windows write) is seen
    // whole and dropped.
    let mut head = [0u8; 3];
    let mut n = 0;
    while n < head.len() {
        match r.read(&mut head[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    let skip = if head[..n] == BOM { n as u64 } else { 0 };
    let mut head = io::Cursor::new(head);
    head.set_position(skip);
    let mut r = BufReader::with_capacity(1 << 16, head.take(n as u64 - skip).chain(r));
    let enc = sniff(&mut r)?;
    Ok(match enc {
        Encoding::Gzip => {
            let mut inner =
                BufReader::with_capacity(1 << 16, flate2::bufread::MultiGzDecoder::new(r));
            if inner.fill_buf()?.starts_with(&BOM) {
                inner.consume(BOM.len());
            }
            let inner_enc = sniff(&mut inner)?;
            let enc = if inner_enc == Encoding::Binary {
                Encoding::Binary
            } else {
                Encoding::Gzip
            };
            (enc, Box::new(inner))
        }
        _ => (enc, Box::new(r)),
    })
}
