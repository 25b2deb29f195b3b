//! The characteristic as written in zone TOML files, and its validation.

use crate::bilinear::BilinearModel;
use crate::error::ZoneError;
use crate::model::{Zone, ZoneModel};
use crate::paper::{ElasticShare, PaperModel};
use crate::table::TabulatedModel;
use crate::validate::{Passivity, check_non_negative};

/// A zone characteristic as written in a zone TOML file, unchecked
/// (`[zone.characteristic]`). Tagged by `model`:
///
/// ```toml
/// # eq. 7-9
/// model = "paper"
/// k1_npm6 = 3.478e6
/// k2_npm4 = 0.0           # optional, default 0
/// k3_npm2 = 2.88e5
/// elastic_share = { ratio = 0.1 }   # or { table = [[p_k_m2, p_sp_m2], ...] }
/// damping_nspm = 0.0      # optional viscous term of eq. 5, default 0
/// ```
///
/// ```toml
/// model = "table"
/// points = [[0.02, 15e3], [0.05, 60e3], [0.10, 90e3]]   # [p_m2, force_n], after (0, 0)
/// elastic_share = { ratio = 0.1 }
/// ```
///
/// ```toml
/// model = "bilinear"
/// k_load_npm2 = 1e6
/// yield_force_n = 5e4
/// k_hard_npm2 = 1e5
/// k_unload_npm2 = 5e6
/// ```
///
/// Unknown keys are an error. [`build`](CharacteristicSpec::build) validates
/// it into a [`Zone`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(from = "RawSpec", into = "RawSpec")]
pub struct CharacteristicSpec {
    /// which model, with its parameters
    pub model: ModelSpec,
    /// viscous coefficient of eq. 5 [N s/m], default 0 (the paper's choice)
    pub damping_nspm: f64,
}

/// The model part of a [`CharacteristicSpec`].
#[derive(Clone, Debug, PartialEq)]
pub enum ModelSpec {
    /// `model = "paper"`: eq. 7's coefficients and the elastic share.
    Paper {
        /// cubic coefficient [N/m^6]
        k1_npm6: f64,
        /// quadratic coefficient [N/m^4] (default 0)
        k2_npm4: f64,
        /// linear coefficient [N/m^2]
        k3_npm2: f64,
        /// elastic share rule `p_sp = f(p_k)`
        elastic_share: ElasticShare,
    },
    /// `model = "table"`: test points and the elastic share.
    Table {
        /// `[p [m^2], force \[N\]]`, after the implied origin
        points: Vec<[f64; 2]>,
        /// elastic share rule `p_sp = f(p_k)`
        elastic_share: ElasticShare,
    },
    /// `model = "bilinear"`: elastic-plastic spring.
    Bilinear {
        /// elastic stiffness [N/m^2]
        k_load_npm2: f64,
        /// yield force \[N\]
        yield_force_n: f64,
        /// hardening stiffness past yield [N/m^2]
        k_hard_npm2: f64,
        /// unloading stiffness [N/m^2]
        k_unload_npm2: f64,
    },
}

impl CharacteristicSpec {
    /// A paper-model spec (no damping): `k1` [N/m^6], `k2` [N/m^4], `k3` [N/m^2].
    pub fn paper(k1_npm6: f64, k2_npm4: f64, k3_npm2: f64, elastic_share: ElasticShare) -> Self {
        CharacteristicSpec {
            model: ModelSpec::Paper {
                k1_npm6,
                k2_npm4,
                k3_npm2,
                elastic_share,
            },
            damping_nspm: 0.0,
        }
    }

    /// A tabulated spec (no damping): `points` as `[p [m^2], force \[N\]]`.
    pub fn table(points: Vec<[f64; 2]>, elastic_share: ElasticShare) -> Self {
        CharacteristicSpec {
            model: ModelSpec::Table {
                points,
                elastic_share,
            },
            damping_nspm: 0.0,
        }
    }

    /// A bilinear spec (no damping): stiffnesses [N/m^2], yield force \[N\].
    pub fn bilinear(
        k_load_npm2: f64,
        yield_force_n: f64,
        k_hard_npm2: f64,
        k_unload_npm2: f64,
    ) -> Self {
        CharacteristicSpec {
            model: ModelSpec::Bilinear {
                k_load_npm2,
                yield_force_n,
                k_hard_npm2,
                k_unload_npm2,
            },
            damping_nspm: 0.0,
        }
    }

    /// Validates the spec into the zone named `zone` (the name appears in
    /// every error).
    pub fn build(&self, zone: &str) -> Result<Zone, ZoneError> {
        self.build_with(zone, Passivity::Check)
    }

    fn build_with(&self, zone: &str, passivity: Passivity) -> Result<Zone, ZoneError> {
        check_non_negative(zone, "damping_nspm", self.damping_nspm)?;
        let model: ZoneModel = match &self.model {
            ModelSpec::Paper {
                k1_npm6,
                k2_npm4,
                k3_npm2,
                elastic_share,
            } => {
                let share = elastic_share.clone();
                PaperModel::new_with(zone, *k1_npm6, *k2_npm4, *k3_npm2, share, passivity)?.into()
            }
            ModelSpec::Table {
                points,
                elastic_share,
            } => TabulatedModel::new_with(zone, points, elastic_share.clone(), passivity)?.into(),
            ModelSpec::Bilinear {
                k_load_npm2,
                yield_force_n,
                k_hard_npm2,
                k_unload_npm2,
            } => BilinearModel::new_with(
                zone,
                *k_load_npm2,
                *yield_force_n,
                *k_hard_npm2,
                *k_unload_npm2,
                passivity,
            )?
            .into(),
        };
        Ok(Zone {
            name: zone.into(),
            model,
            damping_nspm: self.damping_nspm,
        })
    }

    /// The same characteristic with every spring force multiplied by `s`
    /// (a stiffness scale, as the studies vary it): eq. 7's coefficients, a
    /// table's forces, the bilinear stiffnesses and yield force. Deformations,
    /// and so the elastic share and permanent sets, are unchanged; so is the
    /// damping coefficient (not a stiffness). An `s` that is not positive
    /// and finite gives a spec that [`build`](Self::build) rejects.
    pub fn scaled(&self, s: f64) -> CharacteristicSpec {
        let model = match &self.model {
            ModelSpec::Paper {
                k1_npm6,
                k2_npm4,
                k3_npm2,
                elastic_share,
            } => ModelSpec::Paper {
                k1_npm6: k1_npm6 * s,
                k2_npm4: k2_npm4 * s,
                k3_npm2: k3_npm2 * s,
                elastic_share: elastic_share.clone(),
            },
            ModelSpec::Table {
                points,
                elastic_share,
            } => ModelSpec::Table {
                points: points.iter().map(|&[p, f]| [p, f * s]).collect(),
                elastic_share: elastic_share.clone(),
            },
            ModelSpec::Bilinear {
                k_load_npm2,
                yield_force_n,
                k_hard_npm2,
                k_unload_npm2,
            } => ModelSpec::Bilinear {
                k_load_npm2: k_load_npm2 * s,
                yield_force_n: yield_force_n * s,
                k_hard_npm2: k_hard_npm2 * s,
                k_unload_npm2: k_unload_npm2 * s,
            },
        };
        CharacteristicSpec {
            model,
            damping_nspm: self.damping_nspm,
        }
    }
}

/// A characteristic that passed every check of
/// [`CharacteristicSpec::build`]. Multiplying all its spring forces by one
/// positive factor ([`CharacteristicSpec::scaled`]) keeps both passivity
/// laws, since they compare the characteristic's forces and areas with each
/// other and all of them scale alike; so [`build_scaled`](Self::build_scaled)
/// builds a scaled copy without repeating the sampled passivity check, the
/// dearest part of building a zone (240 memory values), while every other
/// check still runs. A study builds one model per sample from a few
/// characteristics at many stiffness scales.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckedCharacteristic(CharacteristicSpec);

impl CheckedCharacteristic {
    /// Check `spec` as [`CharacteristicSpec::build`] does (errors name
    /// `zone`).
    pub fn new(spec: &CharacteristicSpec, zone: &str) -> Result<Self, ZoneError> {
        spec.build(zone)?;
        Ok(CheckedCharacteristic(spec.clone()))
    }

    /// The characteristic that was checked.
    pub fn spec(&self) -> &CharacteristicSpec {
        &self.0
    }

    /// The zone `self.spec().scaled(scale).build(zone)` gives (the same
    /// values, bit for bit), without the passivity check.
    pub fn build_scaled(&self, zone: &str, scale: f64) -> Result<Zone, ZoneError> {
        self.0.scaled(scale).build_with(zone, Passivity::Known)
    }
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// The wire format: one internally tagged enum, so `deny_unknown_fields`
/// works (serde cannot deny unknown fields through `flatten`).
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(tag = "model", rename_all = "lowercase", deny_unknown_fields)]
enum RawSpec {
    Paper {
        k1_npm6: f64,
        #[serde(default)]
        k2_npm4: f64,
        k3_npm2: f64,
        elastic_share: ElasticShare,
        #[serde(default, skip_serializing_if = "is_zero")]
        damping_nspm: f64,
    },
    Table {
        points: Vec<[f64; 2]>,
        elastic_share: ElasticShare,
        #[serde(default, skip_serializing_if = "is_zero")]
        damping_nspm: f64,
    },
    Bilinear {
        k_load_npm2: f64,
        yield_force_n: f64,
        k_hard_npm2: f64,
        k_unload_npm2: f64,
        #[serde(default, skip_serializing_if = "is_zero")]
        damping_nspm: f64,
    },
}

impl From<RawSpec> for CharacteristicSpec {
    fn from(raw: RawSpec) -> Self {
        match raw {
            RawSpec::Paper {
                k1_npm6,
                k2_npm4,
                k3_npm2,
                elastic_share,
                damping_nspm,
            } => CharacteristicSpec {
                model: ModelSpec::Paper {
                    k1_npm6,
                    k2_npm4,
                    k3_npm2,
                    elastic_share,
                },
                damping_nspm,
            },
            RawSpec::Table {
                points,
                elastic_share,
                damping_nspm,
            } => CharacteristicSpec {
                model: ModelSpec::Table {
                    points,
                    elastic_share,
                },
                damping_nspm,
            },
            RawSpec::Bilinear {
                k_load_npm2,
                yield_force_n,
                k_hard_npm2,
                k_unload_npm2,
                damping_nspm,
            } => CharacteristicSpec {
                model: ModelSpec::Bilinear {
                    k_load_npm2,
                    yield_force_n,
                    k_hard_npm2,
                    k_unload_npm2,
                },
                damping_nspm,
            },
        }
    }
}

impl From<CharacteristicSpec> for RawSpec {
    fn from(spec: CharacteristicSpec) -> Self {
        let damping_nspm = spec.damping_nspm;
        match spec.model {
            ModelSpec::Paper {
                k1_npm6,
                k2_npm4,
                k3_npm2,
                elastic_share,
            } => RawSpec::Paper {
                k1_npm6,
                k2_npm4,
                k3_npm2,
                elastic_share,
                damping_nspm,
            },
            ModelSpec::Table {
                points,
                elastic_share,
            } => RawSpec::Table {
                points,
                elastic_share,
                damping_nspm,
            },
            ModelSpec::Bilinear {
                k_load_npm2,
                yield_force_n,
                k_hard_npm2,
                k_unload_npm2,
            } => RawSpec::Bilinear {
                k_load_npm2,
                yield_force_n,
                k_hard_npm2,
                k_unload_npm2,
                damping_nspm,
            },
        }
    }
}
