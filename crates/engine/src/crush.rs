//! CRASH3 crush energy (NHTSA's CRASH3 as the method page states it) and the delta-V it implies.
//!
//! For a crush profile of `N` equally spaced stations `C1..CN` over the crush width `L`, with the
//! crush linear between stations, the energy is the integral over the width of
//! `A·C + B·C²/2 + G` (`G = A²/2B`, the energy absorbed before any crush remains), times the
//! PDOF correction `1 + tan² alpha`. For six stations this is the familiar
//! `(L/5)[(A/2)(C1+2C2+2C3+2C4+2C5+C6) + (B/6)(C1²+2C2²+…+C6²+C1C2+…+C5C6) + 5G](1 + tan² alpha)`.
//! Two vehicles: the closing speed that dissipates `E1 + E2` in a central impact, and the delta-V
//! of each from momentum; with restitution `e` the dissipated energy is `(1 - e²)` of the
//! compression energy, so the delta-V grows by `sqrt((1 + e) / (1 - e))`.

use serde::{Deserialize, Serialize};

use crate::error::InputError;
use crate::scenario::{Check, limits};

pub const CRUSH_FORMAT: &str = "recontour-crush/1";
pub const CRUSH_RESULT_FORMAT: &str = "recontour-crush-result/1";
const KMH: f64 = 3.6;

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct CrushInput {
    pub format: String,
    #[serde(default)]
    pub name: String,
    /// One vehicle (into a rigid barrier) or two (into each other).
    pub vehicles: Vec<CrushVehicle>,
    /// Restitution of the impact, for the second set of delta-V figures (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restitution: Option<f64>,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct CrushVehicle {
    pub id: String,
    pub mass_kg: f64,
    pub a_n_per_m: f64,
    pub b_n_per_m2: f64,
    /// Crush width L.
    pub width_m: f64,
    /// 2, 4 or 6 stations, equally spaced over the width.
    pub crush_m: Vec<f64>,
    /// Principal direction of force relative to the face's normal (the CRASH3 correction).
    #[serde(default)]
    pub pdof_deg: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct CrushResult {
    pub format: String,
    pub vehicles: Vec<CrushVehicleResult>,
    pub total_energy_j: f64,
    pub restitution: f64,
    /// Two vehicles: the central closing speed that dissipates the total energy.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closing_speed_kmh: Option<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct CrushVehicleResult {
    pub id: String,
    pub energy_j: f64,
    /// The part due to `G` (energy absorbed before crush remains).
    pub g_energy_j: f64,
    pub ees_kmh: f64,
    /// Without restitution, and with the given restitution. For a single vehicle into a rigid
    /// barrier this is the barrier-equivalent delta-V.
    pub delta_v_kmh: f64,
    pub delta_v_with_restitution_kmh: f64,
}

/// CRASH3 energy of one crush profile (J), and the part from `G`.
pub fn crush_energy(a: f64, b: f64, width: f64, crush: &[f64], pdof_deg: f64) -> (f64, f64) {
    let n = crush.len();
    let g = a * a / (2.0 * b);
    let dx = width / (n - 1) as f64;
    let mut e = 0.0;
    for w in crush.windows(2) {
        let (c0, c1) = (w[0], w[1]);
        e += dx * (a * (c0 + c1) / 2.0 + b / 6.0 * (c0 * c0 + c0 * c1 + c1 * c1));
    }
    let factor = 1.0 + pdof_deg.to_radians().tan().powi(2);
    ((e + g * width) * factor, g * width * factor)
}

pub fn solve(input: &CrushInput) -> Result<CrushResult, Vec<InputError>> {
    let mut errors = Vec::new();
    if let Err(e) = crate::scenario::check_format(&input.format, CRUSH_FORMAT, "format") {
        errors.push(e);
    }
    if !(1..=2).contains(&input.vehicles.len()) {
        errors.push(InputError::new("vehicles", format!("expected 1 or 2 vehicles, got {}", input.vehicles.len())));
    }
    let e = input.restitution.unwrap_or(0.0);
    if !(0.0..1.0).contains(&e) {
        errors.push(InputError::new("restitution", format!("expected a number in [0, 1), got {e}")));
    }
    for (i, v) in input.vehicles.iter().enumerate() {
        let p = format!("vehicles[{i}]");
        let mut c = Check::new();
        c.range(format!("{p}.mass_kg"), v.mass_kg, limits::MASS_KG.0, limits::MASS_KG.1);
        // B is divided by in the crush energy's A²/2B: a B of 1e-300 gave infinities.
        c.range(format!("{p}.b_n_per_m2"), v.b_n_per_m2, 1.0, limits::B_N_PER_M2);
        c.positive_up_to(format!("{p}.width_m"), v.width_m, limits::SIZE_M);
        c.range(format!("{p}.a_n_per_m"), v.a_n_per_m, 0.0, limits::A_N_PER_M);
        errors.append(&mut c.errors);
        if ![2, 4, 6].contains(&v.crush_m.len()) {
            errors.push(InputError::new(
                format!("{p}.crush_m"),
                format!("expected 2, 4 or 6 stations, got {}", v.crush_m.len()),
            ));
        }
        for (k, c) in v.crush_m.iter().enumerate() {
            if !(*c >= 0.0 && c.is_finite()) {
                errors.push(InputError::new(format!("{p}.crush_m[{k}]"), format!("expected a crush >= 0 m, got {c}")));
            }
        }
        if !(v.pdof_deg.abs() < 60.0) {
            errors.push(InputError::new(format!("{p}.pdof_deg"), "CRASH3's correction holds for |PDOF| below 60 deg"));
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let energies: Vec<(f64, f64)> = input
        .vehicles
        .iter()
        .map(|v| crush_energy(v.a_n_per_m, v.b_n_per_m2, v.width_m, &v.crush_m, v.pdof_deg))
        .collect();
    let total: f64 = energies.iter().map(|x| x.0).sum();
    let boost = ((1.0 + e) / (1.0 - e)).sqrt();
    let (dvs, closing): (Vec<f64>, Option<f64>) = if input.vehicles.len() == 2 {
        let (m1, m2) = (input.vehicles[0].mass_kg, input.vehicles[1].mass_kg);
        let m_star = m1 * m2 / (m1 + m2);
        let vc = (2.0 * total / m_star).sqrt();
        (vec![vc * m2 / (m1 + m2), vc * m1 / (m1 + m2)], Some(vc * KMH))
    } else {
        (vec![(2.0 * total / input.vehicles[0].mass_kg).sqrt()], None)
    };
    let vehicles = input
        .vehicles
        .iter()
        .zip(&energies)
        .zip(&dvs)
        .map(|((v, (en, g)), dv)| CrushVehicleResult {
            id: v.id.clone(),
            energy_j: *en,
            g_energy_j: *g,
            ees_kmh: (2.0 * en / v.mass_kg).sqrt() * KMH,
            delta_v_kmh: dv * KMH,
            delta_v_with_restitution_kmh: dv * boost * KMH,
        })
        .collect();
    Ok(CrushResult {
        format: CRUSH_RESULT_FORMAT.into(),
        vehicles,
        total_energy_j: total,
        restitution: e,
        closing_speed_kmh: closing,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn six_stations_match_the_published_formula() {
        let (a, b, l) = (5.0e4, 4.0e5, 1.5);
        let c = [0.42, 0.38, 0.30, 0.12, 0.02, 0.0];
        let g = a * a / (2.0 * b);
        let sum1 = c[0] + 2.0 * (c[1] + c[2] + c[3] + c[4]) + c[5];
        let sum2 = c[0] * c[0]
            + 2.0 * (c[1] * c[1] + c[2] * c[2] + c[3] * c[3] + c[4] * c[4])
            + c[5] * c[5]
            + c[0] * c[1]
            + c[1] * c[2]
            + c[2] * c[3]
            + c[3] * c[4]
            + c[4] * c[5];
        let pdof: f64 = 20.0;
        let exact = (l / 5.0) * (a / 2.0 * sum1 + b / 6.0 * sum2 + 5.0 * g) * (1.0 + pdof.to_radians().tan().powi(2));
        let (e, _) = crush_energy(a, b, l, &c, pdof);
        assert!((e - exact).abs() < 1e-9 * exact);
    }

    #[test]
    fn uniform_crush_is_the_rectangle_and_two_vehicles_share_momentum() {
        let (e, g) = crush_energy(4.0e4, 6.0e5, 1.7, &[0.3, 0.3], 0.0);
        let exact = 1.7 * (4.0e4 * 0.3 + 6.0e5 * 0.09 / 2.0 + 4.0e4 * 4.0e4 / 1.2e6);
        assert!((e - exact).abs() < 1e-9 * exact && g > 0.0);
        let input = CrushInput {
            format: CRUSH_FORMAT.into(),
            name: String::new(),
            vehicles: vec![
                CrushVehicle {
                    id: "a".into(),
                    mass_kg: 1200.0,
                    a_n_per_m: 4.0e4,
                    b_n_per_m2: 6.0e5,
                    width_m: 1.6,
                    crush_m: vec![0.3, 0.3, 0.3, 0.3],
                    pdof_deg: 0.0,
                },
                CrushVehicle {
                    id: "b".into(),
                    mass_kg: 1500.0,
                    a_n_per_m: 4.0e4,
                    b_n_per_m2: 6.0e5,
                    width_m: 1.6,
                    crush_m: vec![0.2, 0.2],
                    pdof_deg: 0.0,
                },
            ],
            restitution: Some(0.1),
        };
        let r = solve(&input).expect("solves");
        let p1 = 1200.0 * r.vehicles[0].delta_v_kmh;
        let p2 = 1500.0 * r.vehicles[1].delta_v_kmh;
        assert!((p1 - p2).abs() < 1e-9 * p1);
        let ratio = r.vehicles[0].delta_v_with_restitution_kmh / r.vehicles[0].delta_v_kmh;
        assert!((ratio - (1.1f64 / 0.9).sqrt()).abs() < 1e-12);
    }
}
