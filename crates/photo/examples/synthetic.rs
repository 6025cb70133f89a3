//! Writes a synthetic wreck photo of a vehicle's final contour and the matching points file:
//! `cargo run -p recontour-photo --example synthetic RESULT.json VEHICLE OUT_DIR`.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().collect();
    let [_, result, vehicle, out] = a.as_slice() else {
        return Err("usage: synthetic RESULT.json VEHICLE OUT_DIR".into());
    };
    let r: recontour_engine::SimResult = serde_json::from_str(&std::fs::read_to_string(result)?)?;
    let v = r.vehicles.iter().find(|v| &v.id == vehicle).ok_or("no such vehicle")?;
    let cam = recontour_photo::synthetic::camera();
    let dir = std::path::Path::new(out);
    recontour_photo::synthetic::wreck_photo(&v.contour_final_m, &cam, 1200, 800).save(dir.join("wreck.png"))?;
    let spec = serde_json::json!({
        "format": "recontour-photo-points/1",
        "plane": "vehicle",
        "points": recontour_photo::synthetic::marker_points(&cam),
        "crush": { "crush_m": v.crush_profile_m },
    });
    std::fs::write(dir.join("points.json"), serde_json::to_string_pretty(&spec)?)?;
    Ok(())
}
