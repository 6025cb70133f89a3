//! The report's sections, in order. Every number is printed with its unit; every vehicle value
//! with its source.

use printpdf::{Actions, BorderArray, Destination, LinkAnnotation, Op, Pt, Rect, XObjectId};
use recontour_engine::result::{History, VehicleResult};
use recontour_engine::scenario::{Overrides, VehicleDef, ZoneStiffness};

use crate::ReportInput;
use crate::figures::{Key, Label, Shape, color, plan, plot};
use crate::layout::{Align, Col, Layout, MARGIN, TocEntry, rgb, text_ops};

/// `v` with `d` decimals as every number of the report is printed ([`recontour_uncertainty::stats::fixed`]).
pub(crate) fn f(v: f64, d: usize) -> String {
    recontour_uncertainty::stats::fixed(v, d)
}

fn opt(v: Option<f64>, d: usize) -> String {
    v.map_or_else(|| "—".into(), |v| f(v, d))
}

fn or_dash(s: &Option<String>) -> String {
    s.clone().filter(|s| !s.is_empty()).unwrap_or_else(|| "—".into())
}

pub(crate) fn col(title: &str, share: f32, align: Align) -> Col<'_> {
    Col { title, share, align }
}

/// The vehicle definition each result vehicle was simulated with.
fn vehicle_def<'a>(input: &'a ReportInput, id: &str) -> Option<&'a VehicleDef> {
    input.scenario.vehicles.iter().find(|v| v.id == id).and_then(|v| v.vehicle.as_ref())
}

fn name_of(input: &ReportInput, id: &str) -> String {
    vehicle_def(input, id).map_or_else(|| id.to_string(), |d| format!("{} {} ({})", d.make, d.model, d.years))
}

/// The expert as the cover and the signature name them: the case's expert with the report's
/// qualification, either alone, or none.
fn expert_line(input: &ReportInput) -> Option<String> {
    match (&input.detail.case.fields.expert, &input.options.qualification) {
        (Some(e), Some(q)) => Some(format!("{e}, {q}")),
        (Some(e), None) => Some(e.clone()),
        (None, Some(q)) => Some(q.clone()),
        (None, None) => None,
    }
}

pub fn cover(l: &mut Layout, input: &ReportInput) {
    let c = &input.detail.case;
    let mut y = l.h - 150.0;
    l.text_at(MARGIN, y, 11.0, false, rgb(0.3, 0.3, 0.3), "ACCIDENT RECONSTRUCTION REPORT");
    y -= 34.0;
    for line in l.wrap(&c.fields.title, 20.0, true, l.content_width()) {
        l.text_at(MARGIN, y, 20.0, true, rgb(0.05, 0.15, 0.35), &line);
        y -= 26.0;
    }
    y -= 20.0;
    let expert = expert_line(input).unwrap_or_else(|| "—".into());
    let rows = [
        ("Case number", c.case_number.clone()),
        ("Court reference", or_dash(&c.fields.court_ref)),
        ("Insurer reference", or_dash(&c.fields.insurer_ref)),
        ("Client", or_dash(&c.fields.client)),
        ("Accident", format!("{} · {}", or_dash(&c.fields.accident_date), or_dash(&c.fields.accident_place))),
        ("Expert", expert),
        ("Date of report", input.created_text.clone()),
        ("Report identifier", input.report_id.clone()),
        (
            "Reconstruction run",
            format!("{} ({} v{})", input.run.uuid, input.run.scenario_name, input.run.scenario_version),
        ),
    ];
    for (k, v) in rows {
        l.text_at(MARGIN, y, 10.0, true, rgb(0.0, 0.0, 0.0), k);
        let lines = l.wrap(&v, 10.0, false, l.content_width() - 130.0);
        for line in lines {
            l.text_at(MARGIN + 130.0, y, 10.0, false, rgb(0.0, 0.0, 0.0), &line);
            y -= 15.0;
        }
        y -= 4.0;
    }
    // A report built before the case's facts are complete says so where it cannot be missed.
    let missing: Vec<&str> = [
        ("the expert", c.fields.expert.is_none()),
        ("the accident date", c.fields.accident_date.is_none()),
        ("the accident place", c.fields.accident_place.is_none()),
    ]
    .into_iter()
    .filter_map(|(what, gone)| gone.then_some(what))
    .collect();
    if !missing.is_empty() {
        y -= 6.0;
        let text = format!(
            "DRAFT: the case does not name {}. Complete the case's facts before this report is issued.",
            missing.join(", ")
        );
        for line in l.wrap(&text, 10.0, true, l.content_width()) {
            l.text_at(MARGIN, y, 10.0, true, rgb(0.7, 0.1, 0.1), &line);
            y -= 14.0;
        }
    }
    y -= 20.0;
    let note = "This report was produced with Recontour, open-source software implementing the reduced-order impact \
                model (RODM). The scenario and the result it reports are attached to this PDF file; `recontour verify` \
                re-runs the attached scenario and checks the result and the hashes printed in the appendix.";
    for line in l.wrap(note, 8.5, false, l.content_width()) {
        l.text_at(MARGIN, y, 8.5, false, rgb(0.3, 0.3, 0.3), &line);
        y -= 12.0;
    }
}

pub fn contents(l: &mut Layout, toc: &[TocEntry], front: usize) {
    let mut y = l.h - 90.0;
    l.text_at(MARGIN, y, 16.0, true, rgb(0.05, 0.15, 0.35), "Contents");
    y -= 30.0;
    for e in toc {
        let (size, indent, bold) = if e.level == 1 { (10.5, 0.0, true) } else { (9.5, 18.0, false) };
        if y < 70.0 {
            break;
        }
        let page = (e.page + front + 1).to_string();
        l.text_at(MARGIN + indent, y, size, bold, rgb(0.0, 0.0, 0.0), &e.title);
        let w = l.width(&page, size, bold);
        l.text_at(l.w - MARGIN - w, y, size, bold, rgb(0.0, 0.0, 0.0), &page);
        let top = l.h;
        l.push(Op::LinkAnnotation {
            link: LinkAnnotation::new(
                Rect::from_xywh(Pt(MARGIN), Pt(y - 3.0), Pt(l.content_width()), Pt(size + 4.0)),
                Actions::go_to(Destination::Xyz {
                    page: e.page + front + 1,
                    left: Some(0.0),
                    top: Some(top),
                    zoom: None,
                }),
                Some(BorderArray::Solid([0.0, 0.0, 0.0])),
                None,
                None,
            ),
        });
        y -= if e.level == 1 { 17.0 } else { 14.0 };
    }
}

pub fn footer(ops: &mut Vec<Op>, l: &Layout, input: &ReportInput, page: usize, total: usize) {
    let left = format!("Case {} · Report {}", input.detail.case.case_number, input.report_id);
    let right = format!("Page {page} of {total}");
    let grey = rgb(0.35, 0.35, 0.35);
    text_ops(ops, &l.regular.id, MARGIN, 30.0, 7.5, grey.clone(), &left);
    let w = l.regular.width(&right, 7.5);
    text_ops(ops, &l.regular.id, l.w - MARGIN - w, 30.0, 7.5, grey.clone(), &right);
    if page > 2 {
        let title = format!("{} — {}", input.detail.case.case_number, input.detail.case.fields.title);
        let mut t = title.clone();
        while l.regular.width(&t, 7.5) > l.content_width() && t.chars().count() > 4 {
            t.pop();
        }
        if t != title {
            t.push('…');
        }
        text_ops(ops, &l.regular.id, MARGIN, l.h - 36.0, 7.5, grey, &t);
    }
}

pub fn content(l: &mut Layout, input: &ReportInput, images: &[XObjectId]) {
    let r = input.result;
    summary(l, input);
    facts(l, input);
    vehicles(l, input);
    inputs(l, input);
    method(l, input);

    l.heading(1, "Results");
    l.heading(2, "Per vehicle");
    let ids: Vec<&VehicleResult> = r.vehicles.iter().collect();
    let mut cols = vec![col("Quantity", 2.2, Align::Left)];
    for v in &ids {
        cols.push(col(&v.id, 1.0, Align::Right));
    }
    let row = |name: &str, g: &dyn Fn(&VehicleResult) -> String| -> Vec<String> {
        std::iter::once(name.to_string()).chain(ids.iter().map(|v| g(v))).collect()
    };
    let rows = vec![
        row("Impact speed vs (km/h)", &|v| f(v.vs_kmh, 1)),
        row("Post-impact speed vf (km/h)", &|v| f(v.vf_kmh, 1)),
        row("Delta-V (km/h)", &|v| f(v.delta_v_kmh, 1)),
        row("Delta-V forward / left (km/h)", &|v| format!("{} / {}", f(v.delta_v_x_kmh, 1), f(v.delta_v_y_kmh, 1))),
        row("PDOF (deg, from +x CCW; clock)", &|v| {
            format!("{} ({})", opt(v.pdof_deg, 0), v.pdof_clock.map_or_else(|| "—".into(), |c| format!("{c} o'clock")))
        }),
        row("Yaw rate before / after (deg/s)", &|v| {
            format!("{} / {}", f(v.yaw_rate_before_degs, 1), f(v.yaw_rate_after_degs, 1))
        }),
        row("Deformation energy Ed (kJ)", &|v| f(v.deformation_energy_j / 1000.0, 1)),
        row("EES (km/h)", &|v| f(v.ees_kmh, 1)),
        row("Peak / mean acceleration (g)", &|v| format!("{} / {}", f(v.peak_accel_g, 1), f(v.mean_accel_g, 1))),
        row("Maximum / residual crush (m)", &|v| format!("{} / {}", f(v.max_crush_m, 3), f(v.residual_crush_m, 3))),
        row("Crush face, width (m)", &|v| {
            format!("{}, {}", v.crush_face.clone().unwrap_or_else(|| "—".into()), f(v.crush_width_m, 2))
        }),
        row("Crush C1…C6 (m)", &|v| v.crush_profile_m.iter().map(|c| f(*c, 3)).collect::<Vec<_>>().join(" ")),
        row("Rest x, y (m), heading (deg)", &|v| {
            v.rest.as_ref().map_or_else(
                || "not at rest".into(),
                |p| format!("{}, {}, {}", f(p.x_m, 2), f(p.y_m, 2), f(p.heading_deg, 0)),
            )
        }),
        row("Rest against measured (m, deg)", &|v| {
            v.rest_error
                .as_ref()
                .map_or_else(|| "—".into(), |e| format!("{} m, {}°", f(e.distance_m, 2), f(e.heading_deg, 1)))
        }),
    ];
    l.table(&cols, &rows);
    let cps: Vec<Vec<String>> = r
        .vehicles
        .iter()
        .flat_map(|v| {
            v.control_points.iter().map(move |c| {
                vec![
                    v.id.clone(),
                    c.name.clone(),
                    f(c.delta_v_kmh, 1),
                    f(c.peak_accel_g, 1),
                    f(c.mean_accel_g, 1),
                    opt(c.peak_accel_t_s, 3),
                ]
            })
        })
        .collect();
    if !cps.is_empty() {
        l.heading(2, "Occupant positions (control points)");
        l.table(
            &[
                col("Vehicle", 1.0, Align::Left),
                col("Point", 1.5, Align::Left),
                col("Delta-V (km/h)", 1.0, Align::Right),
                col("Peak (g)", 1.0, Align::Right),
                col("Mean (g)", 1.0, Align::Right),
                col("Peak at (s)", 1.0, Align::Right),
            ],
            &cps,
        );
    }
    l.heading(2, "Balances");
    let b = &r.balances;
    l.table(
        &[col("Term", 3.0, Align::Left), col("Value", 1.5, Align::Right)],
        &[
            vec!["Kinetic energy before (kJ)".into(), f(b.kinetic_initial_j / 1000.0, 2)],
            vec!["Kinetic energy after (kJ)".into(), f(b.kinetic_final_j / 1000.0, 2)],
            vec!["Deformation energy (kJ)".into(), f(b.deformation_j / 1000.0, 2)],
            vec!["Inter-vehicle friction work (kJ)".into(), f(b.friction_j / 1000.0, 2)],
            vec!["Tyre work (kJ)".into(), f(b.tyre_j / 1000.0, 2)],
            vec!["Energy residual (kJ)".into(), f(b.residual_j / 1000.0, 3)],
            vec!["Energy residual, relative".into(), format!("{:.2} %", b.energy_residual_rel * 100.0)],
            vec!["Linear momentum residual, relative".into(), format!("{:.1e}", b.momentum_residual_rel)],
            vec!["Angular momentum residual, relative".into(), format!("{:.1e}", b.angular_momentum_residual_rel)],
        ],
    );
    if let Some(c) = &r.step_check {
        l.heading(2, "Time-step check");
        l.para(&format!(
            "The scenario was run a second time at half the time step ({} ms instead of {} ms). The results {} \
             (limits: {} km/h of delta-V, {} m and {}° of rest position). Changes are the half-step run minus this run.",
            c.time_step_ms,
            r.settings.time_step_ms,
            if c.within_limits { "agree within the limits" } else { "move beyond the limits" },
            c.limits.delta_v_kmh,
            c.limits.rest_m,
            c.limits.rest_heading_deg
        ));
        let rows: Vec<Vec<String>> = c
            .vehicles
            .iter()
            .map(|v| {
                vec![
                    v.id.clone(),
                    f(v.delta_v_change_kmh, 2),
                    f(v.vf_change_kmh, 2),
                    f(v.deformation_energy_change_j / 1000.0, 1),
                    if v.rest_state_agrees { opt(v.rest_shift_m, 2) } else { "at rest in one run only".into() },
                    opt(v.rest_heading_change_deg, 1),
                ]
            })
            .collect();
        l.table(
            &[
                col("Vehicle", 1.0, Align::Left),
                col("Delta-V (km/h)", 1.0, Align::Right),
                col("vf (km/h)", 1.0, Align::Right),
                col("Ed (kJ)", 1.0, Align::Right),
                col("Rest moves (m)", 1.2, Align::Right),
                col("Rest heading (deg)", 1.2, Align::Right),
            ],
            &rows,
        );
    }
    if !r.diagnostics.warnings.is_empty() {
        l.heading(2, "Warnings of the engine");
        for w in &r.diagnostics.warnings {
            l.para(&format!("• {w}"));
        }
    }

    figures(l, input);
    pictures(l, input, images);
    crate::studies::section(l, &input.studies);
    signature(l, input);
    appendix(l, input);
}

/// Where the expert signs: the software writes no declaration in the expert's name, only the
/// block a signed report needs, with the name and qualification the case gives.
fn signature(l: &mut Layout, input: &ReportInput) {
    let c = &input.detail.case;
    l.ensure(150.0);
    l.heading(1, "Signature");
    let who = expert_line(input).unwrap_or_else(|| "(no expert is named in the case)".into());
    l.para(&format!("Report {} of case {}, on run {}. Expert: {who}.", input.report_id, c.case_number, input.run.uuid));
    l.para("Place and date: ______________________________        Signature: ______________________________");
}

fn summary(l: &mut Layout, input: &ReportInput) {
    let r = input.result;
    l.heading(1, "Summary of findings");
    let mut s = format!(
        "The collision was reconstructed with the reduced-order impact model (RODM) of {} {}, run {} of scenario '{}' \
         (version {}).",
        r.engine.name, r.engine.version, input.run.uuid, input.run.scenario_name, input.run.scenario_version
    );
    if let Some(i) = &r.impact {
        s.push_str(&format!(
            " The vehicles were in contact from {} s to {} s ({} ms); the maximum intrusion was reached at {} s.",
            f(i.start_s, 3),
            f(i.end_s, 3),
            f((i.end_s - i.start_s) * 1000.0, 0),
            f(i.max_intrusion_s, 3)
        ));
    } else {
        s.push_str(" In this run the vehicles never touched.");
    }
    l.para(&s);
    for v in &r.vehicles {
        let mut t = format!(
            "{} — {}: impact speed {} km/h, delta-V {} km/h (PDOF {}°), deformation energy {} kJ (EES {} km/h), post-impact \
             speed {} km/h.",
            v.id,
            name_of(input, &v.id),
            f(v.vs_kmh, 1),
            f(v.delta_v_kmh, 1),
            opt(v.pdof_deg, 0),
            f(v.deformation_energy_j / 1000.0, 1),
            f(v.ees_kmh, 1),
            f(v.vf_kmh, 1)
        );
        match (&v.rest, &v.rest_error) {
            (Some(p), Some(e)) => t.push_str(&format!(
                " It came to rest at ({} m, {} m), {} m and {}° from the measured rest position.",
                f(p.x_m, 2),
                f(p.y_m, 2),
                f(e.distance_m, 2),
                f(e.heading_deg, 1)
            )),
            (Some(p), None) => t.push_str(&format!(
                " It came to rest at ({} m, {} m) after {} s.",
                f(p.x_m, 2),
                f(p.y_m, 2),
                f(p.t_s, 2)
            )),
            _ => {}
        }
        l.para(&t);
    }
    l.para(&crate::studies::summary(&input.studies));
    let b = &r.balances;
    l.para(&format!(
        "Checks of the run: linear momentum is conserved to {:.0e} (relative) and the energy balance closes to {:.2} % \
         of the initial kinetic energy ({}).",
        b.momentum_residual_rel,
        b.energy_residual_rel * 100.0,
        if b.energy_residual_rel.abs() > recontour_engine::sim::ENERGY_WARNING_REL {
            format!(
                "beyond the {} % at which a run warns: delta-V and Ed carry that much uncertainty",
                recontour_engine::sim::ENERGY_WARNING_REL * 100.0
            )
        } else {
            format!("a run warns beyond {} %", recontour_engine::sim::ENERGY_WARNING_REL * 100.0)
        }
    ));
    if let Some(c) = &r.step_check {
        l.para(&format!(
            "Run again at half the time step ({} ms), delta-V changes by at most {} km/h, {}: {} (see \"Time-step check\" \
             under Results).",
            c.time_step_ms,
            f(c.max_delta_v_change_kmh, 2),
            recontour_engine::stepcheck::rest_text(c),
            if c.within_limits {
                "within the limits of the check"
            } else {
                "beyond the limits of the check, so the results carry that much numerical uncertainty"
            }
        ));
    }
}

fn facts(l: &mut Layout, input: &ReportInput) {
    let c = &input.detail.case;
    l.heading(1, "Case facts");
    let rows = vec![
        vec!["Case number".into(), c.case_number.clone()],
        vec!["Title".into(), c.fields.title.clone()],
        vec!["Status".into(), format!("{:?}", c.fields.status).to_lowercase()],
        vec!["Accident date".into(), or_dash(&c.fields.accident_date)],
        vec!["Accident place".into(), or_dash(&c.fields.accident_place)],
        vec!["Client".into(), or_dash(&c.fields.client)],
        vec!["Insurer reference".into(), or_dash(&c.fields.insurer_ref)],
        vec!["Court reference".into(), or_dash(&c.fields.court_ref)],
        vec!["Expert".into(), or_dash(&c.fields.expert)],
        vec!["Case opened".into(), c.created_at.clone()],
    ];
    l.table(&[col("Item", 1.0, Align::Left), col("", 3.0, Align::Left)], &rows);
    if !c.fields.notes.trim().is_empty() {
        l.para_sized("Notes", 9.5, true);
        l.para(&c.fields.notes);
    }
    let parties: Vec<Vec<String>> = input
        .detail
        .vehicles
        .iter()
        .map(|v| {
            vec![
                v.label.clone(),
                format!("{} {}", v.vehicle.make, v.vehicle.model),
                or_dash(&v.party),
                or_dash(&v.plate),
                or_dash(&v.vin),
            ]
        })
        .collect();
    if !parties.is_empty() {
        l.heading(2, "Vehicles of the case");
        l.table(
            &[
                col("Label", 1.0, Align::Left),
                col("Vehicle", 2.0, Align::Left),
                col("Party", 1.0, Align::Left),
                col("Plate", 1.0, Align::Left),
                col("VIN", 2.0, Align::Left),
            ],
            &parties,
        );
    }
}

const ZONES: [&str; 5] = ["front", "rear", "side", "wheel", "corner"];

fn zone_of<'a>(d: &'a VehicleDef, zone: &str) -> Option<&'a ZoneStiffness> {
    match zone {
        "front" => Some(&d.stiffness.front),
        "rear" => Some(&d.stiffness.rear),
        "side" => Some(&d.stiffness.side),
        "wheel" => d.stiffness.wheel.as_ref(),
        _ => d.stiffness.corner.as_ref(),
    }
}

/// The source of a zone's stiffness as simulated, from the library vehicle `lib` and the case's
/// overrides: the zone's own source (`sources["stiffness.front"]`, as the vehicle editor writes
/// them) or the vehicle's, marked when the case overrode the zone; and whether the zone is still
/// on a class table (its source says so and the override, if any, left its law: A and B, or a
/// load curve).
fn zone_source(lib: &VehicleDef, over: Option<&Overrides>, zone: &str) -> (String, bool) {
    let own = lib.sources.get(&format!("stiffness.{zone}")).or_else(|| lib.sources.get("stiffness"));
    let src = own.cloned().unwrap_or_else(|| "—".into());
    let o = over.and_then(|o| o.stiffness.as_ref()).and_then(|s| match zone {
        "front" => s.front.as_ref(),
        "rear" => s.rear.as_ref(),
        "side" => s.side.as_ref(),
        "wheel" => s.wheel.as_ref(),
        _ => s.corner.as_ref(),
    });
    let law_replaced = o.is_some_and(|z| z.load_curve.is_some() || (z.a_n_per_m.is_some() && z.b_n_per_m2.is_some()));
    let on_table = !law_replaced && recontour_vehicles::classes::class_default_in_source(&src).is_some();
    (if o.is_some() { format!("case override of: {src}") } else { src }, on_table)
}

fn zone_row(id: &str, zone: &str, z: &ZoneStiffness, src: &str) -> Vec<String> {
    vec![
        id.into(),
        zone.into(),
        opt(z.a_n_per_m.map(|a| a / 1000.0), 1),
        opt(z.b_n_per_m2.map(|b| b / 1000.0), 1),
        opt(z.restitution, 2),
        if z.load_curve.is_some() { "load curve".into() } else { "A + B".into() },
        src.into(),
    ]
}

fn vehicles(l: &mut Layout, input: &ReportInput) {
    l.heading(1, "Vehicles");
    l.para(
        "Values as simulated: the library data of each vehicle with the case's overrides applied. The mass and yaw \
         inertia are those the engine used (with where each came from); every other value carries the source given \
         in the vehicle's data.",
    );
    let mut rows = Vec::new();
    let mut stiff = Vec::new();
    let mut sources = Vec::new();
    for (i, v) in input.result.vehicles.iter().enumerate() {
        let s = input.result.settings.vehicles.get(i);
        let Some(lib) = vehicle_def(input, &v.id) else { continue };
        let over = input.scenario.vehicles.iter().find(|x| x.id == v.id).and_then(|x| x.overrides.as_ref());
        // The values as simulated: the library's with the case's overrides, which the sources
        // table names with the library's values they replace.
        let d = &over.map_or_else(|| lib.clone(), |o| lib.with_overrides(o));
        // The inertia's cell says in a word where it came from; a longer account goes to the
        // sources table (the engine's estimate, or a library value kept with another mass).
        let estimated = s.is_some_and(|s| s.yaw_inertia_source.starts_with("estimated"));
        let mut inertia_tag = if estimated { "estimated".to_string() } else { "given".to_string() };
        if estimated && let Some(s) = s {
            sources.push(vec![v.id.clone(), "yaw inertia (as run)".into(), s.yaw_inertia_source.clone()]);
        }
        if let Some(o) = over {
            let mut changed = Vec::new();
            if let Some(m) = o.mass_kg {
                changed.push(format!("mass {} kg (library {} kg)", f(m, 0), f(lib.mass_kg, 0)));
                if o.yaw_inertia_kgm2.is_none() && lib.yaw_inertia_kgm2.is_some() {
                    inertia_tag = format!("library, for {} kg", f(lib.mass_kg, 0));
                    sources.push(vec![
                        v.id.clone(),
                        "yaw inertia (as run)".into(),
                        format!(
                            "the library's, given for its {} kg and not scaled to the case's {} kg",
                            f(lib.mass_kg, 0),
                            f(m, 0)
                        ),
                    ]);
                }
            }
            if let Some(j) = o.yaw_inertia_kgm2 {
                let was = lib.yaw_inertia_kgm2.map_or("estimated".into(), |j| format!("{} kg m²", f(j, 0)));
                changed.push(format!("yaw inertia {} kg m² (library {was})", f(j, 0)));
                inertia_tag = "case override".into();
            }
            if let Some(a) = o.cg_to_front_axle_m {
                changed.push(format!("CG–front axle {} m (library {} m)", f(a, 2), f(lib.cg_to_front_axle_m, 2)));
            }
            if let Some(st) = &o.stiffness {
                let zones: Vec<&str> = [
                    ("front", st.front.is_some()),
                    ("rear", st.rear.is_some()),
                    ("side", st.side.is_some()),
                    ("wheel", st.wheel.is_some()),
                    ("corner", st.corner.is_some()),
                ]
                .into_iter()
                .filter_map(|(z, on)| on.then_some(z))
                .collect();
                changed.push(format!("stiffness of the {} zone(s) (section 3.1)", zones.join(", ")));
            }
            if !changed.is_empty() {
                sources.push(vec![v.id.clone(), "case overrides".into(), changed.join("; ")]);
            }
        }
        rows.push(vec![
            v.id.clone(),
            format!("{} {} ({}), {}", d.make, d.model, d.years, d.class),
            s.map_or_else(|| f(d.mass_kg, 0), |s| f(s.mass_kg, 0)),
            s.map_or_else(|| "—".into(), |s| format!("{} ({inertia_tag})", f(s.yaw_inertia_kgm2, 0))),
            format!("{} × {}", f(d.length_m, 2), f(d.width_m, 2)),
            f(d.wheelbase_m, 2),
            format!("{} / {}", f(d.track_front_m, 2), f(d.track_rear_m, 2)),
            f(d.cg_to_front_axle_m, 2),
        ]);
        // A zone the case overrode says so; wheel and corner zones are listed when the vehicle
        // has its own (else they take the side's and the front's or rear's values).
        for name in ZONES {
            if let Some(z) = zone_of(d, name) {
                let (src, _) = zone_source(lib, over, name);
                stiff.push(zone_row(&v.id, name, z, &src));
            }
        }
        for (k, text) in &d.sources {
            sources.push(vec![v.id.clone(), readable_key(k), text.clone()]);
        }
    }
    l.table(
        &[
            col("Id", 0.9, Align::Left),
            col("Vehicle", 1.9, Align::Left),
            col("Mass (kg)", 0.9, Align::Right),
            col("Yaw inertia (kg m²)", 1.5, Align::Right),
            col("L × W (m)", 1.4, Align::Right),
            col("Wheelbase (m)", 1.4, Align::Right),
            col("Track f/r (m)", 1.2, Align::Right),
            col("CG–front axle (m)", 1.2, Align::Right),
        ],
        &rows,
    );
    l.heading(2, "Stiffness");
    l.table(
        &[
            col("Id", 0.9, Align::Left),
            col("Zone", 0.8, Align::Left),
            col("A (kN/m)", 1.0, Align::Right),
            col("B (kN/m²)", 1.0, Align::Right),
            col("Restitution", 1.2, Align::Right),
            col("Law", 1.0, Align::Left),
            col("Source", 3.5, Align::Left),
        ],
        &stiff,
    );
    l.heading(2, "Sources of the vehicle data");
    l.table(&[col("Id", 0.7, Align::Left), col("Value", 1.6, Align::Left), col("Source", 5.0, Align::Left)], &sources);
}

fn inputs(l: &mut Layout, input: &ReportInput) {
    let s = input.scenario;
    let st = &input.result.settings;
    l.heading(1, "Scenario inputs");
    l.para(&format!(
        "Scenario '{}' as simulated (stored as version {} in the case). Road friction {}, inter-vehicle friction {}, \
         gravity {} m/s². Time step {} ms, {} nodes per vehicle, at most {} s.",
        s.name,
        input.run.scenario_version,
        f(st.road_friction, 2),
        f(st.vehicle_friction, 2),
        f(st.gravity_mps2, 2),
        f(st.time_step_ms, 2),
        st.nodes_per_vehicle,
        f(st.max_time_s, 1)
    ));
    let rows: Vec<Vec<String>> = s
        .vehicles
        .iter()
        .map(|v| {
            let settings: Vec<(String, String)> = v
                .wheels
                .iter()
                .map(|w| {
                    let name = serde_json::to_value(w.wheel)
                        .ok()
                        .and_then(|v| v.as_str().map(|s| s.replace('_', " ")))
                        .unwrap_or_default();
                    let mut t = String::new();
                    if let Some(b) = w.brake {
                        t.push_str(&format!(" brake {}", f(b, 2)));
                    }
                    if w.locked == Some(true) {
                        t.push_str(" locked");
                    }
                    // What most run-outs turn on: the wheels a crash locks (scenario key
                    // `locked_after_impact`), printed so the reader sees the braking assumed.
                    if w.locked_after_impact == Some(true) && w.locked != Some(true) {
                        t.push_str(" locked from first contact");
                    }
                    if let Some(st) = w.steer_deg {
                        t.push_str(&format!(" steer {}°", f(st, 1)));
                    }
                    if t.is_empty() {
                        t.push_str(" rolling freely");
                    }
                    (name, t)
                })
                .collect();
            // Wheels set alike are named together: "front left, front right: locked".
            let mut wheels: Vec<(Vec<String>, String)> = Vec::new();
            for (name, t) in settings {
                match wheels.iter_mut().find(|(_, u)| *u == t) {
                    Some((names, _)) => names.push(name),
                    None => wheels.push((vec![name], t)),
                }
            }
            let wheels: Vec<String> =
                wheels.into_iter().map(|(names, t)| format!("{}:{t}", names.join(", "))).collect();
            let rest = v
                .measured
                .as_ref()
                .and_then(|m| m.rest.as_ref())
                .map(|r| format!("rest {}, {} m, {}°", f(r.x_m, 2), f(r.y_m, 2), f(r.heading_deg, 0)));
            let crush = v
                .measured
                .as_ref()
                .and_then(|m| m.crush_m.as_ref())
                .map(|c| format!("crush {} m", c.iter().map(|c| f(*c, 2)).collect::<Vec<_>>().join(" ")));
            let measured = match [rest, crush].into_iter().flatten().collect::<Vec<_>>() {
                m if m.is_empty() => "—".into(),
                m => m.join("; "),
            };
            vec![
                v.id.clone(),
                format!("{}, {}, {}°", f(v.position.x_m, 2), f(v.position.y_m, 2), f(v.position.heading_deg, 1)),
                f(v.velocity.speed_kmh, 1),
                opt(v.velocity.direction_deg, 1),
                opt(v.velocity.yaw_rate_degs, 1),
                if wheels.is_empty() { "rolling freely".into() } else { wheels.join("; ") },
                measured,
            ]
        })
        .collect();
    l.table(
        &[
            col("Id", 0.8, Align::Left),
            col("Position x, y (m), heading", 1.6, Align::Left),
            col("Speed (km/h)", 0.9, Align::Right),
            col("Direction (deg)", 0.9, Align::Right),
            col("Yaw rate (deg/s)", 0.9, Align::Right),
            col("Wheels", 2.0, Align::Left),
            col("Measured", 1.5, Align::Left),
        ],
        &rows,
    );
    if !s.obstacles.is_empty() {
        l.para(&format!("Obstacles: {}.", serde_json::to_string(&s.obstacles).unwrap_or_default()));
    }
}

fn method(l: &mut Layout, input: &ReportInput) {
    let st = &input.result.settings;
    l.heading(1, "Method, assumptions and limits");
    l.para(
        "Each vehicle is a rigid body in the plane of the road with its plan-view contour resampled to a ring of nodes. \
         Every node is tied to the body by a spring acting along the contour's normal, loading by the zone's law \
         (Campbell's linear A + B crush law or a measured load curve) and unloading along the slope given by the \
         restitution, so that permanent crush remains; neighbouring nodes are tied by tension-only rods of fixed length. \
         Where contours overlap, the contact forces of the two vehicles are found so that the nodes in contact meet \
         with a friction cone between them, and the bodies move under these forces and the tyre forces (friction \
         circle per wheel, static loads) until they separate and come to rest.",
    );
    l.para(
        "The model is the reduced-order dynamic model of the paper \"Vehicle accident reconstruction by a reduced order \
         impact model\", validated there against staged crashes. The engine is checked in its test suite against \
         closed-form impacts (collinear central impacts: delta-V within 1 %, crush within 3 %, contact duration within \
         5 %; a rigid barrier with Campbell's law: crush within 3 %; a sliding impact's force on the friction cone \
         within 0.5°), against conservation of momentum (to 1e-9) and against the paper's staged cases.",
    );
    let convergence = match &input.result.step_check {
        Some(c) => format!(
            "for this run the time step was checked by a second run at {} ms (see \"Time-step check\" under Results)",
            c.time_step_ms
        ),
        None => "for this run the time step was not checked by a second run (the scenario's solver.step_check)".into(),
    };
    l.para(&format!(
        "Assumptions and limits: motion in the plane only (no pitch, roll or vertical crush); the stiffness is that of \
         the data sources listed in section 3, uniform over each zone; tyres carry static loads (no load transfer); \
         frictions are constant (road {}, between vehicles {}). The time step ({} ms) and the number of nodes ({} per \
         vehicle) are echoed in the result with every other default. The test suite checks that delta-V converges \
         with both on an example; {convergence}, and the number of nodes was not varied for it. The results depend on \
         the inputs of section 4, which are the expert's choices and are not themselves verified by the model.",
        f(st.road_friction, 2),
        f(st.vehicle_friction, 2),
        f(st.time_step_ms, 2),
        st.nodes_per_vehicle
    ));
    let class_default: Vec<&str> = input
        .scenario
        .vehicles
        .iter()
        .filter(|v| {
            // A main zone still on a class table: its source says so and the case did not replace
            // its law (an override of its restitution alone leaves A and B the table's).
            v.vehicle.as_ref().is_some_and(|d| {
                ["front", "rear", "side"].into_iter().any(|z| zone_source(d, v.overrides.as_ref(), z).1)
            })
        })
        .map(|v| v.id.as_str())
        .collect();
    if !class_default.is_empty() {
        l.para(&format!(
            "The stiffness of {} is the default of its vehicle class (section 3.1), not data of the model (front from barrier \
             tests of other vehicles of the class, rear taken equal to front). Crush and deformation energy scale with it; \
             where the crush of a vehicle was measured, compare it with the computed one, or vary the stiffness in a \
             Monte Carlo study.",
            class_default.join(", ")
        ));
    }
}

/// The step of `h` nearest to time `t`.
fn at(h: &History, t: f64) -> usize {
    h.t_s.iter().enumerate().min_by(|a, b| (a.1 - t).abs().total_cmp(&(b.1 - t).abs())).map_or(0, |(i, _)| i)
}

fn place(c: &[[f64; 2]], x: f64, y: f64, heading_deg: f64) -> Vec<[f64; 2]> {
    let (s, k) = heading_deg.to_radians().sin_cos();
    c.iter().map(|p| [x + k * p[0] - s * p[1], y + s * p[0] + k * p[1]]).collect()
}

fn pose(input: &ReportInput, i: usize, t: Option<f64>) -> (f64, f64, f64) {
    match (&input.result.history, t) {
        (Some(h), Some(t)) if !h.t_s.is_empty() => {
            let k = at(h, t);
            let v = &h.vehicles[i];
            (v.x_m[k], v.y_m[k], v.heading_deg[k])
        }
        _ => {
            let p = &input.scenario.vehicles[i].position;
            (p.x_m, p.y_m, p.heading_deg)
        }
    }
}

fn figures(l: &mut Layout, input: &ReportInput) {
    let r = input.result;
    let cw = l.content_width();
    l.ensure(cw * 0.5 + 90.0);
    l.heading(1, "Figures");
    let start = r.impact.as_ref().map(|i| i.start_s);
    let max = r.impact.as_ref().map(|i| i.max_intrusion_s);
    let mut keys: Vec<Key> = Vec::new();
    let mut shapes = Vec::new();
    let mut labels: Vec<Label> = Vec::new();
    for (i, v) in r.vehicles.iter().enumerate() {
        let (x, y, h) = pose(input, i, start);
        labels.push(([x, y], v.id.clone(), color(i)));
        shapes.push(Shape {
            points: place(&v.contour_undeformed_m, x, y, h),
            closed: true,
            color: color(i),
            width: 1.0,
            dash: false,
        });
        let (x0, y0, h0) = pose(input, i, None);
        shapes.push(Shape {
            points: place(&v.contour_undeformed_m, x0, y0, h0),
            closed: true,
            color: color(i),
            width: 0.4,
            dash: true,
        });
        keys.push((color(i), false, format!("{} at first contact ({} km/h)", v.id, f(v.vs_kmh, 1))));
    }
    keys.push((rgb(0.4, 0.4, 0.4), true, "dashed: position at the start of the simulation".into()));
    l.ensure(cw * 0.5 + 60.0);
    l.heading(2, "Impact configuration");
    l.figure(
        cw * 0.5,
        "Figure 1. The vehicles at first contact (true to scale) and where the simulation started.",
        |l, a| plan(l, a, &shapes, &keys, &labels, "scene frame"),
    );

    let mut shapes = Vec::new();
    let mut keys: Vec<Key> = Vec::new();
    for (i, v) in r.vehicles.iter().enumerate() {
        let (x, y, h) = pose(input, i, max);
        shapes.push(Shape {
            points: place(&v.contour_undeformed_m, x, y, h),
            closed: true,
            color: rgb(0.6, 0.6, 0.6),
            width: 0.5,
            dash: true,
        });
        shapes.push(Shape {
            points: place(&v.contour_max_intrusion_m, x, y, h),
            closed: true,
            color: color(i),
            width: 1.0,
            dash: false,
        });
        keys.push((color(i), false, format!("{} at maximum intrusion, {} m", v.id, f(v.max_crush_m, 3))));
    }
    keys.push((rgb(0.6, 0.6, 0.6), true, "undeformed contours".into()));
    l.ensure(cw * 0.45 + 60.0);
    l.heading(2, "Maximum intrusion");
    l.figure(cw * 0.45, &format!("Figure 2. The contours at maximum intrusion ({} s).", opt(max, 3)), |l, a| {
        plan(l, a, &shapes, &keys, &[], "scene frame")
    });

    if r.vehicles.iter().any(|v| v.rest.is_some()) {
        let mut shapes = Vec::new();
        let mut keys: Vec<Key> = Vec::new();
        let mut labels: Vec<Label> = Vec::new();
        for (i, v) in r.vehicles.iter().enumerate() {
            if let Some(h) = &r.history {
                let hv = &h.vehicles[i];
                shapes.push(Shape {
                    points: hv.x_m.iter().zip(&hv.y_m).map(|(x, y)| [*x, *y]).collect(),
                    closed: false,
                    color: color(i),
                    width: 0.4,
                    dash: false,
                });
            }
            if let Some(p) = &v.rest {
                shapes.push(Shape {
                    points: place(&v.contour_final_m, p.x_m, p.y_m, p.heading_deg),
                    closed: true,
                    color: color(i),
                    width: 1.0,
                    dash: false,
                });
            }
            if let Some(p) = &v.rest {
                labels.push(([p.x_m, p.y_m], v.id.clone(), color(i)));
            }
            keys.push((color(i), false, format!("{}: computed rest and path of the centre of gravity", v.id)));
            if let Some(m) = input.scenario.vehicles[i].measured.as_ref().and_then(|m| m.rest.as_ref()) {
                shapes.push(Shape {
                    points: place(&v.contour_undeformed_m, m.x_m, m.y_m, m.heading_deg),
                    closed: true,
                    color: color(i),
                    width: 0.8,
                    dash: true,
                });
                keys.push((color(i), true, format!("{}: measured rest position", v.id)));
            }
        }
        l.ensure(cw * 0.6 + 60.0);
        l.heading(2, "Rest positions, computed against measured");
        l.figure(cw * 0.6, "Figure 3. Computed rest positions (deformed contours) with the paths of the centres of gravity, and the measured rest positions.", |l, a| {
            plan(l, a, &shapes, &keys, &labels, "scene frame")
        });
    }

    l.ensure(cw * 0.42 + 60.0);
    l.heading(2, "Deformed contours");
    for (i, v) in r.vehicles.iter().enumerate() {
        let shapes = vec![
            Shape {
                points: v.contour_undeformed_m.clone(),
                closed: true,
                color: rgb(0.5, 0.5, 0.5),
                width: 0.6,
                dash: true,
            },
            Shape {
                points: v.contour_max_intrusion_m.clone(),
                closed: true,
                color: rgb(0.95, 0.55, 0.0),
                width: 0.9,
                dash: false,
            },
            Shape { points: v.contour_final_m.clone(), closed: true, color: color(i), width: 1.1, dash: false },
        ];
        let keys: Vec<Key> = vec![
            (rgb(0.5, 0.5, 0.5), true, "undeformed".into()),
            (rgb(0.95, 0.55, 0.0), false, "maximum intrusion".into()),
            (color(i), false, format!("final (permanent), residual crush {} m", f(v.residual_crush_m, 3))),
        ];
        l.figure(
            cw * 0.42,
            &format!(
                "Figure 4.{}. {} — {}: contours in the vehicle frame (x forward, y left).",
                i + 1,
                v.id,
                name_of(input, &v.id)
            ),
            |l, a| plan(l, a, &shapes, &keys, &[], "vehicle frame: x forward, y left"),
        );
    }

    if let Some(h) = &r.history {
        l.ensure(cw * 0.45 + 60.0);
        l.heading(2, "Kinematics");
        let speed: Vec<(String, Vec<f64>, Vec<f64>)> = r
            .vehicles
            .iter()
            .zip(&h.vehicles)
            .map(|(v, hv)| (v.id.clone(), h.t_s.clone(), hv.speed_kmh.clone()))
            .collect();
        l.figure(cw * 0.45, "Figure 5. Speed of each vehicle's centre of gravity against time.", |l, a| {
            plot(l, a, &speed, "time (s)", "speed (km/h)")
        });
        let (t0, t1) = r.impact.as_ref().map_or((0.0, 0.3), |i| (i.start_s - 0.02, i.end_s + 0.05));
        let window = |xs: &[f64], ys: &[f64]| -> (Vec<f64>, Vec<f64>) {
            xs.iter().zip(ys).filter(|(t, _)| **t >= t0 && **t <= t1).map(|(t, y)| (*t, *y)).unzip()
        };
        let acc: Vec<(String, Vec<f64>, Vec<f64>)> = r
            .vehicles
            .iter()
            .zip(&h.vehicles)
            .map(|(v, hv)| {
                let (x, y) = window(&h.t_s, &hv.accel_g);
                (v.id.clone(), x, y)
            })
            .collect();
        l.figure(cw * 0.45, "Figure 6. Acceleration of each vehicle's centre of gravity during the impact.", |l, a| {
            plot(l, a, &acc, "time (s)", "acceleration (g)")
        });
    }

    let cocas: Vec<(usize, &VehicleResult)> = r.vehicles.iter().enumerate().filter(|(_, v)| v.coca.is_some()).collect();
    if !cocas.is_empty() {
        l.ensure(cw * 0.45 + 60.0);
        l.heading(2, "Circles of constant acceleration (COCA)");
        for (i, v) in cocas {
            let Some(c) = &v.coca else { continue };
            let mut shapes = vec![Shape {
                points: v.contour_undeformed_m.clone(),
                closed: true,
                color: rgb(0.3, 0.3, 0.3),
                width: 0.8,
                dash: false,
            }];
            let mut keys: Vec<Key> = vec![(rgb(0.3, 0.3, 0.3), false, format!("{} at {} s", v.id, f(c.t_s, 3)))];
            if let Some(p) = c.pole_m {
                for (k, (lvl, rad)) in c.levels_g.iter().zip(&c.radii_m).enumerate() {
                    let pts = (0..=72).map(|j| {
                        let a = f64::from(j) / 72.0 * std::f64::consts::TAU;
                        [p[0] + rad * a.cos(), p[1] + rad * a.sin()]
                    });
                    shapes.push(Shape {
                        points: pts.collect(),
                        closed: true,
                        color: color(i + k + 1),
                        width: 0.7,
                        dash: false,
                    });
                    keys.push((color(i + k + 1), false, format!("{} g", f(*lvl, 0))));
                }
                shapes.push(Shape {
                    points: vec![[p[0] - 0.1, p[1]], [p[0] + 0.1, p[1]]],
                    closed: false,
                    color: rgb(0.0, 0.0, 0.0),
                    width: 1.0,
                    dash: false,
                });
                shapes.push(Shape {
                    points: vec![[p[0], p[1] - 0.1], [p[0], p[1] + 0.1]],
                    closed: false,
                    color: rgb(0.0, 0.0, 0.0),
                    width: 1.0,
                    dash: false,
                });
            }
            let what = if c.pole_m.is_some() {
                "the acceleration pole (cross) and the circles of constant acceleration"
            } else {
                "no acceleration pole: the vehicle was not turning (every point had the same acceleration)"
            };
            l.figure(
                cw * 0.45,
                &format!("Figure 7.{}. {} at {} s, vehicle frame: {what}.", i + 1, v.id, f(c.t_s, 3)),
                |l, a| plan(l, a, &shapes, &keys, &[], "vehicle frame: x forward, y left"),
            );
        }
    }
}

fn pictures(l: &mut Layout, input: &ReportInput, images: &[XObjectId]) {
    let cw = l.content_width();
    let n_over = input.overlays.len();
    if n_over > 0 {
        l.heading(1, "Reconstructed deformation on the photographs");
        for (k, img) in input.overlays.iter().enumerate() {
            l.image(
                &images[k],
                img.image.dimensions(),
                cw,
                &format!("{} — {} (SHA-256 {})", img.title, img.caption, img.sha256),
            );
            if let Some(c) = &img.crush {
                l.para(&format!(
                    "Crush on the {} face ({}): RMS difference {} mm.",
                    c.face,
                    c.source,
                    f(c.rms_m * 1000.0, 0)
                ));
                let rows: Vec<Vec<String>> = c
                    .stations
                    .iter()
                    .map(|s| {
                        vec![
                            s.station.clone(),
                            f(s.position_m, 2),
                            opt(s.measured_m.map(|x| x * 1000.0), 0),
                            f(s.reconstructed_m * 1000.0, 0),
                            opt(s.difference_m.map(|x| x * 1000.0), 0),
                        ]
                    })
                    .collect();
                l.table(
                    &[
                        col("Station", 1.0, Align::Left),
                        col("At (m)", 1.0, Align::Right),
                        col("Measured (mm)", 1.3, Align::Right),
                        col("Reconstructed (mm)", 1.3, Align::Right),
                        col("Difference (mm)", 1.3, Align::Right),
                    ],
                    &rows,
                );
            }
        }
    }
    if !input.photos.is_empty() {
        l.heading(1, "Photographs");
        for (k, img) in input.photos.iter().enumerate() {
            l.image(
                &images[n_over + k],
                img.image.dimensions(),
                cw,
                &format!("{} — {} (SHA-256 {})", img.title, img.caption, img.sha256),
            );
        }
    }
}

fn appendix(l: &mut Layout, input: &ReportInput) {
    let m = crate::manifest(input);
    l.heading(1, "Appendix: reproducibility and audit trail");
    l.para(
        "The scenario and the result are attached to this PDF file (scenario.json, result.json, with manifest.json \
         listing their hashes). `recontour verify REPORT.pdf` re-runs the attached scenario with the installed engine \
         and reports whether it gives the attached result and whether the attachments match the hashes printed here.",
    );
    l.table(
        &[col("Item", 1.4, Align::Left), col("Value", 4.0, Align::Left)],
        &[
            vec!["Engine".into(), format!("{} {}", m.engine, m.engine_version)],
            vec!["Run".into(), m.run_uuid.clone()],
            vec!["Report identifier".into(), m.report_id.clone()],
            vec!["Scenario SHA-256 (canonical)".into(), m.scenario_sha256.clone()],
            vec!["scenario.json SHA-256".into(), m.scenario_file_sha256.clone()],
            vec!["result.json SHA-256".into(), m.result_file_sha256.clone()],
            vec!["Run recorded".into(), input.run.created_at.clone()],
        ],
    );
    l.heading(2, "Audit trail of the case");
    l.para(
        "Every change to the case, as the case store's hash-chained log holds it (`recontour audit verify` checks the \
         chain). The sequence numbers are the store's, shared by all the cases it holds, so a case's entries need \
         not start at 1 nor follow on from each other. Times are to the second here, in full in the store.",
    );
    let rows: Vec<Vec<String>> = input
        .detail
        .audit
        .iter()
        .map(|a| {
            vec![
                a.seq.to_string(),
                to_the_second(&a.at),
                a.actor.clone(),
                audit_action(a),
                a.hash.chars().take(16).collect(),
            ]
        })
        .collect();
    l.table(
        &[
            col("Seq", 0.5, Align::Right),
            col("Time (UTC)", 2.0, Align::Left),
            col("Actor", 1.0, Align::Left),
            col("Action", 1.5, Align::Left),
            col("Hash (first 16)", 1.6, Align::Left),
        ],
        &rows,
    );
}

/// An audit entry's action as a reader names it: every recorded computation is a `run` in the
/// store, told apart by its model.
fn audit_action(a: &recontour_store::AuditEntry) -> String {
    if a.action == "run" {
        return match a.detail["model"].as_str() {
            Some("rodm") => "RODM run".into(),
            Some("montecarlo") => "Monte Carlo study".into(),
            Some("fit") => "backward fit".into(),
            Some("impulse") => "impulse–momentum check".into(),
            Some(m) => format!("{m} run"),
            None => "run".into(),
        };
    }
    format!("{} {}", a.action, a.entity)
}

/// `2026-12-24T19:17:56.002533493Z` as `2026-12-24 19:17:56`: a stored RFC 3339 time cut to the
/// second, which fits its column; any other text is printed as it is.
pub(crate) fn to_the_second(t: &str) -> String {
    match (t.get(..10), t.get(11..19)) {
        (Some(d), Some(s)) if t.as_bytes().get(10) == Some(&b'T') => format!("{d} {s}"),
        _ => t.to_string(),
    }
}

/// A vehicle file's key as a reader names it: `cg_to_front_axle_m` as `cg to front axle (m)`.
fn readable_key(key: &str) -> String {
    let (stem, unit) = recontour_uncertainty::split_unit(key);
    let name = stem.replace('_', " ");
    if unit.is_empty() { name } else { format!("{name} ({unit})") }
}
