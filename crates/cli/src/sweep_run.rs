//! Running a sweep's beds on all cores: a rayon pool whose workers take beds in order from a
//! shared counter, and one writer (the calling thread) that puts the rows back in bed order and
//! streams them to a `.partial` file, flushed in chunks, renamed to the output when every bed is
//! done. SIGINT or SIGTERM (Ctrl-C, a cluster's time limit) stops the workers; the rows finished
//! in order are flushed and the partial file is left for `--resume` (beside a regular output;
//! an output written through, such as /dev/null, gets a scratch file that is removed: see
//! [`Partial`]). Memory stays flat in the
//! number of beds: a worker waits while it runs more than [`WINDOW`] beds ahead of the writer.

use crate::CliError;
use granhydro_sweep::{Format, Region, ResultsReader, Shard, Sweep};
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// How far (in beds) a worker may run ahead of the last row written.
const WINDOW: usize = 4096;
/// Rows between flushes of the partial file (and at most this long between two).
const CHUNK: usize = 256;
const FLUSH_EVERY: Duration = Duration::from_millis(500);
/// Without a terminal: a progress line per tenth of the beds, at most one per this long.
const PLAIN_EVERY: Duration = Duration::from_secs(5);

/// Set by SIGINT or SIGTERM.
static STOP: AtomicBool = AtomicBool::new(false);

/// The first SIGINT/SIGTERM asks the run to stop; a second one ends the process at once (the
/// partial file then keeps what was flushed; `--resume` drops a torn last line).
#[cfg(unix)]
extern "C" fn on_signal(_: libc::c_int) {
    if STOP.swap(true, Ordering::SeqCst) {
        // SAFETY: _exit is async-signal-safe.
        unsafe { libc::_exit(130) };
    }
}

#[cfg(unix)]
fn catch_signals() {
    let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
    // SAFETY: the handler only touches an atomic (and calls _exit), which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
}

#[cfg(not(unix))]
fn catch_signals() {}

/// What to run.
pub struct Plan<'a> {
    /// The sweep.
    pub sweep: &'a Sweep,
    /// The part of it.
    pub shard: Shard,
    /// The rows' format.
    pub format: Format,
    /// Worker threads.
    pub threads: usize,
}

/// Where a run's rows go until every bed is done.
pub struct Partial {
    /// The file.
    pub path: PathBuf,
    /// Whether an interrupted run is kept there for `--resume`: beside a regular output
    /// (`results.csv.partial`); an output written through (a device or FIFO such as /dev/null)
    /// gets a scratch file in the temporary directory instead, removed when the run ends, so
    /// that nothing is ever created beside a device.
    pub kept: bool,
}

/// The partial file of `output`; `resume` is refused for an output written through, which
/// keeps no partial file.
pub fn partial_of(output: &Path, resume: bool) -> Result<Partial, CliError> {
    if crate::output::is_written_through(output)? {
        if resume {
            return Err(CliError::Input(format!(
                "--resume: {} is a device or FIFO, beside which no interrupted run is kept: \
                 resume a sweep into a regular file",
                output.display()
            )));
        }
        // unpredictable (pid and the clock) and created new, never over anything there
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let name = format!("granhydro-sweep-{}-{nanos}.partial", std::process::id());
        return Ok(Partial {
            path: std::env::temp_dir().join(name),
            kept: false,
        });
    }
    let mut name = output.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    Ok(Partial {
        path: output.with_file_name(name),
        kept: true,
    })
}

fn io_error(path: &Path) -> impl Fn(std::io::Error) -> CliError + '_ {
    move |e| CliError::Input(format!("cannot write {}: {e}", path.display()))
}

/// Opens the partial file: a new one with the header, or (`resume`) the existing one checked
/// against the sweep and cut after its last complete row. Returns the file and the number of
/// the shard's beds it already holds.
fn open_partial(plan: &Plan, partial: &Path, resume: bool) -> Result<(File, usize), CliError> {
    // a link (even a dangling one) is never written through: the partial file is the sweep's own
    let found = std::fs::symlink_metadata(partial).ok();
    if found.as_ref().is_some_and(|m| m.file_type().is_symlink()) {
        return Err(CliError::Input(format!(
            "{} is a symbolic link: a sweep writes its partial results only to a regular file \
             it creates (delete the link)",
            partial.display()
        )));
    }
    if found.is_some() && !resume {
        return Err(CliError::Input(format!(
            "{} holds an interrupted run of this output: continue it with --resume, or delete it",
            partial.display()
        )));
    }
    if found.is_none() {
        if resume {
            warn!(
                "sweep: nothing to resume at {}: starting from the first bed",
                partial.display()
            );
        }
        let mut file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(partial)
            .map_err(io_error(partial))?;
        file.write_all(plan.format.header(plan.sweep).as_bytes())
            .map_err(io_error(partial))?;
        return Ok((file, 0));
    }
    let mut reader = ResultsReader::open(plan.sweep, partial)?;
    if reader.format() != plan.format {
        return Err(CliError::Input(format!(
            "{} is {}: resume it with --format {}",
            partial.display(),
            reader.format().extension(),
            reader.format().extension()
        )));
    }
    let total = plan.shard.len(plan.sweep.len());
    let mut done = 0;
    while done < total && reader.take(plan.sweep, plan.shard.bed(done))?.is_some() {
        done += 1;
    }
    if !reader.at_end()? && !reader.torn() {
        return Err(CliError::Input(format!(
            "{} has rows beyond this shard's beds: it belongs to another sweep or shard",
            partial.display()
        )));
    }
    let file = OpenOptions::new()
        .write(true)
        .open(partial)
        .map_err(io_error(partial))?;
    file.set_len(reader.offset()).map_err(io_error(partial))?;
    let mut file = file;
    use std::io::Seek;
    file.seek(std::io::SeekFrom::End(0))
        .map_err(io_error(partial))?;
    Ok((file, done))
}

/// Counts of this run's rows, by region.
#[derive(Default)]
pub struct Tally {
    /// Rows by region.
    pub regions: BTreeMap<Region, usize>,
    /// Beds run by this process.
    pub run: usize,
    /// Beds found done in the partial file.
    pub resumed: usize,
    /// Wall time of this process's beds.
    pub seconds: f64,
}

impl Tally {
    fn failures(&self) -> usize {
        self.regions
            .iter()
            .filter(|(r, _)| !matches!(r, Region::FluidizedInversion | Region::Fluidized))
            .map(|(_, n)| n)
            .sum()
    }
}

/// Runs the plan into `output` (through its partial file); returns the tally, or
/// [`CliError::Interrupted`] with the partial file kept.
pub fn run(plan: &Plan, output: &Path, partial: &Partial, resume: bool) -> Result<Tally, CliError> {
    // a scratch file is removed on failure only once this run has created it
    let (file, done) = open_partial(plan, &partial.path, resume)?;
    let result = run_into(plan, output, partial, file, done);
    if !partial.kept && result.is_err() {
        let _ = std::fs::remove_file(&partial.path);
    }
    result
}

fn run_into(
    plan: &Plan,
    output: &Path,
    partial: &Partial,
    file: File,
    done: usize,
) -> Result<Tally, CliError> {
    let (kept, partial) = (partial.kept, partial.path.as_path());
    let total = plan.shard.len(plan.sweep.len());
    catch_signals();
    let mut tally = Tally {
        resumed: done,
        ..Tally::default()
    };
    let mut writer = BufWriter::with_capacity(1 << 16, file);
    let start = Instant::now();
    let written = run_rows(plan, done, total, &mut writer, &mut tally, partial)?;
    tally.seconds = start.elapsed().as_secs_f64();
    let file = writer
        .into_inner()
        .map_err(|e| io_error(partial)(e.into_error()))?;
    file.sync_all().map_err(io_error(partial))?;
    drop(file);
    if written < total && !kept {
        return Err(CliError::Interrupted(format!(
            "interrupted: {written} of {total} beds done; not kept, since {} is a device or FIFO \
             (sweep into a regular file to resume an interrupted run)",
            output.display()
        )));
    }
    if written < total {
        return Err(CliError::Interrupted(format!(
            "interrupted: {written} of {total} beds done and kept in {}; continue with the same \
             command and --resume",
            partial.display()
        )));
    }
    crate::output::install(partial, output)?;
    Ok(tally)
}

/// The parallel part: workers solve beds `done..total` of the shard, this thread writes them in
/// order. Returns how many of the shard's beds are in the file at the end.
fn run_rows(
    plan: &Plan,
    done: usize,
    total: usize,
    out: &mut BufWriter<File>,
    tally: &mut Tally,
    partial: &Path,
) -> Result<usize, CliError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(plan.threads)
        .build()
        .map_err(|e| CliError::Numerical(format!("cannot start {} threads: {e}", plan.threads)))?;
    let next = AtomicUsize::new(done);
    let written = AtomicUsize::new(done);
    let (tx, rx) = mpsc::channel::<(usize, String, Region)>();
    let mut progress = Progress::new(done, total);
    pool.in_place_scope(|scope| {
        for _ in 0..plan.threads {
            let (tx, next, written) = (tx.clone(), &next, &written);
            scope.spawn(move |_| worker(plan, total, next, written, &tx));
        }
        drop(tx);
        let mut pending: BTreeMap<usize, (String, Region)> = BTreeMap::new();
        let (mut at, mut since_flush, mut last_flush) = (done, 0, Instant::now());
        let mut failure = None;
        loop {
            match rx.recv_timeout(Duration::from_millis(100)) {
                Ok((k, line, region)) => {
                    pending.insert(k, (line, region));
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
            while let Some((line, region)) = pending.remove(&at) {
                if let Err(e) = out.write_all(line.as_bytes()) {
                    failure.get_or_insert(e);
                    STOP.store(true, Ordering::SeqCst);
                }
                *tally.regions.entry(region).or_default() += 1;
                (at, since_flush) = (at + 1, since_flush + 1);
                written.store(at, Ordering::Release);
            }
            if since_flush >= CHUNK || (since_flush > 0 && last_flush.elapsed() >= FLUSH_EVERY) {
                if let Err(e) = out.flush() {
                    failure.get_or_insert(e);
                    STOP.store(true, Ordering::SeqCst);
                }
                (since_flush, last_flush) = (0, Instant::now());
            }
            progress.show(at, tally.failures());
        }
        progress.finish(at, tally.failures());
        tally.run = at - done;
        match failure.or_else(|| out.flush().err()) {
            Some(e) => Err(io_error(partial)(e)),
            None => Ok(at),
        }
    })
}

/// A worker: takes the next bed, waits while it is too far ahead of the writer, solves it and
/// sends its line; stops at the end or when asked to.
fn worker(
    plan: &Plan,
    total: usize,
    next: &AtomicUsize,
    written: &AtomicUsize,
    tx: &mpsc::Sender<(usize, String, Region)>,
) {
    while !STOP.load(Ordering::Relaxed) {
        let k = next.fetch_add(1, Ordering::Relaxed);
        if k >= total {
            return;
        }
        while k >= written.load(Ordering::Acquire) + WINDOW {
            if STOP.load(Ordering::Relaxed) {
                return;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        let row = plan.sweep.run(plan.shard.bed(k));
        let line = plan.format.render(plan.sweep, &row);
        if tx.send((k, line, row.region)).is_err() {
            return;
        }
    }
}

/// Progress on stderr: a bar redrawn in place on a terminal, a plain line per tenth of the beds
/// otherwise.
struct Progress {
    start: Instant,
    first: usize,
    total: usize,
    terminal: bool,
    last: Instant,
    tenth: usize,
}

impl Progress {
    fn new(first: usize, total: usize) -> Progress {
        let now = Instant::now();
        Progress {
            start: now,
            first,
            total,
            terminal: std::io::stderr().is_terminal(),
            last: now,
            tenth: first * 10 / total.max(1),
        }
    }

    fn line(&self, done: usize, failures: usize) -> String {
        let seconds = self.start.elapsed().as_secs_f64();
        let rate = (done - self.first) as f64 / seconds.max(1e-9);
        let eta = if rate > 0.0 {
            format!("{:.0} s", (self.total - done) as f64 / rate)
        } else {
            "?".to_owned()
        };
        format!(
            "{done}/{} beds, {rate:.0} beds/s, ETA {eta}, {failures} failed so far",
            self.total
        )
    }

    fn show(&mut self, done: usize, failures: usize) {
        if self.terminal {
            if self.last.elapsed() >= Duration::from_millis(100) {
                let width = 30;
                let filled = done * width / self.total.max(1);
                let bar = format!("{}{}", "#".repeat(filled), "-".repeat(width - filled));
                warn_part!("\r[{bar}] {}\x1b[K", self.line(done, failures));
                self.last = Instant::now();
            }
        } else if done * 10 / self.total.max(1) > self.tenth && self.last.elapsed() >= PLAIN_EVERY {
            self.tenth = done * 10 / self.total.max(1);
            self.last = Instant::now();
            warn!("sweep: {}", self.line(done, failures));
        }
    }

    fn finish(&mut self, done: usize, failures: usize) {
        if self.terminal {
            warn!("\r{}\x1b[K", self.line(done, failures));
        }
    }
}
