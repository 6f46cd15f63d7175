//! `nodal cat`: parse streams and write them back in normal form.

use super::exit;
use super::io::{STDIO, StderrReport, open_input, stdout, stdout_closed};
use nodal_nsi::ascii::{Writer, read_stream};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Parse NSI stream files and write them out again as one normalised ASCII stream.
///
/// The output is in one normal form: each command starts a line, each parameter has a line
/// of its own, and floats are written in the shortest form that reads back to the same
/// bits. It parses to exactly the commands of the input, and `cat` of its own output is
/// byte-identical. Commands with errors
/// are reported and left out. Exit status: 0 if there was no error, 1 otherwise.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Stream files to read, in order (`-` for standard input; gzip is detected).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,

    /// Where to write the stream (`-` for standard output).
    #[arg(short, long, value_name = "OUT", default_value = STDIO)]
    pub output: PathBuf,
}

pub fn run(args: &Args) -> u8 {
    let to_stdout = args.output.as_os_str() == STDIO;
    if !to_stdout && let Some(input) = same_file_as_input(&args.output, &args.files) {
        crate::errln!(
            "error: the output '{}' is also the input '{}'; writing it would destroy the input",
            args.output.display(),
            input.display()
        );
        return exit::USAGE;
    }
    let out_name = if to_stdout {
        "<stdout>".to_owned()
    } else {
        args.output.display().to_string()
    };
    let out: Box<dyn Write> = if to_stdout {
        Box::new(stdout())
    } else {
        match File::create(&args.output) {
            Ok(f) => Box::new(f),
            Err(e) => {
                StderrReport::default().file_error(&out_name, format!("cannot create: {e}"));
                return exit::ERRORS;
            }
        }
    };
    let report = StderrReport::default();
    let mut writer = Writer::new(BufWriter::with_capacity(1 << 16, out));
    for path in &args.files {
        match open_input(path) {
            Ok((src, name)) => {
                read_stream(src, &name, &mut writer, &report);
            }
            Err(e) => report.file_error(&path.display().to_string(), format!("cannot open: {e}")),
        }
        if let Some(e) = writer.take_error() {
            report.file_error(&out_name, format!("cannot write: {e}"));
            return exit::ERRORS;
        }
        if stdout_closed() {
            break; // the reader has gone (`| head`): the rest would be dropped
        }
    }
    if let Err(e) = writer.flush() {
        report.file_error(&out_name, format!("cannot write: {e}"));
    }
    if report.errors() > 0 {
        exit::ERRORS
    } else {
        exit::OK
    }
}

/// The input that `output` would overwrite, if any. Only an existing output can be one.
fn same_file_as_input<'a>(output: &Path, inputs: &'a [PathBuf]) -> Option<&'a Path> {
    let out = output.canonicalize().ok()?;
    inputs
        .iter()
        .find(|i| i.as_os_str() != STDIO && i.canonicalize().is_ok_and(|c| c == out))
        .map(PathBuf::as_path)
}
