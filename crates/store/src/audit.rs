//! The audit log: append-only and hash-chained.
//!
//! Entry `n` stores `hash_n = SHA-256(hash_{n-1} ‖ "\n" ‖ canonical JSON of its fields)`, with
//! `hash_0` = 64 zeros, and `seq` runs 1, 2, 3 … without gaps. Triggers refuse updates and deletes
//! through SQL; an edit behind the store's back (another program, a hex editor) breaks the chain at
//! the edited row, a deleted row leaves a gap, and a cut-off tail no longer matches the head that
//! `meta` records with every append. A rewrite of the whole chain from some row on, head included,
//! cannot be detected from inside the file: for that, the head hash is printed in reports and
//! carried in archives, where it can be compared.

use serde::Serialize;
use serde_json::Value;
use sqlx::SqliteConnection;

use crate::{AuditEntry, Result, Store, now, sha256_hex};

const GENESIS: &str = "0000000000000000000000000000000000000000000000000000000000000000";

/// The hash of an entry given the previous hash. The fields are hashed as a JSON array in a
/// fixed order, the detail as the exact text stored, so the hash never depends on how a JSON
/// library orders keys.
#[allow(clippy::too_many_arguments)]
pub(crate) fn entry_hash(
    prev: &str,
    seq: i64,
    at: &str,
    actor: &str,
    action: &str,
    entity: &str,
    entity_uuid: Option<&str>,
    case_uuid: Option<&str>,
    detail_json: &str,
) -> String {
    let fields = serde_json::json!([seq, at, actor, action, entity, entity_uuid, case_uuid, detail_json]);
    sha256_hex(format!("{prev}\n{fields}").as_bytes())
}

/// What one change says about itself.
pub(crate) struct Change<'a> {
    pub action: &'a str,
    pub entity: &'a str,
    pub entity_uuid: Option<&'a str>,
    pub case_uuid: Option<&'a str>,
    pub detail: Value,
}

/// Appends an entry inside the caller's transaction (which holds the write lock, so the chain
/// cannot fork).
pub(crate) async fn append(conn: &mut SqliteConnection, actor: &str, c: Change<'_>) -> Result<i64> {
    let last: Option<(i64, String)> =
        sqlx::query_as("SELECT seq, hash FROM audit_log ORDER BY seq DESC LIMIT 1").fetch_optional(&mut *conn).await?;
    let (prev_seq, prev_hash) = last.unwrap_or((0, GENESIS.to_string()));
    let seq = prev_seq + 1;
    let at = now();
    let detail = c.detail.to_string();
    let hash = entry_hash(&prev_hash, seq, &at, actor, c.action, c.entity, c.entity_uuid, c.case_uuid, &detail);
    sqlx::query(
        "INSERT INTO audit_log (seq, at, actor, action, entity, entity_uuid, case_uuid, detail_json, prev_hash, hash) \
         VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
    )
    .bind(seq)
    .bind(&at)
    .bind(actor)
    .bind(c.action)
    .bind(c.entity)
    .bind(c.entity_uuid)
    .bind(c.case_uuid)
    .bind(&detail)
    .bind(&prev_hash)
    .bind(&hash)
    .execute(&mut *conn)
    .await?;
    sqlx::query(
        "INSERT INTO meta (key, value) VALUES ('audit_head', ?) ON CONFLICT (key) DO UPDATE SET value = excluded.value",
    )
    .bind(format!("{seq}:{hash}"))
    .execute(&mut *conn)
    .await?;
    Ok(seq)
}

/// The first place where the log does not hold.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct AuditProblem {
    /// The entry (its `seq`) where the chain breaks; for a cut-off tail, the last entry found.
    pub seq: i64,
    pub message: String,
}

/// The outcome of [`Store::verify_audit`].
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct AuditReport {
    pub entries: i64,
    pub head_hash: String,
    pub problem: Option<AuditProblem>,
}

#[derive(sqlx::FromRow)]
struct Row {
    seq: i64,
    at: String,
    actor: String,
    action: String,
    entity: String,
    entity_uuid: Option<String>,
    case_uuid: Option<String>,
    detail_json: String,
    prev_hash: String,
    hash: String,
}

impl Row {
    fn entry(self, source: &str) -> AuditEntry {
        AuditEntry {
            source: source.to_string(),
            seq: self.seq,
            detail: serde_json::from_str(&self.detail_json).unwrap_or(Value::String(self.detail_json.clone())),
            at: self.at,
            actor: self.actor,
            action: self.action,
            entity: self.entity,
            entity_uuid: self.entity_uuid,
            case_uuid: self.case_uuid,
            prev_hash: self.prev_hash,
            hash: self.hash,
        }
    }
}

const COLUMNS: &str = "seq, at, actor, action, entity, entity_uuid, case_uuid, detail_json, prev_hash, hash";

impl Store {
    /// Appends the audit entry of a change made through this handle, inside its transaction.
    pub(crate) async fn log(&self, conn: &mut SqliteConnection, c: Change<'_>) -> Result<i64> {
        append(conn, &self.actor, c).await
    }

    /// Walks the whole chain and says whether it holds, naming the first entry that does not.
    pub async fn verify_audit(&self) -> Result<AuditReport> {
        let rows: Vec<Row> =
            sqlx::query_as(sqlx::AssertSqlSafe(format!("SELECT {COLUMNS} FROM audit_log ORDER BY seq")))
                .fetch_all(&self.pool)
                .await?;
        let head: Option<String> =
            sqlx::query_scalar("SELECT value FROM meta WHERE key = 'audit_head'").fetch_optional(&self.pool).await?;
        let mut prev = GENESIS.to_string();
        let mut problem = None;
        for (expected, r) in (1_i64..).zip(&rows) {
            if r.seq != expected {
                let message = if r.seq == expected + 1 {
                    format!(
                        "entry {expected} is missing (deleted): the log goes from entry {} to entry {}",
                        expected - 1,
                        r.seq
                    )
                } else {
                    format!(
                        "entries {expected} to {} are missing (deleted): the log goes from entry {} to entry {}",
                        r.seq - 1,
                        expected - 1,
                        r.seq
                    )
                };
                problem = Some(AuditProblem { seq: expected, message });
                break;
            }
            let why = if r.prev_hash != prev {
                Some(format!(
                    "entry {} does not continue the chain: it names {} as the previous hash, but the previous entry's hash is {}",
                    r.seq,
                    r.prev_hash.chars().take(16).collect::<String>(),
                    prev.chars().take(16).collect::<String>()
                ))
            } else {
                let h = entry_hash(
                    &r.prev_hash,
                    r.seq,
                    &r.at,
                    &r.actor,
                    &r.action,
                    &r.entity,
                    r.entity_uuid.as_deref(),
                    r.case_uuid.as_deref(),
                    &r.detail_json,
                );
                (h != r.hash).then(|| {
                    format!(
                        "entry {} ({} {}) was altered: its content does not match its hash",
                        r.seq, r.action, r.entity
                    )
                })
            };
            if let Some(message) = why {
                problem = Some(AuditProblem { seq: r.seq, message });
                break;
            }
            prev = r.hash.clone();
        }
        let last = rows.last().map(|r| format!("{}:{}", r.seq, r.hash));
        if problem.is_none() && head != last {
            let seq = rows.last().map(|r| r.seq).unwrap_or(0);
            problem = Some(AuditProblem {
                seq,
                message: format!(
                    "the log ends at entry {seq}, but the store recorded its last entry as {}: entries were removed from the end",
                    head.as_deref().and_then(|h| h.split(':').next()).unwrap_or("none")
                ),
            });
        }
        Ok(AuditReport { entries: rows.len() as i64, head_hash: prev, problem })
    }

    /// The audit entries of one case (its own and those imported with it), or of the whole store.
    pub async fn audit(&self, case_number: Option<&str>) -> Result<Vec<AuditEntry>> {
        let mut conn = self.pool.acquire().await?;
        let case_uuid = match case_number {
            Some(n) => Some(crate::case_id(&mut conn, n).await?.1),
            None => None,
        };
        self.audit_of(&mut conn, case_uuid.as_deref()).await
    }

    pub(crate) async fn audit_of(
        &self,
        conn: &mut SqliteConnection,
        case_uuid: Option<&str>,
    ) -> Result<Vec<AuditEntry>> {
        let own: Vec<Row> = match case_uuid {
            Some(c) => {
                sqlx::query_as(sqlx::AssertSqlSafe(format!(
                    "SELECT {COLUMNS} FROM audit_log WHERE case_uuid = ? ORDER BY seq"
                )))
                .bind(c)
                .fetch_all(&mut *conn)
                .await?
            }
            None => {
                sqlx::query_as(sqlx::AssertSqlSafe(format!("SELECT {COLUMNS} FROM audit_log ORDER BY seq")))
                    .fetch_all(&mut *conn)
                    .await?
            }
        };
        let imported: Vec<(String, Row)> = {
            let sql = format!(
                "SELECT source, {COLUMNS} FROM imported_audit {} ORDER BY source, seq",
                if case_uuid.is_some() { "WHERE case_uuid = ?" } else { "" }
            );
            let q = sqlx::query(sqlx::AssertSqlSafe(sql));
            let q = match case_uuid {
                Some(c) => q.bind(c.to_string()),
                None => q,
            };
            let rows = q.fetch_all(&mut *conn).await?;
            use sqlx::{FromRow, Row as _};
            rows.iter()
                .map(|r| Ok((r.try_get::<String, _>("source")?, Row::from_row(r)?)))
                .collect::<std::result::Result<Vec<_>, sqlx::Error>>()?
        };
        let mut all: Vec<AuditEntry> = imported.into_iter().map(|(s, r)| r.entry(&s)).collect();
        all.extend(own.into_iter().map(|r| r.entry(&self.database_uuid)));
        // Imported history first (it happened elsewhere, before the import), then this store's.
        Ok(all)
    }
}
