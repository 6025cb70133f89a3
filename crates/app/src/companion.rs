//! The impulse–momentum model as the expert's cross-check of a RODM run: the same vehicles, at
//! the same impact point and contact plane the RODM found, with the same restitution and
//! inter-vehicle friction.

use recontour_engine::impulse::{self, ImpactConfig, ImpulseInput, ImpulseResult, ImpulseVehicle};
use recontour_engine::scenario::{Position, Velocity};
use recontour_engine::{Scenario, SimResult};
use recontour_store::{NewRun, Run, Store};
use serde::Serialize;

use crate::{AppError, Result, run_view};

/// The impulse model's input built from a run, and what it gives.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct ImpulseCheck {
    pub input: ImpulseInput,
    pub result: ImpulseResult,
    /// The check as recorded in the case (model `impulse`), when it was.
    pub run: Option<Run>,
}

/// Builds the impulse model's input from a RODM run of two vehicles (`scenario` as simulated,
/// library vehicles resolved): each vehicle where and how fast it was when contact began (from
/// the run's history when it has one, else straight-line motion from the start), the RODM's
/// impact point and plane, the first vehicle's front restitution (or the run's default) and the
/// run's inter-vehicle friction.
pub fn impulse_input(scenario: &Scenario, r: &SimResult) -> Result<ImpulseInput> {
    let fail = |m: &str| AppError::Input(vec![format!("impulse model: {m}")]);
    if scenario.vehicles.len() != 2 || r.vehicles.len() != 2 {
        return Err(fail("it compares two vehicles; this run has another number"));
    }
    let imp = r.impact.as_ref().ok_or_else(|| fail("the run has no impact"))?;
    if imp.bodies.len() != 2 || imp.bodies.iter().any(|b| !scenario.vehicles.iter().any(|v| &v.id == b)) {
        return Err(fail("the first impact is not between the two vehicles"));
    }
    let (point_m, plane_deg) = imp.point_m.zip(imp.plane_deg).ok_or_else(|| fail("the run found no impact plane"))?;
    let t0 = imp.start_s;
    let k = r.history.as_ref().and_then(|h| h.t_s.iter().position(|&t| t >= t0 - 1e-9));
    let mut vehicles = Vec::new();
    for (i, v) in scenario.vehicles.iter().enumerate() {
        // A stored result need not be the engine's own (an archive's is checked against its hash
        // only), so its parts are looked up, not indexed.
        let s = r.settings.vehicles.get(i).ok_or_else(|| fail("the run's settings lack a vehicle"))?;
        let slip = v.velocity.direction_deg.unwrap_or(v.position.heading_deg) - v.position.heading_deg;
        let (position, velocity) = match (k, r.history.as_ref()) {
            (Some(k), Some(h)) => {
                let short = || fail("the run's history is shorter than its times");
                let vh = h.vehicles.get(i).ok_or_else(short)?;
                let at = |x: &[f64]| x.get(k).copied().ok_or_else(short);
                let heading = at(&vh.heading_deg)?;
                (
                    Position { x_m: at(&vh.x_m)?, y_m: at(&vh.y_m)?, heading_deg: heading },
                    Velocity {
                        speed_kmh: at(&vh.speed_kmh)?,
                        direction_deg: Some(heading + slip),
                        yaw_rate_degs: Some(at(&vh.yaw_rate_degs)?),
                    },
                )
            }
            _ => {
                let dir = (v.position.heading_deg + slip).to_radians();
                let speed = v.velocity.speed_kmh / 3.6;
                (
                    Position {
                        x_m: v.position.x_m + dir.cos() * speed * t0,
                        y_m: v.position.y_m + dir.sin() * speed * t0,
                        heading_deg: v.position.heading_deg,
                    },
                    v.velocity,
                )
            }
        };
        vehicles.push(ImpulseVehicle {
            id: v.id.clone(),
            mass_kg: s.mass_kg,
            yaw_inertia_kgm2: s.yaw_inertia_kgm2,
            position,
            velocity,
        });
    }
    let restitution = scenario.vehicles[0]
        .vehicle
        .as_ref()
        .and_then(|d| d.stiffness.front.restitution)
        .unwrap_or(r.settings.default_restitution);
    Ok(ImpulseInput {
        format: impulse::IMPULSE_FORMAT.into(),
        name: format!("impulse check of: {}", scenario.name),
        vehicles,
        impact: ImpactConfig { point_m, plane_deg, restitution, friction: r.settings.vehicle_friction },
        backward: None,
    })
}

/// Runs the impulse model on a run's impact (nothing is recorded: it is recomputed from the
/// recorded run whenever asked, and deterministic).
pub fn impulse_check(scenario: &Scenario, r: &SimResult) -> Result<ImpulseCheck> {
    let input = impulse_input(scenario, r)?;
    let result = impulse::solve(&input).map_err(|e| AppError::Input(e.iter().map(|e| e.to_string()).collect()))?;
    Ok(ImpulseCheck { input, result, run: None })
}

/// Runs the impulse model at the impact of a recorded RODM run of a case and records it as a run
/// of its own (model `impulse`, the same scenario version, the exact input and result), so the
/// case keeps what the expert compared. The input's name says which RODM run it checks.
pub async fn record_impulse_check(store: &Store, case: &str, rodm_run_uuid: &str) -> Result<ImpulseCheck> {
    let view = run_view(store, rodm_run_uuid).await?;
    if view.run.model != "rodm" {
        return Err(AppError::Input(vec![format!("run {rodm_run_uuid} is not a RODM run")]));
    }
    let started = std::time::Instant::now();
    let mut check = impulse_check(&view.scenario, &view.result)?;
    check.input.name = format!("impulse check of run {rodm_run_uuid}: {}", view.scenario.name);
    let encode = |e: serde_json::Error| AppError::Input(vec![format!("cannot encode: {e}")]);
    let run = store
        .record_run(
            case,
            &view.run.scenario_uuid,
            &NewRun {
                model: "impulse".into(),
                scenario_json: serde_json::to_string(&check.input).map_err(encode)?,
                engine_version: recontour_engine::VERSION.into(),
                result_json: serde_json::to_string(&check.result).map_err(encode)?,
                duration_ms: started.elapsed().as_secs_f64() * 1000.0,
            },
        )
        .await?;
    check.run = Some(run);
    Ok(check)
}
