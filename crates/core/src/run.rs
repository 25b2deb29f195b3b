//! One collision end to end: the run's state, the step that advances it,
//! the events located inside a step and what the run records.
//!
//! A step is: the integrator's stages and error control ([`Dopri`]); the
//! events that change the dynamics, located on the dense output and cut
//! the step ([`Event`]); what is only observed ([`Run::observe`]: contact
//! start and end, threshold times, peaks, contours, the output grid); the
//! contact memory committed; the event's action.

use crate::contact::{self, Contact, ContactModel, ElementOut, Springs, zone_pairs};
use crate::dopri::{Controller, Dopri, dense, dense_range};
use crate::error::SimError;
use crate::events::{Peak, RatePeak, brent_max, first_true, hermite_peak, root};
use crate::layout::{BodyState, idx};
use crate::model::Model;
use crate::output::{CarSample, EnergyLedger, Metrics, RunOptions, RunOutput, Sample, ZoneMetrics};
use crate::rhs::{Derived, Rhs};
use crate::spec::RestitutionRule;
use crate::state::{self, RunState, com_closing, seat_energy, speed};

/// What cuts a step: an event that changes the dynamics, located inside it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Event {
    /// The door reaches the hip (the gap closes): the door contact engages.
    HipImpact,
    /// The COGs' distance is smallest: the end of compression (and, under
    /// the paper's rule, the instant every spring turns to restitution).
    EndOfCompression,
    /// A zone-pair spring passed its peak: its memory is committed there.
    SpringPeak,
}

/// Simulate one collision.
pub fn simulate(m: &Model, opts: RunOptions) -> Result<RunOutput, SimError> {
    match &m.contact {
        Contact::ZonePairs(c) => simulate_with(m, c, opts),
        Contact::Profile(c) => simulate_with(m, &**c, opts),
    }
}

/// Simulate one collision of `m`, whose contact model is `c`.
fn simulate_with<C: ContactModel>(
    m: &Model,
    c: &C,
    opts: RunOptions,
) -> Result<RunOutput, SimError> {
    let mut run = Run::new(m, c, opts);
    while !run.done() {
        run.step()?;
    }
    Ok(run.finish())
}

/// A state a run starts an accepted step from, with the contact memory
/// (of the model `C`) and the door's engagement there.
#[cfg(any(test, feature = "oracle"))]
pub(crate) type AcceptedState<C> = (Vec<f64>, <C as ContactModel>::Memory, bool);

/// The states a run of `m` (whose contact model is `c`) starts its
/// accepted steps from: every `every`-th step (for the kernel oracle's
/// comparisons).
#[cfg(any(test, feature = "oracle"))]
pub(crate) fn accepted_states<C: ContactModel>(
    m: &Model,
    c: &C,
    every: usize,
) -> Result<Vec<AcceptedState<C>>, SimError> {
    let mut run = Run::new(m, c, RunOptions::default());
    let mut out = Vec::new();
    let mut steps = 0;
    while !run.done() {
        run.step()?;
        if run.metrics.steps > steps {
            steps = run.metrics.steps;
            if steps % every.max(1) as u64 == 0 {
                out.push((run.s.y.clone(), run.s.mem.clone(), run.s.door));
            }
        }
    }
    Ok(out)
}

/// Evaluates the dense output of a step, and the derived quantities there.
struct Probe<C: ContactModel> {
    y: Vec<f64>,
    /// How many states at the end of the state vector are contact memory
    /// (read by the partial evaluations too).
    memory_states: usize,
    dy: Vec<f64>,
    d: Derived,
    /// The contact's scratch of the probe's evaluations.
    scratch: C::Scratch,
    evals: u64,
    /// Partial evaluations (one element or station set, one zone, the
    /// station, the contact force), not in `evals`.
    partial_evals: u64,
}

impl<C: ContactModel> Probe<C> {
    /// A full evaluation on the dense output `r` of the step `(t0, h)` at
    /// `t`: the derived quantities there and the contact's scratch.
    #[allow(clippy::too_many_arguments)]
    fn at(
        &mut self,
        f: &Rhs<C>,
        r: &[Vec<f64>; 5],
        t0: f64,
        h: f64,
        mem: &C::Memory,
        door: bool,
        t: f64,
    ) -> (&Derived, &C::Scratch) {
        dense(r, (t - t0) / h, &mut self.y);
        f.eval(
            &self.y,
            mem,
            door,
            &mut self.d,
            &mut self.scratch,
            &mut self.dy,
        );
        self.evals += 1;
        (&self.d, &self.scratch)
    }

    /// A partial evaluation `f(y, s)` on the dense output at `t`, `y`
    /// holding the mechanical states (all the contact reads) and `s` the
    /// contact's scratch (what is fixed per model).
    fn partial<T>(
        &mut self,
        r: &[Vec<f64>; 5],
        t0: f64,
        h: f64,
        t: f64,
        f: impl FnOnce(&[f64], &C::Scratch) -> T,
    ) -> T {
        // The motion, and the stations' largest crushes where the state has them.
        dense(r, (t - t0) / h, &mut self.y[..idx::DYN]);
        if self.memory_states > 0 {
            let n = self.y.len();
            let from = n - self.memory_states;
            dense_range(r, (t - t0) / h, &mut self.y, from..n);
        }
        self.partial_evals += 1;
        f(&self.y, &self.scratch)
    }

    /// The first time in `(t0, t1]` at which one of `units` carries load
    /// (`starts`) or all of them are free (`!starts`), by bisection.
    #[allow(clippy::too_many_arguments)]
    fn contact_switch(
        &mut self,
        f: &Rhs<C>,
        (r, t0, h): (&[Vec<f64>; 5], f64, f64),
        t1: f64,
        mem: &C::Memory,
        units: &[usize],
        starts: bool,
    ) -> f64 {
        first_true(
            |tt| {
                self.partial(r, t0, h, tt, |y, s| {
                    contact::any_loaded(f.c, &f.sc, y, mem, s, units)
                }) == starts
            },
            t0,
            t1,
        )
    }
}

/// The previous accepted step, kept so that a peak straddling two steps can
/// be searched on both: its dense output, start, step size (the dense
/// output's parameter), and the memory and door state it was taken with.
struct PrevStep<C: ContactModel> {
    r: [Vec<f64>; 5],
    t0: f64,
    h: f64,
    mem: C::Memory,
    door: bool,
}

/// What the run watches from step end to step end: the previous values of
/// the monitored quantities and the peaks found so far.
struct Watch {
    gap: f64,
    delta: f64,
    zone_c: Vec<f64>,
    normal: f64,
    closing: f64,
    /// The zone-pair elements at the step's start (their shares and rates,
    /// to find a spring that reached its peak inside a step).
    el: Vec<ElementOut>,
    /// The units loaded at the step's start.
    loaded: Vec<usize>,
    /// The largest normal force at a step end so far \[N\].
    normal_peak: f64,
    peak_force: Peak,
    peak_station: RatePeak,
    peak_zone: Vec<RatePeak>,
    /// The largest total deformation of B and its time and contour.
    max_total_b: (f64, f64, Vec<f64>),
    next_contour: usize,
    v_at_end: Option<[(f64, f64); 2]>,
    secondary: bool,
    a_depth_warned: Vec<bool>,
    next_out: f64,
}

/// The contour offsets after first contact [s] (Figs. 16-18).
const CONTOUR_OFFSETS: [f64; 4] = [0.02, 0.04, 0.06, 0.08];

/// One run: the state, the integrator's buffers and what it records.
struct Run<'m, C: ContactModel> {
    m: &'m Model,
    /// The right-hand side, with the contact model picked out of `m`.
    f: Rhs<'m, C>,
    opts: RunOptions,
    /// The time, the state and the contact's memories at the last accepted step.
    s: RunState<C>,
    t_stop: f64,
    /// The derivative at `s.y`.
    f0: Vec<f64>,
    y0: Vec<f64>,
    ke0: f64,
    v0: [(f64, f64); 2],
    dopri: Dopri,
    /// The derived quantities of the last stage (the step's end) or of the cut.
    d: Derived,
    /// The contact's scratch of that evaluation.
    scratch: C::Scratch,
    /// The derivative at a cut.
    dyi: Vec<f64>,
    probe: Probe<C>,
    prev: PrevStep<C>,
    ctl: Controller,
    watch: Watch,
    /// Spring-peak candidates of a step: secant estimate [s], element, spring.
    cands: Vec<(f64, usize, usize)>,
    /// Units whose contact may start or end inside a step.
    units: Vec<usize>,
    evals: u64,
    metrics: Metrics,
    history: Vec<Sample>,
}

impl<'m, C: ContactModel> Run<'m, C> {
    fn new(m: &'m Model, c: &'m C, opts: RunOptions) -> Self {
        let n = state::state_len(m);
        let sol = &m.solver;
        let f = Rhs::new(m, c);
        let mem = c.memory(m.rule == RestitutionRule::GlobalMinDistance);
        let y = state::initial_state(m);
        let mut d = Derived::new(m);
        let mut scratch = c.scratch(&f.sc);
        d.full = true;
        let mut f0 = vec![0.0; n];
        f.eval(&y, &mem, false, &mut d, &mut scratch, &mut f0);
        let dopri = Dopri::new(n);
        let mut history = Vec::new();
        let mut next_out = 0.0;
        if opts.history {
            history.push(sample::<C>(m, 0.0, &y, &d, &scratch));
            next_out = sol.output_step;
        }
        let c = &d.contact;
        let zone_c = contour(m, &d);
        let mut loaded = Vec::new();
        contact::loaded_units::<C>(&scratch, &mut loaded);
        let watch = Watch {
            loaded,
            normal_peak: c.normal_sum,
            gap: d.gap,
            delta: c.delta,
            normal: c.normal_sum,
            closing: com_closing(m, &y),
            el: C::elements(&scratch).to_vec(),
            peak_force: Peak::new(0.0, c.force.norm()),
            peak_station: RatePeak::new(0.0, c.delta, c.delta_dot),
            peak_zone: (0..m.b.zones.len())
                .map(|j| {
                    let wj = m.b.zones[j].width_m;
                    RatePeak::new(0.0, zone_c[j], c.zone_rate_b[j] / wj)
                })
                .collect(),
            zone_c,
            max_total_b: (0.0, 0.0, Vec::new()),
            next_contour: 0,
            v_at_end: None,
            secondary: false,
            a_depth_warned: vec![false; m.a.zones.len()],
            next_out,
        };
        let metrics = initial_metrics(m, &d);
        Run {
            m,
            opts,
            t_stop: sol.duration,
            y0: y.clone(),
            ke0: state::kinetic_energy(m, &y),
            v0: [speed(&y, 0), speed(&y, 1)],
            prev: PrevStep {
                r: dopri.r.clone(),
                t0: 0.0,
                h: 0.0,
                mem: mem.clone(),
                door: false,
            },
            s: RunState {
                t: 0.0,
                peak: mem.clone(),
                switched: m.rule != RestitutionRule::GlobalMinDistance,
                door: false,
                y,
                mem,
            },
            f0,
            dopri,
            dyi: vec![0.0; n],
            probe: Probe {
                y: vec![0.0; n],
                memory_states: n - m.peaks_offset(),
                dy: vec![0.0; n],
                d: Derived::new(m),
                scratch: f.c.scratch(&f.sc),
                evals: 0,
                partial_evals: 0,
            },
            d,
            scratch,
            f,
            ctl: Controller {
                h: (1e-4f64).min(sol.max_step),
                reject_streak: 0,
                last_rejected: false,
                err_prev: 1e-4,
            },
            watch,
            cands: Vec::new(),
            units: Vec::new(),
            evals: 1,
            metrics,
            history,
        }
    }

    fn done(&self) -> bool {
        self.s.t >= self.t_stop * (1.0 - 1e-12)
    }

    /// One attempt at a step: rejected (the step size shrinks) or accepted
    /// and everything that follows from it.
    fn step(&mut self) -> Result<(), SimError> {
        let (m, sol) = (self.m, &self.m.solver);
        if self.metrics.steps + self.metrics.rejected_steps >= sol.max_steps {
            return Err(SimError::TooManySteps {
                t_s: self.s.t,
                max_steps: sol.max_steps,
            });
        }
        // The step limit guards the contact's kinks and events; once the
        // first contact phase is over and nothing carries load, the parted
        // limit holds (a new contact brings the first back at its step end).
        let parted = self.watch.normal <= m.end_force_fraction * self.watch.normal_peak;
        let h_max = if self.metrics.contact_end_s.is_some() && parted {
            sol.max_step_parted
        } else {
            sol.max_step
        };
        let t = self.s.t;
        let h = self.ctl.h.min(h_max).min(self.t_stop - t);
        self.ctl.h = h;
        if h < 1e-12 * t.max(1e-3) || h < 1e-13 {
            return Err(SimError::StepSizeTooSmall { t_s: t, h_s: h });
        }
        self.dopri.k[0].copy_from_slice(&self.f0);
        {
            let Run {
                dopri,
                d,
                scratch,
                f,
                s: RunState { mem, door, .. },
                ..
            } = self;
            let evals = &mut self.evals;
            dopri.stages(&self.s.y, h, |y, dy, last| {
                // The last stage is the step end, whose full outputs are read.
                d.full = last;
                f.eval(y, mem, *door, d, scratch, dy);
                *evals += 1;
            });
        }
        let err = self.dopri.error(&self.s.y, h, sol.rtol, sol.atol);
        if !err.is_finite() || !self.dopri.stages_finite() {
            if h < 1e-9 {
                return Err(SimError::NonFinite {
                    t_s: t,
                    what: "force or acceleration",
                });
            }
            self.ctl.h *= 0.1;
            self.metrics.rejected_steps += 1;
            return Ok(());
        }
        if err > 1.0 {
            self.metrics.rejected_steps += 1;
            self.ctl.rejected(err);
            return Ok(());
        }
        self.accept(t, h, err);
        Ok(())
    }

    /// The accepted step of `h` [s] from `t` [s] with error `err`: its
    /// events, observations, memory commit and actions, and the next step
    /// size.
    fn accept(&mut self, t: f64, h: f64, err: f64) {
        let (m, sol) = (self.m, &self.m.solver);
        self.ctl.reject_streak = 0;
        self.metrics.steps += 1;
        self.dopri.build_dense(&self.s.y, h);
        let t0 = t;
        let mut t1 = t + h;
        // `d` holds the derived quantities at y1 (the last stage is at t + h, y1).
        // Events that change the dynamics cut the step.
        let cut = self.locate(t0, t1, h);
        if let Some((tc, _)) = cut {
            t1 = tc.max(t0 + 1e-12);
            let th = (t1 - t0) / h;
            dense(&self.dopri.r, th, &mut self.dopri.y1);
            self.d.full = true;
            self.f.eval(
                &self.dopri.y1,
                &self.s.mem,
                self.s.door,
                &mut self.d,
                &mut self.scratch,
                &mut self.dyi,
            );
            self.evals += 1;
        }
        self.observe(t0, t1, h);
        self.peaks_and_flags(t0, t1, h);
        // This step becomes the previous one (before its memory is committed).
        C::copy_memory(&mut self.prev.mem, &self.s.mem);
        self.prev.door = self.s.door;
        self.prev.t0 = t0;
        self.prev.h = h;
        std::mem::swap(&mut self.prev.r, &mut self.dopri.r);
        // Memory and event actions.
        let (c, sc) = (self.f.c, &self.f.sc);
        let moved = if self.s.switched {
            c.commit_step(sc, &self.scratch, &mut self.dopri.y1, &mut self.s.mem)
        } else {
            c.track_peaks(sc, &self.scratch, &mut self.s.peak, &mut self.s.mem);
            false
        };
        let recompute = self.act(cut.map(|c| c.1), t1) || moved;
        self.watch.el.copy_from_slice(C::elements(&self.scratch));
        contact::loaded_units::<C>(&self.scratch, &mut self.watch.loaded);
        self.watch.gap = self.d.gap;
        self.watch.delta = self.d.contact.delta;
        self.watch.normal = self.d.contact.normal_sum;
        std::mem::swap(&mut self.s.y, &mut self.dopri.y1);
        self.watch.closing = com_closing(m, &self.s.y);
        if recompute {
            self.d.full = true;
            self.f.eval(
                &self.s.y,
                &self.s.mem,
                self.s.door,
                &mut self.d,
                &mut self.scratch,
                &mut self.f0,
            );
            self.evals += 1;
            self.watch.gap = self.d.gap;
        } else if cut.is_some() {
            // Cut at a spring's peak: a characteristic is continuous where
            // its memory is committed (the unloading branch starts at the
            // peak's force), so the derivative at the cut, taken before the
            // commit, is the one after it, up to the split's round-off in the
            // motion; only the zone-energy split of the peaked element moves
            // (its spring power is ~0 at the peak). Tested in
            // `crate::tests::zone_pairs_committing_at_the_shares_keeps_the_forces`.
            self.f0.copy_from_slice(&self.dyi);
        } else {
            // The same continuity holds for the crush profile's stations,
            // committed at their crush at the step's end.
            self.f0.copy_from_slice(&self.dopri.k[6]);
        }
        self.s.t = t1;
        if let (Some(after), Some(end)) = (sol.end_after_contact, self.metrics.contact_end_s) {
            // Without a hip impact yet, the dummy may still reach the door: run
            // on (a barrier has no door).
            if self.s.door || m.barrier.is_some() {
                self.t_stop = sol.duration.min(end + after).max(self.s.t);
            }
        }
        self.ctl.accepted(err, cut.is_none());
    }

    /// The action of the event `event` that cut the step at `t1` [s]:
    /// whether the derivative there must be evaluated again.
    fn act(&mut self, event: Option<Event>, t1: f64) -> bool {
        let m = self.m;
        match event {
            Some(Event::HipImpact) => {
                self.s.door = true;
                let c = &self.d.contact;
                self.metrics.hip_impact_time_s = Some(t1);
                self.metrics.hip_impact_velocity_mps = Some(c.delta_dot + self.d.s_dot);
                self.metrics.hip_impact_v_def_mps = Some(c.delta_dot);
                self.metrics.hip_impact_v_dum_mps = Some(self.d.s_dot);
                true
            }
            // A spring's peak: the memory was committed above; the
            // derivative needs no new evaluation (below).
            Some(Event::SpringPeak) => false,
            Some(Event::EndOfCompression) => {
                self.metrics.end_of_compression_s = Some(t1);
                self.metrics.contour_end_of_compression_m = contour(m, &self.d);
                if let Some((_, b)) = C::profiles(&self.scratch) {
                    self.metrics.b_profile_end_of_compression_m = b.to_vec();
                }
                if !self.s.switched {
                    // The paper's rule: every loaded spring turns to restitution now.
                    self.f.c.switch_to_restitution(
                        &self.f.sc,
                        &self.scratch,
                        &mut self.dopri.y1,
                        &mut self.s.mem,
                    );
                    self.s.switched = true;
                }
                true
            }
            None => false,
        }
    }

    /// The earliest event inside the accepted step `(t0, t1]` of size `h`
    /// that changes the dynamics, and when.
    fn locate(&mut self, t0: f64, t1: f64, h: f64) -> Option<(f64, Event)> {
        let m = self.m;
        let mut cut: Option<(f64, Event)> = None;
        let (r, probe, d, y1) = (&self.dopri.r, &mut self.probe, &self.d, &self.dopri.y1);
        let (mem, f) = (&self.s.mem, &self.f);
        if !self.s.door && self.watch.gap > 0.0 && d.gap <= 0.0 {
            let tc = root(
                |tt| {
                    probe
                        .partial(r, t0, h, tt, |y, s| {
                            contact::station_gap(f.c, &f.sc, y, mem, s)
                        })
                        .1
                },
                t0,
                self.watch.gap,
                t1,
                d.gap,
                f64::NAN,
            );
            cut = Some((tc, Event::HipImpact));
        }
        let closing1 = com_closing(m, y1);
        if self.metrics.end_of_compression_s.is_none()
            && self.watch.closing < 0.0
            && closing1 >= 0.0
        {
            let tc = root(
                |tt| {
                    dense(r, (tt - t0) / h, &mut probe.y);
                    com_closing(m, &probe.y)
                },
                t0,
                self.watch.closing,
                t1,
                closing1,
                f64::NAN,
            );
            if cut.is_none_or(|(c, _)| tc < c) {
                cut = Some((tc, Event::EndOfCompression));
            }
        }
        if let (true, Some(springs)) = (self.s.switched, f.c.springs(mem, &self.scratch)) {
            let t_limit = cut.map_or(t1, |(c, _)| c);
            let step = (r, t0, h, t1);
            if let Some(tc) =
                spring_peak(&f.sc, springs, probe, step, &self.watch.el, &mut self.cands)
                    .filter(|&tc| tc < t_limit)
            {
                cut = Some((tc, Event::SpringPeak));
            }
        }
        cut
    }

    /// What does not change the dynamics, inside the step `(t0, t1]` (of
    /// size `h`, possibly cut at `t1`): the contact's start and end, the
    /// threshold times, the contours, the output grid.
    fn observe(&mut self, t0: f64, t1: f64, h: f64) {
        let m = self.m;
        let thr = m.station.threshold;
        let nb = m.b.zones.len();
        let Run {
            dopri,
            probe,
            d,
            scratch,
            f,
            units,
            metrics,
            watch,
            s: RunState { mem, .. },
            ..
        } = self;
        let r = &dopri.r;
        let c = &d.contact;
        if metrics.contact_start_s.is_none() && c.normal_sum > 0.0 {
            // The first unit to touch is one of those loaded at the step end.
            contact::loaded_units::<C>(scratch, units);
            let tc = probe.contact_switch(f, (r, t0, h), t1, mem, units, true);
            metrics.contact_start_s = Some(tc);
        }
        let t_first = metrics.contact_start_s.unwrap_or(0.0);
        if watch.delta < thr && c.delta >= thr && metrics.time_to_200mm_s.is_none() {
            let tc = root(
                |tt| {
                    probe
                        .partial(r, t0, h, tt, |y, s| {
                            contact::station_gap(f.c, &f.sc, y, mem, s)
                        })
                        .0
                        - thr
                },
                t0,
                watch.delta - thr,
                t1,
                c.delta - thr,
                f64::NAN,
            );
            metrics.time_to_200mm_s = Some(tc - t_first);
        }
        for j in 0..nb {
            let wj = m.b.zones[j].width_m;
            let c1 = c.zone_p_b[j] / wj;
            if watch.zone_c[j] < thr && c1 >= thr && metrics.zones[j].time_to_200mm_s.is_none() {
                let tc = root(
                    |tt| {
                        probe.partial(r, t0, h, tt, |y, s| {
                            contact::zone_area_b(f.c, &f.sc, y, mem, s, j)
                        }) / wj
                            - thr
                    },
                    t0,
                    watch.zone_c[j] - thr,
                    t1,
                    c1 - thr,
                    f64::NAN,
                );
                metrics.zones[j].time_to_200mm_s = Some(tc - t_first);
            }
        }
        self.contact_phases(t0, t1, h);
        self.records(t0, t1, h);
    }

    /// The first contact phase's end at a fraction of its peak normal
    /// force (or where its units unload), and a secondary contact.
    fn contact_phases(&mut self, t0: f64, t1: f64, h: f64) {
        let m = self.m;
        let Run {
            dopri,
            probe,
            d,
            scratch,
            f,
            units,
            metrics,
            watch,
            s: RunState { mem, .. },
            ..
        } = self;
        let r = &dopri.r;
        let c = &d.contact;
        watch.normal_peak = watch.normal_peak.max(c.normal_sum);
        let floor = m.end_force_fraction * watch.normal_peak;
        // The normal force less the floor at `tt` (the end at a fraction of the peak).
        let above = |probe: &mut Probe<C>, tt: f64| {
            probe.partial(r, t0, h, tt, |y, s| {
                contact::normal_sum(f.c, &f.sc, y, mem, s)
            }) - floor
        };
        // Where in the step the normal force crosses the floor.
        let (above0, above1) = (watch.normal - floor, c.normal_sum - floor);
        let crossing =
            |probe: &mut Probe<C>| root(|tt| above(probe, tt), t0, above0, t1, above1, f64::NAN);
        if metrics.contact_start_s.is_some()
            && metrics.contact_end_s.is_none()
            && watch.normal > floor
            && c.normal_sum <= floor
        {
            // The end of the (first) contact phase: delta-V and duration
            // refer to it. Without a floor the contact ends when the units
            // loaded at the step start are all unloaded.
            let tc = if floor > 0.0 {
                crossing(probe)
            } else {
                units.clear();
                units.extend_from_slice(&watch.loaded);
                probe.contact_switch(f, (r, t0, h), t1, mem, units, false)
            };
            metrics.contact_end_s = Some(tc);
            dense(r, (tc - t0) / h, &mut probe.y);
            watch.v_at_end = Some([speed(&probe.y, 0), speed(&probe.y, 1)]);
        }
        if metrics.contact_end_s.is_some() && !watch.secondary && c.normal_sum > floor {
            watch.secondary = true;
            let tc = if floor > 0.0 && watch.normal <= floor {
                crossing(probe)
            } else {
                contact::loaded_units::<C>(scratch, units);
                probe.contact_switch(f, (r, t0, h), t1, mem, units, true)
            };
            metrics.warnings.push(format!(
                "secondary contact: the cars touch again at {tc:.4} s, after the first contact phase ended; delta-V and the contact duration describe the first phase, the peaks the whole run"
            ));
        }
    }

    /// The contours at their offsets from the contact's start, and the
    /// output grid's samples, inside the step.
    fn records(&mut self, t0: f64, t1: f64, h: f64) {
        let m = self.m;
        let Run {
            dopri,
            probe,
            d,
            scratch,
            f,
            metrics,
            watch,
            history,
            opts,
            s: RunState { mem, door, .. },
            ..
        } = self;
        let (r, y1) = (&dopri.r, &dopri.y1);
        if let Some(ts) = metrics.contact_start_s {
            while watch.next_contour < CONTOUR_OFFSETS.len()
                && ts + CONTOUR_OFFSETS[watch.next_contour] <= t1
            {
                let tc = ts + CONTOUR_OFFSETS[watch.next_contour];
                if tc >= t0 {
                    probe.d.full = true;
                    let (dp, sp) = probe.at(f, r, t0, h, mem, *door, tc);
                    metrics
                        .contour_times_s
                        .push(CONTOUR_OFFSETS[watch.next_contour]);
                    metrics.contours_m.push(contour(m, dp));
                    if let Some((_, b)) = C::profiles(sp) {
                        metrics.b_profile_contours_m.push(b.to_vec());
                    }
                }
                watch.next_contour += 1;
            }
        }
        if opts.history {
            let sol = &m.solver;
            while watch.next_out <= t1 * (1.0 + 1e-12)
                && watch.next_out <= sol.duration * (1.0 + 1e-12)
            {
                if (watch.next_out - t1).abs() <= 1e-12 {
                    history.push(sample::<C>(m, t1, y1, d, scratch));
                } else {
                    probe.d.full = true;
                    probe.at(f, r, t0, h, mem, *door, watch.next_out);
                    let p = &*probe;
                    history.push(sample::<C>(m, watch.next_out, &p.y, &p.d, &p.scratch));
                }
                watch.next_out = (history.len() as f64) * sol.output_step;
            }
        }
    }

    /// Peaks and flags at the step's end `t1`.
    fn peaks_and_flags(&mut self, t0: f64, t1: f64, h: f64) {
        let m = self.m;
        let nb = m.b.zones.len();
        let Run {
            dopri,
            probe,
            d,
            f,
            prev,
            watch,
            metrics,
            s: RunState { mem, .. },
            ..
        } = self;
        let c = &d.contact;
        if let Some(three) = watch.peak_force.push(t1, c.force.norm()) {
            // The first two samples span the previous step, the last two this one.
            let r = &dopri.r;
            let (ts, vs) = brent_max(
                |tt| {
                    let (r, t0, h, mem) = if tt <= t0 {
                        (&prev.r, prev.t0, prev.h, &prev.mem)
                    } else {
                        (r, t0, h, &*mem)
                    };
                    probe.partial(r, t0, h, tt, |y, s| {
                        contact::contact_force(f.c, &f.sc, y, mem, s).norm()
                    })
                },
                three,
                1e-7,
            );
            watch.peak_force.offer(ts, vs);
        }
        watch.peak_station.push(t1, c.delta, c.delta_dot);
        let mut total_b = 0.0;
        for j in 0..nb {
            let zc = c.zone_p_b[j] / m.b.zones[j].width_m;
            total_b += c.zone_p_b[j];
            watch.peak_zone[j].push(t1, zc, c.zone_rate_b[j] / m.b.zones[j].width_m);
            watch.zone_c[j] = zc;
        }
        if total_b > watch.max_total_b.0 {
            watch.max_total_b = (total_b, t1, contour(m, d));
        }
        for (i, &hit) in c.depth_a.iter().enumerate() {
            if hit && !watch.a_depth_warned[i] {
                watch.a_depth_warned[i] = true;
                metrics.warnings.push(format!(
                    "zone depth reached: car A zone {} ({}) at {t1:.4} s; the crush is past the zone's depth there",
                    i + 1,
                    m.a.zones[i].name
                ));
            }
        }
        for (j, &hit) in c.depth_b.iter().enumerate() {
            if hit && !metrics.zones[j].depth_reached {
                metrics.zones[j].depth_reached = true;
                metrics.warnings.push(format!(
                    "zone depth reached: car B zone {} ({}) at {t1:.4} s; the crush is past the zone's depth there",
                    j + 1,
                    m.b.zones[j].name
                ));
            }
        }
    }

    /// The final bookkeeping: peaks, the energy ledger, delta-V, warnings.
    fn finish(mut self) -> RunOutput {
        let m = self.m;
        let (y, w) = (&self.s.y, &self.watch);
        let metrics = &mut self.metrics;
        let nb = m.b.zones.len();
        (
            metrics.peak_contact_force_time_s,
            metrics.peak_contact_force_n,
        ) = w.peak_force.best;
        metrics.peak_station_intrusion_m = w.peak_station.best.1;
        for (zm, p) in metrics.zones.iter_mut().zip(&w.peak_zone) {
            (zm.peak_time_s, zm.peak_intrusion_m) = p.best;
        }
        let (energy, zone_a, zone_b) = energy_ledger(m, y, &self.y0, self.ke0);
        metrics.kinetic_energy_lost_j = energy.kinetic_energy_lost_j;
        metrics.energy_absorbed_j = energy.zone_work_j + y[idx::Q_VISC];
        metrics.energy = energy;
        metrics.a_zone_energy_j = zone_a;
        for j in 0..nb {
            metrics.zones[j].energy_j = zone_b[j];
            metrics.zones[j].residual_intrusion_m =
                self.d.contact.zone_p_b[j] / m.b.zones[j].width_m;
        }
        let t = self.s.t;
        if metrics.contact_end_s.is_none() && metrics.contact_start_s.is_some() {
            metrics.warnings.push(format!(
                "contact still on at the end of the run ({t:.4} s): delta-V taken there"
            ));
        }
        let v0 = self.v0;
        let v1 = w.v_at_end.unwrap_or([speed(y, 0), speed(y, 1)]);
        let dv = |k: usize| ((v1[k].0 - v0[k].0).powi(2) + (v1[k].1 - v0[k].1).powi(2)).sqrt();
        metrics.delta_v_a_mps = dv(0);
        metrics.delta_v_b_mps = dv(1);
        if let (Some(s), Some(e)) = (metrics.contact_start_s, metrics.contact_end_s) {
            metrics.contact_duration_s = Some(e - s);
        }
        // Without contact there was no collision: that is the finding, not
        // what follows from it (no compression, no hip impact).
        let touched = metrics.contact_start_s.is_some();
        if !touched {
            let i = &m.spec.impact;
            metrics.warnings.push(format!(
                "the cars did not touch within {t:.4} s: there was no collision (impact.offset_m = {} m, impact.gap_m = {} m: car A's front must meet car B's side)",
                i.offset_m, i.gap_m
            ));
        }
        if metrics.end_of_compression_s.is_none() {
            if touched {
                metrics.warnings.push("no minimum of the COG distance within the run: contour taken at the largest total deformation".into());
            }
            metrics.contour_end_of_compression_m = w.max_total_b.2.clone();
        }
        metrics.max_zone_time_to_200mm_s = metrics
            .zones
            .iter()
            .filter_map(|z| z.time_to_200mm_s)
            .min_by(|a, b| a.total_cmp(b));
        if m.barrier.is_some() {
            metrics.warnings.push(
                "a barrier run: no car B, so no occupant metrics (hip impact, door intrusion, time to 200 mm) and no B contour".into(),
            );
        } else if touched && metrics.hip_impact_time_s.is_none() {
            metrics
                .warnings
                .push(format!("the door did not reach the hip within {t:.4} s"));
        }
        metrics.b_profile_peak_m = C::peak_crushes(&self.s.mem);
        metrics.rhs_evaluations = self.evals + self.probe.evals;
        metrics.partial_evaluations = self.probe.partial_evals;
        RunOutput {
            metrics: self.metrics,
            history: self.history,
        }
    }
}

/// The energy ledger of a run of `m` that started at `y0` with kinetic
/// energy `ke0` [J] and ended at `y`, and the zones' energies [J] (A's,
/// then B's).
fn energy_ledger(m: &Model, y: &[f64], y0: &[f64], ke0: f64) -> (EnergyLedger, Vec<f64>, Vec<f64>) {
    let nb = m.b.zones.len();
    let ke1 = state::kinetic_energy(m, y);
    let seat = seat_energy(m, y) - seat_energy(m, y0);
    let na = m.a.zones.len();
    let zone_a: Vec<f64> = (0..na).map(|i| y[idx::Q_ZONES + i]).collect();
    let zone_b: Vec<f64> = (0..nb).map(|j| y[idx::Q_ZONES + na + j]).collect();
    let zone_work: f64 = zone_a.iter().chain(&zone_b).sum();
    let ledger = EnergyLedger {
        kinetic_energy_lost_j: ke0 - ke1,
        zone_work_j: zone_work,
        contact_damping_work_j: y[idx::Q_VISC],
        friction_work_j: y[idx::Q_FRICTION],
        tyre_work_j: y[idx::Q_TYRES],
        seat_damper_work_j: y[idx::Q_SEAT],
        seat_spring_energy_j: seat,
        door_contact_work_j: y[idx::Q_DOOR_CONTACT],
        door_work_on_occupant_j: y[idx::Q_DOOR_WORK],
        imbalance_j: 0.0,
    };
    let sum = ledger.zone_work_j
        + ledger.contact_damping_work_j
        + ledger.friction_work_j
        + ledger.tyre_work_j
        + ledger.seat_damper_work_j
        + ledger.seat_spring_energy_j
        + ledger.door_contact_work_j
        - ledger.door_work_on_occupant_j;
    let energy = EnergyLedger {
        imbalance_j: ledger.kinetic_energy_lost_j - sum,
        ..ledger
    };
    (energy, zone_a, zone_b)
}

/// A spring that was loading on its envelope at the step start and whose
/// share shrinks at its end passed its peak inside the step, where the step
/// still used the loading curve: the step is cut at the peak (where the
/// share's rate vanishes) so that the memory is committed there and
/// unloading starts on the right branch. Both springs of an element follow
/// the element's area rate, so one spring per element stands for both. The
/// candidates are tried in the order of their secant estimates; a candidate
/// already past its peak at the cut found so far moves the cut before it.
#[allow(clippy::too_many_arguments)]
fn spring_peak<C: ContactModel>(
    sc: &contact::Scene,
    Springs { zp, mem, s }: Springs,
    probe: &mut Probe<C>,
    (r, t0, h, t1): (&[Vec<f64>; 5], f64, f64, f64),
    prev_el: &[ElementOut],
    cands: &mut Vec<(f64, usize, usize)>,
) -> Option<f64> {
    let el = &s.el;
    cands.clear();
    for e in 0..zp.elements.len() {
        for s in 0..2 {
            let (r0, r1) = (prev_el[e].share_rate[s], el[e].share_rate[s]);
            let started_loading =
                r0 > 0.0 && prev_el[e].share[s] >= mem.springs[e][s].p_k * (1.0 - 1e-12);
            if started_loading && r1 < 0.0 {
                cands.push((t0 + (t1 - t0) * r0 / (r0 - r1), e, s));
                break;
            }
        }
    }
    cands.sort_by(|x, y| x.0.total_cmp(&y.0));
    // B's zones' boxes and edges are fixed per model: the run's scratch
    // holds the same as the probe's.
    let shares = |probe: &mut Probe<C>, tt: f64, e: usize| {
        probe.partial(r, t0, h, tt, |y, _| {
            zone_pairs::element_shares(sc, zp, y, mem, s, e)
        })
    };
    let mut first: Option<f64> = None;
    let mut end = (t1, None::<usize>);
    // (element, spring, share and rate at the bracket's end)
    let mut next = cands
        .first()
        .map(|c| (c.1, c.2, el[c.1].share[c.2], el[c.1].share_rate[c.2]));
    // Each pass moves the cut earlier; the count bounds the passes.
    let mut passes = cands.len();
    while let Some((e, s, v_end, f_end)) = next.take() {
        let (v0, r0) = (prev_el[e].share[s], prev_el[e].share_rate[s]);
        // The Hermite cubic's peak is a first guess good to O(h^3).
        let guess = hermite_peak(v0, r0, v_end, f_end, end.0 - t0)
            .map_or(f64::NAN, |(th, _)| t0 + th * (end.0 - t0));
        let tc = root(|tt| shares(probe, tt, e).1[s], t0, r0, end.0, f_end, guess);
        first = Some(tc);
        end = (tc, Some(e));
        // Is another candidate already past its peak at tc?
        passes -= 1;
        if passes > 0 {
            next = cands.iter().filter(|c| Some(c.1) != end.1).find_map(|c| {
                let (share, rate) = shares(probe, tc, c.1);
                (rate[c.2] < 0.0).then_some((c.1, c.2, share[c.2], rate[c.2]))
            });
        }
    }
    first
}

/// The metrics before the first step.
fn initial_metrics(m: &Model, d: &Derived) -> Metrics {
    let c = &d.contact;
    Metrics {
        hip_impact_velocity_mps: None,
        hip_impact_time_s: None,
        hip_impact_v_def_mps: None,
        hip_impact_v_dum_mps: None,
        time_to_200mm_s: None,
        max_zone_time_to_200mm_s: None,
        contact_start_s: if c.normal_sum > 0.0 { Some(0.0) } else { None },
        contact_end_s: None,
        contact_duration_s: None,
        delta_v_a_mps: 0.0,
        delta_v_b_mps: 0.0,
        peak_contact_force_n: c.force.norm(),
        peak_contact_force_time_s: 0.0,
        energy_absorbed_j: 0.0,
        kinetic_energy_lost_j: 0.0,
        energy: EnergyLedger {
            kinetic_energy_lost_j: 0.0,
            zone_work_j: 0.0,
            contact_damping_work_j: 0.0,
            friction_work_j: 0.0,
            tyre_work_j: 0.0,
            seat_damper_work_j: 0.0,
            seat_spring_energy_j: 0.0,
            door_contact_work_j: 0.0,
            door_work_on_occupant_j: 0.0,
            imbalance_j: 0.0,
        },
        zones: m
            .b
            .zones
            .iter()
            .map(|z| ZoneMetrics {
                zone: z.name.clone(),
                peak_intrusion_m: 0.0,
                peak_time_s: 0.0,
                residual_intrusion_m: 0.0,
                energy_j: 0.0,
                time_to_200mm_s: None,
                depth_reached: false,
            })
            .collect(),
        a_zone_energy_j: vec![0.0; m.a.zones.len()],
        end_of_compression_s: None,
        contour_end_of_compression_m: Vec::new(),
        contour_times_s: Vec::new(),
        contours_m: Vec::new(),
        peak_station_intrusion_m: 0.0,
        b_profile_s_m: match &m.contact {
            Contact::Profile(p) => (0..p.b.len()).map(|k| p.b.centre_m(k)).collect(),
            Contact::ZonePairs(_) => Vec::new(),
        },
        b_profile_contours_m: Vec::new(),
        b_profile_end_of_compression_m: Vec::new(),
        b_profile_peak_m: Vec::new(),
        warnings: Vec::new(),
        rhs_evaluations: 0,
        partial_evaluations: 0,
        steps: 0,
        rejected_steps: 0,
    }
}

/// One row of the history at `t` from the state `y` and its evaluation `d`.
fn sample<C: ContactModel>(m: &Model, t: f64, y: &[f64], d: &Derived, s: &C::Scratch) -> Sample {
    let mut car = [CarSample::default(); 2];
    for (k, c) in car.iter_mut().enumerate() {
        let s = BodyState::read(y, k);
        *c = CarSample {
            x: s.pos.x,
            y: s.pos.y,
            yaw: s.psi,
            vx: s.vel.x,
            vy: s.vel.y,
            yaw_rate: s.w,
            ax: d.acc[k].x,
            ay: d.acc[k].y,
            yaw_acc: d.yaw_acc[k],
            dummy_x: s.dummy_pos.x,
            dummy_y: s.dummy_pos.y,
            dummy_vx: s.dummy_vel.x,
            dummy_vy: s.dummy_vel.y,
        };
    }
    let c = &d.contact;
    let w: Vec<f64> = m.b.zones.iter().map(|z| z.width_m).collect();
    let (profile_a, profile_b) =
        C::profiles(s).map_or((Vec::new(), Vec::new()), |(a, b)| (a.to_vec(), b.to_vec()));
    Sample {
        t,
        car,
        b_area: c.zone_p_b.clone(),
        b_intrusion: c.zone_p_b.iter().zip(&w).map(|(p, w)| p / w).collect(),
        b_rate: c.zone_rate_b.iter().zip(&w).map(|(p, w)| p / w).collect(),
        b_force: c.zone_force_b.clone(),
        a_area: c.zone_p_a.clone(),
        a_force: c.zone_force_a.clone(),
        contact_force: c.force.norm(),
        contact_point: [c.point.x, c.point.y],
        profile_a,
        profile_b,
        profile_b_rate: C::profile_rates(s).map_or(Vec::new(), <[f64]>::to_vec),
        delta: c.delta,
        v_def: c.delta_dot,
        v_dum: d.s_dot,
        gap: d.gap,
        door_force: d.door_force,
        barrier_force: if m.barrier.is_some() {
            c.normal_sum
        } else {
            f64::NAN
        },
        barrier_columns: c.barrier_columns.clone(),
        barrier_crush: m
            .barrier
            .as_ref()
            .map_or(f64::NAN, |w| w.crush_m(&m.a, &BodyState::read(y, 0))),
    }
}

/// B's contour: each zone's mean intrusion [m].
fn contour(m: &Model, d: &Derived) -> Vec<f64> {
    d.contact
        .zone_p_b
        .iter()
        .zip(&m.b.zones)
        .map(|(p, z)| p / z.width_m)
        .collect()
}
