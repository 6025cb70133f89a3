//! The demo case a new database starts with: the paper's real rear-end collision, fully set up and
//! already run, so that a newcomer sees a complete case at once.

use recontour_store::{CaseFields, CaseStatus, Store};

use crate::{LibraryVehicle, Result, ScenarioSource, add_library_vehicle, run_scenario_quiet};

/// The demo case's number.
pub const DEMO_CASE: &str = "DEMO-2019-001";

/// The demo scenario (`examples/scenarios/paper-rear-end-fiorino-a4.json`).
pub const DEMO_SCENARIO: &str = include_str!("../../../examples/scenarios/paper-rear-end-fiorino-a4.json");

/// Creates the demo case with its two vehicles, its scenario and one run, or completes one that
/// a seeding cut short left (the steps are the store's use cases, each its own transaction: a
/// closed app or a full disk between them left a case without its vehicles or run, and no later
/// start went back to it). Called when a database is created and whenever it has the demo case;
/// a complete demo case is left alone, whatever the expert did with it since.
pub async fn seed_demo_case(store: &Store) -> Result<()> {
    if store.case(DEMO_CASE).await.is_err() {
        store.create_case(DEMO_CASE, &demo_fields()).await?;
    }
    let d = store.case_detail(DEMO_CASE).await?;
    for (label, id, party) in [("fiorino", "fiat-fiorino-2008", "striking"), ("a4", "audi-a4-2001", "struck")] {
        if d.vehicles.iter().any(|v| v.label == label) {
            continue;
        }
        let v = LibraryVehicle {
            label: label.into(),
            library_id: id.into(),
            party: Some(party.into()),
            ..LibraryVehicle::default()
        };
        add_library_vehicle(store, DEMO_CASE, v).await?;
    }
    if d.runs.is_empty() {
        run_scenario_quiet(store, DEMO_CASE, ScenarioSource::Text { text: DEMO_SCENARIO, file: "demo scenario" })
            .await?;
    }
    Ok(())
}

fn demo_fields() -> CaseFields {
    CaseFields {
        title: "Demo: rear-end collision, Fiat Fiorino into a standing Audi A4".into(),
        status: CaseStatus::Closed,
        accident_date: None,
        accident_place: Some("straight one-way urban road (paper, Table 2)".into()),
        client: Some("Demo".into()),
        insurer_ref: None,
        court_ref: None,
        expert: None,
        notes: "The real rear-end accident of the RODM paper (Table 2): the Fiorino at 25 km/h into \
                the rear of the Audi A4 held on its brakes. Reference (PC-Crash): delta-V 15 / 13 km/h, \
                post-impact speeds 11 / 13 km/h, deformation energy 14 kJ (the paper's RODM: 15 kJ). \
                Masses and stiffness are the library's; the assumptions are in the scenario's name."
            .into(),
    }
}
