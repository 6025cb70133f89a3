//! # recontour-store
//!
//! The case store: one SQLite file holding an expert's cases and everything used in them —
//! vehicles (snapshots with their overrides), site photos (bytes keyed by SHA-256), scenario
//! versions, runs (the exact scenario simulated, the engine version, the result), reports (the PDF
//! bytes) — the vehicle library, and an append-only, hash-chained audit log of every change.
//!
//! Guarantees, and how they are kept:
//! - **Nothing is lost or silently altered.** Every change is one `BEGIN IMMEDIATE` transaction
//!   that also appends its audit entry; recorded things (scenario versions, runs, reports, stored
//!   bytes, audit entries) are immutable, enforced by triggers; stored bytes are checked against
//!   their hash on every read ([`StoreError::Tampered`]); the audit chain is verified by
//!   [`Store::verify_audit`], which names the first entry that does not hold.
//! - **Concurrent writers wait, they do not fail**: WAL journal, a 30 s busy timeout, and write
//!   transactions that take the write lock when they begin (so no transaction has to upgrade a read
//!   lock, which SQLite cannot wait for).
//! - **Opening is safe**: a file that is not SQLite, an SQLite file of another program, and a store
//!   written by a newer Recontour are refused with a message saying which; before migrations run
//!   on a store that holds data, a consistent copy is written beside it.
//! - **Archives travel whole**: [`Store::export_case`] writes one file with everything a case
//!   references; [`Store::import_archive`] checks it completely before writing anything, imports it
//!   in one transaction, and recognises what it already holds.

mod archive;
mod audit;
mod cases;
mod content;
mod library;
mod types;

use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use sqlx::sqlite::{SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteSynchronous};
use sqlx::{Row, SqliteConnection};

pub use archive::{ARCHIVE_FORMAT, ImportReport};
pub use audit::{AuditProblem, AuditReport};
pub use library::{LibraryRow, LibrarySync};
pub use types::*;

/// The migrations in `migrations/`, embedded at build time.
static MIGRATOR: sqlx::migrate::Migrator = sqlx::migrate!("../../migrations");

/// The application identifier, as the desktop app's: the store lives in
/// `<platform data folder>/org.recontour.desktop/recontour.sqlite`.
pub const APP_IDENTIFIER: &str = "org.recontour.desktop";

/// Why the store could not do what was asked. Messages name the file, the case or the record.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{path}: {message}")]
    Open { path: String, message: String },
    #[error(
        "{path}: this case store was written by a newer Recontour (schema version {found}; this program knows versions \
         up to {known}); open it with a newer Recontour"
    )]
    Newer { path: String, found: i64, known: i64 },
    #[error("no case numbered '{0}'")]
    NoCase(String),
    #[error("{what} '{id}' not found in case '{case}'")]
    NotFound { case: String, what: &'static str, id: String },
    #[error("a case numbered '{0}' already exists")]
    DuplicateCase(String),
    #[error(
        "case '{0}' is archived, and archived cases are read-only: reopen it first (its page's Reopen, or `recontour \
         case edit {0} --status open`)"
    )]
    Archived(String),
    #[error("{0}")]
    Invalid(String),
    #[error("{what} {sha256}: the stored bytes do not match their SHA-256: they were altered behind the store's back")]
    Tampered { what: &'static str, sha256: String },
    #[error("{file}: {message}; nothing was imported")]
    Archive { file: String, message: String },
    #[error("{0}")]
    Io(String),
    #[error("database error: {0}")]
    Db(#[from] sqlx::Error),
}

pub type Result<T> = std::result::Result<T, StoreError>;

/// WAL pages (4 KiB each) at which a commit copies the WAL into the database file itself; see
/// [`Store::commit`].
const WAL_BOUND_PAGES: &str = "10000";

/// An open case store.
#[derive(Clone, Debug)]
pub struct Store {
    pool: SqlitePool,
    path: PathBuf,
    actor: String,
    database_uuid: String,
    /// Whether a background checkpoint is waiting to run (see [`Store::commit`]).
    checkpoint_pending: Arc<AtomicBool>,
}

/// What opening did.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct OpenReport {
    pub created: bool,
    /// Schema versions applied by this open.
    pub migrated_from: Option<i64>,
    pub schema_version: i64,
    /// The copy written before migrating, if any.
    pub backup: Option<PathBuf>,
    pub library: LibrarySync,
}

/// The schema version this build creates and understands.
pub fn schema_version() -> i64 {
    MIGRATOR.iter().map(|m| m.version).max().unwrap_or(0)
}

fn now() -> String {
    let t = time::OffsetDateTime::now_utc();
    t.format(&time::format_description::well_known::Rfc3339).unwrap_or_else(|_| t.unix_timestamp().to_string())
}

fn new_uuid() -> String {
    uuid::Uuid::new_v4().to_string()
}

/// Lower-case hex SHA-256, as every hash in the store and in the result contract is written.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    hex::encode(sha2::Sha256::digest(bytes))
}

impl Store {
    /// The default store file: `recontour.sqlite` in the platform's data folder for this app
    /// (on Linux `$XDG_DATA_HOME/org.recontour.desktop`, as the desktop app's Tauri data folder).
    pub fn default_path() -> Result<PathBuf> {
        let base = directories::BaseDirs::new()
            .ok_or_else(|| StoreError::Io("cannot find the home folder to put the case store in".into()))?;
        Ok(base.data_dir().join(APP_IDENTIFIER).join("recontour.sqlite"))
    }

    /// Opens (creating if needed) the store at `path`, migrating it to this build's schema and
    /// bringing its copy of the shipped vehicle library up to date. `actor` is recorded as the
    /// author of every change made through this handle.
    pub async fn open(path: &Path, actor: &str) -> Result<(Store, OpenReport)> {
        let shown = path.display().to_string();
        let open_err = |m: String| StoreError::Open { path: shown.clone(), message: m };
        let existed = path.is_file() && std::fs::metadata(path).map(|m| m.len() > 0).unwrap_or(false);
        if existed {
            let mut head = [0u8; 16];
            use std::io::Read;
            let n = std::fs::File::open(path)
                .and_then(|mut f| f.read(&mut head))
                .map_err(|e| open_err(format!("cannot read: {e}")))?;
            if n < 16 || &head != b"SQLite format 3\0" {
                return Err(open_err("not a Recontour case store: the file is not an SQLite database".into()));
            }
        } else if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| open_err(format!("cannot create the folder: {e}")))?;
        }
        if existed {
            // Look before touching: switching to WAL rewrites the header of any SQLite file, so a
            // foreign or newer file is inspected read-only first and refused unchanged.
            let look = SqliteConnectOptions::from_str("sqlite://")
                .map_err(|e| open_err(e.to_string()))?
                .filename(path)
                .read_only(true);
            let mut conn =
                sqlx::ConnectOptions::connect(&look).await.map_err(|e| open_err(format!("cannot open: {e}")))?;
            let tables: Vec<String> =
                sqlx::query_scalar("SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%'")
                    .fetch_all(&mut conn)
                    .await
                    .map_err(|e| open_err(format!("not a readable SQLite database: {e}")))?;
            check_ours(&mut conn, &tables, &shown).await?;
            sqlx::Connection::close(conn).await.map_err(|e| open_err(e.to_string()))?;
        }
        let options = SqliteConnectOptions::from_str("sqlite://")
            .map_err(|e| open_err(e.to_string()))?
            .filename(path)
            .create_if_missing(true)
            .journal_mode(SqliteJournalMode::Wal)
            .synchronous(SqliteSynchronous::Full)
            .foreign_keys(true)
            // Checkpoints run after the commit, in the background (see `Store::commit`); SQLite's
            // own, at commit, only bounds the WAL when commits come faster than they copy.
            .pragma("wal_autocheckpoint", WAL_BOUND_PAGES)
            .busy_timeout(Duration::from_secs(30));
        let pool = SqlitePoolOptions::new()
            .max_connections(4)
            .acquire_timeout(Duration::from_secs(60))
            .connect_with(options)
            .await
            .map_err(|e| open_err(format!("cannot open: {e}")))?;
        let mut report = OpenReport { created: !existed, schema_version: schema_version(), ..OpenReport::default() };
        let tables: Vec<String> =
            sqlx::query_scalar("SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%'")
                .fetch_all(&pool)
                .await
                .map_err(|e| open_err(format!("cannot read: {e}")))?;
        let applied = check_ours(&mut *pool.acquire().await?, &tables, &shown).await?;
        let pending = MIGRATOR.iter().any(|m| !applied.contains(&m.version));
        if pending && !applied.is_empty() {
            let from = applied.iter().max().copied().unwrap_or(0);
            let stamp = now().replace([':', '-'], "");
            let name = format!(
                "{}.before-v{}-{stamp}.sqlite",
                path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "store".into()),
                from + 1
            );
            let backup = path.with_file_name(name);
            sqlx::query("VACUUM INTO ?")
                .bind(backup.display().to_string())
                .execute(&pool)
                .await
                .map_err(|e| open_err(format!("cannot write the backup before migrating: {e}")))?;
            report.backup = Some(backup);
            report.migrated_from = Some(from);
        }
        MIGRATOR.run(&pool).await.map_err(|e| open_err(format!("cannot migrate: {e}")))?;
        let mut store = Store {
            pool,
            path: path.to_path_buf(),
            actor: actor.to_string(),
            database_uuid: String::new(),
            checkpoint_pending: Arc::new(AtomicBool::new(false)),
        };
        store.database_uuid = store.init_meta().await?;
        report.library = store.sync_shipped_library().await?;
        Ok((store, report))
    }

    /// Records this database's identity (once) and the version of the program that last opened it.
    async fn init_meta(&self) -> Result<String> {
        let mut tx = self.begin().await?;
        sqlx::query("INSERT OR IGNORE INTO meta (key, value) VALUES ('database_uuid', ?), ('created_at', ?)")
            .bind(new_uuid())
            .bind(now())
            .execute(&mut *tx)
            .await?;
        sqlx::query("INSERT INTO meta (key, value) VALUES ('app_version', ?) ON CONFLICT (key) DO UPDATE SET value = excluded.value")
            .bind(env!("CARGO_PKG_VERSION"))
            .execute(&mut *tx)
            .await?;
        let id: String =
            sqlx::query_scalar("SELECT value FROM meta WHERE key = 'database_uuid'").fetch_one(&mut *tx).await?;
        self.commit(tx).await?;
        Ok(id)
    }

    /// A write transaction that holds the write lock from its start.
    async fn begin(&self) -> Result<sqlx::Transaction<'static, sqlx::Sqlite>> {
        Ok(self.pool.begin_with("BEGIN IMMEDIATE").await?)
    }

    /// Commits a write transaction of [`Store::begin`]'s, then copies the WAL into the database
    /// file in the background.
    ///
    /// SQLite's automatic checkpoint runs in the commit that finds 1,000 pages or more in the WAL
    /// (by default): it copies them and syncs the database file before the commit returns, and a
    /// 6 MB photo always crosses that line. That checkpoint was about 40 of an import's 80 ms
    /// here (measured with Python's sqlite3 and the same settings). The commit is durable once the
    /// WAL is synced (synchronous FULL), so the copy can wait: SQLite's WAL page suggests running
    /// checkpoints in a separate thread. Here a passive one (it blocks neither readers nor
    /// writers) follows every commit, at most one waiting however many commits come in.
    ///
    /// The WAL starts again from its beginning only when a write begins after everything in it
    /// has been copied, and back-to-back commits race their checkpoints: 10,000 cases created in
    /// a loop left a 380 MB WAL on disk, in which every read looks its pages up. So the automatic
    /// checkpoint stays, at [`WAL_BOUND_PAGES`] (40 MB, more than a photo), and is cheap when it
    /// comes, since the background copies have done most of its work.
    /// The last connection to close copies whatever is left; a crash before that loses nothing
    /// (the next open reads the WAL).
    async fn commit(&self, tx: sqlx::Transaction<'static, sqlx::Sqlite>) -> Result<()> {
        tx.commit().await?;
        if !self.checkpoint_pending.swap(true, Ordering::AcqRel) {
            let (pool, pending) = (self.pool.clone(), self.checkpoint_pending.clone());
            tokio::spawn(async move {
                // Cleared before it runs: a commit from now on asks for another.
                pending.store(false, Ordering::Release);
                // A checkpoint that cannot run now (the pool closing) is the close's to do.
                let _ = sqlx::query("PRAGMA wal_checkpoint(PASSIVE)").execute(&pool).await;
            });
        }
        Ok(())
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// This database's identity, carried by the archives it writes.
    pub fn database_uuid(&self) -> &str {
        &self.database_uuid
    }

    pub fn actor(&self) -> &str {
        &self.actor
    }

    /// Closes the connections (pending writes are already committed).
    pub async fn close(self) {
        self.pool.close().await;
    }

    /// `PRAGMA integrity_check`: `ok`, or SQLite's list of problems.
    pub async fn integrity_check(&self) -> Result<String> {
        let rows = sqlx::query("PRAGMA integrity_check").fetch_all(&self.pool).await?;
        let lines: Vec<String> = rows.iter().filter_map(|r| r.try_get::<String, _>(0).ok()).collect();
        Ok(lines.join("\n"))
    }

    /// The schema as SQLite holds it (every table, index and trigger), for comparing stores.
    pub async fn schema_dump(&self) -> Result<String> {
        let rows: Vec<(String, String, String)> = sqlx::query_as(
            "SELECT type, name, sql FROM sqlite_master WHERE sql IS NOT NULL AND name NOT LIKE 'sqlite_%' \
             AND name != '_sqlx_migrations' ORDER BY type, name",
        )
        .fetch_all(&self.pool)
        .await?;
        Ok(rows.into_iter().map(|(t, n, s)| format!("-- {t} {n}\n{s};\n")).collect())
    }
}

/// The schema versions applied to a file, after making sure it is ours and not newer than this
/// build: an SQLite file with tables but no migration history belongs to another program.
async fn check_ours(conn: &mut SqliteConnection, tables: &[String], path: &str) -> Result<Vec<i64>> {
    let applied: Vec<i64> = if tables.iter().any(|t| t == "_sqlx_migrations") {
        let rows: Vec<(i64, Vec<u8>)> =
            sqlx::query_as("SELECT version, checksum FROM _sqlx_migrations WHERE success = 1 ORDER BY version")
                .fetch_all(&mut *conn)
                .await?;
        // Another program that uses sqlx has a migration history too: ours starts with our first
        // migration, as this build has it (a migration never changes once shipped). Without this
        // check a foreign file was reported as written by a newer Recontour, or switched to WAL
        // and backed up before sqlx failed on it.
        let first = MIGRATOR.iter().min_by_key(|m| m.version);
        let empty = rows.is_empty() && tables.iter().all(|t| t == "_sqlx_migrations");
        let ours = empty
            || first.is_some_and(|m| rows.iter().any(|(v, c)| *v == m.version && c[..] == m.checksum[..]))
                && ["meta", "cases"].iter().all(|t| tables.iter().any(|x| x == t));
        if !ours {
            return Err(StoreError::Open {
                path: path.to_string(),
                message: "an SQLite database of another program (its migration history is not a Recontour case \
                          store's); nothing was changed"
                    .into(),
            });
        }
        rows.into_iter().map(|(v, _)| v).collect()
    } else if tables.is_empty() {
        Vec::new()
    } else {
        return Err(StoreError::Open {
            path: path.to_string(),
            message: format!(
                "an SQLite database, but not a Recontour case store (it has the tables {}); nothing was changed",
                tables.join(", ")
            ),
        });
    };
    let known = schema_version();
    if let Some(&found) = applied.iter().max()
        && found > known
    {
        return Err(StoreError::Newer { path: path.to_string(), found, known });
    }
    Ok(applied)
}

/// Marks case `cid` as changed now: the case list shows the latest change first, and adding a
/// vehicle, a photo, a scenario version, a run or a report changes the case as much as editing
/// its facts (before, only an edit of the facts moved it up). An archive's import keeps the
/// archive's time, which is that case's last change.
/// Marks the case changed, in the transaction of the change; every change of a case's content
/// goes through here, so this is also where an archived case refuses it (the transaction is
/// then dropped, and nothing of the change is written).
pub(crate) async fn touch_case(conn: &mut SqliteConnection, cid: i64) -> Result<()> {
    let done = sqlx::query("UPDATE cases SET updated_at = ? WHERE id = ? AND status != 'archived'")
        .bind(now())
        .bind(cid)
        .execute(&mut *conn)
        .await?;
    if done.rows_affected() == 0 {
        let number: String =
            sqlx::query_scalar("SELECT case_number FROM cases WHERE id = ?").bind(cid).fetch_one(conn).await?;
        return Err(StoreError::Archived(number));
    }
    Ok(())
}

/// The case's row id, or [`StoreError::NoCase`].
async fn case_id(conn: &mut SqliteConnection, number: &str) -> Result<(i64, String)> {
    sqlx::query_as::<_, (i64, String)>("SELECT id, uuid FROM cases WHERE case_number = ?")
        .bind(number)
        .fetch_optional(conn)
        .await?
        .ok_or_else(|| StoreError::NoCase(number.to_string()))
}
