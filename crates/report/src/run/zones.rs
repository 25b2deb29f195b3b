//! Car B's zones as the charts lay them out: along `s`, the distance
//! rearward from the front edge of its first zone, with the hip on the
//! same axis.

use broadside_core::Spec;
use broadside_frames::DataFrame;

/// One zone of car B as the charts need it.
pub(crate) struct ZoneInfo {
    pub name: String,
    pub start_m: f64,
    pub width_m: f64,
}

impl ZoneInfo {
    pub fn mid(&self) -> f64 {
        self.start_m + 0.5 * self.width_m
    }
    /// `"B3"` of `"B3 front door"`.
    pub fn short(&self) -> String {
        self.name
            .split_whitespace()
            .next()
            .unwrap_or(&self.name)
            .to_string()
    }
}

/// Car B's zones from a resolved scenario, laid along `s`, the distance
/// rearward from the front edge of the first zone [m] (zones run from
/// `first_zone_start_m` toward decreasing u, front to rear).
pub(crate) fn zones_of(spec: &Spec) -> Vec<ZoneInfo> {
    let mut s = 0.0;
    b_zones(spec)
        .iter()
        .map(|z| {
            let start = s;
            s += z.width_m;
            ZoneInfo {
                name: z.name.clone(),
                start_m: start,
                width_m: z.width_m,
            }
        })
        .collect()
}

/// Car B's zones (none against a barrier).
pub(crate) fn b_zones(spec: &Spec) -> &[broadside_core::spec::ZoneSpec] {
    spec.car_b
        .as_ref()
        .map_or(&[], |b| b.zones.zones.as_slice())
}

/// The hip station on the same `s` axis as [`zones_of`] [m] (NaN against
/// a barrier: no occupant).
pub(crate) fn hip_s(spec: &Spec) -> f64 {
    match (&spec.car_b, &spec.occupant) {
        (Some(b), Some(o)) => b.zones.first_zone_start_m - o.hip_u_m,
        _ => f64::NAN,
    }
}

/// The zone at the hip (index from 0), if the hip lies on one.
pub(crate) fn hip_zone(spec: &Spec) -> Option<usize> {
    let h = hip_s(spec);
    zones_of(spec)
        .iter()
        .position(|z| h >= z.start_m && h <= z.start_m + z.width_m)
}

/// The names of B's first `n` zones (the scenario's, else `B1`..).
pub(super) fn zone_names(spec: Option<&Spec>, n: usize) -> Vec<String> {
    (0..n)
        .map(|j| {
            spec.and_then(|s| b_zones(s).get(j))
                .map(|z| z.name.clone())
                .unwrap_or_else(|| format!("B{}", j + 1))
        })
        .collect()
}

/// Number of B zones in the history (b_zone1.. columns).
pub(super) fn history_zones(df: &DataFrame) -> usize {
    (1..=32)
        .take_while(|j| df.column(&format!("b_zone{j}_intrusion_m")).is_ok())
        .count()
}
