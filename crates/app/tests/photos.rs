//! Photos of a case on a real SQLite file: bad photos store nothing, an overlay preview stores
//! nothing, a saved overlay is two case photos that carry their record.

use recontour_app::{add_photo, demo, photos};
use recontour_photo::synthetic;
use recontour_store::Store;

async fn demo_store() -> (tempfile::TempDir, Store) {
    let dir = tempfile::tempdir().expect("temp dir");
    let (store, _) = Store::open(&dir.path().join("cases.sqlite"), "test").await.expect("open");
    demo::seed_demo_case(&store).await.expect("seed");
    (dir, store)
}

#[tokio::test]
async fn truncated_corrupted_and_oversized_photos_store_nothing() {
    let (_dir, store) = demo_store().await;
    let img =
        synthetic::wreck_photo(&[[1.0, 0.5], [-1.0, 0.5], [-1.0, -0.5], [1.0, -0.5]], &synthetic::camera(), 400, 300);
    let png = recontour_photo::png::encode(&img, &[]);
    let before = store.case_detail(demo::DEMO_CASE).await.expect("case");
    let audit_before = store.audit(Some(demo::DEMO_CASE)).await.expect("audit").len();
    let mut corrupted = png.clone();
    for b in &mut corrupted[100..400] {
        *b = !*b;
    }
    // A PNG header that declares 40000 × 40000 pixels in a few bytes: a decompression bomb.
    let mut bomb = png[..33].to_vec();
    bomb[16..24].copy_from_slice(&[0, 0, 0x9c, 0x40, 0, 0, 0x9c, 0x40]);
    for (name, bytes) in [("cut.png", &png[..png.len() / 2]), ("bad.png", &corrupted[..]), ("bomb.png", &bomb[..])] {
        let e = add_photo(&store, demo::DEMO_CASE, bytes, name, "", None, &[]).await.expect_err(name);
        assert!(e.to_string().starts_with(&format!("{name}: ")), "{e}");
    }
    let after = store.case_detail(demo::DEMO_CASE).await.expect("case");
    assert_eq!(after.photos.len(), before.photos.len(), "nothing stored");
    assert_eq!(store.audit(Some(demo::DEMO_CASE)).await.expect("audit").len(), audit_before);
    // The good one is stored once; the same bytes again are recognised by their hash.
    let first = add_photo(&store, demo::DEMO_CASE, &png, "good.png", "", None, &[]).await.expect("stored");
    let again = add_photo(&store, demo::DEMO_CASE, &png, "copy.png", "", None, &[]).await.expect("known");
    assert!(!first.already_in_case && again.already_in_case);
    assert_eq!(first.photo.uuid, again.photo.uuid);
}

#[tokio::test]
async fn a_saved_overlay_is_two_case_photos_carrying_their_record() {
    let (_dir, store) = demo_store().await;
    let d = store.case_detail(demo::DEMO_CASE).await.expect("case");
    let run = &d.runs[0];
    let view = recontour_app::run_view(&store, &run.uuid).await.expect("run");
    let a4 = view.result.vehicles.iter().find(|v| v.id == "a4").expect("a4");
    let cam = synthetic::camera();
    let png = recontour_photo::png::encode(&synthetic::wreck_photo(&a4.contour_final_m, &cam, 1200, 800), &[]);
    let photo =
        add_photo(&store, demo::DEMO_CASE, &png, "a4-rear.png", "A4 rear", Some("a4"), &[]).await.expect("photo");
    let spec = serde_json::json!({
        "format": "recontour-photo-points/1", "plane": "vehicle",
        "points": synthetic::marker_points(&cam), "crush": { "crush_m": a4.crush_profile_m },
    })
    .to_string();

    let preview = photos::case_overlay(&store, demo::DEMO_CASE, &photo.photo.uuid, &run.uuid, "a4", &spec, false)
        .await
        .expect("preview");
    assert!(preview.stored.is_empty() && preview.top_view_url.starts_with("data:image/png;base64,"));
    assert_eq!(store.case_detail(demo::DEMO_CASE).await.expect("case").photos.len(), 1, "a preview stores nothing");
    assert!(preview.record.fit.max_error_px < 1e-6 && preview.record.crush.as_ref().expect("crush").rms_m < 1e-12);
    assert_eq!(preview.record.result_sha256, run.result_sha256);
    assert_eq!(preview.record.photo_sha256, photo.photo.sha256);

    let saved = photos::case_overlay(&store, demo::DEMO_CASE, &photo.photo.uuid, &run.uuid, "a4", &spec, true)
        .await
        .expect("saved");
    assert_eq!(saved.stored.len(), 2);
    let after = store.case_detail(demo::DEMO_CASE).await.expect("case");
    let overlays: Vec<_> = after.photos.iter().filter(|p| p.tags.iter().any(|t| t == "overlay")).collect();
    assert_eq!(overlays.len(), 2);
    for p in overlays {
        assert_eq!(p.vehicle_label.as_deref(), Some("a4"));
        assert!(
            p.tags.contains(&format!("run:{}", run.uuid)) && p.tags.contains(&format!("source:{}", photo.photo.uuid))
        );
        let bytes = store.blob(&p.sha256).await.expect("bytes");
        let rec = recontour_photo::png::text(&bytes, recontour_photo::overlay::PNG_KEYWORD).expect("record in the PNG");
        let rec: serde_json::Value = serde_json::from_str(&rec).expect("json");
        assert_eq!(rec["result_sha256"], run.result_sha256.as_str());
    }

    // Bad points name the place; a run of another case or a missing photo is refused.
    let e = photos::case_overlay(&store, demo::DEMO_CASE, &photo.photo.uuid, &run.uuid, "a4", "{\"format\": 1}", false)
        .await
        .expect_err("bad spec");
    assert!(e.to_string().contains("at format"), "{e}");
    let e =
        photos::case_overlay(&store, demo::DEMO_CASE, "nope", &run.uuid, "a4", &spec, false).await.expect_err("photo");
    assert!(e.to_string().contains("no photo nope"), "{e}");
    let img = photos::photo_image(&store, demo::DEMO_CASE, &photo.photo.uuid, 300).await.expect("image");
    assert_eq!((img.width_px, img.height_px), (1200, 800));
    assert!((img.scale - 4.0).abs() < 1e-12);

    // The cache gives the same copy, and the second time without decoding; a copy that would
    // pass its size limit pushes the oldest out.
    let cache = photos::DisplayCache::new(img.data_url.len() + 1);
    let first = cache.photo_image(&store, demo::DEMO_CASE, &photo.photo.uuid, 300).await.expect("cached");
    assert_eq!(first.data_url, img.data_url);
    assert_eq!(cache.stats(), (1, 0));
    let again = cache.photo_image(&store, demo::DEMO_CASE, &photo.photo.uuid, 300).await.expect("again");
    assert_eq!(again.data_url, img.data_url);
    assert_eq!(cache.stats(), (1, 1));
    let small = cache.photo_image(&store, demo::DEMO_CASE, &photo.photo.uuid, 100).await.expect("small");
    assert!(small.data_url.len() < img.data_url.len() / 2);
    assert_eq!(cache.stats().0, 1, "the 300 px copy made room for the 100 px one");
    let e = cache.photo_image(&store, demo::DEMO_CASE, "nope", 300).await.expect_err("missing");
    assert!(e.to_string().contains("no photo nope"), "{e}");
}
