//! The right-hand side: forces on the two cars and their dummies (eq. 1-6),
//! and everything derived from a state that a run reports.

use crate::geometry::{
    AxisEdge, Clipped, RigidField, Vec2, axis_edges, bbox, clip, clip_axis_into,
};
use crate::model::{Body, Element, Model};
use crate::spec::WheelState;
use broadside_zones::{Hysteresis, Memory, Split, Zone, series_split};

/// Offsets of one car's states: COG x, y [m], yaw [rad], COG vx, vy [m/s],
/// yaw rate [rad/s], dummy x, y [m], dummy vx, vy [m/s] (all global).
pub mod idx {
    pub const X: usize = 0;
    pub const Y: usize = 1;
    pub const PSI: usize = 2;
    pub const VX: usize = 3;
    pub const VY: usize = 4;
    pub const W: usize = 5;
    pub const MX: usize = 6;
    pub const MY: usize = 7;
    pub const MVX: usize = 8;
    pub const MVY: usize = 9;
    /// States per car.
    pub const PER_CAR: usize = 10;
    /// Mechanical states (the error-controlled ones): 2 cars x 10.
    pub const DYN: usize = 20;
    /// Work quadratures [J], integrated with the motion.
    pub const Q_VISC: usize = 20;
    pub const Q_FRICTION: usize = 21;
    pub const Q_TYRES: usize = 22;
    pub const Q_SEAT: usize = 23;
    pub const Q_DOOR_CONTACT: usize = 24;
    pub const Q_DOOR_WORK: usize = 25;
    /// First zone-energy quadrature: A's zones, then B's.
    pub const Q_ZONES: usize = 26;
}

/// Number of states of a model: 20 mechanical, 6 ledger terms, one energy per zone.
pub fn state_len(m: &Model) -> usize {
    idx::Q_ZONES + m.a.zones.len() + m.b.zones.len()
}

/// Hysteresis memory of every element: `[A's spring, B's spring]`, plus the
/// share fraction p_a/p of the last solve as a warm start.
#[derive(Clone, Debug)]
pub struct Memories {
    pub springs: Vec<[Memory; 2]>,
    pub hints: Vec<f64>,
}

impl Memories {
    pub fn new(m: &Model) -> Self {
        Memories {
            springs: vec![[Memory::default(); 2]; m.elements.len()],
            hints: vec![f64::NAN; m.elements.len()],
        }
    }
}

/// What a force evaluation finds out about one contact element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElementOut {
    /// Overlap area rate [m^2/s], normal force [N], spring force [N].
    pub pdot: f64,
    pub force: f64,
    pub spring: f64,
    /// The shares [m^2] of A's and B's spring, and their rates [m^2/s] (0
    /// when unloaded).
    pub share: [f64; 2],
    pub share_rate: [f64; 2],
    /// A's spring's fraction of the overlap, p_a/p [-] (the memory's hint when unloaded).
    pub frac: f64,
    /// Whether the overlap reached A's / B's depth.
    pub depth: [bool; 2],
}

impl ElementOut {
    /// An element without force: the shares at the permanent sets.
    #[inline]
    fn unloaded(mem: &[Memory; 2], hint: f64) -> Self {
        ElementOut {
            pdot: 0.0,
            force: 0.0,
            spring: 0.0,
            share: [mem[0].p_r, mem[1].p_r],
            share_rate: [0.0, 0.0],
            frac: hint,
            depth: [false, false],
        }
    }
}

/// Everything a force evaluation finds out about a state. Reused between calls.
#[derive(Clone, Debug, Default)]
pub struct Derived {
    /// Per element (`Model::elements` order).
    pub el: Vec<ElementOut>,
    /// Whether `eval` fills the elements' `depth` (the run reads it at step
    /// ends only; other evaluations leave it false).
    pub want_depth: bool,
    /// Per zone of A: deformation area [m^2].
    pub zone_p_a: Vec<f64>,
    /// Per zone of B: deformation area [m^2], its rate [m^2/s], normal force on it [N].
    pub zone_p_b: Vec<f64>,
    pub zone_rate_b: Vec<f64>,
    pub zone_force_b: Vec<f64>,
    /// Resultant contact force on A [N] (B gets the opposite), its point of application [m].
    pub contact_force: Vec2,
    /// Sum of the elements' normal forces [N].
    pub normal_sum: f64,
    /// COG accelerations [m/s^2] and yaw accelerations [rad/s^2] of A and B.
    pub acc: [Vec2; 2],
    pub yaw_acc: [f64; 2],
    /// Occupant of B: intrusion at the station [m] and its rate [m/s], the
    /// dummy's displacement toward the door [m] and its rate [m/s], the gap [m],
    /// the door's force on the hip [N].
    pub delta: f64,
    pub delta_dot: f64,
    pub s: f64,
    pub s_dot: f64,
    pub gap: f64,
    pub door_force: f64,
    /// A's zones and the bounding boxes of both cars' zones, in B's frame
    /// (B's are fixed there: set once by `new`).
    polys_a: Vec<[Vec2; 4]>,
    boxes_a: Vec<(Vec2, Vec2)>,
    boxes_b: Vec<(Vec2, Vec2)>,
    /// B's zones as half-planes when they are axis-aligned in B's frame.
    edges_b: Vec<Option<[AxisEdge; 4]>>,
    /// Buffers of the clipping, reused.
    clip_bufs: [Clipped; 2],
}

impl Derived {
    pub fn new(m: &Model) -> Self {
        let ne = m.elements.len();
        let (na, nb) = (m.a.zones.len(), m.b.zones.len());
        Derived {
            el: vec![ElementOut::unloaded(&[Memory::default(); 2], f64::NAN); ne],
            zone_p_a: vec![0.0; na],
            zone_p_b: vec![0.0; nb],
            zone_rate_b: vec![0.0; nb],
            zone_force_b: vec![0.0; nb],
            polys_a: vec![[Vec2::ZERO; 4]; na],
            boxes_a: vec![(Vec2::ZERO, Vec2::ZERO); na],
            boxes_b: m.b.zones.iter().map(|z| bbox(&z.corners)).collect(),
            edges_b: m.b.zones.iter().map(|z| axis_edges(&z.corners)).collect(),
            ..Default::default()
        }
    }
}

/// Kinematic state of one rigid body read from the state vector.
#[derive(Clone, Copy, Debug)]
pub struct BodyState {
    pub pos: Vec2,
    pub psi: f64,
    pub cs: (f64, f64),
    pub vel: Vec2,
    pub w: f64,
    pub dummy_pos: Vec2,
    pub dummy_vel: Vec2,
}

impl BodyState {
    #[inline]
    pub fn read(y: &[f64], k: usize) -> Self {
        let o = k * idx::PER_CAR;
        let psi = y[o + idx::PSI];
        let (s, c) = psi.sin_cos();
        BodyState {
            pos: Vec2::new(y[o + idx::X], y[o + idx::Y]),
            psi,
            cs: (c, s),
            vel: Vec2::new(y[o + idx::VX], y[o + idx::VY]),
            w: y[o + idx::W],
            dummy_pos: Vec2::new(y[o + idx::MX], y[o + idx::MY]),
            dummy_vel: Vec2::new(y[o + idx::MVX], y[o + idx::MVY]),
        }
    }
    /// Body-frame vector to global.
    #[inline]
    pub fn g(&self, v: Vec2) -> Vec2 {
        v.rotate(self.cs.0, self.cs.1)
    }
    /// Global vector to body frame.
    #[inline]
    pub fn l(&self, v: Vec2) -> Vec2 {
        v.rotate(self.cs.0, -self.cs.1)
    }
}

/// Dummy displacement from its rest point and its rate, both in the body frame.
#[inline]
pub fn dummy_offset(body: &Body, bs: &BodyState) -> (Vec2, Vec2) {
    let rel = bs.dummy_pos - bs.pos;
    let rho = bs.l(rel);
    let e = rho - body.dummy.rest;
    let edot = bs.l(bs.dummy_vel - bs.vel) - rho.perp().scale(bs.w);
    (e, edot)
}

/// Kinetic energy of the four masses [J].
pub fn kinetic_energy(m: &Model, y: &[f64]) -> f64 {
    let mut e = 0.0;
    for (k, body) in [&m.a, &m.b].into_iter().enumerate() {
        let s = BodyState::read(y, k);
        e += 0.5 * body.mass * s.vel.dot(s.vel) + 0.5 * body.inertia * s.w * s.w;
        e += 0.5 * body.dummy.mass * s.dummy_vel.dot(s.dummy_vel);
    }
    e
}

/// Elastic energy stored in the seat springs [J].
pub fn seat_energy(m: &Model, y: &[f64]) -> f64 {
    let mut e = 0.0;
    for (k, body) in [&m.a, &m.b].into_iter().enumerate() {
        let s = BodyState::read(y, k);
        let (d, _) = dummy_offset(body, &s);
        e += 0.5 * (body.dummy.k_u * d.x * d.x + body.dummy.k_v * d.y * d.y);
    }
    e
}

/// A length scale of an overlap [m]: its first edge's length, for relative tests.
#[inline]
fn ov_scale(ov: &crate::geometry::Clipped) -> f64 {
    if ov.n < 2 {
        1.0
    } else {
        (ov.v[1] - ov.v[0]).norm().max(1e-6)
    }
}

/// `tanh(x)` to a few ulp, at a third of libm's cost where the smooth
/// friction laws spend most calls (|x| between 0.5 and 20, where libm goes
/// through `expm1` and a division): `1 - 2/(e^{2|x|} + 1)`, whose
/// subtraction loses nothing there (the result is above 0.46). libm below
/// (the series regime) and exactly +-1 from 19.5 on (where libm's result
/// rounds to 1 too).
#[inline]
fn tanh(x: f64) -> f64 {
    let a = x.abs();
    if a < 0.55 {
        x.tanh()
    } else if a >= 19.5 {
        1.0f64.copysign(x)
    } else {
        (1.0 - 2.0 / ((2.0 * a).exp() + 1.0)).copysign(x)
    }
}

/// `tanh(x)/x` for `x >= 0` (1 at 0), as [`tanh`] and with one division:
/// `(e^{2x} - 1) / ((e^{2x} + 1) x)` in the middle range, and below 0.625
/// Cephes' rational approximation, `1 + z P(z)/Q(z)` with `z = x^2`
/// (relative error 2.4e-16 there, by its authors).
#[inline]
fn tanh_over(x: f64) -> f64 {
    if x < 0.625 {
        let z = x * x;
        let p = (-9.643_991_794_250_522e-1 * z - 9.928_772_310_019_186e1) * z
            - 1.614_687_684_417_084_5e3;
        let q = ((z + 1.128_116_784_916_329_3e2) * z + 2.235_488_390_601_004_6e3) * z
            + 4.844_063_053_251_255e3;
        1.0 + z * p / q
    } else if x >= 19.5 {
        1.0 / x
    } else {
        let e = (2.0 * x).exp();
        (e - 1.0) / ((e + 1.0) * x)
    }
}

#[inline]
fn tanh_ratio(v: f64, eps: f64) -> f64 {
    // tanh(|v|/eps)/|v|, finite at v = 0.
    let a = v.abs();
    if a < 1e-12 * eps {
        1.0 / eps
    } else {
        tanh(a / eps) / a
    }
}

/// Tyre forces of one car: resultant [N] and moment about the COG [N m]; the
/// dissipated power (>= 0) [W].
fn tyres(body: &Body, bs: &BodyState, mu: f64) -> (Vec2, f64, f64) {
    let t = &body.tyres;
    if mu == 0.0 {
        return (Vec2::ZERO, 0.0, 0.0);
    }
    let (sc, ss) = t.steer_cs;
    let e_long = bs.g(Vec2::new(sc, ss));
    let e_lat = e_long.perp();
    let mut force = Vec2::ZERO;
    let mut moment = 0.0;
    let mut power = 0.0;
    // Divisions are the slow part here: one per car instead of per wheel.
    let (inv_eps, inv_mu) = (1.0 / t.v_eps, 1.0 / mu);
    for k in 0..4 {
        let r = bs.g(t.wheels[k]);
        let v = bs.vel + r.perp().scale(bs.w);
        let cap = mu * t.normal_n[k];
        let f = match t.state {
            WheelState::Locked => {
                let speed = (v.dot(v) + t.v_eps * t.v_eps).sqrt();
                v.scale(-cap / speed)
            }
            WheelState::Rolling => {
                let vl = v.dot(e_long);
                let vt = v.dot(e_lat);
                // Demanded force: cornering stiffness times the slip (smoothed
                // near standstill) and rolling resistance; then saturated
                // smoothly at mu N (a friction circle without a kink, so the
                // integrator sees no corner).
                let slip = vt / (vl * vl + t.v_eps * t.v_eps).sqrt();
                let lon = -t.f_r * t.normal_n[k] * tanh(vl * inv_eps);
                let demand = e_long.scale(lon) + e_lat.scale(-t.c_alpha * slip);
                // Saturated: demand * cap tanh(|demand|/cap) / |demand|,
                // i.e. demand * tanh(x)/x with x = |demand|/cap.
                demand.scale(tanh_over(demand.norm() * inv_mu * t.inv_normal_n[k]))
            }
        };
        force = force + f;
        moment += r.cross(f);
        power -= f.dot(v);
    }
    (force, moment, power)
}

/// Where A lies in B's body frame (origin at B's COG), and A's velocity
/// field relative to B's there. The contact geometry is worked in that frame: B's
/// zones are fixed, axis-aligned rectangles there, so only A's move, B's
/// bounding boxes are exact, and one rotation takes the resultant back to
/// the global frame.
struct Relative {
    /// A's COG [m] and the cosine and sine of A's yaw relative to B.
    off: Vec2,
    rot: (f64, f64),
    /// A's velocity field relative to B's.
    field: RigidField,
}

impl Relative {
    #[inline]
    fn new(sa: &BodyState, sb: &BodyState) -> Self {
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

    /// A's body-frame corners in B's frame.
    #[inline]
    fn place(&self, corners: &[Vec2; 4]) -> [Vec2; 4] {
        corners.map(|c| self.off + c.rotate(self.rot.0, self.rot.1))
    }
}

/// An element's two zones in B's frame: A's polygon and its bounding box,
/// B's box and edges.
#[derive(Clone, Copy)]
struct PairGeom<'a> {
    poly_a: &'a [Vec2; 4],
    box_a: (Vec2, Vec2),
    box_b: (Vec2, Vec2),
    edges_b: &'a Option<[AxisEdge; 4]>,
}

/// A loaded contact element, in B's frame.
struct Contact {
    split: Split,
    /// Overlap area [m^2], its centroid [m] and rate [m^2/s], the unit normal
    /// of the force on A.
    area: f64,
    centroid: Vec2,
    rate: f64,
    normal: Vec2,
    /// Whether the overlap reached A's / B's depth (only when asked for).
    depth: [bool; 2],
}

/// Element `e`'s contact, from A's zone polygon and box and B's box and
/// edges in B's frame: `None` when the zones are apart or the overlap lies
/// inside both springs' permanent sets.
#[inline(always)]
fn contact(
    m: &Model,
    e: usize,
    geo: PairGeom,
    mem: &Memories,
    rel: &Relative,
    want_depth: bool,
    bufs: &mut [Clipped; 2],
) -> Option<Contact> {
    let el = &m.elements[e];
    let [ma, mb] = &mem.springs[e];
    let ((la, ha), (lb, hb)) = (geo.box_a, geo.box_b);
    // The boxes' overlap bounds the zones' overlap area.
    let bound = (ha.x.min(hb.x) - la.x.max(lb.x)) * (ha.y.min(hb.y) - la.y.max(lb.y));
    let apart = ha.x <= lb.x || hb.x <= la.x || ha.y <= lb.y || hb.y <= la.y;
    // Apart, or too little overlap to leave both springs' permanent sets.
    if apart || bound <= ma.p_r + mb.p_r {
        return None;
    }
    let zb = &m.b.zones[el.b];
    let ov = match geo.edges_b {
        Some(edges) => &bufs[clip_axis_into(geo.poly_a, geo.box_a, edges, bufs)],
        None => {
            bufs[0] = clip(geo.poly_a, &zb.corners);
            &bufs[0]
        }
    };
    let mo = ov.moments(&rel.field);
    let p = mo.area;
    if p <= 0.0 || p <= ma.p_r + mb.p_r {
        return None;
    }
    let za = &m.a.zones[el.a];
    let split = series_split(&za.model, ma, &zb.model, mb, p, mem.hints[e]);
    if split.force <= 0.0 {
        return None;
    }
    // The normal: the direction in which moving A out of B shrinks the
    // overlap fastest, minus the sum over A's edges of the overlap of
    // their outward normals times their length. With two boundary
    // crossings that sum is the chord D1 D2 turned by 90 degrees (the
    // paper's assumption 2); unlike the chord it stays continuous when
    // the overlap gains or loses a pair of crossings. None (one zone
    // inside the other): B's outward side normal.
    let g = mo.normal_a;
    let gl = g.norm();
    let normal = if gl > 1e-9 * ov_scale(ov) {
        g.scale(-1.0 / gl)
    } else {
        m.b.face_normal
    };
    Some(Contact {
        split,
        area: p,
        centroid: mo.centroid,
        rate: mo.rate,
        normal,
        depth: if want_depth {
            [ov.touches_edge(true, 2), ov.touches_edge(false, 2)]
        } else {
            [false, false]
        },
    })
}

/// A loaded element's normal force [N] (eq. 5: the spring force and the
/// viscous term), and the relative velocity at its centroid along the normal
/// and across it [m/s], in B's frame.
#[inline]
fn normal_force(el: &Element, rel: &Relative, c: &Contact) -> (f64, f64, Vec2) {
    let v_rel = rel.field.at(c.centroid);
    let v_n = v_rel.dot(c.normal);
    let v_t = v_rel - c.normal.scale(v_n);
    (
        Zone::normal_force(c.split.force, el.damping_nspm, -v_n),
        v_n,
        v_t,
    )
}

/// The force of a loaded element on A [N] and its parts, in B's frame.
struct ElementForce {
    /// The whole force, the normal force, the friction force.
    f: Vec2,
    f_n: f64,
    fric: Vec2,
    /// The relative velocity at the centroid along the normal and across it [m/s].
    v_n: f64,
    v_t: Vec2,
}

#[inline]
fn element_force(m: &Model, el: &Element, rel: &Relative, c: &Contact) -> ElementForce {
    let (f_n, v_n, v_t) = normal_force(el, rel, c);
    let fric = v_t.scale(-m.mu_contact * f_n * tanh_ratio(v_t.norm(), m.v_eps_contact));
    ElementForce {
        f: c.normal.scale(f_n) + fric,
        f_n,
        fric,
        v_n,
        v_t,
    }
}

/// Element `e`'s contact at the relative pose `rel`, on its own (the
/// partial evaluations below): A's zone placed, its box, then [`contact`].
fn contact_alone(
    m: &Model,
    rel: &Relative,
    mem: &Memories,
    d: &Derived,
    e: usize,
    bufs: &mut [Clipped; 2],
) -> Option<Contact> {
    let el = &m.elements[e];
    let poly = rel.place(&m.a.zones[el.a].corners);
    let geo = PairGeom {
        poly_a: &poly,
        box_a: bbox(&poly),
        box_b: d.boxes_b[el.b],
        edges_b: &d.edges_b[el.b],
    };
    contact(m, e, geo, mem, rel, false, bufs)
}

/// The resultant contact force on A [N], global frame, at `y`, as [`eval`]
/// finds it, without the rest of the derivative (for the search of its peak).
/// `d` supplies B's zone boxes.
pub fn contact_force(m: &Model, y: &[f64], mem: &Memories, d: &Derived) -> Vec2 {
    let sb = BodyState::read(y, 1);
    let rel = Relative::new(&BodyState::read(y, 0), &sb);
    let mut bufs = [Clipped::default(); 2];
    let mut f_a = Vec2::ZERO;
    for (e, el) in m.elements.iter().enumerate() {
        if let Some(c) = contact_alone(m, &rel, mem, d, e, &mut bufs) {
            f_a = f_a + element_force(m, el, &rel, &c).f;
        }
    }
    sb.g(f_a)
}

/// Whether any of the elements `elements` carries a normal force at `y`, as
/// [`eval`] finds it, at the cost of those elements only (for the searches
/// of the contact's start and end). `d` supplies B's zone boxes.
pub fn any_loaded(m: &Model, y: &[f64], mem: &Memories, d: &Derived, elements: &[usize]) -> bool {
    let rel = Relative::new(&BodyState::read(y, 0), &BodyState::read(y, 1));
    let mut bufs = [Clipped::default(); 2];
    elements.iter().any(|&e| {
        contact_alone(m, &rel, mem, d, e, &mut bufs)
            .is_some_and(|c| normal_force(&m.elements[e], &rel, &c).0 > 0.0)
    })
}

/// Element `e`'s two spring shares [m^2] and their rates [m^2/s] at `y`, as
/// [`eval`] finds them (permanent sets and rate 0 when unloaded), at the
/// cost of that one element: the searches for a spring's peak need nothing
/// else. `d` supplies B's zone boxes (any `Derived` of the model).
pub fn element_shares(
    m: &Model,
    y: &[f64],
    mem: &Memories,
    d: &Derived,
    e: usize,
) -> ([f64; 2], [f64; 2]) {
    let rel = Relative::new(&BodyState::read(y, 0), &BodyState::read(y, 1));
    match contact_alone(m, &rel, mem, d, e, &mut [Clipped::default(); 2]) {
        Some(c) => {
            let share_a = c.split.share_rate_a();
            (
                [c.split.p_a, c.split.p_b],
                [share_a * c.rate, (1.0 - share_a) * c.rate],
            )
        }
        None => {
            let [ma, mb] = &mem.springs[e];
            ([ma.p_r, mb.p_r], [0.0, 0.0])
        }
    }
}

/// The intrusion at the occupant station [m] from the deformation areas of
/// its two zones [m^2] (the contour between their centres, Fig. 16).
#[inline]
fn station_intrusion(m: &Model, p_j0: f64, p_j1: f64) -> f64 {
    let st = &m.station;
    let (wa, wb) = (m.b.zones[st.j0].width_m, m.b.zones[st.j1].width_m);
    (1.0 - st.w1) * p_j0 / wa + st.w1 * p_j1 / wb
}

/// B zone `j`'s deformation area [m^2] at `y`, as [`eval`] finds it, from
/// that zone's elements only (for the searches of its threshold crossing).
/// `d` supplies B's zone boxes (any `Derived` of the model).
pub fn zone_area_b(m: &Model, y: &[f64], mem: &Memories, d: &Derived, j: usize) -> f64 {
    let rel = Relative::new(&BodyState::read(y, 0), &BodyState::read(y, 1));
    zone_area_rel(m, &rel, mem, d, j)
}

fn zone_area_rel(m: &Model, rel: &Relative, mem: &Memories, d: &Derived, j: usize) -> f64 {
    let mut area = 0.0;
    let mut bufs = [Clipped::default(); 2];
    for (e, el) in m.elements.iter().enumerate() {
        if el.b != j {
            continue;
        }
        area += match contact_alone(m, rel, mem, d, e, &mut bufs) {
            Some(c) => c.split.p_b,
            None => mem.springs[e][1].p_r,
        };
    }
    area
}

/// The intrusion at the occupant station [m] and the door-to-hip gap [m] at
/// `y`, as [`eval`] finds them, from the station's zones only.
pub fn station_gap(m: &Model, y: &[f64], mem: &Memories, d: &Derived) -> (f64, f64) {
    let sb = BodyState::read(y, 1);
    let rel = Relative::new(&BodyState::read(y, 0), &sb);
    let st = &m.station;
    let p0 = zone_area_rel(m, &rel, mem, d, st.j0);
    let p1 = if st.j1 == st.j0 {
        p0
    } else {
        zone_area_rel(m, &rel, mem, d, st.j1)
    };
    let delta = station_intrusion(m, p0, p1);
    let (e, _) = dummy_offset(&m.b, &sb);
    (delta, st.gap0 - delta - e.dot(st.toward_door))
}

/// The state derivative `dy` at `y` for the given hysteresis memory, filling
/// `d` with the derived quantities. `door_engaged`: the hip has been struck
/// (the door contact exists from the hip-impact event on).
pub fn eval(
    m: &Model,
    y: &[f64],
    mem: &Memories,
    door_engaged: bool,
    d: &mut Derived,
    dy: &mut [f64],
) {
    let sa = BodyState::read(y, 0);
    let sb = BodyState::read(y, 1);
    let rel = Relative::new(&sa, &sb);
    for (k, z) in m.a.zones.iter().enumerate() {
        let p = rel.place(&z.corners);
        d.boxes_a[k] = bbox(&p);
        d.polys_a[k] = p;
    }
    let na = m.a.zones.len();
    d.zone_p_a.iter_mut().for_each(|v| *v = 0.0);
    d.zone_p_b.iter_mut().for_each(|v| *v = 0.0);
    d.zone_rate_b.iter_mut().for_each(|v| *v = 0.0);
    d.zone_force_b.iter_mut().for_each(|v| *v = 0.0);
    for q in &mut dy[idx::DYN..] {
        *q = 0.0;
    }
    let mut f_a = Vec2::ZERO;
    let mut m_a = 0.0;
    let mut m_b = 0.0;
    let mut normal_sum = 0.0;
    let Derived {
        el: outs,
        polys_a,
        boxes_a,
        boxes_b,
        edges_b,
        zone_p_a,
        zone_p_b,
        zone_rate_b,
        zone_force_b,
        want_depth,
        clip_bufs,
        ..
    } = d;
    for (e, (el, out)) in m.elements.iter().zip(outs.iter_mut()).enumerate() {
        let springs = &mem.springs[e];
        let geo = PairGeom {
            poly_a: &polys_a[el.a],
            box_a: boxes_a[el.a],
            box_b: boxes_b[el.b],
            edges_b: &edges_b[el.b],
        };
        let Some(c) = contact(m, e, geo, mem, &rel, *want_depth, clip_bufs) else {
            *out = ElementOut::unloaded(springs, mem.hints[e]);
            zone_p_a[el.a] += springs[0].p_r;
            zone_p_b[el.b] += springs[1].p_r;
            continue;
        };
        let (split, p, pdot) = (c.split, c.area, c.rate);
        // All in B's frame: the centroid, the normal, the forces.
        let ElementForce {
            f,
            f_n,
            fric,
            v_n,
            v_t,
        } = element_force(m, el, &rel, &c);
        let f_s = split.force;
        f_a = f_a + f;
        m_a += (c.centroid - rel.off).cross(f);
        m_b -= c.centroid.cross(f);
        normal_sum += f_n;
        let share_a = split.share_rate_a();
        // Power balance: spring, viscous and friction work on the pair.
        let spring_power = -f_s * v_n;
        dy[idx::Q_ZONES + el.a] += spring_power * share_a;
        dy[idx::Q_ZONES + na + el.b] += spring_power * (1.0 - share_a);
        dy[idx::Q_VISC] += -(f_n - f_s) * v_n;
        dy[idx::Q_FRICTION] += -fric.dot(v_t);
        *out = ElementOut {
            pdot,
            force: f_n,
            spring: f_s,
            share: [split.p_a, split.p_b],
            share_rate: [share_a * pdot, (1.0 - share_a) * pdot],
            frac: split.p_a / p,
            depth: c.depth,
        };
        zone_p_a[el.a] += split.p_a;
        zone_p_b[el.b] += split.p_b;
        zone_rate_b[el.b] += (1.0 - share_a) * pdot;
        zone_force_b[el.b] += f_n;
    }
    let f_a = sb.g(f_a);
    d.contact_force = f_a;
    d.normal_sum = normal_sum;

    // Occupant of B: intrusion at the station from the contour (Fig. 16).
    let st = &m.station;
    let (wa, wb) = (m.b.zones[st.j0].width_m, m.b.zones[st.j1].width_m);
    d.delta = station_intrusion(m, d.zone_p_b[st.j0], d.zone_p_b[st.j1]);
    d.delta_dot = (1.0 - st.w1) * d.zone_rate_b[st.j0] / wa + st.w1 * d.zone_rate_b[st.j1] / wb;

    let mut total_force = [f_a, -f_a];
    let mut total_moment = [m_a, m_b];
    for (k, (body, bs)) in [(&m.a, &sa), (&m.b, &sb)].into_iter().enumerate() {
        let (ft, mt, pt) = tyres(body, bs, m.mu_road);
        total_force[k] = total_force[k] + ft;
        total_moment[k] += mt;
        dy[idx::Q_TYRES] += pt;
        // Seat and belt (eq. 1): force on the dummy, body frame.
        let dm = &body.dummy;
        let (e, edot) = dummy_offset(body, bs);
        let mut f_body = Vec2::new(
            -dm.k_u * e.x - dm.b_u * edot.x,
            -dm.k_v * e.y - dm.b_v * edot.y,
        );
        dy[idx::Q_SEAT] += dm.b_u * edot.x * edot.x + dm.b_v * edot.y * edot.y;
        if k == 1 {
            d.s = e.dot(st.toward_door);
            d.s_dot = edot.dot(st.toward_door);
            d.gap = st.gap0 - d.delta - d.s;
            let closing = d.delta_dot + d.s_dot;
            let x = -d.gap;
            let nf = if door_engaged && x > 0.0 {
                (st.k_door * x + st.c_door * closing).max(0.0)
            } else {
                0.0
            };
            d.door_force = nf;
            f_body = f_body - st.toward_door.scale(nf);
            dy[idx::Q_DOOR_CONTACT] += nf * closing;
            dy[idx::Q_DOOR_WORK] += nf * d.delta_dot;
        }
        let f = bs.g(f_body);
        let arm = bs.dummy_pos - bs.pos;
        total_force[k] = total_force[k] - f;
        total_moment[k] -= arm.cross(f);
        let o = k * idx::PER_CAR;
        let acc = total_force[k].scale(1.0 / body.mass);
        let alpha = total_moment[k] / body.inertia;
        d.acc[k] = acc;
        d.yaw_acc[k] = alpha;
        dy[o + idx::X] = bs.vel.x;
        dy[o + idx::Y] = bs.vel.y;
        dy[o + idx::PSI] = bs.w;
        dy[o + idx::VX] = acc.x;
        dy[o + idx::VY] = acc.y;
        dy[o + idx::W] = alpha;
        dy[o + idx::MX] = bs.dummy_vel.x;
        dy[o + idx::MY] = bs.dummy_vel.y;
        dy[o + idx::MVX] = f.x / dm.mass;
        dy[o + idx::MVY] = f.y / dm.mass;
    }
}

/// Initial state: the cars at their start positions, the dummies at rest on their seats.
pub fn initial_state(m: &Model) -> Vec<f64> {
    let mut y = vec![0.0; state_len(m)];
    for (k, body) in [&m.a, &m.b].into_iter().enumerate() {
        let o = k * idx::PER_CAR;
        y[o + idx::X] = body.init_pos.x;
        y[o + idx::Y] = body.init_pos.y;
        y[o + idx::PSI] = body.init_yaw;
        y[o + idx::VX] = body.init_vel.x;
        y[o + idx::VY] = body.init_vel.y;
        y[o + idx::W] = body.init_yaw_rate;
        let r = Body::to_global(body.dummy.rest, body.init_yaw);
        let p = body.init_pos + r;
        let v = body.init_vel + r.perp().scale(body.init_yaw_rate);
        y[o + idx::MX] = p.x;
        y[o + idx::MY] = p.y;
        y[o + idx::MVX] = v.x;
        y[o + idx::MVY] = v.y;
    }
    y
}

/// Record every loaded spring's current share as its largest deformation
/// (the memory grows, never shrinks); used to keep the real peaks while the
/// paper's global rule holds the springs on their loading curves.
pub fn commit(m: &Model, d: &Derived, mem: &mut Memories) {
    for (e, el) in m.elements.iter().enumerate() {
        let out = &d.el[e];
        if out.spring > 0.0 {
            let [sa, sb] = out.share;
            m.a.zones[el.a].model.commit(sa, &mut mem.springs[e][0]);
            m.b.zones[el.b].model.commit(sb, &mut mem.springs[e][1]);
            mem.hints[e] = out.frac;
        }
    }
}

/// Commit the hysteresis memory after an accepted step: a spring whose share
/// has stopped growing (it is at or past its peak, where the step was cut)
/// records that share as its largest deformation. A spring still loading is
/// left alone: on the envelope the memory does not matter, and committing it
/// would put the state exactly on the memory's knee, where the slope (and so
/// the split of the area rate between the springs) is ambiguous.
pub fn commit_peaks(m: &Model, d: &Derived, mem: &mut Memories) {
    for (e, el) in m.elements.iter().enumerate() {
        let out = &d.el[e];
        if out.spring > 0.0 {
            let [sa, sb] = out.share;
            let [ra, rb] = out.share_rate;
            if ra <= 0.0 {
                m.a.zones[el.a].model.commit(sa, &mut mem.springs[e][0]);
            }
            if rb <= 0.0 {
                m.b.zones[el.b].model.commit(sb, &mut mem.springs[e][1]);
            }
            mem.hints[e] = out.frac;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::ZoneSpec;
    use crate::test_models::{linear_central, linear_elastic};
    use broadside_zones::{CharacteristicSpec, ElasticShare};

    /// The closed-form model cut into several zones per car (A's front in
    /// four, B's side in five), A turned and off-centre, so that its zones
    /// overlap B's partly and at an angle.
    fn zoned(characteristic: impl Fn(f64) -> CharacteristicSpec) -> Model {
        let mut spec = linear_central(1200.0, 1400.0, 2.0e6, 12.0);
        let zones = |n: usize, w: f64, k: f64| -> Vec<ZoneSpec> {
            (0..n)
                .map(|i| ZoneSpec {
                    name: format!("z{i}"),
                    width_m: w,
                    depth_m: 0.5,
                    start_m: None,
                    stiffness_scale: 1.0 + 0.3 * i as f64,
                    characteristic: characteristic(k),
                })
                .collect()
        };
        spec.car_a.zones.first_zone_start_m = 0.8;
        spec.car_a.zones.zones = zones(4, 0.4, 1.5e6);
        spec.car_b.zones.first_zone_start_m = 2.0;
        spec.car_b.zones.zones = zones(5, 0.8, 2.5e6);
        spec.car_a.heading_deg = -80.0;
        spec.impact.offset_m = 0.3;
        spec.occupant.hip_u_m = 0.2;
        Model::from_spec(&spec).unwrap()
    }

    /// Car A pushed into B along its velocity, turned a little more each time.
    fn pushed_in(m: &Model) -> impl Iterator<Item = Vec<f64>> {
        let y0 = initial_state(m);
        (1..8).map(move |step| {
            let mut y = y0.clone();
            let s = step as f64;
            y[idx::X] += y0[idx::VX] * 0.004 * s;
            y[idx::Y] += y0[idx::VY] * 0.004 * s;
            y[idx::PSI] += 0.01 * s;
            y[idx::PER_CAR + idx::X] += 0.05 * s;
            y
        })
    }

    /// The paper's characteristic (a cubic loading curve, a parabola with
    /// a 15 % elastic share on unloading) of stiffness about `k` [N/m^2].
    fn paper(k: f64) -> CharacteristicSpec {
        CharacteristicSpec::paper(20.0 * k, 0.0, k, ElasticShare::Ratio(0.15))
    }

    #[test]
    fn tanh_agrees_with_libm() {
        let mut worst = 0.0f64;
        for i in -40_000..=40_000 {
            let x = i as f64 * 6.1e-4; // -24.4 to 24.4, across every branch
            let (ours, libm) = (tanh(x), x.tanh());
            worst = worst.max((ours - libm).abs() / libm.abs().max(f64::MIN_POSITIVE));
            assert_eq!(ours.signum(), libm.signum(), "{x}");
        }
        assert!(
            worst <= 4.0 * f64::EPSILON,
            "largest relative difference {worst:e}"
        );
        assert_eq!(tanh(0.0), 0.0);
        assert_eq!(tanh(30.0), 1.0);
        assert_eq!(tanh(-1e300), -1.0);
        let mut worst = 0.0f64;
        for i in 1..=40_000 {
            let x = i as f64 * 6.1e-4;
            let (ours, libm) = (tanh_over(x), x.tanh() / x);
            worst = worst.max((ours - libm).abs() / libm);
        }
        assert!(
            worst <= 6.0 * f64::EPSILON,
            "tanh(x)/x: largest relative difference {worst:e}"
        );
        assert_eq!(tanh_over(0.0), 1.0);
    }

    #[test]
    fn committing_at_the_shares_keeps_the_forces() {
        // Where a spring's memory is committed at its current share the
        // unloading branch starts at the loading curve's force, so the
        // motion's derivative is the same before and after the commit (the
        // run relies on it at a spring's peak).
        let m = zoned(paper);
        let (mut d, mut d2) = (Derived::new(&m), Derived::new(&m));
        let n = state_len(&m);
        let (mut dy, mut dy2) = (vec![0.0; n], vec![0.0; n]);
        let (mut loaded, mut sensitive) = (0, 0);
        for y in pushed_in(&m) {
            let mem = Memories::new(&m);
            eval(&m, &y, &mem, false, &mut d, &mut dy);
            let mut committed = mem.clone();
            commit(&m, &d, &mut committed);
            eval(&m, &y, &committed, false, &mut d2, &mut dy2);
            let scale = dy[..idx::DYN].iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let mut beyond = mem.clone();
            for (e, el) in m.elements.iter().enumerate() {
                if d.el[e].spring > 0.0 {
                    let [sa, sb] = d.el[e].share;
                    m.a.zones[el.a]
                        .model
                        .commit(1.05 * sa, &mut beyond.springs[e][0]);
                    m.b.zones[el.b]
                        .model
                        .commit(1.05 * sb, &mut beyond.springs[e][1]);
                }
            }
            let mut dy3 = vec![0.0; n];
            eval(&m, &y, &beyond, false, &mut d2.clone(), &mut dy3);
            let moved = (0..idx::DYN).any(|i| (dy[i] - dy3[i]).abs() > 1e-6 * scale);
            sensitive += usize::from(moved);
            for i in 0..idx::DYN {
                assert!(
                    (dy[i] - dy2[i]).abs() <= 1e-10 * scale,
                    "state {i}: {} before the commit, {} after",
                    dy[i],
                    dy2[i]
                );
            }
            for e in 0..m.elements.len() {
                assert_eq!(d.el[e].spring > 0.0, d2.el[e].spring > 0.0);
                loaded += usize::from(d.el[e].spring > 0.0);
            }
        }
        assert!(loaded >= 10, "{loaded} loaded elements over the states");
        // The check can fail: a memory committed 5 % beyond the shares puts
        // the springs on their unloading branches, with other forces.
        assert!(sensitive >= 5, "{sensitive} states");
    }

    #[test]
    fn partial_evaluations_agree_with_the_full_one() {
        let m = zoned(linear_elastic);
        let mem = Memories::new(&m);
        let mut d = Derived::new(&m);
        let mut dy = vec![0.0; state_len(&m)];
        let mut loaded = 0;
        for (step, y) in pushed_in(&m).enumerate() {
            eval(&m, &y, &mem, false, &mut d, &mut dy);
            for e in 0..m.elements.len() {
                let (share, rate) = element_shares(&m, &y, &mem, &d, e);
                assert_eq!(share, d.el[e].share, "element {e}, state {step}");
                assert_eq!(rate, d.el[e].share_rate, "element {e}, state {step}");
                let on = any_loaded(&m, &y, &mem, &d, &[e]);
                assert_eq!(on, d.el[e].force > 0.0, "element {e}, state {step}");
                loaded += usize::from(d.el[e].spring > 0.0);
            }
            for j in 0..m.b.zones.len() {
                assert_eq!(zone_area_b(&m, &y, &mem, &d, j), d.zone_p_b[j], "zone {j}");
            }
            assert_eq!(
                station_gap(&m, &y, &mem, &d),
                (d.delta, d.gap),
                "state {step}"
            );
        }
        // The states load several elements, some partly.
        assert!(loaded >= 10, "{loaded} loaded elements over the states");
    }
}
