//! `adins decode`: candump lines in (`-L` logs, or candump's screen output), every frame
//! decoded by the DBC catalog out: text (multi-line, or `--single-line`), JSON lines, CSV (one
//! row per frame, or with `--wide` one row per source cycle with the gateway config's fields
//! summed in SI units). `--id` and `--message` select frames.
//!
//! The input is cut into blocks of whole lines (as much as is ready, up to 32 KiB) decoded on
//! every core and written in input order, one write per block (so `candump -L vcan0 | adins
//! decode` shows frames as they come and a file is written in big writes). A closed stdout (`| head`) ends the run quietly
//! with status 0; any other write error is an error (status 1). No decodable frame in the
//! input is status 3 (see `cli::exit`).

mod blocks;
mod csv;
mod filter;
mod json;
mod plan;
mod text;

use std::fs::File;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context as _;

pub use filter::{Filter, IdRange};
use plan::{Errors, Plan, View};

use super::exit;
use crate::can::candump::{LogReader, ReadError};
use crate::codec::{Catalog, DecodeError, MsgIndex};
use crate::config::Origin;
use crate::config::search::FileArg;
use crate::review::cycles::Wide;

#[derive(clap::Args, Debug, Clone)]
pub struct DecodeArgs {
    /// DBC file or directory of DBC files (repeatable; default: the *.dbc files of the first
    /// dbc/ directory on the search path — ./dbc, …, the built-in set; the single-file catalog
    /// is dbc/merged/adins.dbc, written out by `adins config export`).
    #[arg(long = "dbc", value_name = "FILE", conflicts_with = "wide")]
    pub dbc: Vec<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Text: one line per frame, `MESSAGE(SIGNAL: value unit, …)` after it, like `cantools
    /// decode --single-line` (ARINC label/SDI/SSM/parity signals left out; their problems are
    /// listed).
    #[arg(long)]
    pub single_line: bool,
    /// CSV: one row per source cycle (INS, ADC, flux valve) as the gateway assembles it, each
    /// field of the gateway config summed (coarse + fine words) in SI units.
    #[arg(long)]
    pub wide: bool,
    /// Gateway configuration for --wide (its DBC files and field mapping): a file, or a name
    /// on the search path (config/NAME.toml).
    #[arg(long, value_name = "FILE|NAME", default_value = "gateway")]
    pub gateway_config: FileArg,
    /// --wide: keep only this source (repeatable).
    #[arg(long = "source", value_name = "NAME", requires = "wide",
          value_parser = ["ins", "adc", "flux_valve"])]
    pub sources: Vec<String>,
    /// Only frames with this CAN ID, hex, or a range such as 100-10F (repeatable, or
    /// comma-separated).
    #[arg(long = "id", value_name = "HEX[-HEX]", value_delimiter = ',',
          value_parser = IdRange::parse, conflicts_with = "wide")]
    pub ids: Vec<IdRange>,
    /// Only messages whose name matches this pattern (`*` any run, `?` one character;
    /// repeatable).
    #[arg(long = "message", value_name = "GLOB", conflicts_with = "wide")]
    pub messages: Vec<String>,
    /// Decoding threads; 0: one per core, up to 4 (--wide always uses one).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub threads: usize,
    /// candump log (`candump -L`, or candump's screen output); `-` or nothing reads stdin
    /// (e.g. `candump -L vcan0 | adins decode`).
    #[arg(value_name = "LOG")]
    pub log: Option<PathBuf>,
}

#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// One line per frame, each signal with its value and unit (like `cantools decode`).
    Text,
    /// One JSON object per frame and line.
    Json,
    /// One row per frame (or per source cycle with --wide).
    Csv,
}

/// How to print, resolved from the arguments.
#[derive(Clone, Debug)]
pub struct Options {
    pub format: Format,
    pub single_line: bool,
    pub filter: Filter,
    /// 0: one per core, up to 4.
    pub threads: usize,
}

/// What the run saw; printed to stderr at the end.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Summary {
    pub frames: u64,
    pub decoded: u64,
    pub unknown: u64,
    pub parity_errors: u64,
    pub malformed: u64,
    pub skipped: u64,
    /// Frames the filters let through, and how many of those decoded.
    pub selected: u64,
    pub selected_decoded: u64,
    /// `--wide` rows (complete source cycles).
    pub rows: u64,
    /// SocketCAN error frames (decoded by the kernel's definitions, not the DBC).
    pub error_frames: u64,
    /// stdout was closed by its reader; the run stopped there.
    pub closed: bool,
}

/// The DBC set: `--dbc` paths (files, or directories: their `*.dbc` files), else the `dbc/`
/// directory of the search path (`$ADINS_CONFIG/dbc`, `./dbc`, …, the built-in set).
pub fn load_catalog(paths: &[PathBuf]) -> anyhow::Result<Catalog> {
    let given: Vec<Origin> = if paths.is_empty() {
        vec![super::files::default_dbc_dir()?.origin]
    } else {
        paths.iter().map(|p| Origin::File(p.clone())).collect()
    };
    let mut files = Vec::new();
    for g in given {
        if g.is_dir() {
            let in_dir = g.files_in("dbc")?;
            if in_dir.is_empty() {
                anyhow::bail!("{g}: no .dbc files");
            }
            files.extend(in_dir);
        } else {
            files.push(g);
        }
    }
    Ok(crate::config::catalog(&files)?)
}

pub fn run(args: DecodeArgs) -> anyhow::Result<ExitCode> {
    if args.single_line && args.format != Format::Text {
        return Err(exit::usage("--single-line is for --format text"));
    }
    if args.wide && args.format != Format::Csv {
        return Err(exit::usage("--wide is for --format csv"));
    }
    let mut wide = if args.wide {
        Some(Wide::new(
            super::files::gateway(&args.gateway_config)?,
            &args.sources,
        )?)
    } else {
        None
    };
    let catalog = match &wide {
        Some(w) => w.catalog().clone(),
        None => load_catalog(&args.dbc)?,
    };
    let opts = Options {
        format: args.format,
        single_line: args.single_line,
        filter: Filter {
            ids: args.ids.clone(),
            messages: args.messages.clone(),
        },
        threads: args.threads,
    };
    let (input, name): (Box<dyn Read + Send>, String) = match args.log.as_deref() {
        None => (Box::new(io::stdin()), "stdin".into()),
        Some(p) if p == Path::new("-") => (Box::new(io::stdin()), "stdin".into()),
        Some(p) => (
            Box::new(File::open(p).with_context(|| format!("cannot open {}", p.display()))?),
            p.display().to_string(),
        ),
    };
    let sum = decode_stream(&catalog, input, &name, io::stdout(), &opts, wide.as_mut())?;
    if sum.closed {
        return Ok(ExitCode::SUCCESS);
    }
    let mut line = format!(
        "adins decode: {} frames, {} decoded, {} unknown, {} parity errors, {} malformed lines, {} skipped lines",
        sum.frames, sum.decoded, sum.unknown, sum.parity_errors, sum.malformed, sum.skipped
    );
    if !opts.filter.is_empty() {
        line += &format!(", {} selected by --id/--message", sum.selected);
    }
    if sum.error_frames > 0 {
        line += &format!(", {} error frames", sum.error_frames);
    }
    if wide.is_some() {
        line += &format!(", {} source cycles", sum.rows);
    }
    eprintln!("{line}");
    match no_result(&sum, wide.is_some(), &opts.filter) {
        Some(why) => Err(exit::checks_failed(format!("{name}: {why}"))),
        None => Ok(ExitCode::SUCCESS),
    }
}

/// Why the run produced nothing to analyse, if it did not (status 3).
fn no_result(sum: &Summary, wide: bool, filter: &Filter) -> Option<&'static str> {
    Some(if sum.frames == 0 && sum.malformed == 0 {
        "no frame in the input"
    } else if sum.frames == 0 {
        "no line of the input is a candump frame"
    } else if sum.decoded == 0 && (wide || sum.error_frames == 0) {
        "no frame of the input decodes by the DBC catalog (unknown IDs, short or remote frames)"
    } else if wide && sum.rows == 0 {
        "no complete source cycle in the input"
    } else if !wide && sum.selected_decoded == 0 && !filter.is_empty() {
        "no decoded frame matches --id/--message"
    } else {
        return None;
    })
}

/// Malformed lines reported one by one before the rest are only counted.
const SHOWN_MALFORMED: u64 = 20;

/// What decoding one block gave, beyond its output bytes.
#[derive(Default)]
struct BlockResult {
    sum: Summary,
    /// Lines the block held, to number the next block's lines.
    lines: u64,
    /// Malformed lines (block-relative number, reason), the first few.
    malformed: Vec<(u64, String)>,
    /// A line in a candump view that is not read: the run ends there.
    refused: Option<(u64, String)>,
}

/// Per-worker scratch space, reused for every block.
struct Scratch {
    slots: Vec<f64>,
    errs: Errors,
}

/// What is the same for every block.
struct Ctx<'a> {
    catalog: &'a Catalog,
    plan: &'a Plan,
    opts: &'a Options,
}

/// Decodes the whole lines of `block` into `out`.
fn decode_block(
    ctx: &Ctx<'_>,
    block: &[u8],
    out: &mut Vec<u8>,
    scratch: &mut Scratch,
    mut wide: Option<&mut Wide>,
) -> BlockResult {
    let (catalog, plan, opts) = (ctx.catalog, ctx.plan, ctx.opts);
    let mut reader = LogReader::new(block);
    let mut res = BlockResult::default();
    let sum = &mut res.sum;
    let filtering = !opts.filter.is_empty();
    let slots = &mut scratch.slots;
    loop {
        let rec = match reader.next_record() {
            Ok(Some(rec)) => rec,
            Ok(None) => break,
            Err(ReadError::Line(e)) => {
                sum.malformed += 1;
                if sum.malformed <= SHOWN_MALFORMED + 1 {
                    res.malformed.push((e.line, e.reason.to_string()));
                }
                continue;
            }
            Err(ReadError::Unsupported(e)) => {
                res.refused = Some((e.line, e.reason.to_string()));
                break;
            }
            // A slice cannot fail to read.
            Err(ReadError::Io { .. }) => break,
        };
        sum.frames += 1;
        sum.error_frames += u64::from(rec.frame.is_error());
        let decoded = catalog.decode(&rec.frame, slots);
        let mi = match &decoded {
            Ok(r) => {
                sum.decoded += 1;
                sum.parity_errors += r.parity_errors() as u64;
                Some(MsgIndex(r.message))
            }
            Err(DecodeError::UnknownId(_)) => {
                sum.unknown += 1;
                None
            }
            Err(_) => catalog.lookup(rec.frame.id()),
        };
        if let Some(w) = wide.as_deref_mut() {
            if let Ok(r) = &decoded
                && w.on_frame(rec, r, slots, out)
            {
                sum.rows += 1;
            }
            continue;
        }
        let msg = mi.and_then(|i| Some((catalog.get(i)?, plan.msgs.get(i.0 as usize)?)));
        let selected = !filtering
            || match msg {
                Some((_, p)) => p.selected,
                None => !rec.frame.is_error() && plan.filter.selects_unknown(rec.frame.id().raw()),
            };
        if !selected {
            continue;
        }
        sum.selected += 1;
        sum.selected_decoded += u64::from(decoded.is_ok());
        let view = View {
            rec,
            msg,
            report: decoded.ok(),
        };
        let errs = &mut scratch.errs;
        errs.collect(&view, &decoded);
        match opts.format {
            Format::Json => json::write(out, &view, slots, errs),
            Format::Csv => csv::write(out, &view, slots, errs, plan),
            Format::Text if opts.single_line => text::write_single_line(out, &view, slots, errs),
            Format::Text => text::write(out, &view, slots, errs),
        }
    }
    let st = reader.stats();
    res.lines = st.lines;
    res.sum.skipped = st.skipped;
    res
}

/// How the run ended early.
enum Stop {
    /// stdout closed by its reader.
    Closed,
    Failed(anyhow::Error),
}

/// The writing side, taken in input order.
struct Output<W> {
    out: W,
    /// Sequence number of the block whose turn it is.
    turn: u64,
    /// Lines before that block.
    lines: u64,
    sum: Summary,
    stop: Option<Stop>,
}

impl<W: Write> Output<W> {
    fn write(&mut self, bytes: &[u8]) {
        if self.stop.is_some() || bytes.is_empty() {
            return;
        }
        if let Err(e) = self.out.write_all(bytes).and_then(|()| self.out.flush()) {
            self.stop = Some(if exit::is_broken_pipe(&e) {
                Stop::Closed
            } else {
                Stop::Failed(anyhow::Error::new(e).context("cannot write the output"))
            });
        }
    }

    /// Takes one block's result, in turn: counts, messages, output.
    fn take(&mut self, name: &str, res: BlockResult, bytes: &[u8]) {
        if self.stop.is_some() {
            return;
        }
        let before = self.sum.malformed;
        for (k, (line, reason)) in res.malformed.iter().enumerate() {
            let n = before + k as u64 + 1;
            if n <= SHOWN_MALFORMED {
                eprintln!("adins decode: {name}: line {}: {reason}", self.lines + line);
            } else if n == SHOWN_MALFORMED + 1 {
                eprintln!("adins decode: {name}: more malformed lines, counted but not shown");
            }
        }
        let (a, b) = (&mut self.sum, &res.sum);
        a.frames += b.frames;
        a.decoded += b.decoded;
        a.unknown += b.unknown;
        a.parity_errors += b.parity_errors;
        a.malformed += b.malformed;
        a.skipped += b.skipped;
        a.selected += b.selected;
        a.selected_decoded += b.selected_decoded;
        a.rows += b.rows;
        a.error_frames += b.error_frames;
        self.write(bytes);
        if let (None, Some((line, reason))) = (&self.stop, res.refused) {
            self.stop = Some(Stop::Failed(anyhow::anyhow!(
                "{name}: line {}: {reason}",
                self.lines + line
            )));
        }
        self.lines += res.lines;
    }
}

/// Worker threads for a run: as asked, or the cores there are, up to 4.
fn workers(asked: usize) -> usize {
    match asked {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get().min(4)),
        n => n,
    }
}

/// Decodes a whole stream into `out`. Errors: the input cannot be read, the output cannot be
/// written (other than a closed pipe, which ends the run with `closed` set), a line in a
/// candump view that cannot be read. Malformed lines are reported and counted. Blocks of the
/// input are decoded on every core and written in input order; `--wide` (one assembler
/// following the stream) runs on one.
pub fn decode_stream<R: Read + Send, W: Write + Send>(
    catalog: &Catalog,
    input: R,
    name: &str,
    out: W,
    opts: &Options,
    wide: Option<&mut Wide>,
) -> anyhow::Result<Summary> {
    let plan = Plan::new(catalog, opts.filter.clone()).map_err(exit::usage)?;
    let ctx = Ctx {
        catalog,
        plan: &plan,
        opts,
    };
    let mut head = Vec::new();
    match (&wide, opts.format) {
        (Some(w), _) => w.header(&mut head),
        (None, Format::Csv) => csv::header(&mut head, catalog, &plan),
        _ => {}
    }
    let mut output = Output {
        out,
        turn: 0,
        lines: 0,
        sum: Summary::default(),
        stop: None,
    };
    output.write(&head);
    let scratch = || Scratch {
        slots: vec![0.0; catalog.max_signals().max(1)],
        errs: Errors::default(),
    };
    let mut blocks = blocks::Blocks::new(input);
    let n = workers(opts.threads);
    if let Some(w) = wide {
        // The assembler follows the stream: one thread.
        let (mut buf, mut out, mut s) = (Vec::new(), Vec::new(), scratch());
        let mut wide = Some(w);
        while output.stop.is_none() {
            match blocks.next_block(&mut buf) {
                Ok(true) => {}
                Ok(false) => break,
                Err(e) => {
                    output.stop = Some(Stop::Failed(
                        anyhow::Error::new(e).context(format!("reading {name}")),
                    ));
                    break;
                }
            }
            out.clear();
            let res = decode_block(&ctx, &buf, &mut out, &mut s, wide.as_deref_mut());
            output.take(name, res, &out);
        }
    } else {
        let input = std::sync::Mutex::new((blocks, 0u64));
        let output_lock = std::sync::Mutex::new(output);
        let turn = std::sync::Condvar::new();
        let stopping = std::sync::atomic::AtomicBool::new(false);
        let work = || {
            let (mut buf, mut out, mut s) = (Vec::new(), Vec::new(), scratch());
            loop {
                let seq = {
                    let mut inp = input.lock().unwrap_or_else(|p| p.into_inner());
                    if stopping.load(std::sync::atomic::Ordering::Relaxed) {
                        return;
                    }
                    match inp.0.next_block(&mut buf) {
                        Ok(true) => {}
                        Ok(false) => return,
                        Err(e) => {
                            stopping.store(true, std::sync::atomic::Ordering::Relaxed);
                            let seq = inp.1;
                            drop(inp);
                            let mut o = output_lock.lock().unwrap_or_else(|p| p.into_inner());
                            while o.turn != seq {
                                o = turn.wait(o).unwrap_or_else(|p| p.into_inner());
                            }
                            o.stop.get_or_insert(Stop::Failed(
                                anyhow::Error::new(e).context(format!("reading {name}")),
                            ));
                            return;
                        }
                    }
                    inp.1 += 1;
                    inp.1 - 1
                };
                out.clear();
                let res = decode_block(&ctx, &buf, &mut out, &mut s, None);
                let mut o = output_lock.lock().unwrap_or_else(|p| p.into_inner());
                while o.turn != seq {
                    o = turn.wait(o).unwrap_or_else(|p| p.into_inner());
                }
                o.take(name, res, &out);
                o.turn += 1;
                if o.stop.is_some() {
                    stopping.store(true, std::sync::atomic::Ordering::Relaxed);
                }
                drop(o);
                turn.notify_all();
            }
        };
        std::thread::scope(|sc| {
            for _ in 1..n {
                sc.spawn(work);
            }
            work();
        });
        output = output_lock.into_inner().unwrap_or_else(|p| p.into_inner());
    }
    match output.stop {
        None => Ok(output.sum),
        Some(Stop::Closed) => Ok(Summary {
            closed: true,
            ..output.sum
        }),
        Some(Stop::Failed(e)) => Err(e),
    }
}
