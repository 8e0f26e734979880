//! `fz`: check, evaluate, print, plot and convert fuzzy systems (`.fz`, MATLAB `.fis`,
//! IEC 61131-7 `.fcl`, fuzzylite `.fll`; the format is chosen by the file's extension).

use clap::{Parser, Subcommand};
use fuzzy_dsl::diagnostic::{shorten, Diagnostic, Diagnostics, Severity};
use fuzzy_dsl::interop::{self, Format, ImportOptions};
use fuzzy_dsl::{interpret, show, Model, System};
use miette::LabeledSpan;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "fz",
    version,
    about = "Check, evaluate, print, plot and convert fuzzy-logic systems (.fz, .fis, .fcl, .fll)"
)]
struct Cli {
    /// Read .fis files with the source tool's own sampled defuzzification (MATLAB: 101
    /// points including both bounds) instead of the exact centroid.
    #[arg(long, global = true)]
    native_sampling: bool,
    /// Print every diagnostic; by default at most 10 of each kind are printed, then a count.
    #[arg(long, global = true)]
    all_diagnostics: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Report every error and warning; exit 1 if any file has an error.
    Check {
        /// The files to check.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Evaluate a system: CSV on stdin (header = input names) → CSV on stdout, or one point.
    Eval {
        /// The file holding the system.
        file: PathBuf,
        /// The system to evaluate (needed when the file has more than one).
        #[arg(long)]
        system: Option<String>,
        /// Evaluate at one point instead of reading stdin, e.g. `--at e=0.3,de=-0.5`.
        #[arg(long)]
        at: Option<String>,
    },
    /// Convert between .fz, .fis, .fcl and .fll (by extension); refuses what the target cannot express.
    Convert {
        /// The file to read.
        input: PathBuf,
        /// The file to write (`-` for standard output, as .fz).
        output: PathBuf,
    },
    /// Print the checked model back as .fz text, rule tables as grids.
    Show {
        /// The file to print.
        file: PathBuf,
    },
    /// Draw membership functions, control surfaces and rule tables as PNG and SVG.
    Plot {
        /// The file holding the system.
        file: PathBuf,
        /// The system to draw (needed when the file has more than one).
        #[arg(long)]
        system: Option<String>,
        /// Where to write the pictures (created if missing).
        #[arg(long, default_value = "plots")]
        out: PathBuf,
        /// Only this format (repeatable); both PNG and SVG by default.
        #[arg(long, value_enum)]
        format: Vec<PlotFormat>,
    },
    /// Lay out .fz files canonically (aligned tables, comments kept); in place, or stdin to
    /// stdout when no file (or `-`) is given.
    Fmt {
        /// Change nothing: print a diff for each file that is not formatted, exit 1 if any.
        #[arg(long)]
        check: bool,
        /// The files to format.
        files: Vec<PathBuf>,
    },
    /// Run the language server on stdin/stdout (for editors).
    #[cfg(feature = "lsp")]
    Lsp,
    /// Generate code for another language (`fz emit c FILE --out DIR`).
    #[command(subcommand)]
    Emit(EmitTarget),
}

#[derive(Subcommand)]
enum EmitTarget {
    /// Dependency-free C99: `S.h` and `S.c` per system (suffixed for f32 and fixed point).
    C {
        /// The file holding the systems.
        file: PathBuf,
        /// Where to write the files (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Only this system (all of the file's by default).
        #[arg(long)]
        system: Option<String>,
        /// Number type (repeatable): f64 (default), f32, q15, q31.
        #[arg(long, value_enum)]
        number: Vec<NumberArg>,
    },
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum NumberArg {
    F64,
    F32,
    Q15,
    Q31,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum PlotFormat {
    Png,
    Svg,
}

/// A failure of the command itself (not a diagnostic in a file).
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
enum CliError {
    #[error("cannot read {path}: {source}")]
    Read { path: String, source: io::Error },
    #[error(transparent)]
    Export(#[from] interop::ExportError),
    #[error("{path} has errors")]
    #[diagnostic(help("run `fz check {path}` to see them"))]
    Invalid { path: String },
    #[error("{0}")]
    Usage(String),
    #[error("line {line} of the input: {message}")]
    Csv { line: u64, message: String },
    #[error("writing the output failed: {0}")]
    Write(#[from] io::Error),
    #[error(transparent)]
    Plot(#[from] fuzzy_dsl::plot::PlotError),
    #[error(transparent)]
    EmitC(#[from] fuzzy_dsl::emit_c::EmitCError),
}

/// At most this many diagnostics of one kind are printed unless `--all-diagnostics`.
const SHOWN_PER_KIND: usize = 10;

/// Set once from `--all-diagnostics`.
static ALL_DIAGNOSTICS: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn main() -> ExitCode {
    let cli = Cli::parse();
    ALL_DIAGNOSTICS.store(cli.all_diagnostics, std::sync::atomic::Ordering::Relaxed);
    let opts = ImportOptions {
        native_sampling: cli.native_sampling,
    };
    let result = match cli.command {
        Command::Check { files } => return check(&files, opts),
        Command::Eval { file, system, at } => eval(&file, system.as_deref(), at.as_deref(), opts),
        Command::Convert { input, output } => convert(&input, &output, opts),
        Command::Show { file } => show_file(&file, opts),
        Command::Plot {
            file,
            system,
            out,
            format,
        } => plot(&file, system.as_deref(), &out, &format, opts),
        Command::Emit(EmitTarget::C {
            file,
            out,
            system,
            number,
        }) => emit_c(&file, &out, system.as_deref(), &number, opts),
        Command::Fmt { check, files } => return fmt_files(&files, check),
        #[cfg(feature = "lsp")]
        Command::Lsp => fuzzy_dsl::lsp::run_stdio().map_err(|e| CliError::Usage(e.to_string())),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{:?}", miette::Report::new(e));
            ExitCode::from(1)
        }
    }
}

/// A diagnostic of ours, in miette's terms, so the CLI renders it with colour and arrows.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
struct Report {
    message: String,
    severity: Severity,
    src: Excerpt,
    label: LabeledSpan,
    hint: Option<String>,
}

impl miette::Diagnostic for Report {
    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        })
    }
    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        Some(&self.src)
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        Some(Box::new(std::iter::once(self.label.clone())))
    }
    fn help<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        self.hint.as_ref().map(|h| Box::new(h) as Box<dyn std::fmt::Display>)
    }
}

/// The lines around a diagnostic, each cut to a short window (see
/// `SourceFile::excerpt`), reporting the file's own line and column numbers to miette. The
/// renderer sees a few short lines however long the file and its lines are.
#[derive(Debug)]
struct Excerpt {
    name: String,
    /// The line before (if any), the span's line and the line after (if any).
    text: String,
    /// 0-based line number of the first line of `text` in the file.
    first_line: usize,
    /// 0-based index in `text` of the span's line.
    span_line: usize,
    /// Add to a (byte) column on the span's line to get the file's column.
    column_shift: isize,
}

impl miette::SourceCode for Excerpt {
    fn read_span<'a>(
        &'a self,
        span: &miette::SourceSpan,
        before: usize,
        after: usize,
    ) -> Result<Box<dyn miette::SpanContents<'a> + 'a>, miette::MietteError> {
        let inner = self.text.read_span(span, before, after)?;
        let column = if inner.line() == self.span_line {
            inner.column().saturating_add_signed(self.column_shift)
        } else {
            inner.column()
        };
        Ok(Box::new(miette::MietteSpanContents::new_named(
            self.name.clone(),
            inner.data(),
            *inner.span(),
            inner.line() + self.first_line,
            column,
            inner.line_count(),
        )))
    }
}

fn report(ds: &Diagnostics, d: &Diagnostic) -> Report {
    let file = &ds.file;
    let (line, col) = file.line_col(d.span.start);
    let shown = file.excerpt(d.span);
    // Neighbouring lines give context; they are cut short too.
    let clip = |l: usize| {
        let t = file.line_text(l);
        match t.char_indices().nth(fuzzy_dsl::diagnostic::MAX_SHOWN_LINE) {
            Some((i, _)) => format!("{}…", &t[..i]),
            None => t.to_string(),
        }
    };
    let mut text = String::new();
    let mut first_line = line - 1;
    if line > 1 {
        text.push_str(&clip(line - 1));
        text.push('\n');
        first_line -= 1;
    }
    let offset = text.len();
    text.push_str(&shown.text);
    let last_line = file.line_col(file.text().len()).0;
    if line < last_line {
        text.push('\n');
        text.push_str(&clip(line + 1));
    }
    let column_shift = (col - 1) as isize - shown.start as isize;
    let len = shown.end - shown.start;
    Report {
        // The location is in the message too, so it survives any rendering (and grep).
        message: format!("{} ({}:{line}:{col})", shorten(&d.message), file.path()),
        severity: d.severity,
        src: Excerpt {
            name: file.path().to_string(),
            text,
            first_line,
            span_line: line - 1 - first_line,
            column_shift,
        },
        label: LabeledSpan::new(d.label.as_deref().map(shorten), offset + shown.start, len),
        hint: d.hint.as_deref().map(shorten),
    }
}

/// Print `ds` to stderr through one buffer: at most [`SHOWN_PER_KIND`] diagnostics of each
/// kind (unless `--all-diagnostics`), then one line per kind saying how many were left out.
fn print_diagnostics(ds: &Diagnostics) {
    let all = ALL_DIAGNOSTICS.load(std::sync::atomic::Ordering::Relaxed);
    let cap = if all { usize::MAX } else { SHOWN_PER_KIND };
    let (shown, hidden) = fuzzy_dsl::diagnostic::cap_by_kind(&ds.items, cap);
    let stderr = io::stderr();
    let mut w = io::BufWriter::new(stderr.lock());
    // A failed write to stderr leaves nothing better to report it to.
    for d in shown {
        let _ = writeln!(w, "{:?}", miette::Report::new(report(ds, d)));
    }
    for (severity, pattern, left) in hidden {
        let what = match (severity, left) {
            (Severity::Error, 1) => "error",
            (Severity::Error, _) => "errors",
            (Severity::Warning, 1) => "warning",
            (Severity::Warning, _) => "warnings",
        };
        let _ = writeln!(
            w,
            "… and {} more {what} of this kind in {}: {pattern} (--all-diagnostics prints them all)",
            thousands(left),
            ds.file.path()
        );
    }
    let _ = w.flush();
}

/// `9000` as `9,000`.
fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// Read and check one file (any format, by extension), printing its diagnostics.
fn load(path: &Path, opts: ImportOptions) -> Result<Model, CliError> {
    let name = path.display().to_string();
    let bytes = fuzzy_dsl::limits::read_source(path).map_err(|source| CliError::Read {
        path: name.clone(),
        source,
    })?;
    match interop::load_path(&name, &bytes, opts) {
        Ok((model, warnings)) => {
            print_diagnostics(&warnings);
            Ok(model)
        }
        Err(errors) => {
            print_diagnostics(&errors);
            Err(CliError::Invalid { path: name })
        }
    }
}

fn check(files: &[PathBuf], opts: ImportOptions) -> ExitCode {
    let mut failed = 0;
    for f in files {
        let name = f.display().to_string();
        let bytes = match fuzzy_dsl::limits::read_source(f) {
            Ok(b) => b,
            Err(source) => {
                eprintln!("{:?}", miette::Report::new(CliError::Read { path: name, source }));
                failed += 1;
                continue;
            }
        };
        let (errors, warnings) = match interop::load_path(&name, &bytes, opts) {
            Ok((_, w)) => {
                print_diagnostics(&w);
                (0, w.items.len())
            }
            Err(ds) => {
                print_diagnostics(&ds);
                (ds.error_count(), ds.items.len() - ds.error_count())
            }
        };
        failed += usize::from(errors > 0);
        eprintln!("{name}: {errors} error(s), {warnings} warning(s)");
    }
    if failed > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

fn pick_system<'m>(model: &'m Model, name: Option<&str>) -> Result<&'m System, CliError> {
    let names = || {
        model
            .systems
            .iter()
            .map(|s| s.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    match name {
        Some(n) => model
            .system(n)
            .ok_or_else(|| CliError::Usage(format!("no system `{n}` in the file (it has: {})", names()))),
        None if model.systems.len() == 1 => Ok(&model.systems[0]),
        None => Err(CliError::Usage(format!(
            "the file has several systems ({}); choose one with --system",
            names()
        ))),
    }
}

fn eval(path: &Path, system: Option<&str>, at: Option<&str>, opts: ImportOptions) -> Result<(), CliError> {
    let model = load(path, opts)?;
    let sys = pick_system(&model, system)?;
    let stdout = io::stdout();
    let mut out = csv::Writer::from_writer(stdout.lock());
    let header: Vec<&str> = sys
        .inputs
        .iter()
        .map(|v| v.name.as_str())
        .chain(sys.outputs.iter().map(|o| o.var.name.as_str()))
        .collect();
    let csv_err = |e: csv::Error| CliError::Write(io::Error::other(e));
    out.write_record(&header).map_err(csv_err)?;
    let mut write_point = |inputs: &[f64]| -> Result<(), CliError> {
        let outputs = interpret::evaluate(sys, inputs).map_err(|e| CliError::Usage(e.to_string()))?;
        let row: Vec<String> = inputs.iter().chain(&outputs).map(|x| show::number(*x)).collect();
        out.write_record(&row).map_err(csv_err)
    };
    match at {
        Some(spec) => write_point(&parse_point(sys, spec)?)?,
        None => {
            let mut text = String::new();
            io::stdin().read_to_string(&mut text).map_err(CliError::Write)?;
            let mut reader = csv::ReaderBuilder::new()
                .trim(csv::Trim::All)
                .from_reader(text.as_bytes());
            let headers = reader
                .headers()
                .map_err(|e| CliError::Csv {
                    line: 1,
                    message: e.to_string(),
                })?
                .clone();
            let columns = input_columns(sys, &headers)?;
            for rec in reader.records() {
                let rec = rec.map_err(|e| CliError::Csv {
                    line: e.position().map_or(0, |p| p.line()),
                    message: e.to_string(),
                })?;
                let line = rec.position().map_or(0, |p| p.line());
                let inputs = columns
                    .iter()
                    .map(|&c| {
                        let field = rec.get(c).unwrap_or("");
                        field.parse::<f64>().map_err(|_| CliError::Csv {
                            line,
                            message: format!("`{field}` in column `{}` is not a number", &headers[c]),
                        })
                    })
                    .collect::<Result<Vec<f64>, _>>()?;
                write_point(&inputs)?;
            }
        }
    }
    out.flush()?;
    Ok(())
}

/// For each input of `sys`, the CSV column that holds it.
fn input_columns(sys: &System, headers: &csv::StringRecord) -> Result<Vec<usize>, CliError> {
    let input_names = || {
        sys.inputs
            .iter()
            .map(|v| v.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    if let Some(extra) = headers.iter().find(|h| sys.input_index(h).is_none()) {
        return Err(CliError::Csv {
            line: 1,
            message: format!(
                "column `{extra}` is not an input of `{}` (its inputs are {})",
                sys.name,
                input_names()
            ),
        });
    }
    sys.inputs
        .iter()
        .map(|v| {
            headers.iter().position(|h| h == v.name).ok_or_else(|| CliError::Csv {
                line: 1,
                message: format!(
                    "the header has no column `{}` (the inputs are {})",
                    v.name,
                    input_names()
                ),
            })
        })
        .collect()
}

/// Parse `e=0.3,de=-0.5` into the system's input order.
fn parse_point(sys: &System, spec: &str) -> Result<Vec<f64>, CliError> {
    let mut values: Vec<Option<f64>> = vec![None; sys.inputs.len()];
    for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (name, value) = part
            .split_once('=')
            .ok_or_else(|| CliError::Usage(format!("`{part}` should look like NAME=VALUE")))?;
        let i = sys
            .input_index(name.trim())
            .ok_or_else(|| CliError::Usage(format!("`{}` is not an input of `{}`", name.trim(), sys.name)))?;
        let x = value
            .trim()
            .parse::<f64>()
            .map_err(|_| CliError::Usage(format!("`{value}` is not a number")))?;
        values[i] = Some(x);
    }
    values
        .into_iter()
        .zip(&sys.inputs)
        .map(|(v, var)| v.ok_or_else(|| CliError::Usage(format!("--at gives no value for input `{}`", var.name))))
        .collect()
}

fn show_file(path: &Path, opts: ImportOptions) -> Result<(), CliError> {
    let model = load(path, opts)?;
    io::stdout().write_all(show::model_text(&model).as_bytes())?;
    Ok(())
}

fn plot(
    path: &Path,
    system: Option<&str>,
    out: &Path,
    formats: &[PlotFormat],
    opts: ImportOptions,
) -> Result<(), CliError> {
    use fuzzy_dsl::plot::{write_figures, Format};
    let model = load(path, opts)?;
    let sys = pick_system(&model, system)?;
    let mut chosen: Vec<Format> = formats
        .iter()
        .map(|f| match f {
            PlotFormat::Png => Format::Png,
            PlotFormat::Svg => Format::Svg,
        })
        .collect();
    if chosen.is_empty() {
        chosen = vec![Format::Png, Format::Svg];
    }
    chosen.dedup();
    for written in write_figures(sys, out, &chosen)? {
        eprintln!("wrote {}", written.display());
    }
    Ok(())
}

/// Read `input` in its format and write it as `output`'s format (by extension).
fn convert(input: &Path, output: &Path, opts: ImportOptions) -> Result<(), CliError> {
    let model = load(input, opts)?;
    if output.as_os_str() == "-" {
        io::stdout().write_all(show::model_text(&model).as_bytes())?;
        return Ok(());
    }
    let format = Format::from_path(output).ok_or_else(|| {
        CliError::Usage(format!(
            "`{}` is not a .fz, .fis, .fcl or .fll file name",
            output.display()
        ))
    })?;
    let text = interop::export(&model, format)?;
    std::fs::write(output, text)?;
    eprintln!("wrote {}", output.display());
    Ok(())
}

/// Write the C files of every system (or one) in every number type asked for.
fn emit_c(
    path: &Path,
    out: &Path,
    system: Option<&str>,
    numbers: &[NumberArg],
    opts: ImportOptions,
) -> Result<(), CliError> {
    use fuzzy_dsl::emit_c::{emit_system, Number};
    let model = load(path, opts)?;
    let systems: Vec<&System> = match system {
        Some(_) => vec![pick_system(&model, system)?],
        None => model.systems.iter().collect(),
    };
    let mut chosen: Vec<Number> = numbers
        .iter()
        .map(|n| match n {
            NumberArg::F64 => Number::F64,
            NumberArg::F32 => Number::F32,
            NumberArg::Q15 => Number::Q15,
            NumberArg::Q31 => Number::Q31,
        })
        .collect();
    if chosen.is_empty() {
        chosen.push(Number::F64);
    }
    chosen.dedup();
    // Everything is generated before anything is written: an error leaves no partial output.
    let mut files = Vec::new();
    for sys in systems {
        for &n in &chosen {
            files.push(emit_system(sys, n)?);
        }
    }
    std::fs::create_dir_all(out)?;
    for f in files {
        for (name, text) in [(&f.header_name, &f.header), (&f.source_name, &f.source)] {
            let p = out.join(name);
            std::fs::write(&p, text)?;
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}

/// `fz fmt`: format `files` in place (or stdin to stdout), or with `check` report the ones
/// that are not formatted. Exit 1 on a syntax error or, with `check`, an unformatted file.
fn fmt_files(files: &[PathBuf], check: bool) -> ExitCode {
    let stdin = [PathBuf::from("-")];
    let files = if files.is_empty() { &stdin[..] } else { files };
    let mut failed = false;
    for f in files {
        let name = if f.as_os_str() == "-" {
            "<stdin>".to_string()
        } else {
            f.display().to_string()
        };
        let text = if f.as_os_str() == "-" {
            let mut s = String::new();
            io::stdin().read_to_string(&mut s).map(|_| s)
        } else {
            std::fs::read_to_string(f)
        };
        let text = match text {
            Ok(t) => t,
            Err(source) => {
                eprintln!("{:?}", miette::Report::new(CliError::Read { path: name, source }));
                failed = true;
                continue;
            }
        };
        let formatted = match fuzzy_dsl::fmt::format_source(&name, &text) {
            Ok(t) => t,
            Err(d) => {
                let file = fuzzy_dsl::diagnostic::SourceFile::new(&name, &text);
                print_diagnostics(&Diagnostics::new(file, vec![d]));
                failed = true;
                continue;
            }
        };
        let written = if check {
            if formatted != text {
                print!("{}", fuzzy_dsl::fmt::diff(&name, &text, &formatted));
                failed = true;
            }
            Ok(())
        } else if f.as_os_str() == "-" {
            io::stdout().write_all(formatted.as_bytes())
        } else if formatted != text {
            std::fs::write(f, &formatted)
        } else {
            Ok(())
        };
        if let Err(e) = written {
            eprintln!("{:?}", miette::Report::new(CliError::Write(e)));
            failed = true;
        }
    }
    if failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
