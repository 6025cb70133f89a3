//! `recontour case`, `photo`, `run` and `audit`: the case store from the command line.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use recontour_app::{AppError, LibraryVehicle, ScenarioSource};
use recontour_store::{CaseFields, CaseFilter, CaseStatus, Store, StoreError};

use crate::{Failure, summary};

/// Where the store is and who is working.
#[derive(Args, Clone)]
pub struct StoreArgs {
    /// The case store file (default: recontour.sqlite in the platform's data folder for Recontour).
    #[arg(long, env = "RECONTOUR_DB", value_name = "FILE.sqlite", global = true)]
    pub db: Option<PathBuf>,
    /// Who is making the changes, as recorded in the audit log (default: the login name).
    #[arg(long, env = "RECONTOUR_ACTOR", global = true)]
    pub actor: Option<String>,
}

#[derive(Subcommand)]
pub enum CaseCommand {
    /// Create a case.
    New {
        /// The case number (unique in the store).
        number: String,
        #[command(flatten)]
        fields: FieldArgs,
    },
    /// List cases, newest change first (archived ones only with --all or --status archived).
    List {
        /// Only cases whose number, title, client, place, references or notes contain this.
        #[arg(long)]
        search: Option<String>,
        /// open, in_progress, closed or archived.
        #[arg(long)]
        status: Option<CaseStatus>,
        #[arg(long)]
        client: Option<String>,
        /// Accident dates from and to, YYYY-MM-DD.
        #[arg(long)]
        from: Option<String>,
        #[arg(long)]
        to: Option<String>,
        #[arg(long)]
        all: bool,
        #[arg(long)]
        json: bool,
    },
    /// Show a case with its vehicles, photos, scenarios, runs, reports and audit trail.
    Show {
        number: String,
        #[arg(long)]
        json: bool,
    },
    /// Change a case's facts (only the options given change).
    Edit {
        number: String,
        #[command(flatten)]
        fields: FieldEdits,
    },
    /// Add a library vehicle to a case.
    AddVehicle {
        number: String,
        /// The vehicle's label in the case (A, B, …).
        #[arg(long)]
        label: String,
        /// The library id (`recontour vehicles list`).
        #[arg(long)]
        library: String,
        /// Overrides for this case, as JSON (for example '{"mass_kg": 1350}').
        #[arg(long)]
        overrides: Option<String>,
        #[arg(long)]
        plate: Option<String>,
        #[arg(long)]
        vin: Option<String>,
        #[arg(long)]
        party: Option<String>,
    },
    /// Write one case with everything it references to an archive file.
    Export {
        number: String,
        #[arg(long, value_name = "FILE.rcase")]
        out: PathBuf,
    },
    /// Import a case archive (what this store already holds is recognised, not duplicated).
    Import { archive: PathBuf },
}

#[derive(Args)]
pub struct FieldArgs {
    #[arg(long)]
    pub title: String,
    #[arg(long, default_value = "open")]
    pub status: CaseStatus,
    #[arg(long, value_name = "YYYY-MM-DD")]
    pub accident_date: Option<String>,
    #[arg(long)]
    pub place: Option<String>,
    #[arg(long)]
    pub client: Option<String>,
    #[arg(long)]
    pub insurer_ref: Option<String>,
    #[arg(long)]
    pub court_ref: Option<String>,
    #[arg(long)]
    pub expert: Option<String>,
    #[arg(long, default_value = "")]
    pub notes: String,
}

#[derive(Args)]
pub struct FieldEdits {
    #[arg(long)]
    pub title: Option<String>,
    #[arg(long)]
    pub status: Option<CaseStatus>,
    #[arg(long, value_name = "YYYY-MM-DD")]
    pub accident_date: Option<String>,
    #[arg(long)]
    pub place: Option<String>,
    #[arg(long)]
    pub client: Option<String>,
    #[arg(long)]
    pub insurer_ref: Option<String>,
    #[arg(long)]
    pub court_ref: Option<String>,
    #[arg(long)]
    pub expert: Option<String>,
    #[arg(long)]
    pub notes: Option<String>,
}

#[derive(Subcommand)]
pub enum PhotoCommand {
    /// Import a photo (JPEG, PNG, TIFF, WebP) into a case.
    Add {
        case: String,
        file: PathBuf,
        #[arg(long, default_value = "")]
        caption: String,
        /// The label of the case vehicle it shows.
        #[arg(long)]
        vehicle: Option<String>,
        /// A tag (repeatable).
        #[arg(long)]
        tag: Vec<String>,
    },
}

#[derive(Subcommand)]
pub enum AuditCommand {
    /// Check the whole audit log's hash chain; exit code 1 and the first broken entry if it does not hold.
    Verify,
    /// Print the audit trail of a case, or of the whole store.
    List {
        case: Option<String>,
        #[arg(long)]
        json: bool,
    },
}

pub(crate) fn runtime() -> Result<tokio::runtime::Runtime, Failure> {
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| Failure::other(format!("error: cannot start: {e}")))
}

fn store_failure(e: StoreError) -> Failure {
    app_failure(AppError::from(e))
}

pub(crate) fn app_failure(e: AppError) -> Failure {
    match e {
        AppError::Input(lines) => {
            Failure::input(lines.iter().map(|l| format!("error: {l}")).collect::<Vec<_>>().join("\n"))
        }
        other => Failure::other(format!("error: {other}")),
    }
}

pub(crate) async fn open(a: &StoreArgs) -> Result<Store, Failure> {
    let path = match &a.db {
        Some(p) => p.clone(),
        None => Store::default_path().map_err(store_failure)?,
    };
    let actor = a
        .actor
        .clone()
        .or_else(|| std::env::var("USER").ok())
        .or_else(|| std::env::var("USERNAME").ok())
        .unwrap_or_else(|| "unknown".into());
    let (store, _) = Store::open(&path, &actor).await.map_err(store_failure)?;
    Ok(store)
}

fn json_out<T: serde::Serialize>(v: &T) -> Result<(), Failure> {
    let text = serde_json::to_string_pretty(v).map_err(|e| Failure::other(format!("error: cannot encode: {e}")))?;
    say!("{text}");
    Ok(())
}

pub fn case(c: CaseCommand, a: &StoreArgs) -> Result<(), Failure> {
    runtime()?.block_on(async {
        let store = open(a).await?;
        let r = case_cmd(&store, c).await;
        store.close().await;
        r
    })
}

async fn case_cmd(store: &Store, c: CaseCommand) -> Result<(), Failure> {
    match c {
        CaseCommand::New { number, fields: f } => {
            let fields = CaseFields {
                title: f.title,
                status: f.status,
                accident_date: f.accident_date,
                accident_place: f.place,
                client: f.client,
                insurer_ref: f.insurer_ref,
                court_ref: f.court_ref,
                expert: f.expert,
                notes: f.notes,
            };
            let case = store.create_case(&number, &fields).await.map_err(store_failure)?;
            say!("case {} created ({})", case.case_number, case.uuid);
        }
        CaseCommand::List { search, status, client, from, to, all, json } => {
            let filter = CaseFilter {
                search,
                status,
                include_archived: all,
                client,
                accident_from: from,
                accident_to: to,
                limit: None,
            };
            let rows = store.list_cases(&filter).await.map_err(store_failure)?;
            if json {
                return json_out(&rows);
            }
            say!(
                "{:<16} {:<11} {:<10} {:<20} {:>4} {:>4} {:>4}  title",
                "case",
                "status",
                "accident",
                "client",
                "veh",
                "pho",
                "runs"
            );
            for r in &rows {
                say!(
                    "{:<16} {:<11} {:<10} {:<20} {:>4} {:>4} {:>4}  {}",
                    r.case_number,
                    r.status,
                    r.accident_date.as_deref().unwrap_or("-"),
                    r.client.as_deref().unwrap_or("-"),
                    r.vehicles,
                    r.photos,
                    r.runs,
                    r.title
                );
            }
            say!("{} case(s)", rows.len());
        }
        CaseCommand::Show { number, json } => {
            let d = store.case_detail(&number).await.map_err(store_failure)?;
            if json {
                return json_out(&d);
            }
            let f = &d.case.fields;
            say!("case {} — {}", d.case.case_number, f.title);
            let opt = |o: &Option<String>| o.clone().unwrap_or_else(|| "-".into());
            say!("  status {} · accident {} at {}", f.status.as_str(), opt(&f.accident_date), opt(&f.accident_place));
            say!(
                "  client {} · insurer ref {} · court ref {} · expert {}",
                opt(&f.client),
                opt(&f.insurer_ref),
                opt(&f.court_ref),
                opt(&f.expert)
            );
            say!("  created {} · updated {} · {}", d.case.created_at, d.case.updated_at, d.case.uuid);
            if !f.notes.is_empty() {
                say!("  notes: {}", f.notes);
            }
            say!("vehicles ({}):", d.vehicles.len());
            for v in &d.vehicles {
                say!(
                    "  {} {} {} ({}) plate {} party {}{}",
                    v.label,
                    v.vehicle.make,
                    v.vehicle.model,
                    v.library_id.as_deref().unwrap_or("own vehicle"),
                    opt(&v.plate),
                    opt(&v.party),
                    if v.overrides.is_some() { " with overrides" } else { "" }
                );
            }
            say!("photos ({}):", d.photos.len());
            for p in &d.photos {
                say!(
                    "  {} {} {}×{} {} {}",
                    &p.sha256[..12],
                    p.original_name,
                    p.width_px,
                    p.height_px,
                    opt(&p.exif_time),
                    p.caption
                );
            }
            say!("scenarios ({}):", d.scenarios.len());
            for s in &d.scenarios {
                say!("  {} v{} {} {}", s.name, s.version, &s.sha256[..12], s.created_at);
            }
            say!("runs ({}):", d.runs.len());
            for r in &d.runs {
                say!(
                    "  {} {} of {} v{} engine {} result {} {:.0} ms",
                    r.created_at,
                    r.model,
                    r.scenario_name,
                    r.scenario_version,
                    r.engine_version,
                    &r.result_sha256[..12],
                    r.duration_ms
                );
            }
            say!("reports ({}):", d.reports.len());
            for r in &d.reports {
                say!("  {} {} {} bytes {}", r.created_at, r.title, r.size_bytes, &r.pdf_sha256[..12]);
            }
            say!("audit trail: {} entries (`recontour audit list {}`)", d.audit.len(), d.case.case_number);
        }
        CaseCommand::Edit { number, fields: e } => {
            let mut f = store.case(&number).await.map_err(store_failure)?.fields;
            let set = |o: Option<String>, t: &mut Option<String>| {
                if let Some(v) = o {
                    *t = if v.is_empty() { None } else { Some(v) };
                }
            };
            if let Some(t) = e.title {
                f.title = t;
            }
            if let Some(s) = e.status {
                f.status = s;
            }
            set(e.accident_date, &mut f.accident_date);
            set(e.place, &mut f.accident_place);
            set(e.client, &mut f.client);
            set(e.insurer_ref, &mut f.insurer_ref);
            set(e.court_ref, &mut f.court_ref);
            set(e.expert, &mut f.expert);
            if let Some(n) = e.notes {
                f.notes = n;
            }
            let c = store.update_case(&number, &f).await.map_err(store_failure)?;
            say!("case {} updated", c.case_number);
        }
        CaseCommand::AddVehicle { number, label, library, overrides, plate, vin, party } => {
            let overrides = overrides
                .map(|o| {
                    recontour_engine::json::parse(&o).map_err(|e| Failure::input(format!("error: --overrides: {e}")))
                })
                .transpose()?;
            let v = recontour_app::add_library_vehicle(
                store,
                &number,
                LibraryVehicle { label, library_id: library, overrides, plate, vin, party },
            )
            .await
            .map_err(app_failure)?;
            say!("vehicle {} ({} {}) added to case {number}", v.label, v.vehicle.make, v.vehicle.model);
        }
        CaseCommand::Export { number, out } => {
            let sha = store.export_case(&number, &out).await.map_err(store_failure)?;
            say!("case {number} written to {} (sha256 {sha})", out.display());
        }
        CaseCommand::Import { archive } => {
            let r = store.import_archive(&archive).await.map_err(store_failure)?;
            if !r.added_anything() {
                say!(
                    "case {}: this store already holds everything in {}; nothing imported",
                    r.case_number,
                    archive.display()
                );
            } else {
                say!(
                    "case {} {}: {} vehicle(s), {} photo(s), {} scenario version(s), {} run(s), {} report(s), {} audit entries",
                    r.case_number,
                    if r.new_case { "imported" } else { "completed" },
                    r.vehicles,
                    r.photos,
                    r.scenarios,
                    r.runs,
                    r.reports,
                    r.audit_entries
                );
            }
            for d in &r.differences {
                say!("note: kept this store's {d}");
            }
        }
    }
    Ok(())
}

pub fn photo(c: PhotoCommand, a: &StoreArgs) -> Result<(), Failure> {
    let PhotoCommand::Add { case, file, caption, vehicle, tag } = c;
    let bytes =
        std::fs::read(&file).map_err(|e| Failure::input(format!("error: {}: cannot read: {e}", file.display())))?;
    let name = file.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| file.display().to_string());
    runtime()?.block_on(async {
        let store = open(a).await?;
        let r = recontour_app::add_photo(&store, &case, &bytes, &name, &caption, vehicle.as_deref(), &tag).await;
        store.close().await;
        let r = r.map_err(app_failure)?;
        let p = &r.photo;
        if r.already_in_case {
            say!("{name}: already in case {case} (same bytes, sha256 {})", p.sha256);
        } else {
            say!(
                "{name}: {} {}×{} px{} imported into case {case} (sha256 {})",
                p.mime,
                p.width_px,
                p.height_px,
                p.exif_time.as_deref().map(|t| format!(", taken {t}")).unwrap_or_default(),
                p.sha256
            );
        }
        Ok(())
    })
}

/// `recontour run CASE SCENARIO`: SCENARIO is a scenario file, or the name of one of the case's
/// scenarios (`NAME` for the latest version, `NAME@3` for version 3).
/// SCENARIO as the case commands take it: the text of a file, or a stored NAME or NAME@VERSION.
pub(crate) fn scenario_source<'a>(scenario: &'a str, text: Option<&'a str>) -> Result<ScenarioSource<'a>, Failure> {
    Ok(match text {
        Some(t) => ScenarioSource::Text { text: t, file: scenario },
        None => {
            let (name, version) = match scenario.rsplit_once('@') {
                Some((n, v)) => (
                    n,
                    Some(v.parse::<i64>().map_err(|_| {
                        Failure::input(format!("error: {scenario}: the version after @ must be a number"))
                    })?),
                ),
                None => (scenario, None),
            };
            ScenarioSource::Stored { name, version }
        }
    })
}

pub fn run(case: &str, scenario: &str, a: &StoreArgs) -> Result<(), Failure> {
    let path = Path::new(scenario);
    let text = if path.is_file() { Some(crate::read(path)?) } else { None };
    runtime()?.block_on(async {
        let store = open(a).await?;
        let source = scenario_source(scenario, text.as_deref())?;
        let r = recontour_app::run_scenario_quiet(&store, case, source).await;
        store.close().await;
        let r = r.map_err(app_failure)?;
        say_raw!("{}", summary::render(&r.resolved, &r.result));
        say!(
            "run {} recorded in case {case} (scenario '{}' version {}{}, result sha256 {})",
            r.run.uuid,
            r.scenario.name,
            r.scenario.version,
            if r.new_version { ", saved now" } else { "" },
            r.run.result_sha256
        );
        Ok(())
    })
}

pub fn audit(c: AuditCommand, a: &StoreArgs) -> Result<(), Failure> {
    runtime()?.block_on(async {
        let store = open(a).await?;
        let r = match c {
            AuditCommand::Verify => match store.verify_audit().await {
                Ok(rep) => match &rep.problem {
                    None => {
                        say!("audit log intact: {} entries, head {}", rep.entries, rep.head_hash);
                        Ok(())
                    }
                    Some(p) => Err(Failure::other(format!(
                        "error: {}: audit log broken at entry {}: {}",
                        store.path().display(),
                        p.seq,
                        p.message
                    ))),
                },
                Err(e) => Err(store_failure(e)),
            },
            AuditCommand::List { case, json } => match store.audit(case.as_deref()).await {
                Ok(entries) if json => json_out(&entries),
                Ok(entries) => {
                    for e in &entries {
                        let src = if e.source == store.database_uuid() {
                            String::new()
                        } else {
                            format!(" [from {}]", e.source.chars().take(8).collect::<String>())
                        };
                        say!(
                            "{:>6} {} {:<12} {:<8} {:<16} {}{src}",
                            e.seq,
                            e.at,
                            e.actor,
                            e.action,
                            e.entity,
                            e.detail
                        );
                    }
                    Ok(())
                }
                Err(e) => Err(store_failure(e)),
            },
        };
        store.close().await;
        r
    })
}

/// `recontour report CASE --out REPORT.pdf`.
pub fn report(
    case: &str,
    out: &std::path::Path,
    run: Option<&str>,
    paper: &str,
    qualification: Option<String>,
    record: bool,
    a: &StoreArgs,
) -> Result<(), Failure> {
    let paper = recontour_report::Paper::parse(paper)
        .ok_or_else(|| Failure::input(format!("error: unknown paper '{paper}'")))?;
    runtime()?.block_on(async {
        let store = open(a).await?;
        // Built, staged beside its place, recorded, and only then moved there: a refused record
        // leaves no file, and a file that cannot be written is found before anything is recorded.
        let built = async {
            if record {
                store.case(case).await.map_err(store_failure)?.writable().map_err(store_failure)?;
            }
            let mut r = recontour_app::reports::build_report(&store, case, run, paper, qualification, false)
                .await
                .map_err(app_failure)?;
            let file = crate::stage(out, &r.pdf)?;
            if record {
                recontour_app::reports::record_built(&store, case, &mut r).await.map_err(app_failure)?;
            }
            file.publish()?;
            Ok::<_, Failure>(r)
        }
        .await;
        store.close().await;
        let r = built?;
        say!("{}: report {} of case {case}, {} bytes", out.display(), r.report_id, r.pdf.len());
        if let Some(rep) = &r.report {
            say!("recorded in the case as {} (sha256 {})", rep.uuid, rep.pdf_sha256);
        }
        Ok(())
    })
}
