//! The EV5 header (`vNNNNN.EV5`): test, vehicle, barrier, occupant, restraint
//! and instrumentation sections.
//!
//! Each section starts with a marker line `----- NAME -----`; its rows are
//! `|`-separated fields in the order of the NHTSA Test Reference Guide
//! (version 5). Lines starting with `#` are comments; the database puts the
//! test number there (`# Source: NHTSA Vehicle Database - Test Number: 10146`).
//! Field positions below are 0-based and were checked against test 10146
//! (TEST 20 fields, VEHICLE 81, BARRIER 5, OCCUPANT 44, RESTRAINT 7,
//! INSTRUMENTATION 20).

use serde::Serialize;

use crate::error::NhtsaError;
use crate::units::UnitConversion;

// Divisors rather than factors, so that 380 mm reads as exactly 0.38 m.
const KMH_PER_MPS: f64 = 3.6;
const MM_PER_M: f64 = 1000.0;
const DEG_TO_RAD: f64 = std::f64::consts::PI / 180.0;

/// The parsed EV5 header.
#[derive(Debug, Clone, Serialize)]
pub struct Header {
    /// File name the header was parsed from (for messages).
    pub file_name: String,
    /// NHTSA test number, from the `# ... Test Number: N` comment or else
    /// from a file name like `v10146.EV5`.
    pub test_number: Option<u32>,
    /// The TEST section row.
    pub test: Option<TestInfo>,
    /// One row per vehicle (VEHICLE section).
    pub vehicles: Vec<VehicleInfo>,
    /// The BARRIER section row, if any.
    pub barrier: Option<BarrierInfo>,
    /// One row per occupant (OCCUPANT section).
    pub occupants: Vec<OccupantInfo>,
    /// One row per restraint (RESTRAINT section).
    pub restraints: Vec<RestraintInfo>,
    /// One row per channel (INSTRUMENTATION section), in file order.
    pub channels: Vec<ChannelInfo>,
    /// INSTRUMENTATION rows that could not be parsed; the other channels
    /// still load.
    #[serde(skip)]
    pub channel_row_errors: Vec<NhtsaError>,
    /// Anything odd that did not stop the parse (unknown section, missing
    /// END marker, ...).
    pub warnings: Vec<String>,
}

/// The TEST section: what kind of test, when, where, how fast.
#[derive(Debug, Clone, Serialize)]
pub struct TestInfo {
    /// EV5 format version marker (`V5`).
    pub version: String,
    /// TITLE, e.g. `NCAP - 2018 TOYOTA CAMRY LE 4-DOOR SEDAN`.
    pub title: String,
    /// TSTOBJ, the test objective.
    pub objective: String,
    /// TSTDAT as written (`03/OCT/2017`).
    pub date: String,
    /// TSTPRF, test performer code.
    pub performer: String,
    /// CONNO, contract number.
    pub contract: String,
    /// TSTREF, the performer's reference.
    pub reference: String,
    /// TSTTYP, test type code (`NCA` = NCAP).
    pub test_type: String,
    /// TSTCFN, configuration code (`VTB` = vehicle into barrier).
    pub configuration: String,
    /// TKSURF, track surface code.
    pub track_surface: String,
    /// TKCOND, track condition code.
    pub track_condition: String,
    /// TEMP, ambient temperature \[degC\].
    pub ambient_temperature_c: Option<f64>,
    /// RECTYP, recorder type code.
    pub recorder: String,
    /// LINK, recorder link code.
    pub link: String,
    /// CLSSPD, closing speed as written \[km/h\].
    pub closing_speed_kmh: Option<f64>,
    /// CLSSPD converted \[m/s\].
    pub closing_speed_mps: Option<f64>,
    /// IMPANG, impact angle \[rad\] (written in degrees).
    pub impact_angle_rad: Option<f64>,
    /// OFFSET, lateral offset of the impact \[m\] (written in mm).
    pub offset_m: Option<f64>,
    /// IMPPNT, impact point code/value as written.
    pub impact_point: String,
    /// TOTCRV, number of curves (channels) the header announces.
    pub total_curves: Option<u32>,
    /// TSTCOM, free comment.
    pub comment: String,
    /// 1-based line of the row in the header file.
    pub line: usize,
}

/// One VEHICLE row: identity, masses, dimensions, speed and crush.
#[derive(Debug, Clone, Serialize)]
pub struct VehicleInfo {
    /// VEHNO, vehicle number (1 = first vehicle).
    pub number: u32,
    /// MAKE as a NHTSA code (`16`); the name is not in the header.
    pub make_code: String,
    /// MODEL as a NHTSA code (`03`).
    pub model_code: String,
    /// Make name taken from the test title: the word after the model year
    /// (`NCAP - 2018 TOYOTA CAMRY ...` gives `TOYOTA`). A heuristic: `None`
    /// when the title does not contain the year.
    pub make: Option<String>,
    /// Model name taken from the test title: the rest after the make
    /// (`CAMRY LE 4-DOOR SEDAN`). Same heuristic as `make`.
    pub model: Option<String>,
    /// YEAR, model year.
    pub year: Option<u32>,
    /// NHTSANO, NHTSA vehicle number.
    pub nhtsa_number: String,
    /// BODY, body type code (`4S` = four-door sedan).
    pub body_type: String,
    /// VIN.
    pub vin: String,
    /// ENGINE, engine code (`4CIF`).
    pub engine: String,
    /// ENGDSP, engine displacement \[m^3\] (written in litres).
    pub engine_displacement_m3: Option<f64>,
    /// TRANSM, transmission code.
    pub transmission: String,
    /// VEHTWT, test weight (mass as tested, with dummies and instruments) \[kg\].
    pub test_weight_kg: Option<f64>,
    /// CURBWT, curb mass \[kg\].
    pub curb_weight_kg: Option<f64>,
    /// WHLBAS, wheelbase \[m\].
    pub wheelbase_m: Option<f64>,
    /// VEHLEN, overall length \[m\].
    pub length_m: Option<f64>,
    /// VEHWID, overall width \[m\].
    pub width_m: Option<f64>,
    /// VEHCG, centre of gravity distance behind the front axle \[m\].
    pub cg_behind_front_axle_m: Option<f64>,
    /// VEHSPD, impact speed as written \[km/h\].
    pub impact_speed_kmh: Option<f64>,
    /// VEHSPD converted \[m/s\].
    pub impact_speed_mps: Option<f64>,
    /// CRBANG, crab angle \[rad\].
    pub crab_angle_rad: Option<f64>,
    /// PDOF, principal direction of force \[rad\].
    pub pdof_rad: Option<f64>,
    /// BMPENG, bumper engagement code.
    pub bumper_engagement: String,
    /// SILENG, sill engagement code.
    pub sill_engagement: String,
    /// APLENG, A-pillar engagement code.
    pub a_pillar_engagement: String,
    /// DPD1..DPD6, the static (residual) crush profile C1..C6 across the
    /// crush width \[m\], `None` if any of the six is missing.
    pub crush_profile_m: Option<[f64; 6]>,
    /// VDI, vehicle deformation index (CDC), e.g. `12FDEW2`.
    pub vdi: String,
    /// LENCNT, crush (contact) width over which C1..C6 are measured \[m\].
    pub crush_width_m: Option<f64>,
    /// DAMDST, offset of the damage centre \[m\].
    pub damage_offset_m: Option<f64>,
    /// CRHDST, maximum static crush \[m\].
    pub max_crush_m: Option<f64>,
    /// BX1..BX21, pre-test body reference dimensions \[m\].
    pub before_dimensions_m: Vec<Option<f64>>,
    /// AX1..AX21, post-test body reference dimensions \[m\].
    pub after_dimensions_m: Vec<Option<f64>>,
    /// VEHCOM, free comment.
    pub comment: String,
    /// All fields as written.
    pub raw_fields: Vec<String>,
    /// 1-based line of the row in the header file.
    pub line: usize,
}

/// The BARRIER row.
#[derive(Debug, Clone, Serialize)]
pub struct BarrierInfo {
    /// BARRIG, rigidity code (`R` = rigid).
    pub rigidity: String,
    /// BARSHP, shape code (`LCB` = load-cell barrier).
    pub shape: String,
    /// BARANG, barrier angle \[rad\].
    pub angle_rad: Option<f64>,
    /// BARDIA, diameter (poles) \[m\].
    pub diameter_m: Option<f64>,
    /// BARCOM, description, e.g. `ADVANCED RESEARCH LOAD CELL BARRIER`.
    pub description: String,
    /// 1-based line of the row in the header file.
    pub line: usize,
}

/// One OCCUPANT row (dummy) with its headline injury values.
///
/// The identity fields are read from the start of the row; the injury
/// values from its end (`... HIC|T1|T2|CLIP3M|LFEM|RFEM|CSI|LBELT|SBELT|TTI|PELVG|OCCCOM`),
/// which is how the 44-field rows of test 10146 are laid out. `raw_fields`
/// keeps everything (seat and dummy positioning measurements included).
#[derive(Debug, Clone, Serialize)]
pub struct OccupantInfo {
    /// VEHNO, vehicle the occupant sits in.
    pub vehicle_number: u32,
    /// OCCLOC, seat code (`01` driver, `02` front passenger).
    pub location: String,
    /// OCCTYP, occupant type code (`H3` = Hybrid III).
    pub occupant_type: String,
    /// OCCSEX (`M`, `F`).
    pub sex: String,
    /// DUMSIZ, dummy size percentile code (`50`, `05`).
    pub size_percentile: String,
    /// DUMMAN, dummy manufacturer and serial.
    pub dummy: String,
    /// HIC (head injury criterion, dimensionless).
    pub hic: Option<f64>,
    /// T1, start of the HIC interval \[s\] (written in ms).
    pub hic_t1_s: Option<f64>,
    /// T2, end of the HIC interval \[s\] (written in ms).
    pub hic_t2_s: Option<f64>,
    /// CLIP3M, chest 3 ms clip acceleration \[m/s^2\] (written in g).
    pub chest_clip_3ms_mps2: Option<f64>,
    /// LFEM, left femur load \[N\].
    pub left_femur_n: Option<f64>,
    /// RFEM, right femur load \[N\].
    pub right_femur_n: Option<f64>,
    /// OCCCOM, free comment.
    pub comment: String,
    /// All fields as written.
    pub raw_fields: Vec<String>,
    /// 1-based line of the row in the header file.
    pub line: usize,
}

/// One RESTRAINT row.
#[derive(Debug, Clone, Serialize)]
pub struct RestraintInfo {
    /// VEHNO.
    pub vehicle_number: u32,
    /// OCCLOC, seat the restraint belongs to.
    pub occupant_location: String,
    /// RSTNO, restraint number at that seat.
    pub number: u32,
    /// RSTTYP, restraint type code (`3PT`, `FRT`, `KNE`).
    pub restraint_type: String,
    /// RSTCOM, description.
    pub description: String,
    /// All fields as written.
    pub raw_fields: Vec<String>,
    /// 1-based line of the row in the header file.
    pub line: usize,
}

/// One INSTRUMENTATION row: what a channel file `vNNNNN.CCC` holds.
///
/// EV5 has no CFC field: NHTSA channels are stored unfiltered; `PREFIL` is
/// the hardware anti-alias prefilter corner \[Hz\]. Filter with
/// [`crate::cfc_filter`] before use.
#[derive(Debug, Clone, Serialize)]
pub struct ChannelInfo {
    /// VEHNO; in test 10146 `1` = the car, `0` = the barrier's load cells.
    pub vehicle_number: u32,
    /// CURNO, the channel (curve) number: the file extension `.NNN`.
    pub number: u32,
    /// SENTYP, sensor type (`AC` accelerometer, `LC` load cell, `DS`
    /// displacement, `AV` angular velocity).
    pub sensor_type: String,
    /// SENLOC, sensor location: the occupant seat (`01`, `02`) or `NA` for
    /// vehicle and barrier sensors.
    pub location: String,
    /// SENATT, attachment: body region or vehicle part (`HDCG` head CG,
    /// `FLLR` left rear seat crossmember, `ENGN` engine, `LC0812` barrier
    /// load cell row 08 column 12, ...).
    pub attachment: String,
    /// AXIS (`XL` local x, `XG` global x, ...).
    pub axis: String,
    /// XUNITS, the time unit as written (`SEC`).
    pub time_units: String,
    /// YUNITS, the value unit as written (`G'S`, `NWT`, `NWM`, `MM`, `DPS`).
    pub units: String,
    /// Conversion of `units` to SI.
    pub unit: UnitConversion,
    /// PREFIL, anti-alias prefilter corner frequency \[Hz\].
    pub prefilter_hz: Option<f64>,
    /// INSMAN, instrument make, model and serial.
    pub instrument: String,
    /// CALDAT, calibration date as written.
    pub calibration_date: String,
    /// INSRAT, instrument range in the channel's raw unit.
    pub instrument_range_raw: Option<f64>,
    /// INIVEL, initial velocity given for integration \[m/s\] (written in km/h).
    pub initial_velocity_mps: Option<f64>,
    /// NFP, index of the first sample (negative: pre-trigger).
    pub first_sample: i64,
    /// NLP, index of the last sample.
    pub last_sample: i64,
    /// DELT, sample interval \[s\] (written in microseconds).
    pub sample_interval_s: f64,
    /// DASTAT, data status (`AM` as measured, `CF` channel failed,
    /// `NO` no data).
    pub data_status: String,
    /// CHSTAT, channel status (`P` primary, `R` redundant).
    pub channel_status: String,
    /// INSCOM, the channel's description (`LEFT REAR SEAT CROSSMEMBER X`).
    pub description: String,
    /// All fields as written (field 12, between INSRAT and INIVEL, is kept
    /// here uninterpreted).
    pub raw_fields: Vec<String>,
    /// 1-based line of the row in the header file.
    pub line: usize,
}

impl ChannelInfo {
    /// Number of samples the header promises (`NLP - NFP + 1`).
    pub fn expected_samples(&self) -> usize {
        usize::try_from(self.last_sample - self.first_sample + 1).unwrap_or(0)
    }

    /// Whether the header says the channel holds data worth using: not
    /// `NO` (no data) and not `CF` (channel failed).
    pub fn has_valid_data(&self) -> bool {
        !self.is_no_data() && !self.data_status.eq_ignore_ascii_case("CF")
    }

    /// Whether the header says there is no data (status `NO`, e.g. a belt
    /// load cell that was not installed); such channels have no file.
    pub fn is_no_data(&self) -> bool {
        self.data_status.eq_ignore_ascii_case("NO")
    }

    /// Whether this is the primary (not redundant) channel.
    pub fn is_primary(&self) -> bool {
        !self.channel_status.eq_ignore_ascii_case("R")
    }

    /// The axis letter (`X`, `Y`, `Z`), if the axis code starts with one.
    pub fn axis_letter(&self) -> Option<char> {
        self.axis
            .chars()
            .next()
            .map(|c| c.to_ascii_uppercase())
            .filter(|c| matches!(c, 'X' | 'Y' | 'Z'))
    }

    /// A header-less placeholder for a channel file found on disk alone:
    /// everything unknown except the number, units unconverted.
    pub fn unknown(number: u32) -> Self {
        Self {
            vehicle_number: 0,
            number,
            sensor_type: String::new(),
            location: String::new(),
            attachment: String::new(),
            axis: String::new(),
            time_units: "SEC".into(),
            units: String::new(),
            unit: UnitConversion::for_code("UNKNOWN"),
            prefilter_hz: None,
            instrument: String::new(),
            calibration_date: String::new(),
            instrument_range_raw: None,
            initial_velocity_mps: None,
            first_sample: 0,
            last_sample: -1,
            sample_interval_s: 0.0,
            data_status: String::new(),
            channel_status: String::new(),
            description: "unknown (no EV5 header)".into(),
            raw_fields: Vec::new(),
            line: 0,
        }
    }
}

/// One `|`-separated header row with typed accessors that report the file,
/// line and field on failure.
struct Row<'a> {
    file: &'a str,
    line: usize,
    section: &'static str,
    fields: Vec<&'a str>,
}

impl<'a> Row<'a> {
    fn new(file: &'a str, line: usize, section: &'static str, text: &'a str) -> Self {
        Self {
            file,
            line,
            section,
            fields: text.split('|').collect(),
        }
    }

    fn require(&self, min: usize, layout: &str) -> Result<(), NhtsaError> {
        if self.fields.len() < min {
            return Err(NhtsaError::parse(
                self.file,
                self.line,
                format!(
                    "{} row has {} fields, expected at least {min} ({layout}); truncated or not an EV5 header?",
                    self.section,
                    self.fields.len()
                ),
            ));
        }
        Ok(())
    }

    fn s(&self, i: usize) -> String {
        self.fields
            .get(i)
            .map(|f| f.trim())
            .unwrap_or("")
            .to_owned()
    }

    fn f64(&self, i: usize, name: &str) -> Result<Option<f64>, NhtsaError> {
        let raw = self.fields.get(i).map(|f| f.trim()).unwrap_or("");
        if raw.is_empty() || ["NA", "N/A", "UNK", "UN", "NONE"].contains(&raw) {
            return Ok(None);
        }
        match raw.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(Some(v)),
            _ => Err(NhtsaError::parse(
                self.file,
                self.line,
                format!(
                    "{} field {} ({name}) = {raw:?}: expected a number",
                    self.section,
                    i + 1
                ),
            )),
        }
    }

    fn f64_scaled(&self, i: usize, name: &str, factor: f64) -> Result<Option<f64>, NhtsaError> {
        Ok(self.f64(i, name)?.map(|v| v * factor))
    }

    fn f64_div(&self, i: usize, name: &str, divisor: f64) -> Result<Option<f64>, NhtsaError> {
        Ok(self.f64(i, name)?.map(|v| v / divisor))
    }

    fn int(&self, i: usize, name: &str) -> Result<i64, NhtsaError> {
        let raw = self.fields.get(i).map(|f| f.trim()).unwrap_or("");
        raw.parse::<i64>().map_err(|_| {
            NhtsaError::parse(
                self.file,
                self.line,
                format!(
                    "{} field {} ({name}) = {raw:?}: expected an integer",
                    self.section,
                    i + 1
                ),
            )
        })
    }

    fn uint(&self, i: usize, name: &str) -> Result<u32, NhtsaError> {
        let v = self.int(i, name)?;
        u32::try_from(v).map_err(|_| {
            NhtsaError::parse(
                self.file,
                self.line,
                format!(
                    "{} field {} ({name}) = {v}: expected a non-negative integer",
                    self.section,
                    i + 1
                ),
            )
        })
    }

    fn raw(&self) -> Vec<String> {
        self.fields.iter().map(|f| f.trim().to_owned()).collect()
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Section {
    None,
    Ev5,
    Test,
    Vehicle,
    Barrier,
    Occupant,
    Restraint,
    Instrumentation,
    End,
    Unknown,
}

fn section_marker(line: &str) -> Option<&str> {
    let t = line.trim();
    let inner = t.strip_prefix("-----")?.strip_suffix("-----")?;
    Some(inner.trim())
}

/// Parses an EV5 header given as text. `file_name` is only used in messages
/// and to recover the test number from names like `v10146.EV5`.
///
/// Rows of the TEST, VEHICLE, BARRIER, OCCUPANT and RESTRAINT sections must
/// be well formed (an error names the file, line and field). A malformed
/// INSTRUMENTATION row is collected in [`Header::channel_row_errors`] and
/// skipped, so one bad channel does not hide the others.
///
/// ```
/// let text = "----- TEST -----\n\
/// V5|NCAP - 2018 TOYOTA CAMRY|OBJ|03/OCT/2017|MGA|C|R|NCA|VTB|CON|DRY|22|OTH|OTH|57.09|0|0|0|1|\n\
/// ----- INSTRUMENTATION -----\n\
/// 1|93|AC|NA|FLLR|XG|SEC|G'S|2800|MFG|11/AUG/2017|800|21|57.09|-500|2999|100|AM|P|LEFT REAR SEAT CROSSMEMBER X\n\
/// ----- END -----";
/// let header = broadside_nhtsa::parse_header(text, "v10146.EV5").unwrap();
/// assert_eq!(header.test_number, Some(10146));
/// let ch = &header.channels[0];
/// assert_eq!((ch.number, ch.unit.si_unit.as_str()), (93, "m/s^2"));
/// assert_eq!(ch.sample_interval_s, 100e-6);
/// assert!((ch.initial_velocity_mps.unwrap() - 57.09 / 3.6).abs() < 1e-12);
/// ```
pub fn parse_header(text: &str, file_name: &str) -> Result<Header, NhtsaError> {
    let mut header = Header::empty(file_name);
    let mut section = Section::None;
    let mut saw_marker = false;
    for (idx, raw_line) in text.lines().enumerate() {
        let line_no = idx + 1;
        let line = raw_line.trim_end_matches('\r');
        if line.trim().is_empty() {
            continue;
        }
        if let Some(comment) = line.trim_start().strip_prefix('#') {
            if header.test_number.is_none() {
                header.test_number = test_number_from_comment(comment);
            }
            continue;
        }
        if let Some(name) = section_marker(line) {
            saw_marker = true;
            section = Section::named(name).unwrap_or_else(|| {
                header.warnings.push(format!(
                    "{file_name}:{line_no}: unknown section {name:?} skipped",
                    name = name.to_ascii_uppercase()
                ));
                Section::Unknown
            });
            continue;
        }
        header.add_row(section, file_name, line_no, line)?;
    }
    if !saw_marker {
        return Err(NhtsaError::parse(
            file_name,
            1,
            "not an EV5 header: no section markers like '----- TEST -----'",
        ));
    }
    header.finish(section == Section::End);
    Ok(header)
}

impl Section {
    /// The section a marker names (case-insensitive), `None` if unknown.
    fn named(name: &str) -> Option<Section> {
        Some(match name.to_ascii_uppercase().as_str() {
            "EV5" => Section::Ev5,
            "TEST" => Section::Test,
            "VEHICLE" => Section::Vehicle,
            "BARRIER" => Section::Barrier,
            "OCCUPANT" => Section::Occupant,
            "RESTRAINT" => Section::Restraint,
            "INSTRUMENTATION" => Section::Instrumentation,
            "END" => Section::End,
            _ => return None,
        })
    }
}

impl Header {
    /// A header with nothing read yet.
    fn empty(file_name: &str) -> Header {
        Header {
            file_name: file_name.to_owned(),
            test_number: None,
            test: None,
            vehicles: Vec::new(),
            barrier: None,
            occupants: Vec::new(),
            restraints: Vec::new(),
            channels: Vec::new(),
            channel_row_errors: Vec::new(),
            warnings: Vec::new(),
        }
    }

    /// Adds the data row `line` (line `line_no` of `file_name`) of
    /// `section`: a malformed row of TEST to RESTRAINT is an error, one of
    /// INSTRUMENTATION is collected in `channel_row_errors`, a row outside
    /// any section is refused.
    fn add_row(
        &mut self,
        section: Section,
        file_name: &str,
        line_no: usize,
        line: &str,
    ) -> Result<(), NhtsaError> {
        let row = |name| Row::new(file_name, line_no, name, line);
        match section {
            Section::None | Section::Ev5 => {
                return Err(NhtsaError::parse(
                    file_name,
                    line_no,
                    format!(
                        "data row outside any section (expected a marker like '----- TEST -----'): {:?}",
                        truncate(line, 60)
                    ),
                ));
            }
            Section::Test if self.test.is_some() => self
                .warnings
                .push(format!("{file_name}:{line_no}: second TEST row ignored")),
            Section::Test => self.test = Some(parse_test(&row("TEST"))?),
            Section::Vehicle => self.vehicles.push(parse_vehicle(&row("VEHICLE"))?),
            Section::Barrier => self.barrier = Some(parse_barrier(&row("BARRIER"))?),
            Section::Occupant => self.occupants.push(parse_occupant(&row("OCCUPANT"))?),
            Section::Restraint => self.restraints.push(parse_restraint(&row("RESTRAINT"))?),
            Section::Instrumentation => match parse_instrumentation(&row("INSTRUMENTATION")) {
                Ok(ch) => self.channels.push(ch),
                Err(e) => self.channel_row_errors.push(e),
            },
            Section::End => self.warnings.push(format!(
                "{file_name}:{line_no}: text after the END marker ignored"
            )),
            Section::Unknown => {}
        }
        Ok(())
    }

    /// What follows from the rows read: the END marker's warning (unless
    /// `ended`), the test number from the file name, the first vehicle's
    /// make and model from the title, the TEST row's curve count checked.
    fn finish(&mut self, ended: bool) {
        let file_name = &self.file_name;
        if !ended {
            self.warnings.push(format!(
                "{file_name}: no '----- END -----' marker: the header may be truncated"
            ));
        }
        if self.test_number.is_none() {
            self.test_number = test_number_from_file_name(file_name);
        }
        if let (Some(test), Some(vehicle)) = (&self.test, self.vehicles.first_mut()) {
            let (make, model) = make_model_from_title(&test.title, vehicle.year);
            vehicle.make = make;
            vehicle.model = model;
        }
        if let Some(total) = self.test.as_ref().and_then(|t| t.total_curves) {
            let listed = self.channels.len() + self.channel_row_errors.len();
            if listed != total as usize {
                self.warnings.push(format!(
                    "{}: TEST announces {total} curves, INSTRUMENTATION lists {listed}",
                    self.file_name
                ));
            }
        }
    }
}

fn truncate(s: &str, n: usize) -> String {
    s.chars().take(n).collect()
}

fn test_number_from_comment(comment: &str) -> Option<u32> {
    let lower = comment.to_ascii_lowercase();
    let at = lower.find("test number")?;
    let rest = &comment[at + "test number".len()..];
    let digits: String = rest
        .trim_start_matches(|c: char| c == ':' || c.is_whitespace())
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();
    digits.parse().ok()
}

/// `v10146.EV5` or `v10146.017` gives 10146.
pub(crate) fn test_number_from_file_name(name: &str) -> Option<u32> {
    let stem = name.rsplit(['/', '\\']).next()?.split('.').next()?;
    let digits = stem.trim_start_matches(|c: char| c.is_ascii_alphabetic());
    if digits.is_empty() || !digits.chars().all(|c| c.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

fn make_model_from_title(title: &str, year: Option<u32>) -> (Option<String>, Option<String>) {
    let Some(year) = year else {
        return (None, None);
    };
    let year = year.to_string();
    let words: Vec<&str> = title.split_whitespace().collect();
    let Some(pos) = words.iter().position(|w| *w == year) else {
        return (None, None);
    };
    let make = words.get(pos + 1).map(|w| (*w).to_owned());
    let model = (words.len() > pos + 2).then(|| words[pos + 2..].join(" "));
    (make, model)
}

fn parse_test(row: &Row) -> Result<TestInfo, NhtsaError> {
    row.require(
        19,
        "V5|TITLE|TSTOBJ|TSTDAT|...|CLSSPD|IMPANG|OFFSET|IMPPNT|TOTCRV|TSTCOM",
    )?;
    let closing_speed_kmh = row.f64(14, "CLSSPD, closing speed km/h")?;
    Ok(TestInfo {
        version: row.s(0),
        title: row.s(1),
        objective: row.s(2),
        date: row.s(3),
        performer: row.s(4),
        contract: row.s(5),
        reference: row.s(6),
        test_type: row.s(7),
        configuration: row.s(8),
        track_surface: row.s(9),
        track_condition: row.s(10),
        ambient_temperature_c: row.f64(11, "TEMP, ambient temperature degC")?,
        recorder: row.s(12),
        link: row.s(13),
        closing_speed_kmh,
        closing_speed_mps: closing_speed_kmh.map(|v| v / KMH_PER_MPS),
        impact_angle_rad: row.f64_scaled(15, "IMPANG, impact angle deg", DEG_TO_RAD)?,
        offset_m: row.f64_div(16, "OFFSET, impact offset mm", MM_PER_M)?,
        impact_point: row.s(17),
        total_curves: row
            .f64(18, "TOTCRV, number of curves")?
            .map(|v| v.max(0.0) as u32),
        comment: row.s(19),
        line: row.line,
    })
}

fn parse_vehicle(row: &Row) -> Result<VehicleInfo, NhtsaError> {
    row.require(
        57,
        "VEHNO|MAKE|MODEL|YEAR|...|VEHSPD|...|DPD1..DPD6|VDI|LENCNT|DAMDST|CRHDST|...",
    )?;
    let mut profile = [0.0; 6];
    let mut complete = true;
    for (k, c) in profile.iter_mut().enumerate() {
        match row.f64_div(47 + k, "DPD1..DPD6, crush profile mm", MM_PER_M)? {
            Some(v) => *c = v,
            None => complete = false,
        }
    }
    let dims = |start: usize| -> Result<Vec<Option<f64>>, NhtsaError> {
        (start..start + 21)
            .map(|i| row.f64_div(i, "body reference dimension mm", MM_PER_M))
            .collect()
    };
    let impact_speed_kmh = row.f64(41, "VEHSPD, impact speed km/h")?;
    Ok(VehicleInfo {
        number: row.uint(0, "VEHNO, vehicle number")?,
        make_code: row.s(1),
        model_code: row.s(2),
        make: None,
        model: None,
        year: row.f64(3, "YEAR, model year")?.map(|v| v as u32),
        nhtsa_number: row.s(4),
        body_type: row.s(5),
        vin: row.s(6),
        engine: row.s(7),
        engine_displacement_m3: row.f64_div(8, "ENGDSP, displacement litres", 1000.0)?,
        transmission: row.s(9),
        test_weight_kg: row.f64(10, "VEHTWT, test weight kg")?,
        curb_weight_kg: row.f64(11, "CURBWT, curb weight kg")?,
        wheelbase_m: row.f64_div(12, "WHLBAS, wheelbase mm", MM_PER_M)?,
        length_m: row.f64_div(13, "VEHLEN, length mm", MM_PER_M)?,
        width_m: row.f64_div(14, "VEHWID, width mm", MM_PER_M)?,
        cg_behind_front_axle_m: row.f64_div(15, "VEHCG, CG behind front axle mm", MM_PER_M)?,
        impact_speed_kmh,
        impact_speed_mps: impact_speed_kmh.map(|v| v / KMH_PER_MPS),
        crab_angle_rad: row.f64_scaled(42, "CRBANG, crab angle deg", DEG_TO_RAD)?,
        pdof_rad: row.f64_scaled(43, "PDOF, principal direction of force deg", DEG_TO_RAD)?,
        bumper_engagement: row.s(44),
        sill_engagement: row.s(45),
        a_pillar_engagement: row.s(46),
        crush_profile_m: complete.then_some(profile),
        vdi: row.s(53),
        crush_width_m: row.f64_div(54, "LENCNT, crush width mm", MM_PER_M)?,
        damage_offset_m: row.f64_div(55, "DAMDST, damage offset mm", MM_PER_M)?,
        max_crush_m: row.f64_div(56, "CRHDST, maximum crush mm", MM_PER_M)?,
        before_dimensions_m: dims(20)?,
        after_dimensions_m: if row.fields.len() >= 78 {
            dims(57)?
        } else {
            Vec::new()
        },
        comment: row.s(80),
        raw_fields: row.raw(),
        line: row.line,
    })
}

fn parse_barrier(row: &Row) -> Result<BarrierInfo, NhtsaError> {
    row.require(2, "BARRIG|BARSHP|BARANG|BARDIA|BARCOM")?;
    Ok(BarrierInfo {
        rigidity: row.s(0),
        shape: row.s(1),
        angle_rad: row.f64_scaled(2, "BARANG, barrier angle deg", DEG_TO_RAD)?,
        diameter_m: row.f64_div(3, "BARDIA, barrier diameter mm", MM_PER_M)?,
        description: row.s(4),
        line: row.line,
    })
}

fn parse_occupant(row: &Row) -> Result<OccupantInfo, NhtsaError> {
    row.require(
        24,
        "VEHNO|OCCLOC|OCCTYP|...|HIC|T1|T2|CLIP3M|LFEM|RFEM|CSI|LBELT|SBELT|TTI|PELVG|OCCCOM",
    )?;
    let n = row.fields.len();
    let from_end = |k: usize| n - k;
    Ok(OccupantInfo {
        vehicle_number: row.uint(0, "VEHNO, vehicle number")?,
        location: row.s(1),
        occupant_type: row.s(2),
        sex: row.s(4),
        size_percentile: row.s(8),
        dummy: row.s(9),
        hic: row.f64(from_end(12), "HIC")?,
        hic_t1_s: row.f64_div(from_end(11), "T1, HIC start ms", 1000.0)?,
        hic_t2_s: row.f64_div(from_end(10), "T2, HIC end ms", 1000.0)?,
        chest_clip_3ms_mps2: row.f64_scaled(
            from_end(9),
            "CLIP3M, chest 3 ms clip g",
            crate::units::STANDARD_GRAVITY_MPS2,
        )?,
        left_femur_n: row.f64(from_end(8), "LFEM, left femur N")?,
        right_femur_n: row.f64(from_end(7), "RFEM, right femur N")?,
        comment: row.s(from_end(1)),
        raw_fields: row.raw(),
        line: row.line,
    })
}

fn parse_restraint(row: &Row) -> Result<RestraintInfo, NhtsaError> {
    row.require(4, "VEHNO|OCCLOC|RSTNO|RSTTYP|...|RSTCOM")?;
    Ok(RestraintInfo {
        vehicle_number: row.uint(0, "VEHNO, vehicle number")?,
        occupant_location: row.s(1),
        number: row.uint(2, "RSTNO, restraint number")?,
        restraint_type: row.s(3),
        description: row.s(row.fields.len() - 1),
        raw_fields: row.raw(),
        line: row.line,
    })
}

fn parse_instrumentation(row: &Row) -> Result<ChannelInfo, NhtsaError> {
    row.require(
        19,
        "VEHNO|CURNO|SENTYP|SENLOC|SENATT|AXIS|XUNITS|YUNITS|PREFIL|INSMAN|CALDAT|INSRAT|-|INIVEL|NFP|NLP|DELT|DASTAT|CHSTAT|INSCOM",
    )?;
    let delt_us = row.f64(16, "DELT, sample interval microseconds")?;
    let sample_interval_s = match delt_us {
        Some(v) if v > 0.0 => v / 1e6,
        _ => {
            return Err(NhtsaError::parse(
                row.file,
                row.line,
                format!(
                    "INSTRUMENTATION field 17 (DELT, sample interval microseconds) = {:?}: expected a positive number",
                    row.s(16)
                ),
            ));
        }
    };
    let first_sample = row.int(14, "NFP, first sample index")?;
    let last_sample = row.int(15, "NLP, last sample index")?;
    if last_sample < first_sample {
        return Err(NhtsaError::parse(
            row.file,
            row.line,
            format!("INSTRUMENTATION NLP {last_sample} < NFP {first_sample}"),
        ));
    }
    let units = row.s(7);
    // A '|' inside the description would split it; glue the tail back.
    let description = if row.fields.len() > 20 {
        row.fields[19..].join("|").trim().to_owned()
    } else {
        row.s(19)
    };
    Ok(ChannelInfo {
        vehicle_number: row.uint(0, "VEHNO, vehicle number")?,
        number: row.uint(1, "CURNO, curve number")?,
        sensor_type: row.s(2),
        location: row.s(3),
        attachment: row.s(4),
        axis: row.s(5),
        time_units: row.s(6),
        unit: UnitConversion::for_code(&units),
        units,
        prefilter_hz: row.f64(8, "PREFIL, prefilter Hz")?,
        instrument: row.s(9),
        calibration_date: row.s(10),
        instrument_range_raw: row.f64(11, "INSRAT, instrument range")?,
        initial_velocity_mps: row.f64_div(13, "INIVEL, initial velocity km/h", KMH_PER_MPS)?,
        first_sample,
        last_sample,
        sample_interval_s,
        data_status: row.s(17),
        channel_status: row.s(18),
        description,
        raw_fields: row.raw(),
        line: row.line,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEST_ROW: &str = "V5|NCAP - 2018 TOYOTA CAMRY LE 4-DOOR SEDAN|OBJ|03/OCT/2017|MGA|C|R|NCA|VTB|CON|DRY|22|OTH|OTH|57.09|0|0|0|2|DAS";

    fn header_with(instr: &str) -> String {
        format!(
            "----- EV5 -----\n----- TEST -----\n{TEST_ROW}\n----- INSTRUMENTATION -----\n{instr}\n----- END -----\n"
        )
    }

    #[test]
    fn test_number_from_names_and_comments() {
        assert_eq!(test_number_from_file_name("v10146.EV5"), Some(10146));
        assert_eq!(test_number_from_file_name("/a/b/v10146.017"), Some(10146));
        assert_eq!(test_number_from_file_name("notes.txt"), None);
        assert_eq!(
            test_number_from_comment(" Source: NHTSA Vehicle Database - Test Number: 10146"),
            Some(10146)
        );
    }

    #[test]
    fn make_and_model_come_from_the_title() {
        let (make, model) =
            make_model_from_title("NCAP - 2018 TOYOTA CAMRY LE 4-DOOR SEDAN", Some(2018));
        assert_eq!(make.as_deref(), Some("TOYOTA"));
        assert_eq!(model.as_deref(), Some("CAMRY LE 4-DOOR SEDAN"));
        assert_eq!(
            make_model_from_title("NO YEAR HERE", Some(2018)),
            (None, None)
        );
    }

    #[test]
    fn bad_instrumentation_row_is_collected_not_fatal() {
        let text = header_with(
            "1|1|AC|01|HDCG|XL|SEC|G'S|2800|M|D|1200|4|57.09|-500|2999|100|AM|P|HEAD X\n\
             1|2|AC|01|HDCG|YL|SEC|G'S|2800|M|D|1000|1|0.0|-500|2999|\n\
             1|3|AC|01|HDCG|ZL|SEC|G'S|2800|M|D|1000|2|0.0|-500|abc|100|AM|P|HEAD Z",
        );
        let h = parse_header(&text, "t.EV5").unwrap();
        assert_eq!(h.channels.len(), 1);
        assert_eq!(h.channel_row_errors.len(), 2);
        let msg = h.channel_row_errors[0].to_string();
        assert!(msg.starts_with("t.EV5:6:"), "{msg}");
        assert!(msg.contains("fields"), "{msg}");
        let msg = h.channel_row_errors[1].to_string();
        assert!(msg.starts_with("t.EV5:7:"), "{msg}");
        assert!(msg.contains("NLP"), "{msg}");
    }

    #[test]
    fn bad_vehicle_number_names_file_line_and_field() {
        let text = "----- VEHICLE -----\n1|16|03|2018|N|4S|VIN|E|2.5|AF|heavy|1514\n";
        let err = parse_header(text, "x.EV5").unwrap_err();
        let msg = err.to_string();
        assert!(msg.starts_with("x.EV5:2:"), "{msg}");
        // Too few fields is reported before the bad number.
        assert!(msg.contains("VEHICLE row has 12 fields"), "{msg}");
        let mut fields = vec!["0"; 81];
        fields[10] = "heavy";
        let text = format!("----- VEHICLE -----\n{}\n", fields.join("|"));
        let msg = parse_header(&text, "x.EV5").unwrap_err().to_string();
        assert!(msg.starts_with("x.EV5:2:"), "{msg}");
        assert!(msg.contains("VEHTWT"), "{msg}");
        assert!(msg.contains("\"heavy\""), "{msg}");
    }

    #[test]
    fn missing_end_marker_warns() {
        let text = format!("----- TEST -----\n{TEST_ROW}\n");
        let h = parse_header(&text, "t.EV5").unwrap();
        assert!(h.warnings.iter().any(|w| w.contains("truncated")));
    }

    #[test]
    fn not_a_header_is_an_error_at_line_one() {
        let err = parse_header("-0.05\t0.1\n", "v1.001").unwrap_err();
        assert_eq!(err.location(), Some(("v1.001", 1)));
    }
}
