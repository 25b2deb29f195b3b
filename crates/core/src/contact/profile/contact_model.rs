//! The crush profiles as one of the run's contact models: the memory and
//! scratch of their type, the evaluation, the partial sweeps of the event
//! searches and the commits, as the run calls them.

use super::{Pose, Profile, ProfileMemory, Scratch, commit, eval, switch_to_restitution};
use crate::contact::{ContactModel, ContactOut, Relative, Resultant, Scene};
use crate::geometry::Vec2;

impl ContactModel for Profile {
    type Memory = ProfileMemory;
    type Scratch = Scratch;

    fn memory(&self, envelope_only: bool) -> ProfileMemory {
        ProfileMemory::new(self, envelope_only)
    }

    fn copy_memory(into: &mut ProfileMemory, from: &ProfileMemory) {
        into.copy_from(from);
    }

    fn scratch(&self, _sc: &Scene) -> Scratch {
        Scratch::new(self)
    }

    fn eval(
        &self,
        sc: &Scene,
        rel: &Relative,
        y: &[f64],
        mem: &ProfileMemory,
        full: bool,
        out: &mut ContactOut,
        s: &mut Scratch,
        dy: &mut [f64],
    ) -> Resultant {
        eval(sc, self, rel, y, mem, full, out, s, dy)
    }

    fn loaded_units(s: &Scratch, into: &mut Vec<usize>) {
        s.loaded(into);
    }

    fn any_loaded(
        &self,
        _sc: &Scene,
        rel: &Relative,
        mem: &ProfileMemory,
        _s: &Scratch,
        units: &[usize],
    ) -> bool {
        Pose { p: self, rel, mem }.any_loaded(units)
    }

    fn contact_force(&self, sc: &Scene, rel: &Relative, mem: &ProfileMemory, _s: &Scratch) -> Vec2 {
        Pose { p: self, rel, mem }.contact_force(sc)
    }

    fn normal_sum(&self, _sc: &Scene, rel: &Relative, mem: &ProfileMemory, _s: &Scratch) -> f64 {
        Pose { p: self, rel, mem }.normal_sum()
    }

    fn zone_area_b(
        &self,
        _sc: &Scene,
        rel: &Relative,
        mem: &ProfileMemory,
        _s: &Scratch,
        j: usize,
    ) -> f64 {
        Pose { p: self, rel, mem }.zone_area_b(j)
    }

    fn station_intrusion(
        &self,
        _sc: &Scene,
        rel: &Relative,
        mem: &ProfileMemory,
        _s: &Scratch,
    ) -> f64 {
        Pose { p: self, rel, mem }.station_intrusion()
    }

    fn commit_step(&self, sc: &Scene, s: &Scratch, y: &mut [f64], mem: &mut ProfileMemory) -> bool {
        commit(sc, self, s, y, mem)
    }

    fn track_peaks(
        &self,
        _sc: &Scene,
        s: &Scratch,
        _peak: &mut ProfileMemory,
        mem: &mut ProfileMemory,
    ) {
        // Before the instant the stations stay on their envelopes; only
        // the solver's first guesses follow them.
        for k in 0..mem.hints.len() {
            if let Some(f) = s.hint(k) {
                mem.hints[k] = f;
            }
        }
    }

    fn switch_to_restitution(
        &self,
        sc: &Scene,
        s: &Scratch,
        y: &mut [f64],
        mem: &mut ProfileMemory,
    ) {
        switch_to_restitution(sc, self, s, y, mem)
    }

    fn profiles(s: &Scratch) -> Option<(&[f64], &[f64])> {
        Some(s.profiles())
    }

    fn profile_rates(s: &Scratch) -> Option<&[f64]> {
        Some(s.rates_b())
    }

    fn peak_crushes(mem: &ProfileMemory) -> Vec<f64> {
        mem.b.iter().map(|st| st.c_k).collect()
    }
}
