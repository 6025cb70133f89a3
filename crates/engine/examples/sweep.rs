//! Times the oblique offset example (dt 5 ms, 50 nodes, tyres, run-out to rest) over a grid of
//! the Monte Carlo example's parameter box, one line per case: where the samples' cost comes from
//! (contact steps, Newton iterations), which a single benchmark case cannot show.
//! `cargo run --release -p recontour-engine --example sweep -- [speed_a speed_b heading_b mu [reps]]`;
//! without arguments it runs the whole grid, three repetitions each, and prints the best time.

use recontour_engine::{NoObserver, RunOptions, simulate};

fn main() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenarios/oblique-offset.json");
    let text = std::fs::read_to_string(path).expect("example scenario");
    let base: serde_json::Value = serde_json::from_str(&text).expect("json");
    let args: Vec<f64> = std::env::args().skip(1).map(|x| x.parse().expect("a number")).collect();
    let reps = args.get(4).map_or(3, |r| *r as usize).max(1);
    let axis = |i: usize, grid: &[f64]| if args.len() >= 4 { vec![args[i]] } else { grid.to_vec() };
    for va in axis(0, &[45.0, 50.0, 55.0]) {
        for vb in axis(1, &[35.0, 40.0, 45.0]) {
            for hb in axis(2, &[145.0, 150.0, 155.0]) {
                for mu in axis(3, &[0.7, 0.9]) {
                    let mut v = base.clone();
                    v["vehicles"][0]["velocity"]["speed_kmh"] = va.into();
                    v["vehicles"][1]["velocity"]["speed_kmh"] = vb.into();
                    v["vehicles"][1]["position"]["heading_deg"] = hb.into();
                    v["environment"]["road_friction"] = mu.into();
                    v["solver"]["time_step_ms"] = 5.0.into();
                    v["solver"]["nodes_per_vehicle"] = 50.into();
                    let s = recontour_engine::json::parse_scenario(&v.to_string()).expect("valid scenario");
                    let mut best = f64::INFINITY;
                    let mut last = None;
                    for _ in 0..reps {
                        let t = std::time::Instant::now();
                        last = Some(simulate(&s, &RunOptions::default(), &mut NoObserver).expect("runs"));
                        best = best.min(t.elapsed().as_secs_f64() * 1e3);
                    }
                    let r = last.expect("one run");
                    let d = serde_json::to_value(&r.diagnostics).expect("json");
                    println!(
                        "A {va} km/h, B {vb} km/h at {hb} deg, mu {mu}: {best:.2} ms, steps {}, contact steps {}, Newton {}, line search {}, unconverged {}, rest at {}",
                        d["steps"],
                        d["contact_steps"],
                        d["newton_iterations"],
                        d["line_search_evaluations"],
                        d["unconverged_steps"],
                        r.vehicles[0].rest.as_ref().map_or("none (max_time_s)".into(), |x| format!("{:.3} s", x.t_s)),
                    );
                }
            }
        }
    }
}
