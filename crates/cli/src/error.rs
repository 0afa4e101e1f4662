//! The CLI's error: a message and the exit code it maps to.

use std::fmt;
use std::io::Write as _;

/// A failure of a command: bad input (exit code 2) or a numerical failure (exit code 1).
#[derive(Debug)]
pub enum CliError {
    /// The user's input is wrong; the message says what is valid.
    Input(String),
    /// The computation failed; the message names the cause.
    Numerical(String),
    /// Reading or writing a stream failed (a full disk, a closed descriptor; exit code 1).
    Io(String),
    /// The run was interrupted (SIGINT or SIGTERM, exit code 130); what it finished is kept.
    Interrupted(String),
}

impl CliError {
    /// Process exit code.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Numerical(_) | CliError::Io(_) => 1,
            CliError::Interrupted(_) => 130,
        }
    }
    /// The same error with `context` before its message (e.g. which run of an ensemble).
    pub fn prefixed(self, context: &str) -> CliError {
        match self {
            CliError::Input(m) => CliError::Input(format!("{context}: {m}")),
            CliError::Numerical(m) => CliError::Numerical(format!("{context}: {m}")),
            CliError::Io(m) => CliError::Io(format!("{context}: {m}")),
            CliError::Interrupted(m) => CliError::Interrupted(format!("{context}: {m}")),
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(m)
            | CliError::Numerical(m)
            | CliError::Io(m)
            | CliError::Interrupted(m) => f.write_str(m),
        }
    }
}

impl From<granhydro_closures::ClosureError> for CliError {
    fn from(e: granhydro_closures::ClosureError) -> Self {
        CliError::Input(e.to_string())
    }
}

impl From<granhydro_plot::PlotError> for CliError {
    /// Data that cannot be drawn and a build without plots are input errors (exit 2); a
    /// drawing that failed is a numerical one (exit 1).
    fn from(e: granhydro_plot::PlotError) -> Self {
        match e {
            granhydro_plot::PlotError::Failed(_) => CliError::Numerical(e.to_string()),
            _ => CliError::Input(e.to_string()),
        }
    }
}

impl From<granhydro_sweep::SweepError> for CliError {
    fn from(e: granhydro_sweep::SweepError) -> Self {
        CliError::Input(e.to_string())
    }
}

/// One line on stdout (the `out!` macro); a write failure is a [`CliError::Io`], and so is a
/// closed stdout (`>&-`), whose writes Rust's standard library would silently drop.
pub fn stdout_line(args: fmt::Arguments) -> Result<(), CliError> {
    if stdout_closed() {
        return Err(CliError::Io(
            "cannot write to standard output: it is closed (the output would be lost)".into(),
        ));
    }
    writeln!(std::io::stdout().lock(), "{args}").map_err(stdout_error)
}

/// Whether the program was started with file descriptor 1 closed (Linux; elsewhere never).
/// Rust's runtime reopens a closed standard descriptor on /dev/null before `main`, so the state
/// is recorded by a constructor that runs before it ([`record_stdout`]).
pub fn stdout_closed() -> bool {
    STDOUT_WAS_CLOSED.load(std::sync::atomic::Ordering::Relaxed)
}

static STDOUT_WAS_CLOSED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Records whether descriptor 1 is open, before Rust's runtime initializes (an `.init_array`
/// constructor, run by the loader before `main`).
#[cfg(target_os = "linux")]
extern "C" fn record_stdout() {
    // SAFETY: F_GETFD on a descriptor number only queries the process's descriptor table
    let closed = unsafe { libc::fcntl(1, libc::F_GETFD) } == -1;
    STDOUT_WAS_CLOSED.store(closed, std::sync::atomic::Ordering::Relaxed);
}

#[cfg(target_os = "linux")]
#[used]
#[unsafe(link_section = ".init_array")]
static RECORD_STDOUT: extern "C" fn() = record_stdout;

/// Flushes stdout at the end of a command, so that a failure of the last write is reported.
pub fn flush_stdout() -> Result<(), CliError> {
    std::io::stdout().lock().flush().map_err(stdout_error)
}

fn stdout_error(e: std::io::Error) -> CliError {
    CliError::Io(format!("cannot write to standard output: {e}"))
}

/// One line on stderr (the `warn!` macro); a failing stderr is ignored.
pub fn stderr_line(args: fmt::Arguments) {
    let _ = writeln!(std::io::stderr().lock(), "{args}");
}

/// Text on stderr without a newline (the `warn_part!` macro); a failing stderr is ignored.
pub fn stderr_part(args: fmt::Arguments) {
    let mut e = std::io::stderr().lock();
    let _ = e.write_fmt(args).and_then(|()| e.flush());
}

/// The longest line of an error message printed whole; a longer one (a huge offending line of
/// an input file) is cut there, with the count of characters left out.
pub const MAX_MESSAGE_LINE: usize = 500;

/// An error message as it is printed: control characters (NUL, the ESC of terminal escape
/// sequences, carriage returns) escaped as `\u{1b}` and the like, so that no input can drive
/// the terminal, and every line cut at [`MAX_MESSAGE_LINE`] characters.
pub fn printable(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(4 * MAX_MESSAGE_LINE));
    for (i, line) in message.split('\n').enumerate() {
        if i > 0 {
            out.push('\n');
        }
        for (shown, c) in line.chars().enumerate() {
            if shown == MAX_MESSAGE_LINE {
                let rest = line.chars().count() - shown;
                out.push_str(&format!("… ({rest} more characters)"));
                break;
            }
            if c.is_control() && c != '\t' {
                out.extend(c.escape_default());
            } else {
                out.push(c);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printable_escapes_control_characters_and_cuts_long_lines() {
        assert_eq!(
            printable("a\u{0}b\u{1b}[31mc\nd"),
            "a\\u{0}b\\u{1b}[31mc\nd"
        );
        let long = "x".repeat(MAX_MESSAGE_LINE + 7);
        let p = printable(&long);
        assert!(p.ends_with("… (7 more characters)"), "{p}");
        assert_eq!(p.chars().filter(|&c| c == 'x').count(), MAX_MESSAGE_LINE);
    }
}
