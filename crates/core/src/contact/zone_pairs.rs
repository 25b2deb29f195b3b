//! The paper's contact model (docs/model.md section 3): one element per pair of
//! interpenetrating zones, i of A and j of B. The overlap polygon of the
//! undeformed zones gives its area `p` and point of application, the two
//! zones' characteristics in series give the force, and the direction is
//! normal to the chord through the boundaries' crossing points.

use super::{ContactModel, ContactOut, Relative, Resultant, Scene, Springs};
use crate::body::ZoneGeom;
use crate::geometry::{AxisEdge, Clipped, Vec2, axis_edges, bbox, clip, clip_axis_into};
use crate::layout::idx;
use crate::smooth::tanh_ratio;
use broadside_zones::{Hysteresis, Memory, Split, Zone, ZoneModel, series_split};

/// A contact element: zone `a` of car A against zone `b` of car B.
#[derive(Clone, Copy, Debug)]
pub struct Element {
    /// Zone of A (index from 0).
    pub a: usize,
    /// Zone of B (index from 0).
    pub b: usize,
    /// Series combination of the two zones' viscous coefficients [N s/m].
    pub damping_nspm: f64,
}

/// The zone-pair model as built: its elements and how it reads the
/// intrusion at the occupant station.
#[derive(Clone, Debug)]
pub struct ZonePairs {
    /// Every pair of zones (A's zones times B's), in the order of A's zones.
    pub elements: Vec<Element>,
    /// The two zones whose mid-width points bracket the hip and the weight
    /// of the second: `delta = (1-w) c[j0] + w c[j1]` (Fig. 16, piecewise linear).
    pub j0: usize,
    /// The second zone of the contour at the hip.
    pub j1: usize,
    /// The weight of zone `j1` [-].
    pub w1: f64,
    /// B's zones are rigid (a barrier): A's spring takes the whole overlap
    /// and the elements' damping is A's alone.
    pub rigid_b: bool,
}

impl ZonePairs {
    /// Every zone of A against every zone of B, and the contour's zones at
    /// the hip `hip_u` [m] (footprint frame of B). `rigid_b`: B's face is a
    /// rigid wall ([`ZonePairs::rigid_b`]).
    pub(crate) fn build(a: &[ZoneGeom], b: &[ZoneGeom], hip_u: f64, rigid_b: bool) -> Self {
        let mut elements = Vec::with_capacity(a.len() * b.len());
        for (i, za) in a.iter().enumerate() {
            for (j, zb) in b.iter().enumerate() {
                let (ca, cb) = (za.damping_nspm, zb.damping_nspm);
                let damping = if rigid_b {
                    ca
                } else if ca > 0.0 && cb > 0.0 {
                    ca * cb / (ca + cb)
                } else {
                    0.0
                };
                elements.push(Element {
                    a: i,
                    b: j,
                    damping_nspm: damping,
                });
            }
        }
        // The occupant station between the zones' mid-width points (u decreases with j).
        let mids: Vec<f64> = b.iter().map(|z| z.mid_m).collect();
        let (j0, j1, w1) = if hip_u >= mids[0] {
            (0, 0, 0.0)
        } else if hip_u <= *mids.last().unwrap_or(&0.0) {
            let l = mids.len() - 1;
            (l, l, 0.0)
        } else {
            let j = (0..mids.len() - 1)
                .find(|&j| mids[j] >= hip_u && hip_u >= mids[j + 1])
                .unwrap_or(0);
            (j, j + 1, (mids[j] - hip_u) / (mids[j] - mids[j + 1]))
        };
        ZonePairs {
            elements,
            j0,
            j1,
            w1,
            rigid_b,
        }
    }
}

/// Hysteresis memory of every element: `[A's spring, B's spring]`, plus the
/// share fraction p_a/p of the last solve as a warm start.
#[derive(Clone, Debug)]
pub struct Memories {
    /// Per element: A's spring, B's spring.
    pub springs: Vec<[Memory; 2]>,
    /// Per element: the fraction `p_a / p` of the last committed solve (NaN: none).
    pub hints: Vec<f64>,
}

impl Memories {
    /// Virgin springs.
    pub fn new(zp: &ZonePairs) -> Self {
        Memories {
            springs: vec![[Memory::default(); 2]; zp.elements.len()],
            hints: vec![f64::NAN; zp.elements.len()],
        }
    }

    /// Copies `other` into `self` without allocating (same model).
    pub fn copy_from(&mut self, other: &Memories) {
        self.springs.copy_from_slice(&other.springs);
        self.hints.copy_from_slice(&other.hints);
    }
}

/// What a force evaluation finds out about one contact element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElementOut {
    /// Overlap area rate [m^2/s].
    pub pdot: f64,
    /// Normal force \[N\].
    pub force: f64,
    /// Spring force \[N\].
    pub spring: f64,
    /// The shares [m^2] of A's and B's spring.
    pub share: [f64; 2],
    /// The shares' rates [m^2/s] (0 when unloaded).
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

/// The zone-pair model's part of an evaluation, reused between calls.
#[derive(Clone, Debug)]
pub(crate) struct Scratch {
    /// Per element (`ZonePairs::elements` order).
    pub el: Vec<ElementOut>,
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

impl Scratch {
    pub fn new(m: &Scene, zp: &ZonePairs) -> Self {
        let na = m.a.zones.len();
        Scratch {
            el: vec![ElementOut::unloaded(&[Memory::default(); 2], f64::NAN); zp.elements.len()],
            polys_a: vec![[Vec2::ZERO; 4]; na],
            boxes_a: vec![(Vec2::ZERO, Vec2::ZERO); na],
            boxes_b: m.b.zones.iter().map(|z| bbox(&z.corners)).collect(),
            edges_b: m.b.zones.iter().map(|z| axis_edges(&z.corners)).collect(),
            clip_bufs: [Clipped::default(); 2],
        }
    }
}

/// A length scale of an overlap [m]: its first edge's length, for relative tests.
#[inline]
fn ov_scale(ov: &Clipped) -> f64 {
    if ov.n < 2 {
        1.0
    } else {
        (ov.v[1] - ov.v[0]).norm().max(1e-6)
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
struct Loaded {
    split: Split,
    /// Overlap area [m^2], its centroid [m] and rate [m^2/s], the unit normal
    /// of the force on A.
    area: f64,
    centroid: Vec2,
    rate: f64,
    normal: Vec2,
    /// Whether the overlap reached A's / B's depth (only when asked for).
    depth: [bool; 2],
    /// The overlap's extent along B's u axis [m] (B's frame).
    span: (f64, f64),
}

/// A's spring alone against a rigid face: the whole overlap `p` [m^2] is
/// A's. B's slope is `f64::MAX`, so that [`Split::share_rate_a`] is exactly 1.
#[inline]
fn rigid_split(a: &ZoneModel, ma: &Memory, p: f64) -> Split {
    let (force, slope_a) = a.force_slope(p, ma);
    Split {
        force,
        p_a: p,
        p_b: 0.0,
        slope_a,
        slope_b: f64::MAX,
    }
}

/// Element `e`'s contact, from A's zone polygon and box and B's box and
/// edges in B's frame: `None` when the zones are apart or the overlap lies
/// inside both springs' permanent sets.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn contact(
    m: &Scene,
    zp: &ZonePairs,
    e: usize,
    geo: PairGeom,
    mem: &Memories,
    rel: &Relative,
    want_depth: bool,
    bufs: &mut [Clipped; 2],
) -> Option<Loaded> {
    let el = &zp.elements[e];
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
    let split = if zp.rigid_b {
        rigid_split(&za.model, ma, p)
    } else {
        series_split(&za.model, ma, &zb.model, mb, p, mem.hints[e])
    };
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
    let span = ov.v[..ov.n]
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v.x), hi.max(v.x))
        });
    Some(Loaded {
        span,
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

/// A loaded element's normal force \[N\] (eq. 5: the spring force and the
/// viscous term), and the relative velocity at its centroid along the normal
/// and across it [m/s], in B's frame.
#[inline]
fn normal_force(el: &Element, rel: &Relative, c: &Loaded) -> (f64, f64, Vec2) {
    let v_rel = rel.field.at(c.centroid);
    let v_n = v_rel.dot(c.normal);
    let v_t = v_rel - c.normal.scale(v_n);
    (
        Zone::normal_force(c.split.force, el.damping_nspm, -v_n),
        v_n,
        v_t,
    )
}

/// The force of a loaded element on A \[N\] and its parts, in B's frame.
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
fn element_force(m: &Scene, el: &Element, rel: &Relative, c: &Loaded) -> ElementForce {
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

/// The zone-pair contact at `rel` (see [`super::eval`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn eval(
    m: &Scene,
    zp: &ZonePairs,
    rel: &Relative,
    mem: &Memories,
    want_depth: bool,
    out: &mut ContactOut,
    s: &mut Scratch,
    dy: &mut [f64],
) -> Resultant {
    for (k, z) in m.a.zones.iter().enumerate() {
        let p = rel.place(&z.corners);
        s.boxes_a[k] = bbox(&p);
        s.polys_a[k] = p;
    }
    let na = m.a.zones.len();
    out.clear_zones();
    for q in &mut dy[idx::DYN..] {
        *q = 0.0;
    }
    let mut f_a = Vec2::ZERO;
    let mut m_a = 0.0;
    let mut m_b = 0.0;
    let mut normal_sum = 0.0;
    let mut point = Vec2::ZERO;
    let Scratch {
        el: outs,
        polys_a,
        boxes_a,
        boxes_b,
        edges_b,
        clip_bufs,
    } = s;
    for (e, (el, eo)) in zp.elements.iter().zip(outs.iter_mut()).enumerate() {
        let springs = &mem.springs[e];
        let geo = PairGeom {
            poly_a: &polys_a[el.a],
            box_a: boxes_a[el.a],
            box_b: boxes_b[el.b],
            edges_b: &edges_b[el.b],
        };
        let Some(c) = contact(m, zp, e, geo, mem, rel, want_depth, clip_bufs) else {
            *eo = ElementOut::unloaded(springs, mem.hints[e]);
            out.zone_p_a[el.a] += springs[0].p_r;
            out.zone_p_b[el.b] += springs[1].p_r;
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
        } = element_force(m, el, rel, &c);
        let f_s = split.force;
        f_a = f_a + f;
        m_a += (c.centroid - rel.off).cross(f);
        m_b -= c.centroid.cross(f);
        normal_sum += f_n;
        point = point + c.centroid.scale(f_n);
        let share_a = split.share_rate_a();
        // Power balance: spring, viscous and friction work on the pair.
        let spring_power = -f_s * v_n;
        dy[idx::Q_ZONES + el.a] += spring_power * share_a;
        dy[idx::Q_ZONES + na + el.b] += spring_power * (1.0 - share_a);
        dy[idx::Q_VISC] += -(f_n - f_s) * v_n;
        dy[idx::Q_FRICTION] += -fric.dot(v_t);
        *eo = ElementOut {
            pdot,
            force: f_n,
            spring: f_s,
            share: [split.p_a, split.p_b],
            share_rate: [share_a * pdot, (1.0 - share_a) * pdot],
            frac: split.p_a / p,
            depth: c.depth,
        };
        out.zone_p_a[el.a] += split.p_a;
        out.zone_force_a[el.a] += f_n;
        out.zone_p_b[el.b] += split.p_b;
        out.zone_rate_b[el.b] += (1.0 - share_a) * pdot;
        out.zone_force_b[el.b] += f_n;
        if let Some(wall) = &m.barrier {
            // A barrier's load cells: the element's force spread evenly
            // over the overlap's extent across the wall.
            wall.spread(c.span.0, c.span.1, f_n, &mut out.barrier_columns);
        }
    }
    finish_out(m, zp, outs, want_depth, normal_sum, point, out);
    Resultant {
        force: f_a,
        moment_a: m_a,
        moment_b: m_b,
    }
}

/// What follows from the elements' outputs `outs` of one evaluation: the
/// normal forces' sum `normal_sum` \[N\] and their point of application
/// (`point`, their force-weighted sum [N m]), the depth flags
/// (`want_depth`), the intrusion at the occupant station and its rate.
fn finish_out(
    m: &Scene,
    zp: &ZonePairs,
    outs: &[ElementOut],
    want_depth: bool,
    normal_sum: f64,
    point: Vec2,
    out: &mut ContactOut,
) {
    out.normal_sum = normal_sum;
    out.point = if normal_sum > 0.0 {
        point.scale(1.0 / normal_sum)
    } else {
        Vec2::ZERO
    };
    if want_depth {
        out.depth_a.iter_mut().for_each(|v| *v = false);
        out.depth_b.iter_mut().for_each(|v| *v = false);
        for (el, eo) in zp.elements.iter().zip(outs.iter()) {
            out.depth_a[el.a] |= eo.depth[0];
            out.depth_b[el.b] |= eo.depth[1];
        }
    }
    // Occupant of B: intrusion at the station from the contour (Fig. 16).
    let (wa, wb) = (m.b.zones[zp.j0].width_m, m.b.zones[zp.j1].width_m);
    out.delta = station_intrusion(m, zp, out.zone_p_b[zp.j0], out.zone_p_b[zp.j1]);
    out.delta_dot =
        (1.0 - zp.w1) * out.zone_rate_b[zp.j0] / wa + zp.w1 * out.zone_rate_b[zp.j1] / wb;
}

/// Element `e`'s contact at the relative pose `rel`, on its own (the
/// partial evaluations below): A's zone placed, its box, then [`contact`].
fn contact_alone(
    m: &Scene,
    zp: &ZonePairs,
    rel: &Relative,
    mem: &Memories,
    s: &Scratch,
    e: usize,
    bufs: &mut [Clipped; 2],
) -> Option<Loaded> {
    let el = &zp.elements[e];
    let poly = rel.place(&m.a.zones[el.a].corners);
    let geo = PairGeom {
        poly_a: &poly,
        box_a: bbox(&poly),
        box_b: s.boxes_b[el.b],
        edges_b: &s.edges_b[el.b],
    };
    contact(m, zp, e, geo, mem, rel, false, bufs)
}

/// The resultant contact force on A \[N\] in B's frame.
pub(crate) fn contact_force(
    m: &Scene,
    zp: &ZonePairs,
    rel: &Relative,
    mem: &Memories,
    s: &Scratch,
) -> Vec2 {
    let mut bufs = [Clipped::default(); 2];
    let mut f_a = Vec2::ZERO;
    for (e, el) in zp.elements.iter().enumerate() {
        if let Some(c) = contact_alone(m, zp, rel, mem, s, e, &mut bufs) {
            f_a = f_a + element_force(m, el, rel, &c).f;
        }
    }
    f_a
}

/// The sum of the elements' normal forces \[N\].
pub(crate) fn normal_sum(
    m: &Scene,
    zp: &ZonePairs,
    rel: &Relative,
    mem: &Memories,
    s: &Scratch,
) -> f64 {
    let mut bufs = [Clipped::default(); 2];
    (0..zp.elements.len())
        .filter_map(|e| contact_alone(m, zp, rel, mem, s, e, &mut bufs).map(|c| (e, c)))
        .map(|(e, c)| normal_force(&zp.elements[e], rel, &c).0)
        .sum()
}

/// Whether any of the elements `elements` carries a normal force.
pub(crate) fn any_loaded(
    m: &Scene,
    zp: &ZonePairs,
    rel: &Relative,
    mem: &Memories,
    s: &Scratch,
    elements: &[usize],
) -> bool {
    let mut bufs = [Clipped::default(); 2];
    elements.iter().any(|&e| {
        contact_alone(m, zp, rel, mem, s, e, &mut bufs)
            .is_some_and(|c| normal_force(&zp.elements[e], rel, &c).0 > 0.0)
    })
}

/// Element `e`'s two spring shares [m^2] and their rates [m^2/s] at `y`, as
/// the evaluation finds them (permanent sets and rate 0 when unloaded), at
/// the cost of that one element: the searches for a spring's peak need
/// nothing else.
pub(crate) fn element_shares(
    m: &Scene,
    zp: &ZonePairs,
    y: &[f64],
    mem: &Memories,
    s: &Scratch,
    e: usize,
) -> ([f64; 2], [f64; 2]) {
    let rel = Relative::at(y);
    match contact_alone(m, zp, &rel, mem, s, e, &mut [Clipped::default(); 2]) {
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
fn station_intrusion(m: &Scene, zp: &ZonePairs, p_j0: f64, p_j1: f64) -> f64 {
    let (wa, wb) = (m.b.zones[zp.j0].width_m, m.b.zones[zp.j1].width_m);
    (1.0 - zp.w1) * p_j0 / wa + zp.w1 * p_j1 / wb
}

/// B zone `j`'s deformation area [m^2] from that zone's elements only.
pub(crate) fn zone_area_b(
    m: &Scene,
    zp: &ZonePairs,
    rel: &Relative,
    mem: &Memories,
    s: &Scratch,
    j: usize,
) -> f64 {
    let mut area = 0.0;
    let mut bufs = [Clipped::default(); 2];
    for (e, el) in zp.elements.iter().enumerate() {
        if el.b != j {
            continue;
        }
        area += match contact_alone(m, zp, rel, mem, s, e, &mut bufs) {
            Some(c) => c.split.p_b,
            None => mem.springs[e][1].p_r,
        };
    }
    area
}

/// The intrusion at the occupant station [m] from the station's zones only.
pub(crate) fn station_intrusion_at(
    m: &Scene,
    zp: &ZonePairs,
    rel: &Relative,
    mem: &Memories,
    s: &Scratch,
) -> f64 {
    let p0 = zone_area_b(m, zp, rel, mem, s, zp.j0);
    let p1 = if zp.j1 == zp.j0 {
        p0
    } else {
        zone_area_b(m, zp, rel, mem, s, zp.j1)
    };
    station_intrusion(m, zp, p0, p1)
}

/// Record every loaded spring's current share as its largest deformation
/// (the memory grows, never shrinks); used to keep the real peaks while the
/// paper's global rule holds the springs on their loading curves.
pub(crate) fn commit(m: &Scene, zp: &ZonePairs, s: &Scratch, mem: &mut Memories) {
    for (e, el) in zp.elements.iter().enumerate() {
        let out = &s.el[e];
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
pub(crate) fn commit_peaks(m: &Scene, zp: &ZonePairs, s: &Scratch, mem: &mut Memories) {
    for (e, el) in zp.elements.iter().enumerate() {
        let out = &s.el[e];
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

/// The paper's rule at its instant: every loaded spring turns to restitution.
pub(crate) fn switch_to_restitution(m: &Scene, zp: &ZonePairs, s: &Scratch, mem: &mut Memories) {
    for (e, el) in zp.elements.iter().enumerate() {
        if s.el[e].spring > 0.0 {
            let [sa, sb] = s.el[e].share;
            mem.springs[e] = [
                m.a.zones[el.a].model.memory_at(sa),
                m.b.zones[el.b].model.memory_at(sb),
            ];
        }
    }
}

impl ContactModel for ZonePairs {
    type Memory = Memories;
    type Scratch = Scratch;

    fn memory(&self, _envelope_only: bool) -> Memories {
        // Under the paper's rule the springs are held on their loading
        // curves by the run (which commits only the peaks it tracks).
        Memories::new(self)
    }

    fn copy_memory(into: &mut Memories, from: &Memories) {
        into.copy_from(from);
    }

    fn scratch(&self, sc: &Scene) -> Scratch {
        Scratch::new(sc, self)
    }

    fn eval(
        &self,
        sc: &Scene,
        rel: &Relative,
        _y: &[f64],
        mem: &Memories,
        full: bool,
        out: &mut ContactOut,
        s: &mut Scratch,
        dy: &mut [f64],
    ) -> Resultant {
        eval(sc, self, rel, mem, full, out, s, dy)
    }

    fn loaded_units(s: &Scratch, into: &mut Vec<usize>) {
        into.extend((0..s.el.len()).filter(|&e| s.el[e].force > 0.0));
    }

    fn any_loaded(
        &self,
        sc: &Scene,
        rel: &Relative,
        mem: &Memories,
        s: &Scratch,
        units: &[usize],
    ) -> bool {
        any_loaded(sc, self, rel, mem, s, units)
    }

    fn contact_force(&self, sc: &Scene, rel: &Relative, mem: &Memories, s: &Scratch) -> Vec2 {
        contact_force(sc, self, rel, mem, s)
    }

    fn normal_sum(&self, sc: &Scene, rel: &Relative, mem: &Memories, s: &Scratch) -> f64 {
        normal_sum(sc, self, rel, mem, s)
    }

    fn zone_area_b(
        &self,
        sc: &Scene,
        rel: &Relative,
        mem: &Memories,
        s: &Scratch,
        j: usize,
    ) -> f64 {
        zone_area_b(sc, self, rel, mem, s, j)
    }

    fn station_intrusion(&self, sc: &Scene, rel: &Relative, mem: &Memories, s: &Scratch) -> f64 {
        station_intrusion_at(sc, self, rel, mem, s)
    }

    fn commit_step(&self, sc: &Scene, s: &Scratch, _y: &mut [f64], mem: &mut Memories) -> bool {
        // Committed at the shares, which keeps the forces.
        commit_peaks(sc, self, s, mem);
        false
    }

    fn track_peaks(&self, sc: &Scene, s: &Scratch, peak: &mut Memories, mem: &mut Memories) {
        commit(sc, self, s, peak);
        mem.hints.copy_from_slice(&peak.hints);
    }

    fn switch_to_restitution(&self, sc: &Scene, s: &Scratch, _y: &mut [f64], mem: &mut Memories) {
        switch_to_restitution(sc, self, s, mem)
    }

    fn elements(s: &Scratch) -> &[ElementOut] {
        &s.el
    }

    fn springs<'a>(&'a self, mem: &'a Memories, s: &'a Scratch) -> Option<Springs<'a>> {
        Some(Springs { zp: self, mem, s })
    }
}
