//! Acceptance tests of the ASCII stream reader and writer (issue 2, stream part).
//!
//! One test binary with modules, so that the suite links once.

mod corpus;
mod props;
mod reader;
mod writer;

use nodal_nsi::ascii::{ReadSummary, Reader, write_commands};
use nodal_nsi::diagnostic::Collect;
use nodal_nsi::{Code, Command, Diagnostic, Level};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::io::{self, Read};

/// The source name every helper passes to the reader.
pub const SOURCE: &str = "t.nsi";

/// Everything one read produced.
#[derive(Debug)]
pub struct Out {
    pub cmds: Vec<Command>,
    /// Line and column of each command's keyword.
    pub at: Vec<(u32, u32)>,
    pub diags: Vec<Diagnostic>,
    pub summary: ReadSummary,
    /// The largest lexer buffer seen while reading.
    pub max_buffer: usize,
}

impl Out {
    /// `(level, code, line, column)` of every diagnostic, after checking that each names
    /// the source.
    pub fn codes(&self) -> Vec<(Level, i32, u32, u32)> {
        self.diags
            .iter()
            .map(|d| {
                let l = d
                    .location
                    .as_ref()
                    .unwrap_or_else(|| panic!("diagnostic without a location: {d}"));
                assert_eq!(&*l.source, SOURCE, "{d}");
                assert!(l.line >= 1 && l.column >= 1, "{d}");
                assert!(!d.message.is_empty());
                (d.level, d.code.0, l.line, l.column)
            })
            .collect()
    }

    /// Asserts that nothing was reported.
    pub fn clean(&self) -> &Self {
        assert!(
            self.diags.is_empty(),
            "unexpected diagnostics: {:#?}",
            self.diags
        );
        self
    }

    /// The message of the only diagnostic with `code`.
    pub fn message(&self, code: Code) -> &str {
        let m: Vec<&Diagnostic> = self.diags.iter().filter(|d| d.code == code).collect();
        assert_eq!(m.len(), 1, "{:#?}", self.diags);
        &m[0].message
    }
}

pub fn read_from(src: impl Read) -> Out {
    let report = Collect::default();
    let mut reader = Reader::new(src, SOURCE, &report);
    let mut cmds = Vec::new();
    let mut at = Vec::new();
    let mut max_buffer = reader.buffer_capacity();
    while let Some((c, loc)) = reader.next_command() {
        assert_eq!(&*loc.source, SOURCE);
        cmds.push(c);
        at.push((loc.line, loc.column));
        max_buffer = max_buffer.max(reader.buffer_capacity());
    }
    let summary = reader.summary();
    drop(reader);
    let diags = report.take();
    assert_eq!(summary.commands, cmds.len());
    assert_eq!(
        summary.errors,
        diags.iter().filter(|d| d.level == Level::Error).count()
    );
    assert_eq!(
        summary.warnings,
        diags.iter().filter(|d| d.level == Level::Warning).count()
    );
    Out {
        cmds,
        at,
        diags,
        summary,
        max_buffer,
    }
}

pub fn read(bytes: &[u8]) -> Out {
    read_from(bytes)
}

/// Reads through a source that hands out 1 to 7 bytes per call.
pub fn read_trickle(bytes: &[u8], seed: u64) -> Out {
    read_from(Trickle::new(bytes, seed))
}

pub fn write(cmds: &[Command]) -> Vec<u8> {
    let mut out = Vec::new();
    write_commands(&mut out, cmds).expect("writing to a Vec cannot fail");
    out
}

/// Asserts that two reads gave the same commands (bit for bit), positions and diagnostics.
pub fn assert_same(a: &Out, b: &Out) {
    assert_eq!(a.cmds.len(), b.cmds.len(), "{:#?}\n{:#?}", a.diags, b.diags);
    for (i, (x, y)) in a.cmds.iter().zip(&b.cmds).enumerate() {
        assert!(x.bit_eq(y), "command {i} differs:\n{x:?}\n{y:?}");
    }
    assert_eq!(a.at, b.at);
    assert_eq!(a.diags, b.diags);
    assert_eq!(a.summary, b.summary);
}

/// Every command equal bit for bit.
pub fn bit_eq_all(a: &[Command], b: &[Command]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.bit_eq(y))
}

/// A `Read` that returns between 1 and 7 bytes per call, chosen by a fixed-seed generator,
/// so that every token eventually straddles a read boundary.
pub struct Trickle<'a> {
    data: &'a [u8],
    state: u64,
}

impl<'a> Trickle<'a> {
    pub fn new(data: &'a [u8], seed: u64) -> Trickle<'a> {
        Trickle {
            data,
            state: seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1,
        }
    }
}

impl Read for Trickle<'_> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        // xorshift64
        self.state ^= self.state << 13;
        self.state ^= self.state >> 7;
        self.state ^= self.state << 17;
        let n = (1 + (self.state % 7) as usize)
            .min(buf.len())
            .min(self.data.len());
        buf[..n].copy_from_slice(&self.data[..n]);
        self.data = &self.data[n..];
        Ok(n)
    }
}

/// Counts the bytes each thread has allocated and not freed, so that a test can measure
/// the peak memory of the work it does itself, whatever other tests run meanwhile.
struct Counting;

thread_local! {
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn count(delta: isize) {
    // `try_with`: allocations during thread teardown are not counted.
    let _ = LIVE.try_with(|live| {
        let now = live.get() + delta;
        live.set(now);
        let _ = PEAK.try_with(|peak| peak.set(peak.get().max(now)));
    });
}

// SAFETY: every call is forwarded to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            count(layout.size() as isize);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            count(layout.size() as isize);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        count(-(layout.size() as isize));
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            count(new_size as isize - layout.size() as isize);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Runs `f` and returns its result with the most memory it held at once (bytes allocated
/// on this thread beyond what was live before).
pub fn peak_memory<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let before = LIVE.with(Cell::get);
    PEAK.with(|p| p.set(before));
    let r = f();
    let peak = PEAK.with(Cell::get);
    (r, (peak - before).max(0) as usize)
}

#[test]
fn peak_memory_sees_allocations() {
    let ((), peak) = peak_memory(|| {
        let v = vec![1u8; 3 << 20];
        assert_eq!(v.len(), 3 << 20);
    });
    assert!((3 << 20..4 << 20).contains(&peak), "{peak}");
}
