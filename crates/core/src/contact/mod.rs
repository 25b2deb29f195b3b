//! The contact between car A's front and car B's struck side: the paper's
//! zone pairs (docs/model.md section 3) and the crush profiles (section 3b),
//! behind one interface.
//!
//! A contact model turns the relative pose of the cars and its memory into
//! the resultant force on A (B gets the opposite) and its moments, the
//! per-zone deformations and forces, the intrusion at the occupant station,
//! and the powers of the energy ledger. Its memory changes only through
//! `commit_step`, `track_peaks` and `switch_to_restitution`, which the
//! run calls at accepted step ends.
//!
//! Both models are made of *units*, each of which carries load or not: the
//! zone-pair elements, or the stations of B's face. The searches for the
//! contact's start and end look only at the units loaded at the step's ends.

pub mod profile;
pub mod zone_pairs;

use crate::barrier::Barrier;
use crate::body::{Body, Station};
use crate::geometry::{RigidField, Vec2};
use crate::layout::{BodyState, idx};
use crate::occupant::dummy_offset;
pub use profile::{Profile, ProfileMemory, StationMemory};
pub use zone_pairs::{Element, ElementOut, Memories, ZonePairs};

/// The contact model of a [`Model`](crate::Model), built once with it: the
/// model's own parameters and what it precomputes. A run picks the model
/// out once and runs generic over it (the crate's `ContactModel`), so that its
/// memory and scratch are of that model's types.
#[derive(Clone, Debug)]
pub enum Contact {
    /// One series element per pair of overlapping zone polygons.
    ZonePairs(ZonePairs),
    /// A crush profile on each face.
    Profile(Box<Profile>),
}

impl Contact {
    /// How many states at the end of the state vector the contact adds:
    /// under the crush profiles, the largest crush each station of B's
    /// side has reached since its memory was last committed (an observer
    /// integrated with the motion); none under the zone pairs.
    pub fn observed_states(&self) -> usize {
        match self {
            Contact::Profile(p) => p.b.len(),
            Contact::ZonePairs(_) => 0,
        }
    }
}

/// What a contact model reads of the rest of the model: the two bodies
/// (their zones, B's face normal, B's dummy), the wall struck instead of
/// car B, B's occupant station, and the zone-to-zone friction. A view
/// built by `Model::scene`, so that the contact names
/// nothing of the model that holds it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Scene<'a> {
    /// Car A, the striking car.
    pub a: &'a Body,
    /// Car B, or the wall's body under a barrier.
    pub b: &'a Body,
    /// The rigid wall struck instead of car B.
    pub barrier: Option<&'a Barrier>,
    /// Car B's occupant station.
    pub station: &'a Station,
    /// Zone-to-zone friction coefficient [-].
    pub mu_contact: f64,
    /// Regularisation speed of the contact friction [m/s].
    pub v_eps_contact: f64,
}

impl Scene<'_> {
    /// Where the stations' observed largest crushes start in the state
    /// (after the mechanical states, the ledger and the zones' energies).
    #[inline]
    pub fn peaks_offset(&self) -> usize {
        idx::Q_ZONES + self.a.zones.len() + self.b.zones.len()
    }
}

/// One contact model: the implementing type holds its parameters (part of
/// the immutable model), [`ContactModel::Memory`] what a run carries from
/// step to step, [`ContactModel::Scratch`] what its evaluations reuse. The
/// run is generic over it: a memory and a scratch are always of the model
/// they are evaluated with.
pub(crate) trait ContactModel: Sync + std::fmt::Debug {
    /// A run's contact memory: what the forces depend on besides the pose.
    type Memory: Clone + std::fmt::Debug;
    /// The scratch space of the model's evaluations, reused between calls
    /// (it holds what the last evaluation found, read by the commits).
    type Scratch: Clone + std::fmt::Debug;

    /// The virgin memory (`envelope_only`: under the paper's global rule,
    /// before its instant, every unit follows its loading curve).
    fn memory(&self, envelope_only: bool) -> Self::Memory;

    /// Copies `from` into `into` without allocating (same model).
    fn copy_memory(into: &mut Self::Memory, from: &Self::Memory);

    /// Fresh scratch for evaluations in `sc`.
    fn scratch(&self, sc: &Scene) -> Self::Scratch;

    /// Evaluates the contact at the relative pose `rel`: fills `out` (in
    /// B's frame for the force; the caller turns it global), adds the zone,
    /// damper and friction powers to `dy`'s quadratures, and returns the
    /// resultant. `full`: a step end or an output time, where the depth
    /// flags (and the profile of A's face) are wanted too.
    #[allow(clippy::too_many_arguments)]
    fn eval(
        &self,
        sc: &Scene,
        rel: &Relative,
        y: &[f64],
        mem: &Self::Memory,
        full: bool,
        out: &mut ContactOut,
        s: &mut Self::Scratch,
        dy: &mut [f64],
    ) -> Resultant;

    /// The units (zone-pair elements or B stations) that carry a normal
    /// force in the last evaluation held by `s`, appended to `into`.
    fn loaded_units(s: &Self::Scratch, into: &mut Vec<usize>);

    /// Whether any of `units` carries a normal force at `rel`, at the cost
    /// of those units only. `s` supplies what is fixed per model.
    fn any_loaded(
        &self,
        sc: &Scene,
        rel: &Relative,
        mem: &Self::Memory,
        s: &Self::Scratch,
        units: &[usize],
    ) -> bool;

    /// The resultant contact force on A \[N\] at `rel`, in B's frame.
    fn contact_force(
        &self,
        sc: &Scene,
        rel: &Relative,
        mem: &Self::Memory,
        s: &Self::Scratch,
    ) -> Vec2;

    /// The sum of the units' normal forces \[N\] at `rel`.
    fn normal_sum(&self, sc: &Scene, rel: &Relative, mem: &Self::Memory, s: &Self::Scratch) -> f64;

    /// B zone `j`'s deformation area [m^2] at `rel`, from that zone's units only.
    fn zone_area_b(
        &self,
        sc: &Scene,
        rel: &Relative,
        mem: &Self::Memory,
        s: &Self::Scratch,
        j: usize,
    ) -> f64;

    /// The intrusion at the occupant station [m] at `rel`, from the
    /// station's units only.
    fn station_intrusion(
        &self,
        sc: &Scene,
        rel: &Relative,
        mem: &Self::Memory,
        s: &Self::Scratch,
    ) -> f64;

    /// Commits the memory after an accepted step under the per-unit rule
    /// (docs/model.md section 4): what has unloaded keeps its largest
    /// deformation. `s` holds the evaluation at the step's end, `y` the
    /// state there. Returns whether the forces there changed with the
    /// memory (then the derivative at the step's end must be evaluated again).
    fn commit_step(
        &self,
        sc: &Scene,
        s: &Self::Scratch,
        y: &mut [f64],
        mem: &mut Self::Memory,
    ) -> bool;

    /// Under the paper's global rule, before its instant: `peak` follows
    /// every loaded unit's largest deformation while the forces stay on the
    /// loading curves; `mem` takes the solver hints from it.
    fn track_peaks(
        &self,
        sc: &Scene,
        s: &Self::Scratch,
        peak: &mut Self::Memory,
        mem: &mut Self::Memory,
    );

    /// The paper's global rule at its instant: every loaded unit turns to
    /// restitution from the deformation it has now (`y` the state there).
    fn switch_to_restitution(
        &self,
        sc: &Scene,
        s: &Self::Scratch,
        y: &mut [f64],
        mem: &mut Self::Memory,
    );

    /// The crush profiles of A's and B's faces \[m\], one value per
    /// station, as of the last full evaluation (`None` without stations).
    fn profiles(_s: &Self::Scratch) -> Option<(&[f64], &[f64])> {
        None
    }

    /// B's crush rate at each station [m/s] as of the last full evaluation
    /// (`None` without stations).
    fn profile_rates(_s: &Self::Scratch) -> Option<&[f64]> {
        None
    }

    /// B's stations' largest crushes in `mem` \[m\] (empty without stations).
    fn peak_crushes(_mem: &Self::Memory) -> Vec<f64> {
        Vec::new()
    }

    /// The zone-pair elements' outputs of the last evaluation (empty for
    /// a model without elements).
    fn elements(_s: &Self::Scratch) -> &[ElementOut] {
        &[]
    }

    /// The zone-pair model with its memory and scratch, for the search of
    /// a spring's peak inside a step (`None` for a model without springs).
    fn springs<'a>(&'a self, _mem: &'a Self::Memory, _s: &'a Self::Scratch) -> Option<Springs<'a>> {
        None
    }
}

/// The zone-pair model, its memory and its scratch, as the search of a
/// spring's peak reads them.
#[derive(Clone, Copy)]
pub(crate) struct Springs<'a> {
    /// The model.
    pub zp: &'a ZonePairs,
    /// Its memory.
    pub mem: &'a Memories,
    /// Its scratch (its fixed part: the boxes and edges of B's zones).
    pub s: &'a zone_pairs::Scratch,
}

/// What one evaluation of the contact finds, common to both models.
#[derive(Clone, Debug, Default)]
pub struct ContactOut {
    /// Per zone of A: deformation area [m^2] and the normal force on it \[N\].
    pub zone_p_a: Vec<f64>,
    /// Normal force on each zone of A \[N\].
    pub zone_force_a: Vec<f64>,
    /// Per zone of B: deformation area [m^2] (the integral of crush over the zone).
    pub zone_p_b: Vec<f64>,
    /// Rate of each B zone's deformation area [m^2/s].
    pub zone_rate_b: Vec<f64>,
    /// Normal force on each zone of B \[N\].
    pub zone_force_b: Vec<f64>,
    /// Resultant contact force on A \[N\], global frame (B gets the opposite).
    pub force: Vec2,
    /// Where it acts \[m\], global frame: the normal-force-weighted mean of
    /// the units' points of application (the origin when nothing touches).
    pub point: Vec2,
    /// Sum of the units' normal forces \[N\].
    pub normal_sum: f64,
    /// Intrusion of B's side at the occupant station \[m\] and its rate [m/s].
    pub delta: f64,
    /// Rate of the intrusion at the station [m/s].
    pub delta_dot: f64,
    /// Whether each zone of A / B has been crushed to its depth (filled by
    /// full evaluations only, see [`crate::Derived::full`]).
    pub depth_a: Vec<bool>,
    /// The same for B's zones.
    pub depth_b: Vec<bool>,
    /// A barrier's load-cell columns: the normal force on each \[N\]
    /// (empty without a barrier or a grid).
    pub barrier_columns: Vec<f64>,
}

impl ContactOut {
    pub(crate) fn new(m: &Scene) -> Self {
        let (na, nb) = (m.a.zones.len(), m.b.zones.len());
        ContactOut {
            zone_p_a: vec![0.0; na],
            zone_force_a: vec![0.0; na],
            zone_p_b: vec![0.0; nb],
            zone_rate_b: vec![0.0; nb],
            zone_force_b: vec![0.0; nb],
            depth_a: vec![false; na],
            depth_b: vec![false; nb],
            barrier_columns: vec![0.0; m.barrier.as_ref().map_or(0, |w| w.columns())],
            ..Default::default()
        }
    }

    pub(crate) fn clear_zones(&mut self) {
        for v in [
            &mut self.zone_p_a,
            &mut self.zone_force_a,
            &mut self.zone_p_b,
            &mut self.zone_rate_b,
            &mut self.zone_force_b,
            &mut self.barrier_columns,
        ] {
            v.iter_mut().for_each(|x| *x = 0.0);
        }
    }
}

/// The resultant of a contact evaluation in B's frame: force on A \[N\],
/// its moment about A's COG and the opposite force's about B's [N m].
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Resultant {
    pub force: Vec2,
    pub moment_a: f64,
    pub moment_b: f64,
}

/// Where A lies in B's body frame (origin at B's COG), and A's velocity
/// field relative to B's there. The contact geometry is worked in that
/// frame: B's face is fixed there, so only A moves, and one rotation takes
/// the resultant back to the global frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Relative {
    /// A's COG [m] and the cosine and sine of A's yaw relative to B.
    pub off: Vec2,
    pub rot: (f64, f64),
    /// A's velocity field relative to B's (the rate of B-frame coordinates
    /// of A's material points).
    pub field: RigidField,
}

impl Relative {
    #[inline]
    pub fn new(sa: &BodyState, sb: &BodyState) -> Self {
        let (ca, sa_) = sa.cs;
        let (cb, sb_) = sb.cs;
        let off = sb.l(sa.pos - sb.pos);
        let field_a = RigidField {
            v0: sb.l(sa.vel),
            center: off,
            w: sa.w,
        };
        let field_b = RigidField {
            v0: sb.l(sb.vel),
            center: Vec2::ZERO,
            w: sb.w,
        };
        Relative {
            off,
            rot: (ca * cb + sa_ * sb_, sa_ * cb - ca * sb_),
            field: field_a.minus(&field_b),
        }
    }

    /// A body-frame point of A (relative to A's COG) in B's frame.
    #[inline]
    pub fn place_point(&self, p: Vec2) -> Vec2 {
        self.off + p.rotate(self.rot.0, self.rot.1)
    }

    /// A's body-frame corners in B's frame.
    #[inline]
    pub fn place(&self, corners: &[Vec2; 4]) -> [Vec2; 4] {
        corners.map(|c| self.place_point(c))
    }

    /// The relative pose at state `y`.
    #[inline]
    pub fn at(y: &[f64]) -> Self {
        Relative::new(&BodyState::read(y, 0), &BodyState::read(y, 1))
    }
}

/// The units (zone-pair elements or B stations) that carry a normal force
/// in the last evaluation held by `s`, into `into`.
pub(crate) fn loaded_units<C: ContactModel>(s: &C::Scratch, into: &mut Vec<usize>) {
    into.clear();
    C::loaded_units(s, into);
}

/// Whether any of `units` carries a normal force at `y`, as
/// [`ContactModel::eval`] finds it, at the cost of those units only (the
/// searches of the contact's start and end).
pub(crate) fn any_loaded<C: ContactModel>(
    c: &C,
    sc: &Scene,
    y: &[f64],
    mem: &C::Memory,
    s: &C::Scratch,
    units: &[usize],
) -> bool {
    c.any_loaded(sc, &Relative::at(y), mem, s, units)
}

/// The resultant contact force on A \[N\], global frame, at `y`, as
/// [`ContactModel::eval`] finds it, without the rest of the derivative (for
/// the search of its peak).
pub(crate) fn contact_force<C: ContactModel>(
    c: &C,
    sc: &Scene,
    y: &[f64],
    mem: &C::Memory,
    s: &C::Scratch,
) -> Vec2 {
    let sb = BodyState::read(y, 1);
    let rel = Relative::new(&BodyState::read(y, 0), &sb);
    sb.g(c.contact_force(sc, &rel, mem, s))
}

/// The sum of the units' normal forces \[N\] at `y`, as
/// [`ContactModel::eval`] finds it (for the search of the contact's end at
/// a fraction of its peak).
pub(crate) fn normal_sum<C: ContactModel>(
    c: &C,
    sc: &Scene,
    y: &[f64],
    mem: &C::Memory,
    s: &C::Scratch,
) -> f64 {
    c.normal_sum(sc, &Relative::at(y), mem, s)
}

/// B zone `j`'s deformation area [m^2] at `y`, as [`ContactModel::eval`]
/// finds it, from that zone's units only (for the searches of its
/// threshold crossing).
pub(crate) fn zone_area_b<C: ContactModel>(
    c: &C,
    sc: &Scene,
    y: &[f64],
    mem: &C::Memory,
    s: &C::Scratch,
    j: usize,
) -> f64 {
    c.zone_area_b(sc, &Relative::at(y), mem, s, j)
}

/// The intrusion at the occupant station [m] and the door-to-hip gap [m] at
/// `y`, as [`ContactModel::eval`] finds them, from the station's units only.
pub(crate) fn station_gap<C: ContactModel>(
    c: &C,
    sc: &Scene,
    y: &[f64],
    mem: &C::Memory,
    s: &C::Scratch,
) -> (f64, f64) {
    let sb = BodyState::read(y, 1);
    let rel = Relative::new(&BodyState::read(y, 0), &sb);
    let delta = c.station_intrusion(sc, &rel, mem, s);
    let st = sc.station;
    let (e, _) = dummy_offset(sc.b, &sb);
    (delta, st.gap0 - delta - e.dot(st.toward_door))
}
