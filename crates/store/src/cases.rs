//! Cases: create, edit, list and search, archive.

use serde_json::json;
use sqlx::SqliteConnection;

use crate::audit::Change;
use crate::{
    Case, CaseDetail, CaseFields, CaseFilter, CaseStatus, CaseSummary, Result, Store, StoreError, new_uuid, now,
};

/// A case row as stored; also its form in case archives.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize, sqlx::FromRow)]
#[serde(deny_unknown_fields)]
pub(crate) struct CaseRow {
    pub uuid: String,
    pub case_number: String,
    pub title: String,
    pub status: String,
    pub accident_date: Option<String>,
    pub accident_place: Option<String>,
    pub client: Option<String>,
    pub insurer_ref: Option<String>,
    pub court_ref: Option<String>,
    pub expert: Option<String>,
    pub notes: String,
    pub created_at: String,
    pub updated_at: String,
}

impl CaseRow {
    fn case(self) -> Case {
        Case {
            uuid: self.uuid,
            case_number: self.case_number,
            fields: CaseFields {
                title: self.title,
                status: self.status.parse().unwrap_or_default(),
                accident_date: self.accident_date,
                accident_place: self.accident_place,
                client: self.client,
                insurer_ref: self.insurer_ref,
                court_ref: self.court_ref,
                expert: self.expert,
                notes: self.notes,
            },
            created_at: self.created_at,
            updated_at: self.updated_at,
        }
    }
}

/// Checks what the database cannot: a case number and title that say something, a real date.
pub(crate) fn check_fields(number: &str, f: &CaseFields) -> Result<()> {
    if number.trim().is_empty() {
        return Err(StoreError::Invalid("the case number must not be empty".into()));
    }
    if f.title.trim().is_empty() {
        return Err(StoreError::Invalid(format!("case '{number}': the title must not be empty")));
    }
    if let Some(d) = &f.accident_date {
        let fmt = time::macros::format_description!("[year]-[month]-[day]");
        time::Date::parse(d, &fmt).map_err(|_| {
            StoreError::Invalid(format!("case '{number}': accident date '{d}' is not a date (YYYY-MM-DD)"))
        })?;
    }
    for (name, v) in [("case number", number), ("title", f.title.as_str()), ("notes", f.notes.as_str())] {
        if v.contains('\0') {
            return Err(StoreError::Invalid(format!("case '{number}': the {name} contains a NUL character")));
        }
    }
    Ok(())
}

const CASE_COLUMNS: &str = "uuid, case_number, title, status, accident_date, accident_place, client, insurer_ref, \
                            court_ref, expert, notes, created_at, updated_at";

pub(crate) async fn read_case(conn: &mut SqliteConnection, number: &str) -> Result<Case> {
    let row: Option<CaseRow> =
        sqlx::query_as(sqlx::AssertSqlSafe(format!("SELECT {CASE_COLUMNS} FROM cases WHERE case_number = ?")))
            .bind(number)
            .fetch_optional(conn)
            .await?;
    row.map(CaseRow::case).ok_or_else(|| StoreError::NoCase(number.to_string()))
}

/// The fields that differ, as `{field: [old, new]}`, for the audit entry.
fn changes(old: &CaseFields, new: &CaseFields) -> serde_json::Value {
    let (a, b) = (serde_json::to_value(old).unwrap_or_default(), serde_json::to_value(new).unwrap_or_default());
    let mut out = serde_json::Map::new();
    if let (Some(a), Some(b)) = (a.as_object(), b.as_object()) {
        for (k, v) in b {
            if a.get(k) != Some(v) {
                out.insert(k.clone(), json!([a.get(k), v]));
            }
        }
    }
    serde_json::Value::Object(out)
}

impl Store {
    pub async fn create_case(&self, case_number: &str, fields: &CaseFields) -> Result<Case> {
        check_fields(case_number, fields)?;
        let mut tx = self.begin().await?;
        let exists: Option<i64> = sqlx::query_scalar("SELECT id FROM cases WHERE case_number = ?")
            .bind(case_number)
            .fetch_optional(&mut *tx)
            .await?;
        if exists.is_some() {
            return Err(StoreError::DuplicateCase(case_number.to_string()));
        }
        let (uuid, t) = (new_uuid(), now());
        sqlx::query(
            "INSERT INTO cases (uuid, case_number, title, status, accident_date, accident_place, client, insurer_ref, \
             court_ref, expert, notes, created_at, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        )
        .bind(&uuid)
        .bind(case_number)
        .bind(&fields.title)
        .bind(fields.status.as_str())
        .bind(&fields.accident_date)
        .bind(&fields.accident_place)
        .bind(&fields.client)
        .bind(&fields.insurer_ref)
        .bind(&fields.court_ref)
        .bind(&fields.expert)
        .bind(&fields.notes)
        .bind(&t)
        .bind(&t)
        .execute(&mut *tx)
        .await?;
        self.log(
            &mut tx,
            Change {
                action: "create",
                entity: "case",
                entity_uuid: Some(&uuid),
                case_uuid: Some(&uuid),
                detail: json!({ "case_number": case_number, "fields": fields }),
            },
        )
        .await?;
        let case = read_case(&mut tx, case_number).await?;
        self.commit(tx).await?;
        Ok(case)
    }

    /// Replaces the case's facts with `fields`; the audit entry lists what changed.
    pub async fn update_case(&self, case_number: &str, fields: &CaseFields) -> Result<Case> {
        check_fields(case_number, fields)?;
        self.edit_case(case_number, |_| fields.clone()).await
    }

    /// Writes `edit(fields as stored)` in the transaction that reads them, so that an edit made
    /// meanwhile (the app and the command line share the file) is neither undone nor lost.
    async fn edit_case(&self, case_number: &str, edit: impl FnOnce(&CaseFields) -> CaseFields) -> Result<Case> {
        let mut tx = self.begin().await?;
        let old = read_case(&mut tx, case_number).await?;
        let new = edit(&old.fields);
        let fields = &new;
        let diff = changes(&old.fields, fields);
        if diff.as_object().is_some_and(|o| o.is_empty()) {
            return Ok(old);
        }
        // An archived case changes only by being reopened (its other facts may change with it).
        if old.fields.status == CaseStatus::Archived && fields.status == CaseStatus::Archived {
            return Err(StoreError::Archived(case_number.to_string()));
        }
        sqlx::query(
            "UPDATE cases SET title = ?, status = ?, accident_date = ?, accident_place = ?, client = ?, insurer_ref = ?, \
             court_ref = ?, expert = ?, notes = ?, updated_at = ? WHERE case_number = ?",
        )
        .bind(&fields.title)
        .bind(fields.status.as_str())
        .bind(&fields.accident_date)
        .bind(&fields.accident_place)
        .bind(&fields.client)
        .bind(&fields.insurer_ref)
        .bind(&fields.court_ref)
        .bind(&fields.expert)
        .bind(&fields.notes)
        .bind(now())
        .bind(case_number)
        .execute(&mut *tx)
        .await?;
        self.log(
            &mut tx,
            Change {
                action: "update",
                entity: "case",
                entity_uuid: Some(&old.uuid),
                case_uuid: Some(&old.uuid),
                detail: diff,
            },
        )
        .await?;
        let case = read_case(&mut tx, case_number).await?;
        self.commit(tx).await?;
        Ok(case)
    }

    /// Sets the case's status to archived: kept whole, out of the default lists.
    /// (Read and written in one transaction: read first and written after, an edit made in
    /// between was undone.)
    pub async fn archive_case(&self, case_number: &str) -> Result<Case> {
        self.edit_case(case_number, |f| CaseFields { status: CaseStatus::Archived, ..f.clone() }).await
    }

    pub async fn case(&self, case_number: &str) -> Result<Case> {
        let mut conn = self.pool.acquire().await?;
        read_case(&mut conn, case_number).await
    }

    /// The case list, newest change first. SQLite builds the whole list as one JSON array, which
    /// is read in one piece: decoding ten thousand rows one by one through the driver costs
    /// several times more than the query itself.
    pub async fn list_cases(&self, f: &CaseFilter) -> Result<Vec<CaseSummary>> {
        let mut sql = String::from(
            "SELECT c.uuid, c.case_number, c.title, c.status, c.accident_date, c.client, c.updated_at, \
             (SELECT count(*) FROM case_vehicles v WHERE v.case_id = c.id) AS vehicles, \
             (SELECT count(*) FROM case_photos p WHERE p.case_id = c.id) AS photos, \
             (SELECT count(*) FROM runs r WHERE r.case_id = c.id) AS runs \
             FROM cases c WHERE 1 = 1",
        );
        let like = f.search.as_ref().filter(|s| !s.is_empty()).map(|s| {
            let escaped = s.replace('\\', "\\\\").replace('%', "\\%").replace('_', "\\_");
            format!("%{escaped}%")
        });
        if like.is_some() {
            sql.push_str(
                " AND (c.case_number LIKE ?1 ESCAPE '\\' OR c.title LIKE ?1 ESCAPE '\\' OR c.client LIKE ?1 ESCAPE '\\' \
                 OR c.accident_place LIKE ?1 ESCAPE '\\' OR c.insurer_ref LIKE ?1 ESCAPE '\\' \
                 OR c.court_ref LIKE ?1 ESCAPE '\\' OR c.notes LIKE ?1 ESCAPE '\\')",
            );
        }
        match f.status {
            Some(_) => sql.push_str(" AND c.status = ?2"),
            None if !f.include_archived => sql.push_str(" AND c.status != 'archived'"),
            None => {}
        }
        if f.client.is_some() {
            sql.push_str(" AND c.client = ?3");
        }
        if f.accident_from.is_some() {
            sql.push_str(" AND c.accident_date >= ?4");
        }
        if f.accident_to.is_some() {
            sql.push_str(" AND c.accident_date <= ?5");
        }
        sql.push_str(" ORDER BY c.updated_at DESC, c.case_number LIMIT ?6");
        // A row is an array in the order of `CaseSummary`'s fields, which serde reads a struct
        // from. Without the ten keys in every row the text of 10,000 cases is 1.6 MB instead of
        // 2.7 MB; SQLite built it in 28-30 ms instead of 35, and serde read it in 5-7 ms instead
        // of 10 (timed in the store on this machine).
        let sql = format!(
            "SELECT coalesce(json_group_array(json_array(uuid, case_number, title, status, accident_date, client, \
             updated_at, vehicles, photos, runs)), '[]') FROM ({sql})"
        );
        let text: String = sqlx::query_scalar(sqlx::AssertSqlSafe(sql))
            .bind(like)
            .bind(f.status.map(|s| s.as_str()))
            .bind(&f.client)
            .bind(&f.accident_from)
            .bind(&f.accident_to)
            .bind(f.limit.unwrap_or(-1))
            .fetch_one(&self.pool)
            .await?;
        let mut rows: Vec<CaseSummary> = serde_json::from_str(&text)
            .map_err(|e| StoreError::Invalid(format!("the case list cannot be read: {e}")))?;
        // SQLite leaves the order of an aggregate's rows open. Sorting them in SQL took a second
        // temporary B-tree, a third of the time to list 10,000 cases; here it is a millisecond.
        // Byte order, as SQLite's BINARY collation of the inner ORDER BY that chose them under
        // the LIMIT (which the index `cases_list` serves without a sort).
        rows.sort_by(|a, b| b.updated_at.cmp(&a.updated_at).then_with(|| a.case_number.cmp(&b.case_number)));
        Ok(rows)
    }

    /// Everything about one case.
    pub async fn case_detail(&self, case_number: &str) -> Result<CaseDetail> {
        let mut conn = self.pool.acquire().await?;
        let case = read_case(&mut conn, case_number).await?;
        Ok(CaseDetail {
            vehicles: self.vehicles_of(&mut conn, &case.uuid).await?,
            photos: self.photos_of(&mut conn, &case.uuid).await?,
            scenarios: self.scenarios_of(&mut conn, &case.uuid).await?,
            runs: self.runs_of(&mut conn, &case.uuid).await?,
            reports: self.reports_of(&mut conn, &case.uuid).await?,
            audit: self.audit_of(&mut conn, Some(&case.uuid)).await?,
            case,
        })
    }
}
