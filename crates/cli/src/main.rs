//! `recontour`: the headless front end. Every command reads the project's JSON contracts and
//! reports bad input with the file, the JSON path and what was expected, exiting with code 2.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// mimalloc instead of glibc's malloc: the engine allocates small vectors every step (see the
/// workspace's `mimalloc` dependency).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// `println!` that ends the program quietly when standard output is closed (`recontour … | head`),
/// instead of panicking, and with an error when it cannot be written ([`stdout_failed`]).
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = writeln!(std::io::stdout(), $($t)*) {
            $crate::stdout_failed(e);
        }
    }};
}

/// `print!` with the same care as [`say!`].
macro_rules! say_raw {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = write!(std::io::stdout(), $($t)*) {
            $crate::stdout_failed(e);
        }
    }};
}

/// A reader that stopped reading (`| head`) ends the command quietly; any other failure to
/// write standard output (a full disk behind `> file`) is an error, not a success with nothing
/// written.
fn stdout_failed(e: std::io::Error) -> ! {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        std::process::exit(0);
    }
    eprintln!("error: cannot write to standard output: {e}");
    std::process::exit(1);
}

mod cases;
mod studies;
mod summary;

use studies::StudyArgs;
mod vehicles;

/// Vehicle accident reconstruction with a reduced-order impact model (RODM).
#[derive(Parser)]
#[command(name = "recontour", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate the impact of a `recontour-scenario/1` file and write a `recontour-result/1`.
    ///
    /// Prints a readable summary (vs, vf, delta-V, PDOF, Ed per vehicle, and the balances).
    /// Exit codes: 0 success, 2 invalid input (the message names the file and the JSON path),
    /// 1 any other failure (for example the output cannot be written).
    Simulate {
        /// The scenario (`recontour-scenario/1` JSON).
        scenario: PathBuf,
        /// Write the result JSON to this file (written whole or not at all).
        #[arg(long, value_name = "RESULT.json")]
        out: Option<PathBuf>,
        /// Include time histories and deformation frames in the result.
        #[arg(long)]
        history: bool,
        /// Run the scenario again at half the time step and report how far delta-V and the rest
        /// positions move (`solver.step_check`); warns when beyond 1 km/h, 0.5 m or 5 deg.
        #[arg(long)]
        check_step: bool,
        /// Print the result JSON on standard output instead of the summary.
        #[arg(long)]
        json: bool,
        /// A folder of the user's own vehicle files, besides the shipped library (repeatable).
        #[arg(long, value_name = "DIR")]
        library: Vec<PathBuf>,
    },
    /// Monte Carlo: run a scenario N times with uncertain inputs and report the spread.
    ///
    /// SPEC (`recontour-montecarlo/1`) gives scenario numbers, addressed by JSON Pointer, a
    /// uniform, normal or triangular distribution. Prints percentiles (5, 50, 95) of delta-V, vf,
    /// Ed and rest positions, and the fraction of samples within the measured rest positions and
    /// crush. With `--case`, SCENARIO may be a stored scenario (NAME or NAME@VERSION) and the
    /// study is recorded in the case. Exit codes: 0 success, 2 bad input, 1 other failures.
    Montecarlo {
        scenario: String,
        #[arg(long, value_name = "SPEC.json")]
        spec: PathBuf,
        /// Number of samples.
        #[arg(short = 'n', long = "samples", default_value_t = 1000,
              value_parser = clap::value_parser!(u64).range(1..=recontour_uncertainty::montecarlo::MAX_SAMPLES as u64))]
        n: u64,
        /// Seed of the random draws: the same seed gives the same result on any machine.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Write the `recontour-montecarlo-result/1` (with every sample) to this file.
        #[arg(long, value_name = "RESULT.json")]
        out: Option<PathBuf>,
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        study: StudyArgs,
    },
    /// Backward reconstruction: the unknowns (e.g. pre-impact speeds) that best reproduce the
    /// measured rest positions, crush and EDR delta-V.
    ///
    /// UNKNOWNS (`recontour-fit/1`) lists the unknowns with bounds and starting guesses, and
    /// optionally the measurements with their sds and the inputs whose influence to report.
    Fit {
        scenario: String,
        #[arg(long, value_name = "UNKNOWNS.json")]
        unknowns: PathBuf,
        /// Write the `recontour-fit-result/1` to this file.
        #[arg(long, value_name = "RESULT.json")]
        out: Option<PathBuf>,
        /// Write the fitted scenario (a `recontour-scenario/1`) to this file.
        #[arg(long, value_name = "SCENARIO.json")]
        scenario_out: Option<PathBuf>,
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        study: StudyArgs,
    },
    /// Browse the vehicle library: `vehicles list`, `vehicles show ID`.
    Vehicles {
        #[command(subcommand)]
        command: vehicles::VehiclesCommand,
    },
    /// Read a vehicle's outline from a DXF drawing and write a complete `recontour-vehicle/1`.
    ///
    /// The data a drawing does not carry (mass, wheelbase, tracks, CG position...) come from
    /// `--template` and/or the value options; each given value may have its source
    /// (`--source mass_kg="..."`). Nothing is written unless the import succeeds. Exit codes: 0
    /// success, 2 bad input (the message names the file and the place), 1 other failures.
    ImportDxf(Box<vehicles::ImportDxf>),
    /// Write a vehicle's outline (library id or vehicle file) as a DXF drawing in millimetres.
    ExportDxf {
        /// A library id or a `recontour-vehicle/1` file.
        vehicle: String,
        #[arg(long, value_name = "FILE.dxf")]
        out: PathBuf,
        /// A folder of the user's own vehicle files (repeatable).
        #[arg(long, value_name = "DIR")]
        library: Vec<PathBuf>,
    },
    /// Manage cases in the case store: new, list, show, edit, add-vehicle, export, import.
    ///
    /// The store is one SQLite file (`--db`, or RECONTOUR_DB, or the platform's data folder).
    /// Every change is recorded in the store's hash-chained audit log.
    Case {
        #[command(subcommand)]
        command: cases::CaseCommand,
        #[command(flatten)]
        store: cases::StoreArgs,
    },
    /// Import site photos into a case: `photo add CASE FILE`.
    Photo {
        #[command(subcommand)]
        command: cases::PhotoCommand,
        #[command(flatten)]
        store: cases::StoreArgs,
    },
    /// Simulate a scenario of a case and record the run (the exact scenario, engine, result).
    ///
    /// SCENARIO is a scenario file (saved as a new version of its name when it changed) or the
    /// name of a stored scenario (NAME or NAME@VERSION).
    Run {
        case: String,
        scenario: String,
        #[command(flatten)]
        store: cases::StoreArgs,
    },
    /// Build the court-ready PDF report of a case's run and record it in the case.
    ///
    /// The run is the case's latest RODM run unless `--run` names one. The scenario and result
    /// are attached to the PDF; `recontour verify` checks them later.
    Report {
        case: String,
        #[arg(long, value_name = "REPORT.pdf")]
        out: PathBuf,
        /// The run to report (its UUID).
        #[arg(long, value_name = "UUID")]
        run: Option<String>,
        /// Paper size: a4 or letter.
        #[arg(long, default_value = "a4", value_parser = ["a4", "letter"])]
        paper: String,
        /// The expert's qualification, as it should stand on the cover.
        #[arg(long, value_name = "TEXT")]
        qualification: Option<String>,
        /// Write the PDF without recording it in the case.
        #[arg(long)]
        no_record: bool,
        #[command(flatten)]
        store: cases::StoreArgs,
    },
    /// Check a report: re-run its attached scenario with this engine and compare the result with
    /// the attached one, and the attachments with the hashes printed in it.
    ///
    /// Exit codes: 0 every check passed, 1 a check failed (each is listed with what differs),
    /// 2 the file is not a readable Recontour report.
    Verify {
        report: PathBuf,
        /// Print the checks as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Check or print the store's audit log: `audit verify`, `audit list [CASE]`.
    Audit {
        #[command(subcommand)]
        command: cases::AuditCommand,
        #[command(flatten)]
        store: cases::StoreArgs,
    },
    /// Solve an impact with the impulse–momentum model (Kudlich–Slibar), forward or backward.
    ///
    /// Reads `recontour-impulse/1` (docs/companion-models.md): two vehicles, the point of impact,
    /// the contact plane, restitution and friction. With a `backward` section it finds the
    /// pre-impact speeds from the post-impact motion. Exit codes as for `simulate`.
    Impulse {
        input: PathBuf,
        #[arg(long, value_name = "RESULT.json")]
        out: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// Overlay a run's contours on a photo: a true-scale top view and the photo itself.
    ///
    /// POINTS.json (`recontour-photo-points/1`, docs/photos.md) gives four or more points clicked
    /// on the upright photo with their coordinates on the vehicle frame or the ground, the top
    /// view's resolution, the contour opacity and optionally the measured crush. Prints each
    /// point's reprojection error and, with a measured crush, the comparison per station. The
    /// PNGs carry their inputs and findings as a text chunk. Exit codes as for `simulate`.
    Overlay {
        /// The photo (JPEG, PNG, TIFF or WebP); its EXIF orientation is applied first.
        photo: PathBuf,
        #[arg(long, value_name = "POINTS.json")]
        points: PathBuf,
        /// A `recontour-result/1` file (from `simulate`).
        #[arg(long, value_name = "RESULT.json")]
        result: PathBuf,
        /// The id of the vehicle in the result whose contours are drawn.
        #[arg(long, value_name = "ID")]
        vehicle: String,
        /// The top view with the contours (PNG).
        #[arg(long, value_name = "OVERLAY.png")]
        out: PathBuf,
        /// Also write the photo with the contours projected back onto it (PNG).
        #[arg(long, value_name = "PHOTO.png")]
        photo_out: Option<PathBuf>,
        /// Also write the overlay record (fit, errors, crush comparison) as JSON.
        #[arg(long, value_name = "RECORD.json")]
        record: Option<PathBuf>,
    },
    /// CRASH3 crush energy, EES and delta-V from measured crush profiles.
    ///
    /// Reads `recontour-crush/1` (docs/companion-models.md): per vehicle mass, Campbell A and B,
    /// crush width and 2, 4 or 6 crush depths, and the PDOF. Exit codes as for `simulate`.
    Crush {
        input: PathBuf,
        #[arg(long, value_name = "RESULT.json")]
        out: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
}

/// A failure with the exit code it maps to.
pub(crate) struct Failure {
    code: u8,
    message: String,
}

impl Failure {
    pub(crate) fn input(message: String) -> Failure {
        Failure { code: 2, message }
    }
    pub(crate) fn other(message: String) -> Failure {
        Failure { code: 1, message }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Err(f) = check_outputs(&cli.command) {
        eprintln!("{}", f.message);
        return ExitCode::from(f.code);
    }
    let r = match cli.command {
        Command::Simulate { scenario, out, history, check_step, json, library } => {
            simulate(&scenario, out.as_deref(), RunChoices { history, check_step }, json, &library)
        }
        Command::Montecarlo { scenario, spec, n, seed, out, json, study } => {
            studies::montecarlo(&scenario, &spec, n as usize, seed, out.as_deref(), json, &study)
        }
        Command::Fit { scenario, unknowns, out, scenario_out, json, study } => {
            studies::fit(&scenario, &unknowns, out.as_deref(), scenario_out.as_deref(), json, &study)
        }
        Command::Vehicles { command } => vehicles::run(command),
        Command::Case { command, store } => cases::case(command, &store),
        Command::Photo { command, store } => cases::photo(command, &store),
        Command::Run { case, scenario, store } => cases::run(&case, &scenario, &store),
        Command::Audit { command, store } => cases::audit(command, &store),
        Command::Report { case, out, run, paper, qualification, no_record, store } => {
            cases::report(&case, &out, run.as_deref(), &paper, qualification, !no_record, &store)
        }
        Command::Verify { report, json } => verify(&report, json),
        Command::ImportDxf(args) => vehicles::import_dxf(&args),
        Command::ExportDxf { vehicle, out, library } => vehicles::export_dxf(&vehicle, &out, &library),
        Command::Impulse { input, out, json } => companion(&input, out.as_deref(), json, |t| {
            let i: recontour_engine::impulse::ImpulseInput = recontour_engine::json::parse(t).map_err(|e| vec![e])?;
            recontour_engine::impulse::solve(&i).map(|r| {
                let text = summary::impulse(&i, &r);
                (serde_json::to_value(&r), text)
            })
        }),
        Command::Overlay { photo, points, result, vehicle, out, photo_out, record } => {
            overlay(&photo, &points, &result, &vehicle, &out, photo_out.as_deref(), record.as_deref())
        }
        Command::Crush { input, out, json } => companion(&input, out.as_deref(), json, |t| {
            let i: recontour_engine::crush::CrushInput = recontour_engine::json::parse(t).map_err(|e| vec![e])?;
            recontour_engine::crush::solve(&i).map(|r| {
                let text = summary::crush(&r);
                (serde_json::to_value(&r), text)
            })
        }),
    };
    // What is still buffered is written now, where its failure can still be reported.
    if let Err(e) = std::io::Write::flush(&mut std::io::stdout()) {
        stdout_failed(e);
    }
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("{}", f.message);
            ExitCode::from(f.code)
        }
    }
}

fn overlay(
    photo: &Path,
    points: &Path,
    result: &Path,
    vehicle: &str,
    out: &Path,
    photo_out: Option<&Path>,
    record: Option<&Path>,
) -> Result<(), Failure> {
    let bytes =
        std::fs::read(photo).map_err(|e| Failure::input(format!("error: {}: cannot read: {e}", photo.display())))?;
    let spec = recontour_photo::overlay::parse_spec(&read(points)?, &points.display().to_string())
        .map_err(|e| Failure::input(format!("error: {e}")))?;
    let rtext = read(result)?;
    let r: recontour_engine::SimResult =
        recontour_engine::json::parse(&rtext).map_err(|e| input_errors(result, &[e]))?;
    let name = photo.file_name().map_or_else(|| photo.display().to_string(), |n| n.to_string_lossy().into_owned());
    let title = format!("Vehicle {vehicle} of {} on {name}", result.display());
    let o = recontour_app::photos::overlay(
        &bytes,
        &photo.display().to_string(),
        &spec,
        &r,
        &recontour_store::sha256_hex(rtext.as_bytes()),
        vehicle,
        &title,
    )
    .map_err(|e| Failure::input(format!("error: {e}")))?;
    write_atomic(out, &o.rectified_png())?;
    if let Some(p) = photo_out {
        write_atomic(p, &o.photo_png())?;
    }
    if let Some(p) = record {
        let json = serde_json::to_string_pretty(&o.record).map_err(|e| Failure::other(format!("error: {e}")))?;
        write_atomic(p, json.as_bytes())?;
    }
    say_raw!("{}", summary::overlay(&o.record));
    say!("top view: {} ({} × {} px)", out.display(), o.rectified.width(), o.rectified.height());
    Ok(())
}

fn verify(path: &Path, json: bool) -> Result<(), Failure> {
    let bytes =
        std::fs::read(path).map_err(|e| Failure::input(format!("error: {}: cannot read: {e}", path.display())))?;
    let v = recontour_report::verify::verify(&bytes)
        .map_err(|e| Failure::input(format!("error: {}: {e}", path.display())))?;
    if json {
        say!("{}", serde_json::to_string_pretty(&v).map_err(|e| Failure::other(e.to_string()))?);
    } else {
        say!("report {} of case {}, run {}", v.manifest.report_id, v.manifest.case_number, v.manifest.run_uuid);
        for c in &v.checks {
            say!("{} {}: {}", if c.ok { "ok  " } else { "FAIL" }, c.name, c.detail);
        }
    }
    if v.ok() {
        say!("{}: verified", path.display());
        Ok(())
    } else {
        Err(Failure::other(format!("error: {}: the report does not verify", path.display())))
    }
}

/// A text file; a UTF-8 byte order mark, which Windows editors write at the start of JSON files,
/// is not part of the text (serde_json read it as an unexpected value at line 1, column 1).
pub(crate) fn read(path: &Path) -> Result<String, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::input(format!("error: {}: cannot read: {e}", path.display())))?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

/// The files a command writes and the files it reads, so that where its outputs go is checked
/// before it computes: a report or study is recorded in the case before its file is written,
/// and a run can take minutes.
fn files(c: &Command) -> (Vec<&Path>, Vec<&Path>) {
    match c {
        Command::Simulate { scenario, out, .. } => (out.iter().map(|p| p.as_path()).collect(), vec![scenario]),
        Command::Montecarlo { scenario, spec, out, study, .. } => (
            out.iter().map(|p| p.as_path()).collect(),
            [Path::new(scenario), spec].into_iter().chain(study.store_file()).collect(),
        ),
        Command::Fit { scenario, unknowns, out, scenario_out, study, .. } => (
            out.iter().chain(scenario_out).map(|p| p.as_path()).collect(),
            [Path::new(scenario), unknowns].into_iter().chain(study.store_file()).collect(),
        ),
        Command::Report { out, store, .. } => (vec![out], store_file(store).into_iter().collect()),
        Command::ExportDxf { vehicle, out, .. } => (vec![out], vec![Path::new(vehicle)]),
        Command::ImportDxf(a) => (vec![&a.out], vec![&a.dxf]),
        Command::Impulse { input, out, .. } | Command::Crush { input, out, .. } => {
            (out.iter().map(|p| p.as_path()).collect(), vec![input])
        }
        Command::Overlay { photo, points, result, out, photo_out, record, .. } => (
            std::iter::once(out).chain(photo_out).chain(record).map(|p| p.as_path()).collect(),
            vec![photo, points, result],
        ),
        _ => (vec![], vec![]),
    }
}

/// The case store file a command opens, when it names one (`--db` or `RECONTOUR_DB`); the
/// platform's default file lies in the app's data folder, where no `--out` goes by accident.
pub(crate) fn store_file(a: &cases::StoreArgs) -> Option<&Path> {
    a.db.as_deref()
}

/// Each output must go into a folder that exists, not onto a folder, and not over one of the
/// command's inputs or another of its outputs.
fn check_outputs(c: &Command) -> Result<(), Failure> {
    let (outs, ins) = files(c);
    let same = |a: &Path, b: &Path| match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    };
    for (k, out) in outs.iter().enumerate() {
        let bad = |why: String| Err(Failure::input(format!("error: {}: {why}", out.display())));
        if out.is_dir() {
            return bad("is a folder; give a file name".into());
        }
        let dir = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        if !dir.is_dir() {
            return bad(format!("cannot be written: the folder {} does not exist", dir.display()));
        }
        if let Some(i) = ins.iter().find(|i| same(out, i)) {
            return bad(format!("would overwrite the input {}; give another file name", i.display()));
        }
        if outs[..k].iter().any(|o| same(out, o)) {
            return bad("is given for two outputs".into());
        }
    }
    Ok(())
}

/// Writes through a temporary file in the same folder, so a reader never sees half a file.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    stage(path, bytes)?.publish()
}

/// A file written beside its place and not yet moved there: what is staged is published, or
/// removed when dropped. A report is staged, recorded in its case, then published, so that a
/// refused record leaves no file and a failed write no record.
pub(crate) struct Staged {
    tmp: PathBuf,
    path: PathBuf,
}

pub(crate) fn stage(path: &Path, bytes: &[u8]) -> Result<Staged, Failure> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    let staged = Staged { tmp: dir.join(format!(".{name}.tmp-{}", std::process::id())), path: path.to_path_buf() };
    std::fs::write(&staged.tmp, bytes).map_err(|e| staged.failure(e))?;
    Ok(staged)
}

impl Staged {
    pub(crate) fn publish(self) -> Result<(), Failure> {
        std::fs::rename(&self.tmp, &self.path).map_err(|e| self.failure(e))
    }
    fn failure(&self, e: std::io::Error) -> Failure {
        Failure::other(format!("error: {}: cannot write: {e}", self.path.display()))
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        // Gone already once published.
        let _ = std::fs::remove_file(&self.tmp);
    }
}

pub(crate) fn input_errors(path: &Path, errors: &[recontour_engine::InputError]) -> Failure {
    let lines: Vec<String> = errors.iter().map(|e| format!("error: {}: {e}", path.display())).collect();
    Failure::input(lines.join("\n"))
}

type Solved = (serde_json::Result<serde_json::Value>, String);

/// The companion models share one shape: read, solve, write the result, print a summary.
fn companion(
    path: &Path,
    out: Option<&Path>,
    json: bool,
    run: impl FnOnce(&str) -> Result<Solved, Vec<recontour_engine::InputError>>,
) -> Result<(), Failure> {
    let text = read(path)?;
    let (value, summary) = run(&text).map_err(|e| input_errors(path, &e))?;
    let value = value.map_err(|e| Failure::other(format!("error: cannot encode the result: {e}")))?;
    emit(&value, out, json, &summary, false)
}

/// Writes a result to `out` (whole or not at all), then prints it as JSON or its summary.
pub(crate) fn emit<T: serde::Serialize>(
    value: &T,
    out: Option<&Path>,
    json: bool,
    summary: &str,
    say_written: bool,
) -> Result<(), Failure> {
    let bytes = serde_json::to_vec_pretty(value)
        .map_err(|e| Failure::other(format!("error: cannot encode the result: {e}")))?;
    if let Some(out) = out {
        write_atomic(out, &bytes)?;
    }
    if json {
        say!("{}", String::from_utf8_lossy(&bytes));
    } else {
        say_raw!("{summary}");
        if let (true, Some(out)) = (say_written, out) {
            say!("result written to {}", out.display());
        }
    }
    Ok(())
}

/// What `simulate` adds to the scenario's own choices.
struct RunChoices {
    history: bool,
    check_step: bool,
}

fn simulate(
    path: &Path,
    out: Option<&Path>,
    choices: RunChoices,
    json: bool,
    library: &[PathBuf],
) -> Result<(), Failure> {
    let text = read(path)?;
    let scenario = recontour_engine::json::parse_scenario(&text).map_err(|e| input_errors(path, &e))?;
    let mut scenario = vehicles::library(library)?.resolve(&scenario).map_err(|e| input_errors(path, &e))?;
    if choices.check_step {
        scenario.solver.get_or_insert_with(Default::default).step_check = Some(true);
    }
    let opts = recontour_engine::RunOptions { history: choices.history };
    let result =
        recontour_engine::simulate(&scenario, &opts, &mut recontour_engine::NoObserver).map_err(|e| match e {
            recontour_engine::SimError::Input(errs) => input_errors(path, &errs),
            other => Failure::other(format!("error: {}: {other}", path.display())),
        })?;
    emit(&result, out, json, &summary::render(&scenario, &result), true)
}
