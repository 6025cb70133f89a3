//! The measured crush profile against the reconstructed one, station by station.
//!
//! The stations are the result's (`crush_face`, `crush_width_m`, `crush_offset_m`), and the
//! crush of a digitised edge is measured by the engine's own [`station_crush`], so that both
//! profiles mean exactly the same thing.

use recontour_engine::geometry::V2;
use recontour_engine::result::VehicleResult;
use recontour_engine::sim::{station_crush, station_positions};
use serde::{Deserialize, Serialize};

/// The measured crush: typed in at the six stations, or an edge digitised on the rectified photo.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct MeasuredCrush {
    /// C1..C6 in metres, in the result's station order.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crush_m: Option<Vec<f64>>,
    /// The damaged edge as clicked, in the vehicle frame (metres), in any order along the face.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edge_m: Option<Vec<[f64; 2]>>,
}

impl MeasuredCrush {
    /// What can be checked without the run, so that a points file is refused when it is read,
    /// with its name; `at` is the measurement's path in that file (`"crush."`, or `""`), and the
    /// message starts with the path of the offending value.
    pub fn check(&self, at: &str) -> Result<(), String> {
        match (&self.crush_m, &self.edge_m) {
            (Some(c), None) => {
                if c.len() != 6 {
                    return Err(format!("{at}crush_m: 6 stations (C1..C6) expected, {} given", c.len()));
                }
                if let Some(k) = c.iter().position(|x| !x.is_finite() || *x < 0.0) {
                    return Err(format!("{at}crush_m[{k}]: a crush in metres, 0 or more, expected"));
                }
            }
            (None, Some(e)) => {
                if e.len() < 2 {
                    return Err(format!("{at}edge_m: at least two points along the damaged edge expected"));
                }
                if let Some(k) = e.iter().position(|p| p.iter().any(|x| !x.is_finite())) {
                    return Err(format!("{at}edge_m[{k}]: a point of finite metres expected"));
                }
            }
            _ => {
                let whole = if at.is_empty() { "the measured crush" } else { at.trim_end_matches('.') };
                return Err(format!("{whole}: give exactly one of crush_m (typed) and edge_m (digitised)"));
            }
        }
        Ok(())
    }
}

/// One station of the comparison.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct StationComparison {
    pub station: String,
    /// Lateral position of the station (y on the front and rear, x on the sides), metres.
    pub position_m: f64,
    pub measured_m: Option<f64>,
    pub reconstructed_m: f64,
    /// Reconstructed minus measured, metres; `None` where nothing was measured.
    pub difference_m: Option<f64>,
}

/// Measured against reconstructed crush for one vehicle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct CrushComparison {
    pub vehicle: String,
    pub face: String,
    pub width_m: f64,
    pub offset_m: f64,
    /// `typed` or `digitised`.
    pub source: String,
    pub stations: Vec<StationComparison>,
    /// Root mean square of the differences over the stations that were measured.
    pub rms_m: f64,
    pub max_abs_m: f64,
}

/// Compares `measured` with the vehicle's reconstructed crush profile.
pub fn compare(v: &VehicleResult, measured: &MeasuredCrush) -> Result<CrushComparison, String> {
    let face = v.crush_face.clone().ok_or_else(|| {
        format!("vehicle {}: the run left no crush (no face was damaged), so there is nothing to compare", v.id)
    })?;
    measured.check("")?;
    let (values, source): (Vec<Option<f64>>, &str) = if let Some(c) = &measured.crush_m {
        (c.iter().map(|x| Some(*x)).collect(), "typed")
    } else {
        let und: Vec<V2> = v.contour_undeformed_m.iter().map(|p| V2::new(p[0], p[1])).collect();
        // `check` has made sure the edge is there, with two points or more.
        let mut edge: Vec<V2> = measured.edge_m.iter().flatten().map(|p| V2::new(p[0], p[1])).collect();
        // Clicks may come in either direction; order them along the face so the polyline
        // does not fold back on itself.
        let lateral_y = matches!(face.as_str(), "front" | "rear");
        edge.sort_by(|a, b| if lateral_y { a.y.total_cmp(&b.y) } else { a.x.total_cmp(&b.x) });
        let c = station_crush(&face, v.crush_width_m, v.crush_offset_m, &und, &edge, false)
            .ok_or_else(|| format!("vehicle {}: unknown crush face '{face}'", v.id))?;
        (c.to_vec(), "digitised")
    };
    let at = station_positions(v.crush_width_m, v.crush_offset_m);
    let stations: Vec<StationComparison> = (0..6)
        .map(|k| {
            let rec = v.crush_profile_m.get(k).copied().unwrap_or(0.0);
            StationComparison {
                station: format!("C{}", k + 1),
                position_m: at[k],
                measured_m: values[k],
                reconstructed_m: rec,
                difference_m: values[k].map(|m| rec - m),
            }
        })
        .collect();
    let diffs: Vec<f64> = stations.iter().filter_map(|s| s.difference_m).collect();
    if diffs.is_empty() {
        return Err("the digitised edge reaches none of the six stations; click along the whole damaged span".into());
    }
    let rms = (diffs.iter().map(|d| d * d).sum::<f64>() / diffs.len() as f64).sqrt();
    let max_abs = diffs.iter().map(|d| d.abs()).fold(0.0, f64::max);
    Ok(CrushComparison {
        vehicle: v.id.clone(),
        face,
        width_m: v.crush_width_m,
        offset_m: v.crush_offset_m,
        source: source.into(),
        stations,
        rms_m: rms,
        max_abs_m: max_abs,
    })
}
