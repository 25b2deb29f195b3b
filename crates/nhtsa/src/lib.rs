//! # broadside-nhtsa: NHTSA crash tests in, zone characteristics and validation out
//!
//! Engineers who use broadside have NHTSA Vehicle Crash Test Database tests
//! on their disks. This crate reads them and turns a rigid-barrier test into
//! what the simulator needs, the way the paper built car A's front from
//! NHTSA barrier tests and validated the model by Pearson correlation:
//!
//! 1. **Read** an EV5 ASCII test ([`read_test`]), a folder or the zip
//!    archive NHTSA distributes: the `vNNNNN.EV5` header
//!    (test, vehicle, barrier, occupants, instrumentation) and every
//!    channel file `vNNNNN.CCC`, converted to SI (g to m/s^2 with
//!    9.80665, kN to N, mm to m, km/h to m/s, degrees to rad). Malformed
//!    or truncated files give an error naming the file and line; a channel
//!    that fails is recorded in [`TestRecord::channel_errors`] and the
//!    others still load. [`parse_header`] and [`parse_channel`] work on
//!    strings.
//! 2. **Filter** to SAE J211/1 channel frequency classes ([`cfc_filter`],
//!    CFC 60/180/600/1000): the phaseless four-pole Butterworth of
//!    Appendix C.
//! 3. **Derive** the crush history (double integration of the filtered
//!    structural acceleration from the impact speed, [`crush_history`]), the
//!    barrier force (sum of the load cells, [`barrier_force`]) and the
//!    force-deformation curve F(c) up to the peak crush, overall and per
//!    load-cell column ([`force_deformation`]); [`group_columns`] sums the
//!    columns into lateral bands such as a car's front zones.
//! 4. **Cross-check** ([`analyse_barrier_test`]): barrier work against the
//!    impact energy, dynamic against static crush, Campbell's A and B from
//!    the crush profile C1..C6.
//! 5. **Derive** car A's front zones ([`derive_front_zones`]): the wall
//!    bands in front of the paper's five zones, each zone's characteristic
//!    as eq. 7 or as a monotone table, the elastic share from the static
//!    crush capped at the largest passive share, and the zone file
//!    ([`front_zone_file`]). The instrumented parts of a test (a parts file
//!    beside it, [`PartsFile`]) give the mass-weighted energy check
//!    ([`mass_weighted_energy`]).
//! 6. **Validate** a simulated against a measured channel ([`correlate`]):
//!    time alignment, linear resampling onto a common grid, Pearson's r.
//!
//! Everything inside is SI; every field names its unit. The crate is pure
//! Rust and does no plotting and no DataFrames: `broadside-frames` wraps it
//! into the polars data layer and the CLI.
//!
//! ## Example
//!
//! Parse a two-channel header and a channel file from strings, filter the
//! channel and integrate it:
//!
//! ```
//! use broadside_nhtsa::{cfc_filter, parse_channel, parse_header, Channel, Cfc};
//!
//! let header = parse_header(
//!     "----- INSTRUMENTATION -----\n\
//!      1|93|AC|NA|FLLR|XG|SEC|G'S|2800|MFG|11/AUG/2017|800|21|57.09|0|999|100|AM|P|LEFT REAR SEAT CROSSMEMBER X\n\
//!      ----- END -----",
//!     "v10146.EV5",
//! )?;
//! // A 20 g half-sine deceleration of 0.1 s, sampled at 10 kHz.
//! let text: String = (0..1000)
//!     .map(|k| {
//!         let t = k as f64 * 1e-4;
//!         format!("{t:.6}\t{:.6}\n", -20.0 * (std::f64::consts::PI * t / 0.1).sin())
//!     })
//!     .collect();
//! let raw = parse_channel(&text, "v10146.093")?;
//! let ch = Channel::from_parts(header.channels[0].clone(), "v10146.093", raw)?;
//! assert_eq!(ch.si_unit(), "m/s^2");
//!
//! let a = cfc_filter(&ch.value_si, ch.sample_interval_s(), Cfc::Cfc180)?;
//! // Velocity change = integral of a dt: 20 g * 0.1 s * 2/pi = 12.5 m/s.
//! let dv: f64 = a.iter().sum::<f64>() * ch.sample_interval_s();
//! assert!((dv + 20.0 * 9.80665 * 0.1 * 2.0 / std::f64::consts::PI).abs() < 0.05, "{dv}");
//! # Ok::<(), broadside_nhtsa::NhtsaError>(())
//! ```
//!
//! Reading a real test, a folder or its zip archive (the vendored test 10146):
//!
//! ```no_run
//! use broadside_nhtsa::{analyse_barrier_test, read_test, BarrierOptions};
//! let record = read_test("data/nhtsa/v10146.zip")?;
//! for e in &record.channel_errors {
//!     eprintln!("{e}");
//! }
//! let analysis = analyse_barrier_test(&record, &BarrierOptions::default())?;
//! println!("{}", analysis.checks);
//! # Ok::<(), broadside_nhtsa::NhtsaError>(())
//! ```

#![warn(missing_docs)]

mod barrier;
mod channel;
mod checks;
mod correlate;
mod csv_table;
mod curve;
mod curve_file;
mod curve_fit;
mod curve_mapping;
mod curve_rating;
mod error;
mod ev5;
mod filter;
mod front_zones;
mod like_for_like;
mod parts;
mod record;
mod source;
mod units;
mod zone_edit;
mod zone_file;

pub use barrier::{
    BandCurve, BarrierForce, BarrierLayout, BarrierOptions, ColumnCurve, CrushHistory, CrushSource,
    ForceDeformation, HIGH_RESOLUTION_CELL_PITCH_M, LEGACY_CELL_PITCH_M, LoadCell, barrier_force,
    crush_from_barrier_force, crush_history, force_deformation, group_columns, load_cell_position,
    structural_accelerometers,
};
pub use broadside_rating::pearson;
pub use channel::{Channel, RawSamples, parse_channel};
pub use checks::{
    BarrierAnalysis, CAMPBELL_B0_MPS, CampbellCoefficients, CrossChecks, CrushComparison,
    EnergyCheck, MAX_SPRING_BACK_FRACTION, analyse_barrier_test, average_crush_m,
    campbell_coefficients, compare_crush, energy_check,
};
pub use correlate::{
    Alignment, Correlation, CorrelationOptions, correlate, onset_time, resample_linear,
};
pub use curve::{Abscissa, MeasuredCurve};
pub use curve_file::{CurveColumn, CurveFile, read_curve_file, unit_tag};
pub use curve_fit::{CurveFitOptions, CurveFitOutcome, fit_curve};
pub use curve_mapping::{
    CurveMap, CurveMapping, MeasuredValue, ProfileMap, ScalarMap, TimeColumn, read_curve_mapping,
};
pub use curve_rating::{
    CurveValidation, PROFILE_GRID_M, ProfileRating, RunCurves, ScalarRating, StationCrush,
    rate_against_curves,
};
pub use error::NhtsaError;
pub use ev5::{
    BarrierInfo, ChannelInfo, Header, OccupantInfo, RestraintInfo, TestInfo, VehicleInfo,
    parse_header,
};
pub use filter::{Cfc, J211_DESIGN_RATIO, J211Coefficients, cfc_filter, cfc_gain_db, j211_filter};
pub use front_zones::{
    DEFAULT_ELASTIC_RATIO, DerivedZone, ELASTIC_RATIO_RANGE, FRONT_ZONE_NAMES, FRONT_ZONE_SHARES,
    FrontZoneOptions, FrontZones, SIGNIFICANT_DIGITS, ZoneForm, derive_front_zones, front_bands_m,
};
pub use like_for_like::{
    ACCEL, CRUSH, ChannelRating, Curves, FORCE, LikeForLike, MeasuredBarrier, RunKind, VELOCITY,
    measured_barrier, rate_run, zone_channel, zone_forces,
};
pub use parts::{
    FittedMass, LumpedCrush, LumpedPart, MassSource, MassWeightedEnergy, PartsFile,
    WeightedBalance, find_parts_file, fit_part_mass, lumped_crush, mass_weighted_energy,
};
pub use record::{ChannelLoadError, TestRecord, read_test};
pub use units::{STANDARD_GRAVITY_MPS2, UnitConversion};
pub use zone_edit::ZoneFile;
pub use zone_file::{Provenance, front_zone_file};

/// What is shared across rayon workers must be `Sync` (checked at compile
/// time, as rapier does).
#[allow(dead_code)]
fn assert_sync() {
    fn check<T: Sync + Send>() {}
    check::<TestRecord>();
    check::<BarrierAnalysis>();
}
