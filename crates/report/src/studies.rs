//! The report's "Uncertainty and backward reconstruction" section: the Monte Carlo studies and
//! backward fits recorded for the reported scenario version.

use recontour_uncertainty::distribution::Distribution;
use recontour_uncertainty::fit::FitResult;
use recontour_uncertainty::montecarlo::McResult;
use recontour_uncertainty::stats::{PercentileIntervals, fraction_text, interval_text};

use crate::figures::{Key, Shape, color, plan, plot};
use crate::layout::{Align, Col, Layout};
use crate::sections::{col, f, to_the_second};

/// A recorded study, as the report prints it.
pub enum ReportStudy {
    /// `measured_rest`: per vehicle, the scenario's `measured.rest` (x, y) if any.
    Montecarlo {
        run_uuid: String,
        created_at: String,
        result: Box<McResult>,
        measured_rest: Vec<Option<[f64; 2]>>,
    },
    Fit {
        run_uuid: String,
        created_at: String,
        result: Box<FitResult>,
    },
}

/// Samples drawn in the scatter of rest positions (the statistics use every sample).
const SCATTER_SAMPLES: usize = 2000;

fn distribution(d: &Distribution) -> String {
    match d {
        Distribution::Uniform { min, max } => format!("uniform [{min}, {max}]"),
        Distribution::Normal { mean, sd, min, max } => {
            let mut s = format!("normal, mean {}, sd {sd}", mean.map_or("nominal".into(), |m| m.to_string()));
            if min.is_some() || max.is_some() {
                s += &format!(
                    ", within [{}, {}]",
                    min.map_or("−∞".into(), |v| v.to_string()),
                    max.map_or("∞".into(), |v| v.to_string())
                );
            }
            s
        }
        Distribution::Triangular { min, mode, max } => {
            format!("triangular [{min}, {max}], mode {}", mode.map_or("nominal".into(), |m| m.to_string()))
        }
    }
}

pub fn section(l: &mut Layout, studies: &[ReportStudy]) {
    l.heading(1, "Uncertainty and backward reconstruction");
    if studies.is_empty() {
        l.para(
            "No uncertainty analysis (Monte Carlo or backward fit) has been recorded for this scenario version. The \
             figures above are the result of one run with the inputs of section 4; their sensitivity to those inputs \
             has not been quantified in this report.",
        );
        return;
    }
    for s in studies {
        match s {
            ReportStudy::Montecarlo { run_uuid, created_at, result, measured_rest } => {
                montecarlo(l, run_uuid, created_at, result, measured_rest)
            }
            ReportStudy::Fit { run_uuid, created_at, result } => fit(l, run_uuid, created_at, result),
        }
    }
}

/// The summary's account of the studies: the impact speeds of the reported run are inputs, so a
/// reader of the summary must learn there what the fits and Monte Carlo studies made of them.
pub fn summary(studies: &[ReportStudy]) -> String {
    if studies.is_empty() {
        return "The pre-impact speeds, headings and positions above are inputs of the scenario, not findings of \
                this run; no Monte Carlo study or backward fit of them has been recorded (see \"Uncertainty and \
                backward reconstruction\")."
            .into();
    }
    let mut out = vec![
        "The pre-impact speeds, headings and positions above are inputs of the scenario; what the recorded studies \
         (section \"Uncertainty and backward reconstruction\") make of them:"
            .to_string(),
    ];
    let mut items = Vec::new();
    for s in studies {
        match s {
            ReportStudy::Fit { run_uuid, created_at, result: r } => {
                let values: Vec<String> = r
                    .unknowns
                    .iter()
                    .map(|u| {
                        let unit = match recontour_uncertainty::unit_of(&u.path) {
                            "" => String::new(),
                            u => format!(" {u}"),
                        };
                        // A friction or a brake fraction needs two decimals, a speed or a mass one.
                        let d = if u.value.abs() < 10.0 { 2 } else { 1 };
                        let se = u.standard_error.map_or(String::new(), |e| format!(" ± {}", f(e, d)));
                        let bound = if u.at_bound { " (at a bound of its range)" } else { "" };
                        format!("{} {}{se}{unit}{bound}", u.label, f(u.value, d))
                    })
                    .collect();
                let se =
                    if r.unknowns.iter().any(|u| u.standard_error.is_some()) { " (± one standard error)" } else { "" };
                items.push(format!(
                    "the backward fit {} of {} gives {}{se}{}",
                    short(run_uuid),
                    to_the_second(created_at),
                    values.join(", "),
                    if r.converged { "" } else { ", but its search did NOT converge, so these are not a best fit" }
                ));
            }
            ReportStudy::Montecarlo { run_uuid, created_at, result: r, .. } => {
                let dv: Vec<String> = r
                    .vehicles
                    .iter()
                    .filter_map(|v| {
                        v.delta_v_kmh.as_ref().map(|st| format!("{} {} to {} km/h", v.id, f(st.p5, 1), f(st.p95, 1)))
                    })
                    .collect();
                let within = r.within_all_fraction.map_or(String::new(), |x| {
                    format!(
                        ", and {} of its runs agree with every measurement",
                        fraction_text(x, r.within_all_fraction_ci95)
                    )
                });
                items.push(format!(
                    "in the Monte Carlo study {} of {} ({} runs), delta-V lies between the 5th and 95th percentiles \
                     {}{within}",
                    short(run_uuid),
                    to_the_second(created_at),
                    r.completed,
                    dv.join(", ")
                ));
            }
        }
    }
    out.push(items.join("; ") + ".");
    out.join(" ")
}

/// A run's identifier as the summary cites it (the tables give it whole).
fn short(uuid: &str) -> &str {
    uuid.get(..8).unwrap_or(uuid)
}

fn montecarlo(l: &mut Layout, uuid: &str, created: &str, r: &McResult, measured: &[Option<[f64; 2]>]) {
    l.heading(2, &format!("Monte Carlo study, {} samples", r.samples_requested));
    l.para(&format!(
        "Study {uuid} of {created}: the scenario was run {} times with the inputs below drawn at random (seed {}, \
         {}); {} runs completed{}. Percentiles are {}. Each run is the full RODM impact and run-out, engine {}.",
        r.samples_requested,
        r.seed,
        r.generator,
        r.completed,
        if r.failed > 0 {
            format!(" and {} were refused by the engine's input checks", r.failed)
        } else {
            String::new()
        },
        r.percentile_method,
        r.engine.version
    ));
    let rows: Vec<Vec<String>> = r
        .spec
        .parameters
        .iter()
        .zip(&r.parameters)
        .map(|(p, s)| {
            let st = s.stats.as_ref();
            vec![
                recontour_uncertainty::with_unit(&s.label, &s.path),
                f(s.nominal, 3),
                distribution(&p.distribution),
                st.map_or("—".into(), |st| f(st.p5, 3)),
                st.map_or("—".into(), |st| f(st.p95, 3)),
            ]
        })
        .collect();
    l.table(
        &[
            col("Varied input", 2.4, Align::Left),
            col("Nominal", 1.0, Align::Right),
            col("Distribution", 2.8, Align::Left),
            col("Drawn p5", 1.0, Align::Right),
            col("Drawn p95", 1.0, Align::Right),
        ],
        &rows,
    );
    let mut rows = Vec::new();
    for v in &r.vehicles {
        for (name, st, k, d) in [
            ("delta-V (km/h)", &v.delta_v_kmh, 1.0, 1),
            ("vf (km/h)", &v.vf_kmh, 1.0, 1),
            ("Ed (kJ)", &v.deformation_energy_j, 1e-3, 1),
            ("rest x (m)", &v.rest_x_m, 1.0, 2),
            ("rest y (m)", &v.rest_y_m, 1.0, 2),
            ("rest heading (deg)", &v.rest_heading_deg, 1.0, 1),
        ] {
            if let Some(st) = st {
                let ci = |pick: fn(&PercentileIntervals) -> [Option<f64>; 2]| {
                    st.ci95.as_ref().map_or("—".into(), |c| interval_text(&pick(c), k, d))
                };
                rows.push(vec![
                    v.id.clone(),
                    name.into(),
                    f(st.p5 * k, d),
                    f(st.p50 * k, d),
                    f(st.p95 * k, d),
                    ci(|c| c.p5),
                    ci(|c| c.p50),
                    ci(|c| c.p95),
                    st.n.to_string(),
                ]);
            }
        }
    }
    l.table(
        &[
            col("Vehicle", 1.0, Align::Left),
            col("Quantity", 1.9, Align::Left),
            col("p5", 0.8, Align::Right),
            col("p50", 0.8, Align::Right),
            col("p95", 0.8, Align::Right),
            col("CI of p5", 1.45, Align::Right),
            col("CI of p50", 1.45, Align::Right),
            col("CI of p95", 1.45, Align::Right),
            col("Runs", 0.75, Align::Right),
        ],
        &rows,
    );
    l.para(
        "The confidence intervals (CI, 95 %) say how far each percentile of these runs can be from the percentile of all \
         possible runs with these input distributions: the percentile lies within its interval with at least 95 % \
         confidence. They come from the runs' order statistics and assume no distribution; they are the sampling \
         error alone, not the model's. A bound written ≤ or ≥ has its other side open: too few runs to bound it. \
         The fractions of runs within the measurements carry exact (Clopper–Pearson) 95 % intervals.",
    );
    let a = r.spec.acceptance.as_ref();
    let tol = |v: Option<f64>| v.map_or("—".into(), |v| v.to_string());
    let pct = |x: Option<f64>, ci: Option<[f64; 2]>| x.map_or(String::new(), |x| fraction_text(x, ci));
    for v in &r.vehicles {
        let rest = v.within_rest_fraction.map_or("no rest position was measured".into(), |x| {
            format!(
                "within the measured rest position (distance ≤ {} m, heading ≤ {}°) in {} of the completed runs",
                tol(a.and_then(|a| a.rest_distance_m)),
                tol(a.and_then(|a| a.rest_heading_deg)),
                pct(Some(x), v.within_rest_fraction_ci95)
            )
        });
        let crush = v.within_crush_fraction.map_or("no crush was measured".into(), |x| {
            format!(
                "within the measured crush (RMS ≤ {} m) in {}",
                tol(a.and_then(|a| a.crush_rms_m)),
                pct(Some(x), v.within_crush_fraction_ci95)
            )
        });
        let moving = if v.not_at_rest > 0 {
            format!("; still moving at the end of {} runs", v.not_at_rest)
        } else {
            String::new()
        };
        l.para(&format!("{}: {rest}; {crush}{moving}.", v.id));
    }
    if r.within_all_fraction.is_some() {
        l.para(&format!(
            "Runs within every measurement of every vehicle: {}.",
            pct(r.within_all_fraction, r.within_all_fraction_ci95)
        ));
    }
    // Histograms of delta-V as step lines, one per vehicle, on one axis.
    let series: Vec<(String, Vec<f64>, Vec<f64>)> = r
        .vehicles
        .iter()
        .filter_map(|v| {
            let h = &v.delta_v_kmh.as_ref()?.histogram;
            let mut xs = vec![h.edges[0]];
            let mut ys = vec![0.0];
            for (k, &c) in h.counts.iter().enumerate() {
                xs.extend([h.edges[k], h.edges[k + 1]]);
                ys.extend([c as f64, c as f64]);
            }
            xs.push(h.edges[h.edges.len() - 1]);
            ys.push(0.0);
            Some((format!("delta-V of {}", v.id), xs, ys))
        })
        .collect();
    if !series.is_empty() {
        l.figure(170.0, "Distribution of delta-V over the runs (histogram, runs per bin).", |l, a| {
            plot(l, a, &series, "delta-V (km/h)", "runs")
        });
    }
    // Scatter of rest positions, with the measured rest and its acceptance circle.
    let mut shapes = Vec::new();
    let mut keys: Vec<Key> = Vec::new();
    // The engine always states the acceptance distance; a result without it gets no circle
    // rather than one of a guessed size.
    let radius = a.and_then(|a| a.rest_distance_m);
    for (j, v) in r.vehicles.iter().enumerate() {
        let c = color(j);
        let mut any = false;
        for s in r.samples.iter().take(SCATTER_SAMPLES) {
            if let Some(p) = s.vehicles.get(j).and_then(|sv| sv.rest.as_ref()) {
                let d = 0.06;
                shapes.push(Shape {
                    points: vec![[p.x_m - d, p.y_m], [p.x_m + d, p.y_m]],
                    closed: false,
                    color: c.clone(),
                    width: 0.5,
                    dash: false,
                });
                shapes.push(Shape {
                    points: vec![[p.x_m, p.y_m - d], [p.x_m, p.y_m + d]],
                    closed: false,
                    color: c.clone(),
                    width: 0.5,
                    dash: false,
                });
                any = true;
            }
        }
        if any {
            keys.push((c.clone(), false, format!("rest of {} (one cross per run)", v.id)));
        }
        if let (Some(m), Some(radius)) = (measured.get(j).copied().flatten(), radius) {
            shapes.push(Shape {
                points: (0..32)
                    .map(|k| {
                        let t = std::f64::consts::TAU * k as f64 / 32.0;
                        [m[0] + radius * t.cos(), m[1] + radius * t.sin()]
                    })
                    .collect(),
                closed: true,
                color: c.clone(),
                width: 1.0,
                dash: true,
            });
            keys.push((c, true, format!("measured rest of {}, {radius} m around it", v.id)));
        }
    }
    if !shapes.is_empty() {
        let shown = r.samples.len().min(SCATTER_SAMPLES);
        l.figure(260.0, &format!("Rest positions of the vehicles' centres of gravity in {shown} runs."), |l, a| {
            plan(l, a, &shapes, &keys, &[], "scene frame")
        });
    }
}

fn fit(l: &mut Layout, uuid: &str, created: &str, r: &FitResult) {
    l.heading(2, "Backward reconstruction (fit)");
    l.para(&format!(
        "Fit {uuid} of {created}: the unknowns below were varied within their bounds until the runs reproduced the \
         measurements best, minimising the sum of squared differences each divided by its standard deviation \
         (cost {}). Method: {}. The search {} after {} runs ({}).",
        f(r.cost, 4),
        r.method,
        if r.converged { "converged" } else { "did NOT converge" },
        r.evaluations,
        r.termination
    ));
    let rows: Vec<Vec<String>> = r
        .unknowns
        .iter()
        .map(|u| {
            vec![
                recontour_uncertainty::with_unit(&u.label, &u.path),
                f(u.start, 2),
                f(u.value, 2),
                u.standard_error.map_or("—".into(), |s| f(s, 2)),
                format!("[{}, {}]{}", u.min, u.max, if u.at_bound { " at a bound" } else { "" }),
            ]
        })
        .collect();
    l.table(
        &[
            col("Unknown", 2.6, Align::Left),
            col("Start", 1.0, Align::Right),
            col("Fitted", 1.0, Align::Right),
            col("± 1 s.e.", 1.0, Align::Right),
            col("Bounds", 1.6, Align::Left),
        ],
        &rows,
    );
    let rows: Vec<Vec<String>> = r
        .residuals
        .iter()
        .map(|x| {
            vec![
                format!("{} ({})", x.measurement, x.unit),
                f(x.measured, 3),
                x.computed.map_or("—".into(), |c| f(c, 3)),
                f(x.sd, 3),
                f(x.normalised, 2),
            ]
        })
        .collect();
    l.table(
        &[
            col("Measurement", 2.6, Align::Left),
            col("Measured", 1.0, Align::Right),
            col("Computed", 1.0, Align::Right),
            col("s.d.", 0.8, Align::Right),
            col("(c − m)/s.d.", 1.0, Align::Right),
        ],
        &rows,
    );
    for x in r.residuals.iter().filter_map(|x| x.note.as_ref().map(|n| (x, n))) {
        l.para(&format!("{}: {}", x.0.measurement, x.1));
    }
    l.para(&format!("Sensitivity: {}.", r.sensitivity.note));
    if !r.sensitivity.to_inputs.is_empty() && r.sensitivity.identifiable {
        let titles: Vec<String> =
            r.unknowns.iter().map(|u| recontour_uncertainty::with_unit(&u.label, &u.path)).collect();
        let mut cols = vec![col("Input changed", 2.4, Align::Left), col("Change", 1.2, Align::Right)];
        for t in &titles {
            cols.push(Col { title: t.as_str(), share: 1.2, align: Align::Right });
        }
        let rows: Vec<Vec<String>> = r
            .sensitivity
            .to_inputs
            .iter()
            .map(|i| {
                let label = recontour_uncertainty::with_unit(&i.label, &i.path);
                let mut row = vec![format!("{label} (from {})", f(i.nominal, 3)), format!("{:+}", i.step)];
                row.extend(i.change.iter().map(|c| format!("{c:+.2}")));
                row
            })
            .collect();
        l.table(&cols, &rows);
    }
}
