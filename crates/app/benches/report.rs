//! A report of the demo case with ten photos, an overlay and every figure: the whole build,
//! from the store to the PDF bytes (photos decoded and scaled, figures drawn, fonts embedded).

use criterion::{Criterion, criterion_group, criterion_main};
use recontour_app::{add_photo, demo, photos, reports};
use recontour_photo::synthetic;
use recontour_store::Store;

/// The allocator of the product's binaries (see the workspace's `mimalloc` dependency), so that
/// the figures are theirs.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn bench(c: &mut Criterion) {
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().expect("runtime");
    let dir = tempfile::tempdir().expect("tmp");
    let store: Store = rt.block_on(async {
        let (store, _) = Store::open(&dir.path().join("cases.sqlite"), "bench").await.expect("open");
        demo::seed_demo_case(&store).await.expect("seed");
        let d = store.case_detail(demo::DEMO_CASE).await.expect("case");
        let run = d.runs[0].uuid.clone();
        let view = recontour_app::run_view(&store, &run).await.expect("run");
        let a4 = view.result.vehicles.iter().find(|v| v.id == "a4").expect("a4").clone();
        let cam = synthetic::camera();
        let mut first = None;
        for k in 0..10 {
            // 12-megapixel-class photos of the scene (4000 × 2667), each different.
            let contour: Vec<[f64; 2]> = a4.contour_final_m.iter().map(|q| [q[0] + 0.03 * f64::from(k), q[1]]).collect();
            let img = synthetic::wreck_photo(&contour, &cam, 1200, 800);
            let big = image::imageops::resize(&img, 4000, 2667, image::imageops::FilterType::Triangle);
            let png = recontour_photo::png::encode(&big, &[]);
            let p = add_photo(&store, demo::DEMO_CASE, &png, &format!("photo-{k}.png"), "scene", None, &[]).await.expect("photo");
            first.get_or_insert(p.photo.uuid);
        }
        let spec = serde_json::json!({
            "format": "recontour-photo-points/1", "plane": "vehicle",
            "points": synthetic::marker_points(&cam).into_iter().map(|mut p| { p.px = [p.px[0] * 4000.0 / 1200.0, p.px[1] * 2667.0 / 800.0]; p }).collect::<Vec<_>>(),
            "crush": { "crush_m": a4.crush_profile_m },
        })
        .to_string();
        photos::case_overlay(&store, demo::DEMO_CASE, &first.expect("a photo"), &run, "a4", &spec, true).await.expect("overlay");
        store
    });
    let mut g = c.benchmark_group("report");
    g.sample_size(10);
    g.bench_function("demo case, ten 4000x2667 photos, overlay, all figures", |b| {
        b.iter(|| {
            rt.block_on(reports::build_report(&store, demo::DEMO_CASE, None, recontour_report::Paper::A4, None, false))
                .expect("report")
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
