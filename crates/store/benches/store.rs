//! Case-store benchmarks: listing and searching 10,000 cases (goal under 50 ms) and importing a
//! 6 MB photo (goal under 100 ms), on a real SQLite file with the store's settings (WAL,
//! synchronous FULL, foreign keys).

use criterion::{Criterion, criterion_group, criterion_main};
use recontour_store::{CaseFields, CaseFilter, NewPhoto, PhotoMeta, Store};

/// The allocator of the product's binaries (see the workspace's `mimalloc` dependency), so that
/// the figures are theirs.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn bench(c: &mut Criterion) {
    let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(1).enable_all().build().expect("runtime");
    let dir = tempfile::tempdir().expect("tmp");
    let store = rt.block_on(async {
        let (s, _) = Store::open(&dir.path().join("bench.sqlite"), "bench").await.expect("open");
        for i in 0..10_000 {
            let f = CaseFields {
                title: format!("Kreuzung {i} Hauptstraße / Ringstraße"),
                client: Some(["Allianz", "HUK-Coburg", "AXA", "Generali"][i % 4].into()),
                accident_date: Some(format!("20{:02}-{:02}-{:02}", 10 + i % 16, 1 + i % 12, 1 + i % 28)),
                notes: "Zeuge: Fahrer B bremste spät; Spuren 12 m.".repeat(5),
                ..CaseFields::default()
            };
            s.create_case(&format!("K-{i:05}"), &f).await.expect("case");
        }
        s
    });
    c.bench_function("list 10000 cases", |b| {
        b.to_async(&rt).iter(|| async {
            let rows = store.list_cases(&CaseFilter::default()).await.expect("list");
            assert_eq!(rows.len(), 10_000);
        })
    });
    c.bench_function("search 10000 cases (text in notes and titles)", |b| {
        b.to_async(&rt).iter(|| async {
            let rows = store
                .list_cases(&CaseFilter { search: Some("ze 12".into()), ..CaseFilter::default() })
                .await
                .expect("search");
            assert!(rows.len() < 10_000);
        })
    });
    let photo: Vec<u8> = (0..6_000_000u32).map(|i| (i.wrapping_mul(2_654_435_761) >> 11) as u8).collect();
    let mut n: u64 = 0;
    c.bench_function("import a 6 MB photo", |b| {
        b.iter(|| {
            n += 1;
            let mut bytes = photo.clone();
            bytes[..8].copy_from_slice(&n.to_le_bytes());
            let meta = PhotoMeta {
                mime: "image/jpeg".into(),
                width_px: 6000,
                height_px: 4000,
                orientation: 1,
                exif_time: None,
                camera: None,
            };
            rt.block_on(store.import_photo(
                "K-00001",
                &NewPhoto {
                    bytes: &bytes,
                    meta,
                    original_name: "IMG.JPG".into(),
                    caption: String::new(),
                    vehicle_label: None,
                    tags: vec![],
                },
            ))
            .expect("import");
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
