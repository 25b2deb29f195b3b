//! A rigid-barrier test turned into a force-deformation characteristic:
//! crush history from the vehicle accelerometers, barrier force from the
//! load cells, F(c) overall and per load-cell column.
//!
//! Conventions: x points forward in the vehicle; the vehicle moves at `+v0`
//! toward the barrier, so its deceleration is negative (as NHTSA stores
//! it). Crush `c(t)` is the vehicle's displacement since first contact
//! (`t = 0`), which against a rigid wall is the dynamic crush of the front.
//! Barrier force is positive in compression. Lateral positions `y` \[m\] on
//! the barrier face are measured from its centre line, increasing with the
//! column number.

use serde::Serialize;

use crate::channel::Channel;
use crate::correlate::resample_linear;
use crate::error::NhtsaError;
use crate::filter::{Cfc, cfc_filter};
use crate::record::TestRecord;

/// Cell pitch of the high-resolution load-cell walls (8 x 16 and 11 x 16
/// cells) \[m\]: 16 columns of 125 mm make the 2.0 m face. In test 10146 the
/// 14 columns that carry load span 14 x 125 mm = 1.75 m against the car's
/// 1.837 m width, which a 250 mm pitch (4 m of loaded face) cannot match.
pub const HIGH_RESOLUTION_CELL_PITCH_M: f64 = 0.125;

/// Cell pitch assumed for other walls, e.g. the legacy 4 x 9 (36-cell)
/// NHTSA wall \[m\]. An assumption: the EV5 header does not give cell sizes.
pub const LEGACY_CELL_PITCH_M: f64 = 0.25;

/// Where the crush history comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum CrushSource {
    /// Double integration of the vehicle's structural accelerometers (CG,
    /// else rear seat crossmember): the displacement of the occupant
    /// compartment, independent of the load cells.
    Accelerometers,
    /// Double integration of `-F_barrier / m`: the displacement of the
    /// vehicle's centre of mass. Its work closes the energy balance by
    /// construction (so it is no check of the load cells), but it is the
    /// crush a single-mass model sees.
    BarrierMomentum,
}

/// Options of the barrier-test analysis. `Default` follows SAE J211/1's
/// recommendations for the two channel kinds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BarrierOptions {
    /// Class for the vehicle accelerometers before integration (J211:
    /// CFC 180 for integration to velocity and displacement).
    pub accel_cfc: Cfc,
    /// Class for the barrier load cells (J211: CFC 60 for barrier forces).
    pub force_cfc: Cfc,
    /// What the crush history is integrated from.
    pub crush_source: CrushSource,
    /// Accelerometer channels to average and integrate; `None` picks the
    /// CG accelerometers, else the rear seat crossmember / floor ones
    /// (see [`structural_accelerometers`]).
    pub accel_channels: Option<Vec<u32>>,
    /// Lateral pitch of the load-cell columns \[m\]; `None` = by wall type
    /// ([`HIGH_RESOLUTION_CELL_PITCH_M`] for 16 columns, else
    /// [`LEGACY_CELL_PITCH_M`]).
    pub cell_pitch_m: Option<f64>,
    /// Test mass \[kg\]; `None` = the header's test weight (VEHTWT). Give it
    /// when the header is missing.
    pub mass_kg: Option<f64>,
    /// Impact speed \[m/s\]; `None` = the header's VEHSPD. Give it when the
    /// header is missing.
    pub impact_speed_mps: Option<f64>,
    /// Subtract each channel's pre-impact mean (t < 0): the sensor offset.
    pub remove_pre_impact_offset: bool,
}

impl Default for BarrierOptions {
    fn default() -> Self {
        Self {
            accel_cfc: Cfc::Cfc180,
            force_cfc: Cfc::Cfc60,
            crush_source: CrushSource::Accelerometers,
            accel_channels: None,
            cell_pitch_m: None,
            mass_kg: None,
            impact_speed_mps: None,
            remove_pre_impact_offset: true,
        }
    }
}

impl BarrierOptions {
    /// The test mass \[kg\] from the options or the record.
    pub fn mass_kg(&self, record: &TestRecord) -> Result<f64, NhtsaError> {
        let m = self
            .mass_kg
            .or_else(|| record.test_weight_kg())
            .ok_or_else(|| NhtsaError::MissingMetadata {
                what: "test weight (VEHTWT in the EV5 VEHICLE row); pass BarrierOptions::mass_kg"
                    .into(),
            })?;
        if !(m.is_finite() && m > 0.0) {
            return Err(NhtsaError::invalid("mass_kg", m, "a positive mass [kg]"));
        }
        Ok(m)
    }

    /// The impact speed \[m/s\] from the options or the record.
    pub fn impact_speed_mps(&self, record: &TestRecord) -> Result<f64, NhtsaError> {
        let v = self
            .impact_speed_mps
            .or_else(|| record.impact_speed_mps())
            .ok_or_else(|| NhtsaError::MissingMetadata {
                what: "impact speed (VEHSPD / CLSSPD in the EV5 header); pass BarrierOptions::impact_speed_mps".into(),
            })?;
        if !(v.is_finite() && v > 0.0) {
            return Err(NhtsaError::invalid(
                "impact_speed_mps",
                v,
                "a positive speed [m/s]",
            ));
        }
        Ok(v)
    }
}

/// The vehicle's motion from first contact, from its structural
/// accelerometers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrushHistory {
    /// What was integrated.
    pub source: CrushSource,
    /// Channels averaged (accelerometers), or the load cells summed.
    pub channels: Vec<u32>,
    /// Filter applied before integration.
    pub cfc: Cfc,
    /// Speed at contact \[m/s\].
    pub impact_speed_mps: f64,
    /// Times from contact (`t = 0`) to the end of the record \[s\].
    pub time_s: Vec<f64>,
    /// Filtered acceleration integrated, x forward (deceleration negative)
    /// \[m/s^2\].
    pub acceleration_mps2: Vec<f64>,
    /// Velocity toward the barrier \[m/s\]; negative after rebound.
    pub velocity_mps: Vec<f64>,
    /// Displacement since contact = dynamic crush \[m\].
    pub crush_m: Vec<f64>,
    /// Index of the peak crush (first zero crossing of the velocity).
    pub peak_index: usize,
    /// Peak dynamic crush \[m\].
    pub peak_crush_m: f64,
    /// Time of peak crush \[s\].
    pub time_of_peak_s: f64,
    /// Largest speed away from the barrier after the peak \[m/s\] (>= 0).
    pub rebound_speed_mps: f64,
    /// Whether the channels' sign was reversed because they showed
    /// acceleration rather than deceleration.
    pub sign_flipped: bool,
}

/// One barrier load cell's force.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoadCell {
    /// Channel number.
    pub channel: u32,
    /// Row (1 = row A; in test 10146 row A is the top and K = 11 the
    /// bottom, judging by where the car's rails load the wall).
    pub row: u32,
    /// Column, 1-based, across the wall.
    pub column: u32,
    /// Filtered force, compression positive \[N\].
    pub force_n: Vec<f64>,
}

/// Geometry of the load-cell wall as far as the analysis needs it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BarrierLayout {
    /// Number of rows seen in the channel list.
    pub rows: u32,
    /// Number of columns seen in the channel list.
    pub columns: u32,
    /// Lateral cell pitch \[m\].
    pub cell_pitch_m: f64,
    /// Where the pitch comes from.
    pub pitch_source: String,
}

impl BarrierLayout {
    /// Lateral extent `(y_min, y_max)` \[m\] of a column (1-based), measured
    /// from the wall's centre line, increasing with the column number. The
    /// header does not say which side of the car column 1 faced.
    pub fn column_extent_m(&self, column: u32) -> (f64, f64) {
        let left = -0.5 * self.columns as f64 * self.cell_pitch_m;
        let lo = left + (column as f64 - 1.0) * self.cell_pitch_m;
        (lo, lo + self.cell_pitch_m)
    }

    /// Lateral centre of a column \[m\].
    pub fn column_center_m(&self, column: u32) -> f64 {
        let (a, b) = self.column_extent_m(column);
        0.5 * (a + b)
    }
}

/// The barrier force: total and per load cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BarrierForce {
    /// Filter applied to each cell.
    pub cfc: Cfc,
    /// Sample times \[s\] (the whole record, pre-trigger included).
    pub time_s: Vec<f64>,
    /// Sum of all cells, compression positive \[N\].
    pub total_n: Vec<f64>,
    /// The cells summed.
    pub cells: Vec<LoadCell>,
    /// Force channels left out, with the reason.
    pub excluded: Vec<(u32, String)>,
    /// Whether the files' sign was reversed (NHTSA load cells report
    /// compression as negative, as in test 10146).
    pub sign_flipped: bool,
    /// Wall geometry.
    pub layout: BarrierLayout,
}

impl BarrierForce {
    /// Lateral centre of the force \[m\], weighted by each column's impulse
    /// over `[t0, t1]` \[s\]: where the car's centre line sat on the wall.
    pub fn lateral_centroid_m(&self, t0: f64, t1: f64) -> f64 {
        let (mut sum, mut weight) = (0.0, 0.0);
        for cell in &self.cells {
            let impulse: f64 = self
                .time_s
                .iter()
                .zip(&cell.force_n)
                .filter(|(t, _)| **t >= t0 && **t <= t1)
                .map(|(_, f)| f.max(0.0))
                .sum();
            sum += impulse * self.layout.column_center_m(cell.column);
            weight += impulse;
        }
        if weight > 0.0 { sum / weight } else { 0.0 }
    }

    /// Force of one column (all its rows) \[N\], on [`BarrierForce::time_s`].
    pub fn column_force_n(&self, column: u32) -> Vec<f64> {
        let mut out = vec![0.0; self.time_s.len()];
        for cell in self.cells.iter().filter(|c| c.column == column) {
            for (o, f) in out.iter_mut().zip(&cell.force_n) {
                *o += f;
            }
        }
        out
    }
}

/// One column's share of the force-deformation curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ColumnCurve {
    /// Column, 1-based.
    pub column: u32,
    /// Lateral extent on the wall \[m\] (see [`BarrierLayout::column_extent_m`]).
    pub lateral_min_m: f64,
    /// Lateral extent on the wall \[m\].
    pub lateral_max_m: f64,
    /// Column force at each point of [`ForceDeformation::crush_m`] \[N\].
    pub force_n: Vec<f64>,
}

/// Force against crush, from contact up to the peak crush (the loading
/// branch).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ForceDeformation {
    /// Times of the points \[s\].
    pub time_s: Vec<f64>,
    /// Crush at each point \[m\] (non-decreasing up to the peak).
    pub crush_m: Vec<f64>,
    /// Total barrier force at each point \[N\].
    pub force_n: Vec<f64>,
    /// The same per load-cell column.
    pub columns: Vec<ColumnCurve>,
}

impl ForceDeformation {
    /// Work of the force over the crush, `integral F dc` (trapezoid) \[J\].
    pub fn work_j(&self) -> f64 {
        work(&self.crush_m, &self.force_n)
    }

    /// Impulse `integral F dt` over the loading branch \[N s\].
    pub fn impulse_n_s(&self) -> f64 {
        work(&self.time_s, &self.force_n)
    }
}

/// The force of a group of columns (a lateral band of the wall).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BandCurve {
    /// Band edges on the wall \[m\].
    pub lateral_min_m: f64,
    /// Band edges on the wall \[m\].
    pub lateral_max_m: f64,
    /// Columns contributing and the fraction of each that lies in the band.
    pub columns: Vec<(u32, f64)>,
    /// Band force at each point of [`ForceDeformation::crush_m`] \[N\].
    pub force_n: Vec<f64>,
}

fn work(x: &[f64], f: &[f64]) -> f64 {
    x.windows(2)
        .zip(f.windows(2))
        .map(|(x, f)| 0.5 * (f[0] + f[1]) * (x[1] - x[0]))
        .sum()
}

fn is_occupant_seat(location: &str) -> bool {
    let l = location.trim();
    !l.is_empty() && l.chars().all(|c| c.is_ascii_digit()) && l != "00"
}

fn accel_rank(ch: &Channel) -> Option<u8> {
    let i = &ch.info;
    if !i.sensor_type.eq_ignore_ascii_case("AC")
        || !i.unit.is_acceleration()
        || i.axis_letter() != Some('X')
        || is_occupant_seat(&i.location)
        || i.vehicle_number == 0
        || !i.has_valid_data()
    {
        return None;
    }
    let att = i.attachment.to_ascii_uppercase();
    let desc = i.description.to_ascii_uppercase();
    if att == "VECG" || att == "CG" || desc.contains("CENTER OF GRAVITY") || desc.contains(" CG") {
        Some(0)
    } else if desc.contains("CROSSMEMBER") || desc.contains("FLOOR") || desc.contains("SILL") {
        Some(1)
    } else {
        None
    }
}

/// The vehicle accelerometers a crush history is integrated from: X-axis
/// structural accelerometers with valid data, the CG ones if the test has
/// any, else the rear seat crossmember / floor / sill ones (engine, brake
/// and occupant sensors never). Primary channels are preferred; redundant
/// ones are used only when no primary qualifies.
pub fn structural_accelerometers(record: &TestRecord) -> Vec<&Channel> {
    let ranked: Vec<(u8, &Channel)> = record
        .channels
        .iter()
        .filter_map(|c| accel_rank(c).map(|r| (r, c)))
        .collect();
    let Some(best) = ranked.iter().map(|(r, _)| *r).min() else {
        return Vec::new();
    };
    let tier: Vec<&Channel> = ranked
        .into_iter()
        .filter(|(r, _)| *r == best)
        .map(|(_, c)| c)
        .collect();
    if tier.iter().any(|c| c.info.is_primary()) {
        tier.into_iter().filter(|c| c.info.is_primary()).collect()
    } else {
        tier
    }
}

fn pre_impact_mean(ch: &Channel) -> f64 {
    let pre: Vec<f64> = ch
        .time_s
        .iter()
        .zip(&ch.value_si)
        .filter(|(t, _)| **t < 0.0)
        .map(|(_, v)| *v)
        .collect();
    if pre.is_empty() {
        0.0
    } else {
        pre.iter().sum::<f64>() / pre.len() as f64
    }
}

fn same_grid(a: &Channel, b: &Channel) -> bool {
    a.time_s.len() == b.time_s.len()
        && a.time_s
            .iter()
            .zip(&b.time_s)
            .all(|(x, y)| (x - y).abs() < 1e-9)
}

/// Integrates the (filtered, averaged) structural acceleration twice from
/// the impact speed: `v = v0 + integral a dt`, `c = integral v dt`
/// (trapezoid), from the first sample at `t >= 0`.
pub fn crush_history(
    record: &TestRecord,
    options: &BarrierOptions,
) -> Result<CrushHistory, NhtsaError> {
    let v0 = options.impact_speed_mps(record)?;
    let chosen: Vec<&Channel> = match &options.accel_channels {
        Some(numbers) => numbers
            .iter()
            .map(|n| {
                record
                    .channel(*n)
                    .ok_or_else(|| NhtsaError::MissingChannel {
                        what: format!("accelerometer channel {n} is not loaded"),
                    })
            })
            .collect::<Result<_, _>>()?,
        None => structural_accelerometers(record),
    };
    if chosen.is_empty() {
        return Err(NhtsaError::MissingChannel {
            what: "vehicle X accelerometer at the CG, rear seat crossmember, floor or sill (SENTYP AC, axis X, SENLOC NA, valid data); pass BarrierOptions::accel_channels".into(),
        });
    }
    let first = chosen[0];
    if let Some(odd) = chosen.iter().find(|c| !same_grid(c, first)) {
        return Err(NhtsaError::invalid(
            "accel_channels",
            odd.info.number,
            format!("channels on one time grid (channel {})", first.info.number),
        ));
    }
    let dt = first.sample_interval_s();
    let n = first.time_s.len();
    let mut mean = vec![0.0; n];
    for ch in &chosen {
        let offset = if options.remove_pre_impact_offset {
            pre_impact_mean(ch)
        } else {
            0.0
        };
        let raw: Vec<f64> = ch.value_si.iter().map(|v| v - offset).collect();
        let filtered = cfc_filter(&raw, dt, options.accel_cfc)?;
        for (m, f) in mean.iter_mut().zip(filtered) {
            *m += f / chosen.len() as f64;
        }
    }
    let i0 = first
        .time_s
        .iter()
        .position(|t| *t >= -0.5 * dt)
        .ok_or_else(|| NhtsaError::MissingChannel {
            what: format!("channel {} has no samples at t >= 0", first.info.number),
        })?;
    let time_s: Vec<f64> = first.time_s[i0..].to_vec();
    let mut acc: Vec<f64> = mean[i0..].to_vec();
    if time_s.len() < 3 {
        return Err(NhtsaError::MissingChannel {
            what: "accelerometer record after contact is shorter than 3 samples".into(),
        });
    }
    // x forward, moving at +v0: the crash must decelerate (net negative).
    let net: f64 = work(&time_s, &acc);
    let sign_flipped = net > 0.0;
    if sign_flipped {
        acc.iter_mut().for_each(|a| *a = -*a);
    }
    Ok(integrate(
        CrushSource::Accelerometers,
        chosen.iter().map(|c| c.info.number).collect(),
        options.accel_cfc,
        v0,
        time_s,
        acc,
        sign_flipped,
    ))
}

/// The centre-of-mass motion from the barrier force alone: `a = -F / m`,
/// integrated twice from `v0` \[m/s\] with mass `mass_kg` \[kg\] (see
/// [`CrushSource::BarrierMomentum`]).
pub fn crush_from_barrier_force(
    force: &BarrierForce,
    mass_kg: f64,
    impact_speed_mps: f64,
) -> Result<CrushHistory, NhtsaError> {
    let dt = if force.time_s.len() >= 2 {
        force.time_s[1] - force.time_s[0]
    } else {
        0.0
    };
    let i0 = force
        .time_s
        .iter()
        .position(|t| *t >= -0.5 * dt)
        .ok_or_else(|| NhtsaError::MissingChannel {
            what: "barrier force has no samples at t >= 0".into(),
        })?;
    let time_s = force.time_s[i0..].to_vec();
    if time_s.len() < 3 {
        return Err(NhtsaError::MissingChannel {
            what: "barrier force record after contact is shorter than 3 samples".into(),
        });
    }
    let acc = force.total_n[i0..].iter().map(|f| -f / mass_kg).collect();
    Ok(integrate(
        CrushSource::BarrierMomentum,
        force.cells.iter().map(|c| c.channel).collect(),
        force.cfc,
        impact_speed_mps,
        time_s,
        acc,
        false,
    ))
}

fn integrate(
    source: CrushSource,
    channels: Vec<u32>,
    cfc: Cfc,
    v0: f64,
    time_s: Vec<f64>,
    acc: Vec<f64>,
    sign_flipped: bool,
) -> CrushHistory {
    let mut velocity = Vec::with_capacity(acc.len());
    let mut crush = Vec::with_capacity(acc.len());
    let (mut v, mut c) = (v0, 0.0);
    velocity.push(v);
    crush.push(c);
    for k in 1..acc.len() {
        let h = time_s[k] - time_s[k - 1];
        let v_new = v + 0.5 * (acc[k - 1] + acc[k]) * h;
        c += 0.5 * (v + v_new) * h;
        v = v_new;
        velocity.push(v);
        crush.push(c);
    }
    // Peak: where the velocity first reaches zero (the sample before it if
    // the last trapezoid step already went back), else the largest crush.
    let peak_index = match velocity.iter().position(|v| *v <= 0.0) {
        Some(k) if k > 0 && crush[k - 1] > crush[k] => k - 1,
        Some(k) => k,
        None => crush
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(k, _)| k)
            .unwrap_or(0),
    };
    let rebound = velocity[peak_index..]
        .iter()
        .fold(0.0_f64, |m, v| m.max(-v));
    CrushHistory {
        source,
        channels,
        cfc,
        impact_speed_mps: v0,
        peak_crush_m: crush[peak_index],
        time_of_peak_s: time_s[peak_index],
        time_s,
        acceleration_mps2: acc,
        velocity_mps: velocity,
        crush_m: crush,
        peak_index,
        rebound_speed_mps: rebound,
        sign_flipped,
    }
}

/// Row and column of a load cell from its attachment code `LCrrcc`
/// (`LC0812` = row 8, column 12) or its description `BARRIER H-12 Fx`.
pub fn load_cell_position(attachment: &str, description: &str) -> Option<(u32, u32)> {
    let att = attachment.trim().to_ascii_uppercase();
    if let Some(digits) = att.strip_prefix("LC")
        && digits.len() == 4
        && digits.chars().all(|c| c.is_ascii_digit())
    {
        let row: u32 = digits[..2].parse().ok()?;
        let col: u32 = digits[2..].parse().ok()?;
        if row > 0 && col > 0 {
            return Some((row, col));
        }
    }
    let desc = description.trim().to_ascii_uppercase();
    let rest = desc.strip_prefix("BARRIER")?.trim_start();
    let (row_letter, tail) = rest.split_once('-')?;
    let row_letter = row_letter.trim();
    if row_letter.len() != 1 {
        return None;
    }
    let row = row_letter.chars().next()? as u32 - 'A' as u32 + 1;
    let col: u32 = tail
        .chars()
        .take_while(char::is_ascii_digit)
        .collect::<String>()
        .parse()
        .ok()?;
    ((1..=26).contains(&row) && col > 0).then_some((row, col))
}

fn is_barrier_force(ch: &Channel) -> bool {
    let i = &ch.info;
    i.sensor_type.eq_ignore_ascii_case("LC")
        && i.unit.is_force()
        && i.axis_letter() == Some('X')
        && (i.vehicle_number == 0
            || i.attachment.to_ascii_uppercase().starts_with("LC")
            || i.description.to_ascii_uppercase().starts_with("BARRIER"))
        && !is_occupant_seat(&i.location)
}

/// Sums the barrier's load cells (X-force channels `LC..` on vehicle 0):
/// each filtered, offset-corrected, oriented compression-positive.
/// Channels with failed or no data, or whose position cannot be read, are
/// listed in [`BarrierForce::excluded`].
pub fn barrier_force(
    record: &TestRecord,
    options: &BarrierOptions,
) -> Result<BarrierForce, NhtsaError> {
    let mut excluded = Vec::new();
    let picked = placed_load_cells(record, &mut excluded);
    let Some(&(reference, _, _)) = picked.first() else {
        return Err(NhtsaError::MissingChannel {
            what: "barrier load cells (SENTYP LC, axis X, force units, SENATT LCrrcc)".into(),
        });
    };
    let mut cells = filtered_cells(picked, options, &mut excluded)?;
    let mut total = vec![0.0; reference.time_s.len()];
    for cell in &cells {
        for (t, f) in total.iter_mut().zip(&cell.force_n) {
            *t += f;
        }
    }
    let (lo, hi) = total
        .iter()
        .fold((0.0_f64, 0.0_f64), |(lo, hi), f| (lo.min(*f), hi.max(*f)));
    let sign_flipped = -lo > hi;
    if sign_flipped {
        total.iter_mut().for_each(|f| *f = -*f);
        for cell in &mut cells {
            cell.force_n.iter_mut().for_each(|f| *f = -*f);
        }
    }
    Ok(BarrierForce {
        cfc: options.force_cfc,
        time_s: reference.time_s.clone(),
        total_n: total,
        layout: barrier_layout(&cells, options)?,
        cells,
        excluded,
        sign_flipped,
    })
}

/// The barrier's load cells with valid data and a readable position, as
/// (channel, row, column); the others are added to `excluded` with why.
fn placed_load_cells<'a>(
    record: &'a TestRecord,
    excluded: &mut Vec<(u32, String)>,
) -> Vec<(&'a Channel, u32, u32)> {
    let mut picked = Vec::new();
    for ch in record.channels.iter().filter(|c| is_barrier_force(c)) {
        let n = ch.info.number;
        if !ch.info.has_valid_data() {
            excluded.push((
                n,
                format!(
                    "data status {:?}: {}",
                    ch.info.data_status, ch.info.description
                ),
            ));
            continue;
        }
        match load_cell_position(&ch.info.attachment, &ch.info.description) {
            Some((row, col)) => picked.push((ch, row, col)),
            None => excluded.push((
                n,
                format!(
                    "cannot read row/column from {:?} / {:?}",
                    ch.info.attachment, ch.info.description
                ),
            )),
        }
    }
    picked
}

/// Each picked cell on the first one's time grid, its pre-impact offset
/// removed (if the options say so) and CFC-filtered; a cell on another
/// grid is added to `excluded`.
fn filtered_cells(
    picked: Vec<(&Channel, u32, u32)>,
    options: &BarrierOptions,
    excluded: &mut Vec<(u32, String)>,
) -> Result<Vec<LoadCell>, NhtsaError> {
    let reference = picked[0].0;
    let dt = reference.sample_interval_s();
    let mut cells = Vec::with_capacity(picked.len());
    for (ch, row, column) in picked {
        if !same_grid(ch, reference) {
            excluded.push((
                ch.info.number,
                format!("time grid differs from channel {}", reference.info.number),
            ));
            continue;
        }
        let offset = if options.remove_pre_impact_offset {
            pre_impact_mean(ch)
        } else {
            0.0
        };
        let raw: Vec<f64> = ch.value_si.iter().map(|v| v - offset).collect();
        cells.push(LoadCell {
            channel: ch.info.number,
            row,
            column,
            force_n: cfc_filter(&raw, dt, options.force_cfc)?,
        });
    }
    Ok(cells)
}

/// The wall's rows, columns and cell pitch: the pitch as the options give
/// it, else assumed from the number of columns (and said so).
fn barrier_layout(
    cells: &[LoadCell],
    options: &BarrierOptions,
) -> Result<BarrierLayout, NhtsaError> {
    let rows = cells.iter().map(|c| c.row).max().unwrap_or(0);
    let columns = cells.iter().map(|c| c.column).max().unwrap_or(0);
    let (cell_pitch_m, pitch_source) = match options.cell_pitch_m {
        Some(p) if p.is_finite() && p > 0.0 => {
            (p, "given in BarrierOptions::cell_pitch_m".to_owned())
        }
        Some(p) => {
            return Err(NhtsaError::invalid(
                "cell_pitch_m",
                p,
                "a positive pitch [m]",
            ));
        }
        None if columns == 16 => (
            HIGH_RESOLUTION_CELL_PITCH_M,
            "assumed: 16-column high-resolution wall, 125 mm cells (header gives no cell size)"
                .to_owned(),
        ),
        None => (
            LEGACY_CELL_PITCH_M,
            format!("assumed: {columns}-column wall, 250 mm cells (header gives no cell size)"),
        ),
    };
    Ok(BarrierLayout {
        rows,
        columns,
        cell_pitch_m,
        pitch_source,
    })
}

/// The loading branch of F(c): the barrier force at each crush sample from
/// contact to the peak crush, overall and per column. The force is
/// interpolated onto the crush history's times.
pub fn force_deformation(
    crush: &CrushHistory,
    force: &BarrierForce,
) -> Result<ForceDeformation, NhtsaError> {
    let end = crush.peak_index + 1;
    let time_s = crush.time_s[..end].to_vec();
    let crush_m = crush.crush_m[..end].to_vec();
    let force_n = resample_linear(&force.time_s, &force.total_n, &time_s)?;
    let mut column_numbers: Vec<u32> = force.cells.iter().map(|c| c.column).collect();
    column_numbers.sort_unstable();
    column_numbers.dedup();
    let columns = column_numbers
        .into_iter()
        .map(|column| {
            let (lateral_min_m, lateral_max_m) = force.layout.column_extent_m(column);
            Ok(ColumnCurve {
                column,
                lateral_min_m,
                lateral_max_m,
                force_n: resample_linear(&force.time_s, &force.column_force_n(column), &time_s)?,
            })
        })
        .collect::<Result<_, NhtsaError>>()?;
    Ok(ForceDeformation {
        time_s,
        crush_m,
        force_n,
        columns,
    })
}

/// Groups columns into lateral bands `[(y_min, y_max), ...]` \[m\] on the
/// wall (same frame as [`BarrierLayout::column_extent_m`]): each column
/// contributes the fraction of its width that lies inside the band, so
/// bands that split a column share its force. Use it to map the wall onto
/// a car's front zones: zone edges in the car frame plus the car's lateral
/// position on the wall ([`BarrierForce::lateral_centroid_m`]).
pub fn group_columns(
    curve: &ForceDeformation,
    bands_m: &[(f64, f64)],
) -> Result<Vec<BandCurve>, NhtsaError> {
    bands_m
        .iter()
        .map(|&(lo, hi)| {
            if !(lo.is_finite() && hi.is_finite() && hi > lo) {
                return Err(NhtsaError::invalid(
                    "band",
                    format!("({lo}, {hi})"),
                    "y_min < y_max [m]",
                ));
            }
            let mut force_n = vec![0.0; curve.crush_m.len()];
            let mut columns = Vec::new();
            for col in &curve.columns {
                let width = col.lateral_max_m - col.lateral_min_m;
                let overlap = (hi.min(col.lateral_max_m) - lo.max(col.lateral_min_m)).max(0.0);
                let share = if width > 0.0 { overlap / width } else { 0.0 };
                if share > 1e-12 {
                    columns.push((col.column, share));
                    for (o, f) in force_n.iter_mut().zip(&col.force_n) {
                        *o += share * f;
                    }
                }
            }
            Ok(BandCurve {
                lateral_min_m: lo,
                lateral_max_m: hi,
                columns,
                force_n,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn load_cell_positions_from_codes_and_descriptions() {
        assert_eq!(load_cell_position("LC0812", ""), Some((8, 12)));
        assert_eq!(
            load_cell_position("LC1101", "BARRIER K-01 Fx"),
            Some((11, 1))
        );
        assert_eq!(load_cell_position("XX", "BARRIER H-12 Fx"), Some((8, 12)));
        assert_eq!(load_cell_position("FLLR", "LEFT REAR SEAT"), None);
    }

    #[test]
    fn columns_tile_the_wall_symmetrically() {
        let layout = BarrierLayout {
            rows: 11,
            columns: 16,
            cell_pitch_m: 0.125,
            pitch_source: String::new(),
        };
        assert_eq!(layout.column_extent_m(1), (-1.0, -0.875));
        assert_eq!(layout.column_extent_m(16), (0.875, 1.0));
        assert!((layout.column_center_m(8) + 0.0625).abs() < 1e-12);
    }

    #[test]
    fn bands_share_split_columns_and_conserve_force() {
        let columns: Vec<ColumnCurve> = (1..=4)
            .map(|c| ColumnCurve {
                column: c,
                lateral_min_m: -0.5 + 0.25 * (c as f64 - 1.0),
                lateral_max_m: -0.25 + 0.25 * (c as f64 - 1.0),
                force_n: vec![c as f64 * 1000.0; 2],
            })
            .collect();
        let fd = ForceDeformation {
            time_s: vec![0.0, 0.001],
            crush_m: vec![0.0, 0.01],
            force_n: vec![10_000.0; 2],
            columns,
        };
        // Bands split column 2 in half and together cover the wall.
        let bands = group_columns(&fd, &[(-0.5, -0.125), (-0.125, 0.5)]).unwrap();
        assert_eq!(bands[0].columns, vec![(1, 1.0), (2, 0.5)]);
        assert!((bands[0].force_n[0] - 2000.0).abs() < 1e-9);
        let sum: f64 = bands.iter().map(|b| b.force_n[1]).sum();
        assert!((sum - 10_000.0).abs() < 1e-9, "bands sum to {sum} N");
        assert!(group_columns(&fd, &[(0.2, 0.1)]).is_err());
    }

    #[test]
    fn work_is_the_trapezoid_integral() {
        // F = k c on c in [0, 0.5]: work k c^2 / 2.
        let c: Vec<f64> = (0..=100).map(|k| k as f64 * 0.005).collect();
        let f: Vec<f64> = c.iter().map(|c| 4.0e5 * c).collect();
        assert!((work(&c, &f) - 0.5 * 4.0e5 * 0.25).abs() < 1e-6);
    }
}
