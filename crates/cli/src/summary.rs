//! The human-readable summary of a result: what an expert reads first.

use std::fmt::Write;

use recontour_engine::crush::CrushResult;
use recontour_engine::impulse::{ImpulseInput, ImpulseResult};
use recontour_engine::{Scenario, SimResult};
use recontour_uncertainty::stats::{fixed, fraction_text, interval_text};

pub fn render(s: &Scenario, r: &SimResult) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "{}", s.name);
    let _ = writeln!(
        o,
        "engine {} · dt {} ms · {} nodes/vehicle · scenario sha256 {}",
        r.engine.version,
        r.settings.time_step_ms,
        r.settings.nodes_per_vehicle,
        &r.scenario_sha256[..12.min(r.scenario_sha256.len())]
    );
    match &r.impact {
        Some(i) => {
            let _ = writeln!(
                o,
                "impact from {:.3} s to {:.3} s ({:.0} ms), maximum intrusion at {:.3} s",
                i.start_s,
                i.end_s,
                (i.end_s - i.start_s) * 1000.0,
                i.max_intrusion_s
            );
        }
        None => {
            let _ = writeln!(o, "no impact: the bodies never touched");
        }
    }
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "{:<10} {:>8} {:>8} {:>9} {:>9} {:>6} {:>9} {:>8} {:>8} {:>8} {:>9}",
        "vehicle",
        "vs km/h",
        "vf km/h",
        "dV km/h",
        "PDOF deg",
        "clock",
        "Ed kJ",
        "EES km/h",
        "peak g",
        "mean g",
        "crush m"
    );
    for v in &r.vehicles {
        let pdof = v.pdof_deg.map(|p| format!("{p:.1}")).unwrap_or_else(|| "-".into());
        let clock = v.pdof_clock.map(|c| c.to_string()).unwrap_or_else(|| "-".into());
        let _ = writeln!(
            o,
            "{:<10} {:>8.1} {:>8.1} {:>9.1} {:>9} {:>6} {:>9.1} {:>8.1} {:>8.1} {:>8.1} {:>9.3}",
            v.id,
            v.vs_kmh,
            v.vf_kmh,
            v.delta_v_kmh,
            pdof,
            clock,
            v.deformation_energy_j / 1000.0,
            v.ees_kmh,
            v.peak_accel_g,
            v.mean_accel_g,
            v.residual_crush_m
        );
    }
    let b = &r.balances;
    let _ = writeln!(o);
    let _ = writeln!(o, "total deformation energy {:.1} kJ", r.total_deformation_energy_j / 1000.0);
    let _ = writeln!(
        o,
        "energy: initial {:.1} kJ = final {:.1} + deformation {:.1} + friction {:.1} + tyres {:.1} + residual {:.2} kJ ({:+.2} %)",
        b.kinetic_initial_j / 1000.0,
        b.kinetic_final_j / 1000.0,
        b.deformation_j / 1000.0,
        b.friction_j / 1000.0,
        b.tyre_j / 1000.0,
        b.residual_j / 1000.0,
        b.energy_residual_rel * 100.0
    );
    let _ = writeln!(
        o,
        "momentum residual {:.1e} (relative), angular momentum residual {:.1e}",
        b.momentum_residual_rel, b.angular_momentum_residual_rel
    );
    if let Some(c) = &r.step_check {
        let _ = writeln!(
            o,
            "time-step check at {} ms: delta-V within {:.2} km/h, {} ({})",
            c.time_step_ms,
            c.max_delta_v_change_kmh,
            recontour_engine::stepcheck::rest_text(c),
            if c.within_limits { "converged" } else { "NOT converged, see the warning" }
        );
    }
    for w in &r.diagnostics.warnings {
        let _ = writeln!(o, "warning: {w}");
    }
    o
}

pub fn impulse(i: &ImpulseInput, r: &ImpulseResult) -> String {
    let mut o = String::new();
    if !i.name.is_empty() {
        let _ = writeln!(o, "{}", i.name);
    }
    let _ = writeln!(
        o,
        "impulse-momentum ({}), {} impact: impulse {:.0} N·s normal, {:.0} N·s tangential; {:.1} kJ dissipated",
        r.mode,
        r.impact_type,
        r.impulse_normal_ns,
        r.impulse_tangential_ns,
        r.energy_dissipated_j / 1000.0
    );
    if let Some(b) = &r.backward {
        let _ = writeln!(
            o,
            "backward: pre-impact speeds {} km/h; the forward solution misses the given motion by {:.2e} km/h and {:.2e} deg/s",
            b.speeds_kmh.iter().map(|s| format!("{s:.2}")).collect::<Vec<_>>().join(" / "),
            b.velocity_misfit_kmh,
            b.yaw_rate_misfit_degs
        );
    }
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "{:<10} {:>8} {:>8} {:>9} {:>9} {:>6} {:>11} {:>11}",
        "vehicle", "vs km/h", "vf km/h", "dV km/h", "PDOF deg", "clock", "yaw0 deg/s", "yaw1 deg/s"
    );
    for v in &r.vehicles {
        let _ = writeln!(
            o,
            "{:<10} {:>8.1} {:>8.1} {:>9.1} {:>9.1} {:>6} {:>11.1} {:>11.1}",
            v.id,
            v.vs_kmh,
            v.vf_kmh,
            v.delta_v_kmh,
            v.pdof_deg,
            v.pdof_clock,
            v.yaw_rate_before_degs,
            v.yaw_rate_after_degs
        );
    }
    o
}

pub fn crush(r: &CrushResult) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "CRASH3 crush energy: {:.1} kJ in all (restitution {:.2})",
        r.total_energy_j / 1000.0,
        r.restitution
    );
    if let Some(v) = r.closing_speed_kmh {
        let _ = writeln!(o, "central closing speed that dissipates it: {v:.1} km/h");
    }
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "{:<10} {:>10} {:>10} {:>9} {:>9} {:>12}",
        "vehicle", "E kJ", "G part kJ", "EES km/h", "dV km/h", "dV (e) km/h"
    );
    for v in &r.vehicles {
        let _ = writeln!(
            o,
            "{:<10} {:>10.1} {:>10.1} {:>9.1} {:>9.1} {:>12.1}",
            v.id,
            v.energy_j / 1000.0,
            v.g_energy_j / 1000.0,
            v.ees_kmh,
            v.delta_v_kmh,
            v.delta_v_with_restitution_kmh
        );
    }
    o
}

/// The fit of the clicked points and the crush comparison of an overlay.
pub fn overlay(r: &recontour_photo::overlay::OverlayRecord) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "homography from {} points: RMS {:.2} px, max {:.2} px",
        r.fit.points.len(),
        r.fit.rms_error_px,
        r.fit.max_error_px
    );
    let _ = writeln!(o, "{:<28} {:>10} {:>10}", "point", "error px", "error mm");
    for p in &r.fit.points {
        let _ = writeln!(o, "{:<28} {:>10.2} {:>10.1}", p.name, p.error_px, p.error_m * 1000.0);
    }
    if let Some(c) = &r.crush {
        let _ = writeln!(o);
        let _ = writeln!(
            o,
            "crush, {} face ({}), width {:.2} m at {:.2} m: RMS {:.3} m, max {:.3} m",
            c.face,
            c.source,
            c.width_m,
            c.offset_m + 0.0,
            c.rms_m,
            c.max_abs_m
        );
        let _ = writeln!(
            o,
            "{:<8} {:>10} {:>12} {:>15} {:>13}",
            "station", "at m", "measured m", "reconstructed m", "difference m"
        );
        for s in &c.stations {
            let f = |x: Option<f64>| x.map_or_else(|| "—".to_string(), |v| format!("{v:.3}"));
            let _ = writeln!(
                o,
                "{:<8} {:>10.3} {:>12} {:>15.3} {:>13}",
                s.station,
                s.position_m,
                f(s.measured_m),
                s.reconstructed_m,
                f(s.difference_m)
            );
        }
    }
    o
}

/// Percentiles per vehicle and how many samples end within the measurements.
pub fn montecarlo(r: &recontour_uncertainty::montecarlo::McResult) -> String {
    use recontour_uncertainty::stats::Stats;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "Monte Carlo: {} samples (seed {}), {} completed, {} refused by the engine · engine {} · scenario sha256 {}",
        r.samples_requested,
        r.seed,
        r.completed,
        r.failed,
        r.engine.version,
        &r.scenario_sha256[..12.min(r.scenario_sha256.len())]
    );
    let _ = writeln!(o, "\n{:<34} {:>10} {:>10} {:>10}", "varied input", "p5", "p50", "p95");
    for p in &r.parameters {
        if let Some(s) = &p.stats {
            let label = recontour_uncertainty::with_unit(&p.label, &p.path);
            let _ = writeln!(o, "{:<34} {:>10.3} {:>10.3} {:>10.3}", label, s.p5, s.p50, s.p95);
        }
    }
    let _ = writeln!(
        o,
        "\n{:<10} {:<24} {:>10} {:>10} {:>10} {:>17} {:>17} {:>17}",
        "vehicle", "quantity", "p5", "p50", "p95", "95 % CI of p5", "of p50", "of p95"
    );
    for v in &r.vehicles {
        let rows: [(&str, &Option<Stats>); 6] = [
            ("delta-V km/h", &v.delta_v_kmh),
            ("vf km/h", &v.vf_kmh),
            ("Ed kJ", &v.deformation_energy_j),
            ("rest x m", &v.rest_x_m),
            ("rest y m", &v.rest_y_m),
            ("rest heading deg", &v.rest_heading_deg),
        ];
        for (name, s) in rows {
            if let Some(s) = s {
                let k = if name == "Ed kJ" { 1e-3 } else { 1.0 };
                let ci = |iv: Option<[Option<f64>; 2]>| iv.map_or("—".to_string(), |iv| interval_text(&iv, k, 2));
                let iv = s.ci95.as_ref();
                let _ = writeln!(
                    o,
                    "{:<10} {:<24} {:>10} {:>10} {:>10} {:>17} {:>17} {:>17}",
                    v.id,
                    name,
                    fixed(s.p5 * k, 2),
                    fixed(s.p50 * k, 2),
                    fixed(s.p95 * k, 2),
                    ci(iv.map(|c| c.p5)),
                    ci(iv.map(|c| c.p50)),
                    ci(iv.map(|c| c.p95))
                );
            }
        }
        if v.not_at_rest > 0 {
            let _ = writeln!(o, "{:<10} still moving at the end of the run in {} samples", v.id, v.not_at_rest);
        }
        let _ = writeln!(
            o,
            "{:<10} within the measured rest position: {} · within the measured crush: {}",
            v.id,
            fraction(v.within_rest_fraction, v.within_rest_fraction_ci95),
            fraction(v.within_crush_fraction, v.within_crush_fraction_ci95)
        );
    }
    if r.within_all_fraction.is_some() {
        let _ = writeln!(
            o,
            "\nwithin every measurement: {} of the completed samples",
            fraction(r.within_all_fraction, r.within_all_fraction_ci95)
        );
    }
    let _ = writeln!(
        o,
        "\n95 % CI: where the percentile of all possible runs lies, with at least 95 % confidence, from these \
         samples' order statistics\n(no distribution assumed; the sampling error only, not the model's); \
         ≤ or ≥ where too few samples bound the other side. Fractions: exact (Clopper–Pearson) intervals."
    );
    o
}

/// A fraction of samples as a percentage with its 95 % interval.
fn fraction(f: Option<f64>, ci: Option<[f64; 2]>) -> String {
    f.map_or("not measured".to_string(), |f| fraction_text(f, ci))
}

/// The fitted unknowns, the residuals and the sensitivities.
pub fn fit(r: &recontour_uncertainty::fit::FitResult) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "Backward fit: {} ({}), {} evaluations, cost {:.4} · engine {}",
        if r.converged { "converged" } else { "NOT converged" },
        r.termination,
        r.evaluations,
        r.cost,
        r.engine.version
    );
    let _ = writeln!(o, "\n{:<34} {:>10} {:>10} {:>10} {:>18}", "unknown", "start", "fitted", "± 1 se", "bounds");
    for u in &r.unknowns {
        let se = u.standard_error.map_or("—".to_string(), |s| format!("{s:.3}"));
        let _ = writeln!(
            o,
            "{:<34} {:>10.3} {:>10.3} {:>10} {:>18}{}",
            recontour_uncertainty::with_unit(&u.label, &u.path),
            u.start,
            u.value,
            se,
            format!("[{}, {}]", u.min, u.max),
            if u.at_bound { "  AT A BOUND" } else { "" }
        );
    }
    let _ = writeln!(o, "\n{:<24} {:>10} {:>10} {:>8} {:>10}", "measurement", "measured", "computed", "sd", "(c-m)/sd");
    for x in &r.residuals {
        let c = x.computed.map_or("—".to_string(), |c| format!("{c:.3}"));
        // The unit is the measurement's (measured, computed, sd); the last column has none.
        let name = format!("{} ({})", x.measurement, x.unit);
        let _ = writeln!(o, "{:<24} {:>10.3} {:>10} {:>8.3} {:>10.2}", name, x.measured, c, x.sd, x.normalised);
        if let Some(n) = &x.note {
            let _ = writeln!(o, "    {n}");
        }
    }
    let _ = writeln!(o, "\nsensitivity: {}", r.sensitivity.note);
    for i in &r.sensitivity.to_inputs {
        let changes: Vec<String> =
            i.change.iter().zip(&r.unknowns).map(|(c, u)| format!("{} {:+.3}", u.label, c)).collect();
        let label = recontour_uncertainty::with_unit(&i.label, &i.path);
        let _ = writeln!(o, "  {label} {:+} (from {}): {}", i.step, i.nominal, changes.join(", "));
    }
    o
}
