//! The stations' memory committed after an accepted step, and the
//! paper's global turn to restitution.

use super::{FaceProfile, Profile, ProfileMemory, Scratch};

/// Commits the stations' memory after an accepted step (`s` the full
/// evaluation at its end, `y` the state there): each station's largest
/// crush grows to the largest its observer saw (inside the step, or as A's
/// front left it, not only at the step's end); A's stations whose
/// material's crush grows are flagged as loading. Returns whether a force
/// at the step's end changed with the memory: a station that peaked inside
/// the step finds itself on its unloading branch, below the peak it kept.
pub(crate) fn commit(
    m: &crate::contact::Scene,
    p: &Profile,
    s: &Scratch,
    y: &mut [f64],
    mem: &mut ProfileMemory,
) -> bool {
    let off = m.peaks_offset();
    let mut changed = false;
    // A change of force smaller than this part of a station's crush is none.
    let tiny = 1e-9;
    for k in 0..p.b.len() {
        let inside = k >= s.range.0 && k < s.range.1 && s.loaded[k];
        // What the observer saw, but no more than the station's memory
        // followed at the step's evaluations (see `Scratch::seen`).
        let observed = y[off + k].min(s.seen_in(k, mem.step).max(mem.b[k].c_k));
        let peak = if inside {
            mem.hints[k] = s.frac[k];
            if s.rate_peak[k] > 0.0 {
                // Still loading: its crush is its peak (the observer, whose
                // rate switches on the crush's knee, only approximates it).
                s.c_peak[k]
            } else {
                // Peaked inside the step.
                observed.max(s.c_peak[k])
            }
        } else {
            // A's front left it (or never pressed it): what the observer saw.
            observed
        };
        if peak > mem.b[k].c_k {
            mem.b[k] = p.b.memory_at(k, peak);
            // A station that peaked inside the step. A station partly
            // under an inclined front, kept at its deepest point, also
            // reads its shallower part on the unloading branch from there
            // (relative 1e-5 of the derivative in the core's tests); to
            // evaluate again there was tried on an earlier revision, and it
            // moved the peak intrusion of TZ1's B2 at 60 km/h from 0.202 m
            // to 0.242 m (0.194 m at 1 cm, 0.187 m at 0.5 cm), the zone A's
            // corner sweeps: open in docs/model.md.
            changed |= inside && peak > s.c_peak[k] * (1.0 + tiny);
        }
        // The observer starts the next step from what was committed.
        y[off + k] = if inside && s.rate_peak[k] > 0.0 {
            s.c_peak[k]
        } else {
            mem.b[k].c_k
        };
    }
    for i in 0..p.a.len() {
        let (c, rate) = (s.c_a[i], s.rate_a[i]);
        // Loading while the material's crush grows (its rate, not two
        // nearly equal crushes compared across a step, decides). A's crush
        // is read between B's stations, and so is its rate: an observer
        // integrating that rate's positive part would collect its noise, so
        // A's stations are committed at their crush at the step's end.
        let loading = rate > 0.0 && c > 0.0;
        let was = mem.loading_a[i];
        if c > mem.a[i].c_k {
            mem.a[i] = p.a.memory_at(i, c);
        }
        // Only the station's own crush is checked. A's law is also read
        // between its stations, where a flag that flips moves the force a
        // little without a new evaluation; evaluating again at every flip
        // was tried and moved TZ1's B2 as the note on B's stations above
        // says.
        changed |= !loading && was && c < mem.a[i].c_k * (1.0 - tiny) && c > mem.a[i].c_r;
        mem.loading_a[i] = loading;
    }
    rest_areas(&p.b, mem);
    mem.step += 1;
    changed
}

/// The memory's per-zone sums of B's permanent sets.
pub(super) fn rest_areas(b: &FaceProfile, mem: &mut ProfileMemory) {
    mem.rest_b.iter_mut().for_each(|v| *v = 0.0);
    for (k, law) in b.stations.iter().enumerate() {
        let rest = if mem.envelope_only { 0.0 } else { mem.b[k].c_r };
        for i in 0..law.n {
            mem.rest_b[law.zones[i]] += rest * law.frac[i] * b.h_m;
        }
    }
}

/// The paper's global rule at its instant: every loaded station turns to
/// restitution from its crush now (`y` the state there, whose observers
/// are set to it).
pub(crate) fn switch_to_restitution(
    m: &crate::contact::Scene,
    p: &Profile,
    s: &Scratch,
    y: &mut [f64],
    mem: &mut ProfileMemory,
) {
    let off = m.peaks_offset();
    for k in s.range.0..s.range.1 {
        if s.loaded[k] {
            mem.b[k] = p.b.memory_at(k, s.c_peak[k]);
            y[off + k] = s.c_peak[k];
        }
    }
    for (i, &c) in s.c_a.iter().enumerate() {
        if c > 0.0 {
            mem.a[i] = p.a.memory_at(i, c);
        }
    }
    mem.envelope_only = false;
    rest_areas(&p.b, mem);
}
