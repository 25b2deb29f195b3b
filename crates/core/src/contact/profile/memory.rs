//! The stations' memory: each station's largest crush and what follows
//! from it, committed at accepted step ends, and the view the laws read.

use super::{FaceProfile, Profile};
use broadside_zones::Memory;

/// One station's memory: its largest crush and what follows from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StationMemory {
    /// Largest crush reached \[m\].
    pub c_k: f64,
    /// The crush at and below which the station carries no force \[m\]: its
    /// permanent set (the smallest of its zones').
    pub c_r: f64,
    /// Per zone of the station: the per-width memory of its law.
    pub comps: [Memory; 2],
}

impl Default for StationMemory {
    fn default() -> Self {
        StationMemory {
            c_k: 0.0,
            c_r: 0.0,
            comps: [Memory::default(); 2],
        }
    }
}

/// The memory of both faces' stations, committed at accepted step ends,
/// and what goes with it.
#[derive(Clone, Debug)]
pub struct ProfileMemory {
    /// A's stations.
    pub a: Vec<StationMemory>,
    /// B's stations.
    pub b: Vec<StationMemory>,
    /// Per A station: whether its material's crush was growing at the last
    /// step's end (then its law is its envelope through the next step).
    pub loading_a: Vec<bool>,
    /// Per B station: A's share `c_A / d` at the last step's end, the
    /// solver's first guess (NaN: none).
    pub hints: Vec<f64>,
    /// Under the paper's rule, before its instant: every station follows
    /// its loading envelope.
    pub envelope_only: bool,
    /// Per zone of B: the integral of its stations' permanent sets over the
    /// zone [m^2] (its deformation area where nothing presses on it).
    pub rest_b: Vec<f64>,
    /// How many steps have been committed: the evaluations of one step
    /// (its stages, and any search inside it) carry its number, so that a
    /// station's largest crush seen within the step can be told from an
    /// earlier step's (the crush-profile scratch's `seen`).
    pub step: u64,
}

impl ProfileMemory {
    /// Virgin stations.
    pub fn new(p: &Profile, envelope_only: bool) -> Self {
        ProfileMemory {
            a: vec![StationMemory::default(); p.a.len()],
            b: vec![StationMemory::default(); p.b.len()],
            loading_a: vec![false; p.a.len()],
            hints: vec![f64::NAN; p.b.len()],
            envelope_only,
            rest_b: vec![0.0; p.b.laws.len()],
            step: 0,
        }
    }

    /// Copies `other` into `self` without allocating (same model).
    pub fn copy_from(&mut self, other: &ProfileMemory) {
        self.a.copy_from_slice(&other.a);
        self.b.copy_from_slice(&other.b);
        self.loading_a.copy_from_slice(&other.loading_a);
        self.hints.copy_from_slice(&other.hints);
        self.envelope_only = other.envelope_only;
        self.rest_b.copy_from_slice(&other.rest_b);
        self.step = other.step;
    }
}

/// The unloaded memory: a station on its loading envelope.
pub(super) static VIRGIN: StationMemory = StationMemory {
    c_k: 0.0,
    c_r: 0.0,
    comps: [Memory {
        p_k: 0.0,
        r_k: 0.0,
        p_r: 0.0,
        r1: 0.0,
    }; 2],
};

/// The stations' committed memories as the laws read them (a view of
/// [`ProfileMemory`]: on their envelopes before the paper's instant, A's
/// loading stations on theirs).
pub(super) struct MemoryView<'a> {
    /// A's and B's stations' committed memories.
    pub a: &'a [StationMemory],
    pub b: &'a [StationMemory],
    /// Which of A's stations are loading (on their envelopes through the step).
    pub loading_a: &'a [bool],
    /// Forces on the loading envelopes only (the paper's rule before its instant).
    pub envelope_only: bool,
}

impl<'a> MemoryView<'a> {
    pub(super) fn of(mem: &'a ProfileMemory) -> Self {
        MemoryView {
            a: &mem.a,
            b: &mem.b,
            loading_a: &mem.loading_a,
            envelope_only: mem.envelope_only,
        }
    }

    /// B station `k`'s memory as its law reads it.
    #[inline]
    pub fn b_memory(&self, k: usize) -> &StationMemory {
        if self.envelope_only {
            &VIRGIN
        } else {
            &self.b[k]
        }
    }

    /// B station `k`'s permanent set [m] (its crush where nothing presses on it).
    #[inline]
    pub fn b_rest(&self, _face: &FaceProfile, k: usize) -> f64 {
        self.b_memory(k).c_r
    }

    /// A station `i`'s permanent set [m].
    #[inline]
    pub fn a_rest(&self, _face: &FaceProfile, i: usize) -> f64 {
        if self.envelope_only || self.loading_a[i] {
            0.0
        } else {
            self.a[i].c_r
        }
    }
}
