//! Writing to stdout without panicking (`println!` panics when the pipe is closed).

use std::io::{ErrorKind, Write};

use crate::CliError;

/// Writes `text` to stdout; a closed pipe (`pmp … | head`) is not an error.
pub fn emit(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != ErrorKind::BrokenPipe => Err(CliError::Message(format!("cannot write the output: {e}"))),
        _ => Ok(()),
    }
}
