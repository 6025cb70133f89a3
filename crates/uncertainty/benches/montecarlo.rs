//! Monte Carlo on the two-car oblique offset example with tyres (impact and run-out to rest, 50
//! nodes per vehicle, dt = 5 ms), on every core: 1,000 samples per iteration. The README's goal is
//! for 10,000 samples, ten times this; ten iterations of 10,000 would take about 20 minutes here.

use criterion::{Criterion, criterion_group, criterion_main};
use recontour_uncertainty::{Unmonitored, montecarlo};

/// The allocator of the product's binaries (see the workspace's `mimalloc` dependency), so that
/// the figures are theirs.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn oblique() -> recontour_engine::Scenario {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenarios/oblique-offset.json");
    let text = std::fs::read_to_string(path).expect("example scenario");
    let mut s = recontour_engine::json::parse_scenario(&text).expect("valid scenario");
    let sol = s.solver.get_or_insert_with(Default::default);
    sol.time_step_ms = Some(5.0);
    sol.nodes_per_vehicle = Some(50);
    s.environment.road_friction = 0.8;
    s
}

fn spec() -> montecarlo::Spec {
    montecarlo::parse_spec(include_str!("../../../examples/uncertainty/oblique-offset.montecarlo.json"))
        .expect("example spec")
}

fn samples(c: &mut Criterion) {
    let (s, spec) = (oblique(), spec());
    let mut g = c.benchmark_group("montecarlo");
    g.sample_size(10);
    g.warm_up_time(std::time::Duration::from_millis(1));
    g.bench_function("1000 samples, oblique offset, impact and run-out, dt 5 ms", |b| {
        b.iter(|| montecarlo::run(std::hint::black_box(&s), &spec, 1000, 1, &Unmonitored).expect("runs"))
    });
    g.finish();
}

criterion_group!(benches, samples);
criterion_main!(benches);
