//! One collision end to end: an adaptive Dormand-Prince 5(4) integrator with
//! dense output (Hairer's `dopri5` continuous extension), events located
//! inside the step, the uniform output grid and the scalar results.

use crate::dynamics::{self, BodyState, Derived, Memories, idx};
use crate::error::SimError;
use crate::model::Model;
use crate::spec::RestitutionRule;
use broadside_zones::Hysteresis;
use serde::Serialize;

/// Per zone of car B: what the run did to it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ZoneMetrics {
    pub zone: String,
    /// Largest intrusion depth c = p / w [m] and when [s].
    pub peak_intrusion_m: f64,
    pub peak_time_s: f64,
    /// Intrusion left at the end of the run (permanent set) [m].
    pub residual_intrusion_m: f64,
    /// Work absorbed by the zone's springs [J].
    pub energy_j: f64,
    /// Time after first contact at which the intrusion reached the threshold [s].
    pub time_to_200mm_s: Option<f64>,
    /// The crush reached the zone's depth: the overlap stopped growing there.
    pub depth_reached: bool,
}

/// The energy ledger [J]: kinetic energy lost = zone work + contact damping +
/// friction + tyres + seat dampers + seat springs' stored energy + door
/// contact work - door work on the occupant (MODEL.md section 6).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnergyLedger {
    pub kinetic_energy_lost_j: f64,
    pub zone_work_j: f64,
    pub contact_damping_work_j: f64,
    pub friction_work_j: f64,
    pub tyre_work_j: f64,
    pub seat_damper_work_j: f64,
    pub seat_spring_energy_j: f64,
    /// Work of the door-to-hip contact force over the contact's compression rate.
    pub door_contact_work_j: f64,
    /// Work the intruding door does on the occupant (the door is driven by the
    /// zones, not a degree of freedom, so it feeds energy in).
    pub door_work_on_occupant_j: f64,
    /// Kinetic energy lost minus the sum of the terms.
    pub imbalance_j: f64,
}

/// Scalar results of a run. Times are simulation times [s] unless named "time to".
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// Closing speed of door and hip when the gap closes [m/s]; None: no hip impact.
    pub hip_impact_velocity_mps: Option<f64>,
    pub hip_impact_time_s: Option<f64>,
    /// Door intrusion rate and dummy speed toward the door at the hip impact [m/s].
    pub hip_impact_v_def_mps: Option<f64>,
    pub hip_impact_v_dum_mps: Option<f64>,
    /// Time after first contact at which the intrusion at the occupant station
    /// reached the threshold (0.2 m) [s].
    pub time_to_200mm_s: Option<f64>,
    /// Same for the most deformed zone (the earliest of the zones) [s].
    pub max_zone_time_to_200mm_s: Option<f64>,
    pub contact_start_s: Option<f64>,
    pub contact_end_s: Option<f64>,
    pub contact_duration_s: Option<f64>,
    /// Change of COG speed over the contact (to its end, or the run's end) [m/s].
    pub delta_v_a_mps: f64,
    pub delta_v_b_mps: f64,
    /// Largest resultant contact force [N] and when [s].
    pub peak_contact_force_n: f64,
    pub peak_contact_force_time_s: f64,
    /// Work absorbed by all zones, springs and contact dampers [J].
    pub energy_absorbed_j: f64,
    pub kinetic_energy_lost_j: f64,
    pub energy: EnergyLedger,
    pub zones: Vec<ZoneMetrics>,
    /// Work absorbed by each zone of car A [J].
    pub a_zone_energy_j: Vec<f64>,
    /// End of compression: the minimum of the COG distance [s], and B's contour then [m].
    pub end_of_compression_s: Option<f64>,
    pub contour_end_of_compression_m: Vec<f64>,
    /// B's contour at 0.02, 0.04, 0.06, 0.08 s after first contact [m].
    pub contour_times_s: Vec<f64>,
    pub contours_m: Vec<Vec<f64>>,
    /// Peak intrusion at the occupant station [m].
    pub peak_station_intrusion_m: f64,
    pub warnings: Vec<String>,
    /// Full evaluations of the derivative.
    pub rhs_evaluations: u64,
    /// Evaluations of a part of the forces in the event and peak searches
    /// (one element, one zone, the station, the contact force alone), each
    /// far cheaper than a full one; not in `rhs_evaluations`.
    pub partial_evaluations: u64,
    pub steps: u64,
    pub rejected_steps: u64,
}

/// One car at one output time: COG position [m], yaw [rad], COG velocity
/// [m/s], yaw rate [rad/s], accelerations [m/s^2], [rad/s^2], dummy position
/// [m] and velocity [m/s] (global frame).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct CarSample {
    pub x: f64,
    pub y: f64,
    pub yaw: f64,
    pub vx: f64,
    pub vy: f64,
    pub yaw_rate: f64,
    pub ax: f64,
    pub ay: f64,
    pub yaw_acc: f64,
    pub dummy_x: f64,
    pub dummy_y: f64,
    pub dummy_vx: f64,
    pub dummy_vy: f64,
}

/// One row of the time history on the uniform output grid.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Sample {
    pub t: f64,
    pub car: [CarSample; 2],
    /// Per zone of B: area [m^2], intrusion [m], intrusion rate [m/s], normal force [N].
    pub b_area: Vec<f64>,
    pub b_intrusion: Vec<f64>,
    pub b_rate: Vec<f64>,
    pub b_force: Vec<f64>,
    /// Per zone of A: area [m^2].
    pub a_area: Vec<f64>,
    /// Magnitude of the resultant contact force [N].
    pub contact_force: f64,
    /// Occupant: intrusion at the station [m], its rate v_def [m/s], the
    /// dummy's speed toward the door v_dum [m/s], the gap [m], door force [N].
    pub delta: f64,
    pub v_def: f64,
    pub v_dum: f64,
    pub gap: f64,
    pub door_force: f64,
}

/// What a run produces.
#[derive(Clone, Debug)]
pub struct RunOutput {
    pub metrics: Metrics,
    /// Empty unless asked for.
    pub history: Vec<Sample>,
}

/// Options of one run.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Record the time history on the uniform grid (single runs; a study leaves it off).
    pub history: bool,
}

// Dormand-Prince 5(4) tableau (nodes 0, 1/5, 3/10, 4/5, 8/9, 1, 1; the system is autonomous).
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// The largest value of a quantity known only at points (the contact
/// force): the step ends flag a local maximum that may beat the best so far,
/// and [`brent_max`] then finds it on the dense output of the two steps
/// around it, so that the peak does not depend on where the steps end.
#[derive(Clone, Copy, Debug)]
struct Peak {
    last: [(f64, f64); 3],
    n: usize,
    best: (f64, f64),
}

impl Peak {
    fn new(t: f64, v: f64) -> Self {
        Peak {
            last: [(t, v); 3],
            n: 1,
            best: (t, v),
        }
    }
    /// Adds a step-end sample; returns the last three samples when the
    /// middle one is a local maximum at least as high as the best so far
    /// (the real peak lies between the outer two).
    fn push(&mut self, t: f64, v: f64) -> Option<[(f64, f64); 3]> {
        self.last = [self.last[1], self.last[2], (t, v)];
        self.n += 1;
        let before = self.best.1;
        if v > self.best.1 {
            self.best = (t, v);
        }
        let [(t0, v0), (t1, v1), (t2, v2)] = self.last;
        (self.n >= 3 && v1 >= v0 && v1 >= v2 && v1 >= before && t1 > t0 && t2 > t1)
            .then_some(self.last)
    }
    fn offer(&mut self, t: f64, v: f64) {
        if v > self.best.1 {
            self.best = (t, v);
        }
    }
}

/// Brent's maximisation of `f` on `[a, b]` from the point `x` inside, to
/// `tol` [s] in the abscissa: golden sections with parabolic steps. The
/// values at the three points are known (`fa`, `fx`, `fb`), so the first
/// step is the parabola through them.
fn brent_max(
    mut f: impl FnMut(f64) -> f64,
    [(a, fa), (x, fx), (b, fb)]: [(f64, f64); 3],
    tol: f64,
) -> (f64, f64) {
    const C: f64 = 0.381_966_011_250_105_1;
    let (mut a, mut b) = (a, b);
    let (mut x, mut w, mut v) = (x, a, b);
    // Minimise g = -f.
    let (mut gx, mut gw, mut gv) = (-fx, -fa, -fb);
    let (mut d, mut e): (f64, f64) = (0.0, b - a);
    for _ in 0..60 {
        let xm = 0.5 * (a + b);
        let tol1 = tol + 1e-12 * x.abs();
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            let r = (x - w) * (gx - gv);
            let mut q = (x - v) * (gx - gw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let e_old = e;
            e = d;
            if p.abs() < (0.5 * q * e_old).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = if xm >= x { tol1 } else { -tol1 };
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= xm { a - x } else { b - x };
            d = C * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + if d > 0.0 { tol1 } else { -tol1 }
        };
        let gu = -f(u);
        if gu <= gx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, gv, w, gw, x, gx) = (w, gw, x, gx, u, gu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if gu <= gw || w == x {
                (v, gv, w, gw) = (w, gw, u, gu);
            } else if gu <= gv || v == x || v == w {
                (v, gv) = (u, gu);
            }
        }
    }
    (x, -gx)
}

/// The largest value of a quantity whose rate is known at the step ends:
/// where the rate turns from positive to negative inside a step, the peak is
/// the maximum of the cubic Hermite interpolant of the two ends (fourth-order
/// accurate in the step, so the peak hardly depends on where the steps end).
#[derive(Clone, Copy, Debug)]
struct RatePeak {
    last: (f64, f64, f64),
    best: (f64, f64),
}

impl RatePeak {
    fn new(t: f64, v: f64, rate: f64) -> Self {
        RatePeak {
            last: (t, v, rate),
            best: (t, v),
        }
    }
    fn push(&mut self, t: f64, v: f64, rate: f64) {
        let (t0, v0, r0) = self.last;
        self.last = (t, v, rate);
        if v > self.best.1 {
            self.best = (t, v);
        }
        let h = t - t0;
        if !(r0 > 0.0 && rate <= 0.0 && h > 0.0) {
            return;
        }
        let Some((s, vs)) = hermite_peak(v0, r0, v, rate, h) else {
            return;
        };
        if vs > self.best.1 {
            self.best = (t0 + s * h, vs);
        }
    }
}

/// The previous accepted step, kept so that a peak straddling two steps can
/// be searched on both: its dense output, start, step size (the dense
/// output's parameter), and the memory and door state it was taken with.
struct PrevStep {
    r: [Vec<f64>; 5],
    t0: f64,
    h: f64,
    mem: Memories,
    door: bool,
}

/// The reusable buffers of one run (a per-thread workspace).
struct Work {
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    /// A weighted sum of the stages.
    acc: Vec<f64>,
    y1: Vec<f64>,
    /// Dense-output coefficients of the last accepted step.
    r: [Vec<f64>; 5],
    dyi: Vec<f64>,
    d: Derived,
    probe: Probe,
    /// Spring-peak candidates of a step: secant estimate [s], element, spring.
    cands: Vec<(f64, usize, usize)>,
    /// Elements whose contact may start or end inside a step.
    cands_loaded: Vec<usize>,
    evals: u64,
}

/// Evaluates the dense output of the last step, and the derived quantities there.
struct Probe {
    y: Vec<f64>,
    dy: Vec<f64>,
    d: Derived,
    evals: u64,
    /// Partial evaluations (one element, one zone, the station, the contact
    /// force), not in `evals`.
    element_evals: u64,
}

impl Probe {
    #[allow(clippy::too_many_arguments)]
    fn at(
        &mut self,
        m: &Model,
        r: &[Vec<f64>; 5],
        t0: f64,
        h: f64,
        mem: &Memories,
        door: bool,
        t: f64,
    ) -> &Derived {
        dense(r, (t - t0) / h, &mut self.y);
        dynamics::eval(m, &self.y, mem, door, &mut self.d, &mut self.dy);
        self.evals += 1;
        &self.d
    }
}

impl Probe {
    /// A partial evaluation `f(y, d)` on the dense output at `t`, `y`
    /// holding the mechanical states (all the contact reads) and `d` B's zone
    /// boxes.
    fn partial<T>(
        &mut self,
        r: &[Vec<f64>; 5],
        t0: f64,
        h: f64,
        t: f64,
        f: impl FnOnce(&[f64], &Derived) -> T,
    ) -> T {
        dense(r, (t - t0) / h, &mut self.y[..idx::DYN]);
        self.element_evals += 1;
        f(&self.y, &self.d)
    }
}

impl Work {
    fn new(m: &Model) -> Self {
        let n = dynamics::state_len(m);
        let v = || vec![0.0; n];
        Work {
            k: [v(), v(), v(), v(), v(), v(), v()],
            tmp: v(),
            acc: v(),
            y1: v(),
            r: [v(), v(), v(), v(), v()],
            dyi: v(),
            d: Derived::new(m),
            probe: Probe {
                y: v(),
                dy: v(),
                d: Derived::new(m),
                evals: 0,
                element_evals: 0,
            },
            cands: Vec::new(),
            cands_loaded: Vec::new(),
            evals: 0,
        }
    }
}

/// `acc = sum_j c_j k_j` over the given coefficients, summed in order of j.
fn combine(acc: &mut [f64], c: &[f64], k: &[Vec<f64>; 7]) {
    acc.fill(0.0);
    for (cj, kj) in c.iter().zip(k) {
        for (a, v) in acc.iter_mut().zip(kj) {
            *a += cj * v;
        }
    }
}

/// Interpolate the last accepted step at fraction `th` into `out`.
fn dense(r: &[Vec<f64>; 5], th: f64, out: &mut [f64]) {
    let th1 = 1.0 - th;
    for i in 0..out.len() {
        out[i] = r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])));
    }
}

/// Root tolerance of the events [s] (0.1 ns: a spring's share is flat at its
/// peak, and a cut 1e-10 s off commits it off by `share'' dt^2 / 2`, ~1e-18 m^2).
const ROOT_TOL_S: f64 = 1e-10;

/// Root of `f` between t0 (f0) and t1 (f1) of opposite signs, to [`ROOT_TOL_S`],
/// by Brent's method (secant and inverse quadratic steps, bisection when
/// they stall, and never a step below the tolerance, so a good estimate is
/// bracketed tightly at once). `guess` (NaN for none) is tried first. The
/// time returned lies on t1's side of the crossing (or on it): an action
/// taken at the event (the door engaging) finds the crossing already made,
/// and no discontinuity is left inside the next step.
fn root(mut f: impl FnMut(f64) -> f64, t0: f64, f0: f64, t1: f64, f1: f64, guess: f64) -> f64 {
    let tol = ROOT_TOL_S;
    let end_positive = f1 > 0.0;
    let (mut a, mut fa, mut b, mut fb) = (t0, f0, t1, f1);
    if guess > t0.min(t1) && guess < t0.max(t1) {
        let fg = f(guess);
        if fg == 0.0 {
            return guess;
        }
        if (fg > 0.0) == end_positive {
            (b, fb) = (guess, fg);
        } else {
            (a, fa) = (guess, fg);
        }
    }
    let (mut c, mut fc) = (b, fb);
    let (mut d, mut e) = (b - a, b - a);
    for _ in 0..100 {
        if (fb > 0.0) == (fc > 0.0) {
            (c, fc) = (a, fa);
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            (a, fa) = (b, fb);
            (b, fb) = (c, fc);
            (c, fc) = (a, fa);
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            break;
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            if 2.0 * p < (3.0 * xm * q - (tol1 * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        (a, fa) = (b, fb);
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b);
    }
    // b and c bracket the crossing (or b is on it): the one with the end's sign.
    if fb == 0.0 || (fb > 0.0) == end_positive {
        b
    } else {
        c
    }
}

/// The peak of the cubic Hermite interpolant of a quantity with values `v0`,
/// `v1` and rates `r0 > 0 >= r1` at the ends of a step of length `h`: the
/// fraction of the step where it lies and the value there.
fn hermite_peak(v0: f64, r0: f64, v1: f64, r1: f64, h: f64) -> Option<(f64, f64)> {
    // p'(s) = a s^2 + b s + c on s in [0, 1], p'(0) > 0 >= p'(1).
    let (d0, d1) = (h * r0, h * r1);
    let a = 6.0 * (v0 - v1) + 3.0 * (d0 + d1);
    let b = 6.0 * (v1 - v0) - 4.0 * d0 - 2.0 * d1;
    let c = d0;
    let s = if a.abs() < 1e-14 * (b.abs() + c.abs()) {
        -c / b
    } else {
        // With p'(0) > 0 >= p'(1) exactly one root lies in (0, 1].
        let disc = (b * b - 4.0 * a * c).max(0.0);
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        let (s1, s2) = (q / a, if q != 0.0 { c / q } else { f64::NAN });
        if (0.0..=1.0).contains(&s1) { s1 } else { s2 }
    };
    if !(0.0..=1.0).contains(&s) {
        return None;
    }
    let (s2, s3) = (s * s, s * s * s);
    let v = (2.0 * s3 - 3.0 * s2 + 1.0) * v0
        + (s3 - 2.0 * s2 + s) * d0
        + (-2.0 * s3 + 3.0 * s2) * v1
        + (s3 - s2) * d1;
    Some((s, v))
}

/// The first time in `(t0, t1]` at which one of the elements `cands` carries
/// load (`starts`) or all of them are free (`!starts`), on the dense output
/// of the step `(r, t0, h)` (by bisection, [`first_true`]).
fn contact_switch(
    m: &Model,
    probe: &mut Probe,
    (r, t0, h): (&[Vec<f64>; 5], f64, f64),
    t1: f64,
    mem: &Memories,
    cands: &[usize],
    starts: bool,
) -> f64 {
    first_true(
        |tt| {
            probe.partial(r, t0, h, tt, |y, d| {
                dynamics::any_loaded(m, y, mem, d, cands)
            }) == starts
        },
        t0,
        t1,
    )
}

/// First time in (t0, t1] at which `pred` turns true, by bisection to 1e-7 s (pred(t0) false, pred(t1) true).
fn first_true(mut pred: impl FnMut(f64) -> bool, mut t0: f64, mut t1: f64) -> f64 {
    // 0.1 us: far finer than any reported time needs, a dozen evaluations.
    while t1 - t0 > 1e-7 {
        let t = 0.5 * (t0 + t1);
        if pred(t) {
            t1 = t;
        } else {
            t0 = t;
        }
    }
    t1
}

fn com_closing(y: &[f64]) -> f64 {
    let a = BodyState::read(y, 0);
    let b = BodyState::read(y, 1);
    (a.pos - b.pos).dot(a.vel - b.vel)
}

fn sample(m: &Model, t: f64, y: &[f64], d: &Derived) -> Sample {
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
    let w: Vec<f64> = m.b.zones.iter().map(|z| z.width_m).collect();
    Sample {
        t,
        car,
        b_area: d.zone_p_b.clone(),
        b_intrusion: d.zone_p_b.iter().zip(&w).map(|(p, w)| p / w).collect(),
        b_rate: d.zone_rate_b.iter().zip(&w).map(|(p, w)| p / w).collect(),
        b_force: d.zone_force_b.clone(),
        a_area: d.zone_p_a.clone(),
        contact_force: d.contact_force.norm(),
        delta: d.delta,
        v_def: d.delta_dot,
        v_dum: d.s_dot,
        gap: d.gap,
        door_force: d.door_force,
    }
}

fn contour(m: &Model, d: &Derived) -> Vec<f64> {
    d.zone_p_b
        .iter()
        .zip(&m.b.zones)
        .map(|(p, z)| p / z.width_m)
        .collect()
}

fn speed(y: &[f64], k: usize) -> (f64, f64) {
    let o = k * idx::PER_CAR;
    (y[o + idx::VX], y[o + idx::VY])
}

/// Simulate one collision.
pub fn simulate(m: &Model, opts: RunOptions) -> Result<RunOutput, SimError> {
    let n = dynamics::state_len(m);
    let nb = m.b.zones.len();
    let sol = &m.solver;
    let t_end = sol.duration;
    let thr = m.station.threshold;
    let global_rule = m.rule == RestitutionRule::GlobalMinDistance;
    let mut w = Work::new(m);
    let mut mem = Memories::new(m);
    // Under the paper's rule the springs follow the loading curve until the
    // common switch; `peak` keeps their real largest deformation meanwhile.
    let mut peak = Memories::new(m);
    let mut switched = !global_rule;
    let mut door = false;

    let mut y = dynamics::initial_state(m);
    let y0 = y.clone();
    let ke0 = dynamics::kinetic_energy(m, &y);
    let v0 = [speed(&y, 0), speed(&y, 1)];
    let mut f0 = vec![0.0; n];
    dynamics::eval(m, &y, &mem, door, &mut w.d, &mut f0);
    w.evals += 1;

    let mut history = Vec::new();
    let mut next_out = 0.0;
    if opts.history {
        history.push(sample(m, 0.0, &y, &w.d));
        next_out = sol.output_step;
    }

    let mut metrics = Metrics {
        hip_impact_velocity_mps: None,
        hip_impact_time_s: None,
        hip_impact_v_def_mps: None,
        hip_impact_v_dum_mps: None,
        time_to_200mm_s: None,
        max_zone_time_to_200mm_s: None,
        contact_start_s: if w.d.normal_sum > 0.0 {
            Some(0.0)
        } else {
            None
        },
        contact_end_s: None,
        contact_duration_s: None,
        delta_v_a_mps: 0.0,
        delta_v_b_mps: 0.0,
        peak_contact_force_n: w.d.contact_force.norm(),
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
        warnings: Vec::new(),
        rhs_evaluations: 0,
        partial_evaluations: 0,
        steps: 0,
        rejected_steps: 0,
    };
    let mut a_depth_warned = vec![false; m.a.zones.len()];
    let contour_offsets = [0.02, 0.04, 0.06, 0.08];
    let mut next_contour = 0usize;
    let mut v_at_end: Option<[(f64, f64); 2]> = None;
    let mut secondary = false;
    let mut max_total_b = (0.0, 0.0, Vec::new());

    let mut t = 0.0;
    let mut h = (1e-4f64).min(sol.max_step);
    let mut reject_streak = 0u32;
    let mut last_rejected = false;
    // Previous accepted error, for the PI step-size controller (Hairer's dopri5: beta = 0.04).
    let mut err_prev: f64 = 1e-4;
    // Previous step-end values of the monitored quantities.
    let mut prev_gap = w.d.gap;
    let mut prev_delta = w.d.delta;
    let mut prev_zone_c = contour(m, &w.d);
    let mut prev_normal = w.d.normal_sum;
    let mut prev_closing = com_closing(&y);
    // Step-start shares and share rates of every spring, to find a spring
    // that reached its peak inside a step.
    let mut prev_el = w.d.el.clone();
    let mut peak_force = Peak::new(0.0, w.d.contact_force.norm());
    let mut prev = PrevStep {
        r: w.r.clone(),
        t0: 0.0,
        h: 0.0,
        mem: mem.clone(),
        door,
    };
    let mut peak_station = RatePeak::new(0.0, w.d.delta, w.d.delta_dot);
    let mut peak_zone: Vec<RatePeak> = (0..nb)
        .map(|j| {
            let wj = m.b.zones[j].width_m;
            RatePeak::new(0.0, prev_zone_c[j], w.d.zone_rate_b[j] / wj)
        })
        .collect();

    let mut t_stop = t_end;
    while t < t_stop * (1.0 - 1e-12) {
        if metrics.steps + metrics.rejected_steps >= sol.max_steps {
            return Err(SimError::TooManySteps {
                t_s: t,
                max_steps: sol.max_steps,
            });
        }
        // The step limit guards the contact's kinks and events; once the
        // first contact phase is over and nothing carries load, the parted
        // limit holds (a new contact brings the first back at its step end).
        let h_max = if metrics.contact_end_s.is_some() && prev_normal <= 0.0 {
            sol.max_step_parted
        } else {
            sol.max_step
        };
        h = h.min(h_max).min(t_stop - t);
        if h < 1e-12 * t.max(1e-3) || h < 1e-13 {
            return Err(SimError::StepSizeTooSmall { t_s: t, h_s: h });
        }
        // Stages.
        w.k[0].copy_from_slice(&f0);
        for s in 1..7 {
            // Column by column (the same sums in the same order as per
            // state, but vectorised): tmp = y + h sum_j a_sj k_j.
            combine(&mut w.acc, &A[s][..s], &w.k);
            for ((t, yi), acc) in w.tmp.iter_mut().zip(&y).zip(&w.acc) {
                *t = yi + h * acc;
            }
            let (head, tail) = w.k.split_at_mut(s);
            let _ = head;
            // The last stage is the step end, whose depth flags are read.
            w.d.want_depth = s == 6;
            dynamics::eval(m, &w.tmp, &mem, door, &mut w.d, &mut tail[0]);
            w.evals += 1;
            if s == 6 {
                w.y1.copy_from_slice(&w.tmp);
            }
        }
        // Error of the mechanical states.
        let mut err = 0.0;
        combine(&mut w.acc, &E, &w.k);
        for i in 0..idx::DYN {
            let sc = sol.atol + sol.rtol * y[i].abs().max(w.y1[i].abs());
            let r = h * w.acc[i] / sc;
            err += r * r;
        }
        let err = (err / idx::DYN as f64).sqrt();
        if !err.is_finite()
            || w.k
                .iter()
                .any(|k| k[..idx::DYN].iter().any(|v| !v.is_finite()))
        {
            if h < 1e-9 {
                return Err(SimError::NonFinite {
                    t_s: t,
                    what: "force or acceleration",
                });
            }
            h *= 0.1;
            metrics.rejected_steps += 1;
            continue;
        }
        if err > 1.0 {
            metrics.rejected_steps += 1;
            reject_streak += 1;
            last_rejected = true;
            let fac = (0.9 * err.powf(-0.2)).clamp(0.1, 1.0);
            h *= if reject_streak > 3 { 0.1 } else { fac };
            continue;
        }
        reject_streak = 0;
        metrics.steps += 1;
        // Dense output of the accepted step.
        combine(&mut w.acc, &D, &w.k);
        for i in 0..n {
            let dy = w.y1[i] - y[i];
            let bspl = h * w.k[0][i] - dy;
            w.r[0][i] = y[i];
            w.r[1][i] = dy;
            w.r[2][i] = bspl;
            w.r[3][i] = dy - h * w.k[6][i] - bspl;
            w.r[4][i] = h * w.acc[i];
        }
        let t0 = t;
        let mut t1 = t + h;
        // w.d holds the derived quantities at y1 (last stage is at t + h, y1).
        // Events that change the dynamics cut the step.
        let mut cut: Option<(f64, u8)> = None;
        {
            let Work {
                r, probe, d, y1, ..
            } = &mut w;
            if !door && prev_gap > 0.0 && d.gap <= 0.0 {
                let tc = root(
                    |tt| {
                        probe
                            .partial(r, t0, h, tt, |y, d| dynamics::station_gap(m, y, &mem, d))
                            .1
                    },
                    t0,
                    prev_gap,
                    t1,
                    d.gap,
                    f64::NAN,
                );
                cut = Some((tc, 0));
            }
            let closing1 = com_closing(y1);
            if metrics.end_of_compression_s.is_none() && prev_closing < 0.0 && closing1 >= 0.0 {
                let tc = root(
                    |tt| {
                        dense(r, (tt - t0) / h, &mut probe.y);
                        com_closing(&probe.y)
                    },
                    t0,
                    prev_closing,
                    t1,
                    closing1,
                    f64::NAN,
                );
                if cut.is_none_or(|(c, _)| tc < c) {
                    cut = Some((tc, 1));
                }
            }
        }
        // A spring that was loading on its envelope at the step start and
        // whose share shrinks at its end passed its peak inside the step,
        // where the step still used the loading curve: cut the step at the
        // peak (where the share's rate vanishes) so that the memory is
        // committed there and unloading starts on the right branch. Both
        // springs of an element follow the element's area rate, so one
        // spring per element stands for both. The candidates are tried in
        // the order of their secant estimates; a candidate already past its
        // peak at the cut found so far moves the cut before it.
        if switched {
            let Work {
                r, probe, d, cands, ..
            } = &mut w;
            let t_limit = cut.map_or(t1, |(c, _)| c);
            cands.clear();
            for e in 0..m.elements.len() {
                for s in 0..2 {
                    let (r0, r1) = (prev_el[e].share_rate[s], d.el[e].share_rate[s]);
                    let started_loading =
                        r0 > 0.0 && prev_el[e].share[s] >= mem.springs[e][s].p_k * (1.0 - 1e-12);
                    if started_loading && r1 < 0.0 {
                        cands.push((t0 + (t1 - t0) * r0 / (r0 - r1), e, s));
                        break;
                    }
                }
            }
            cands.sort_by(|x, y| x.0.total_cmp(&y.0));
            let mut first: Option<f64> = None;
            let mut end = (t1, None::<usize>);
            // (element, spring, share and rate at the bracket's end)
            let mut next = cands
                .first()
                .map(|c| (c.1, c.2, d.el[c.1].share[c.2], d.el[c.1].share_rate[c.2]));
            // Each pass moves the cut earlier; the count bounds the passes.
            let mut passes = cands.len();
            while let Some((e, s, v_end, f_end)) = next.take() {
                let (v0, r0) = (prev_el[e].share[s], prev_el[e].share_rate[s]);
                // The Hermite cubic's peak is a first guess good to O(h^3).
                let guess = hermite_peak(v0, r0, v_end, f_end, end.0 - t0)
                    .map_or(f64::NAN, |(th, _)| t0 + th * (end.0 - t0));
                let tc = root(
                    |tt| {
                        probe
                            .partial(r, t0, h, tt, |y, d| {
                                dynamics::element_shares(m, y, &mem, d, e)
                            })
                            .1[s]
                    },
                    t0,
                    r0,
                    end.0,
                    f_end,
                    guess,
                );
                first = Some(tc);
                end = (tc, Some(e));
                // Is another candidate already past its peak at tc?
                passes -= 1;
                if passes > 0 {
                    next = cands.iter().filter(|c| Some(c.1) != end.1).find_map(|c| {
                        let (share, rate) = probe.partial(r, t0, h, tc, |y, d| {
                            dynamics::element_shares(m, y, &mem, d, c.1)
                        });
                        (rate[c.2] < 0.0).then_some((c.1, c.2, share[c.2], rate[c.2]))
                    });
                }
            }
            if let Some(tc) = first.filter(|&tc| tc < t_limit) {
                cut = Some((tc, 2));
            }
        }
        if let Some((tc, _)) = cut {
            t1 = tc.max(t0 + 1e-12);
            let th = (t1 - t0) / h;
            dense(&w.r, th, &mut w.y1);
            w.d.want_depth = true;
            dynamics::eval(m, &w.y1, &mem, door, &mut w.d, &mut w.dyi);
            w.evals += 1;
        }
        // Monitors that do not change the dynamics.
        {
            let Work {
                r,
                probe,
                d,
                y1,
                cands_loaded,
                ..
            } = &mut w;
            let start = metrics.contact_start_s;
            if start.is_none() && d.normal_sum > 0.0 {
                // The first element to touch is one of those loaded at the step end.
                cands_loaded.clear();
                cands_loaded.extend((0..m.elements.len()).filter(|&e| d.el[e].force > 0.0));
                let tc = contact_switch(m, probe, (r, t0, h), t1, &mem, cands_loaded, true);
                metrics.contact_start_s = Some(tc);
            }
            let t_first = metrics.contact_start_s.unwrap_or(0.0);
            if prev_delta < thr && d.delta >= thr && metrics.time_to_200mm_s.is_none() {
                let tc = root(
                    |tt| {
                        probe
                            .partial(r, t0, h, tt, |y, d| dynamics::station_gap(m, y, &mem, d))
                            .0
                            - thr
                    },
                    t0,
                    prev_delta - thr,
                    t1,
                    d.delta - thr,
                    f64::NAN,
                );
                metrics.time_to_200mm_s = Some(tc - t_first);
            }
            for j in 0..nb {
                let wj = m.b.zones[j].width_m;
                let c1 = d.zone_p_b[j] / wj;
                if prev_zone_c[j] < thr && c1 >= thr && metrics.zones[j].time_to_200mm_s.is_none() {
                    let tc = root(
                        |tt| {
                            probe.partial(r, t0, h, tt, |y, d| {
                                dynamics::zone_area_b(m, y, &mem, d, j)
                            }) / wj
                                - thr
                        },
                        t0,
                        prev_zone_c[j] - thr,
                        t1,
                        c1 - thr,
                        f64::NAN,
                    );
                    metrics.zones[j].time_to_200mm_s = Some(tc - t_first);
                }
            }
            if metrics.contact_start_s.is_some()
                && metrics.contact_end_s.is_none()
                && prev_normal > 0.0
                && d.normal_sum <= 0.0
            {
                // The end of the (first) contact phase: delta-V and duration
                // refer to it. The contact ends when the elements loaded at
                // the step start are all unloaded.
                cands_loaded.clear();
                cands_loaded.extend((0..m.elements.len()).filter(|&e| prev_el[e].force > 0.0));
                let tc = contact_switch(m, probe, (r, t0, h), t1, &mem, cands_loaded, false);
                metrics.contact_end_s = Some(tc);
                dense(r, (tc - t0) / h, &mut probe.y);
                v_at_end = Some([speed(&probe.y, 0), speed(&probe.y, 1)]);
            }
            if metrics.contact_end_s.is_some() && !secondary && d.normal_sum > 0.0 {
                secondary = true;
                cands_loaded.clear();
                cands_loaded.extend((0..m.elements.len()).filter(|&e| d.el[e].force > 0.0));
                let tc = contact_switch(m, probe, (r, t0, h), t1, &mem, cands_loaded, true);
                metrics.warnings.push(format!(
                    "secondary contact: the cars touch again at {tc:.4} s, after the first contact phase ended; delta-V and the contact duration describe the first phase, the peaks the whole run"
                ));
            }
            if let Some(ts) = metrics.contact_start_s {
                while next_contour < contour_offsets.len()
                    && ts + contour_offsets[next_contour] <= t1
                {
                    let tc = ts + contour_offsets[next_contour];
                    if tc >= t0 {
                        let dp = probe.at(m, r, t0, h, &mem, door, tc);
                        metrics.contour_times_s.push(contour_offsets[next_contour]);
                        metrics.contours_m.push(contour(m, dp));
                    }
                    next_contour += 1;
                }
            }
            if opts.history {
                while next_out <= t1 * (1.0 + 1e-12) && next_out <= t_end * (1.0 + 1e-12) {
                    if (next_out - t1).abs() <= 1e-12 {
                        history.push(sample(m, t1, y1, d));
                    } else {
                        probe.at(m, r, t0, h, &mem, door, next_out);
                        history.push(sample(m, next_out, &probe.y, &probe.d));
                    }
                    next_out = (history.len() as f64) * sol.output_step;
                }
            }
        }
        // Peaks and flags at the step end.
        let d = &w.d;
        if let Some(three) = peak_force.push(t1, d.contact_force.norm()) {
            // The first two samples span the previous step, the last two this one.
            let (r, probe) = (&w.r, &mut w.probe);
            let (ts, vs) = brent_max(
                |tt| {
                    let (r, t0, h, mem) = if tt <= t0 {
                        (&prev.r, prev.t0, prev.h, &prev.mem)
                    } else {
                        (&*r, t0, h, &mem)
                    };
                    probe.partial(r, t0, h, tt, |y, d| {
                        dynamics::contact_force(m, y, mem, d).norm()
                    })
                },
                three,
                1e-7,
            );
            peak_force.offer(ts, vs);
        }
        peak_station.push(t1, d.delta, d.delta_dot);
        let mut total_b = 0.0;
        for j in 0..nb {
            let c = d.zone_p_b[j] / m.b.zones[j].width_m;
            total_b += d.zone_p_b[j];
            peak_zone[j].push(t1, c, d.zone_rate_b[j] / m.b.zones[j].width_m);
            prev_zone_c[j] = c;
        }
        if total_b > max_total_b.0 {
            max_total_b = (total_b, t1, contour(m, d));
        }
        for (e, el) in m.elements.iter().enumerate() {
            let [ha, hb] = d.el[e].depth;
            if ha && !a_depth_warned[el.a] {
                a_depth_warned[el.a] = true;
                metrics.warnings.push(format!(
                    "zone depth reached: car A zone {} ({}) at {t1:.4} s; the overlap stops growing there",
                    el.a + 1,
                    m.a.zones[el.a].name
                ));
            }
            if hb && !metrics.zones[el.b].depth_reached {
                metrics.zones[el.b].depth_reached = true;
                metrics.warnings.push(format!(
                    "zone depth reached: car B zone {} ({}) at {t1:.4} s; the overlap stops growing there",
                    el.b + 1,
                    m.b.zones[el.b].name
                ));
            }
        }
        // This step becomes the previous one (before its memory is committed).
        prev.mem.springs.copy_from_slice(&mem.springs);
        prev.mem.hints.copy_from_slice(&mem.hints);
        prev.door = door;
        prev.t0 = t0;
        prev.h = h;
        std::mem::swap(&mut prev.r, &mut w.r);
        // Memory and event actions.
        if switched {
            dynamics::commit_peaks(m, d, &mut mem);
        } else {
            dynamics::commit(m, d, &mut peak);
            mem.hints.copy_from_slice(&peak.hints);
        }
        let mut recompute = false;
        match cut {
            Some((_, 0)) => {
                door = true;
                metrics.hip_impact_time_s = Some(t1);
                metrics.hip_impact_velocity_mps = Some(d.delta_dot + d.s_dot);
                metrics.hip_impact_v_def_mps = Some(d.delta_dot);
                metrics.hip_impact_v_dum_mps = Some(d.s_dot);
                recompute = true;
            }
            Some((_, 2)) => {
                // A spring's peak: the memory was committed above; the
                // derivative needs no new evaluation (below).
            }
            Some((_, _)) => {
                metrics.end_of_compression_s = Some(t1);
                metrics.contour_end_of_compression_m = contour(m, d);
                if !switched {
                    // The paper's rule: every loaded spring turns to restitution now.
                    for (e, el) in m.elements.iter().enumerate() {
                        if d.el[e].spring > 0.0 {
                            let [sa, sb] = d.el[e].share;
                            mem.springs[e] = [
                                m.a.zones[el.a].model.memory_at(sa),
                                m.b.zones[el.b].model.memory_at(sb),
                            ];
                        }
                    }
                    switched = true;
                }
                recompute = true;
            }
            None => {}
        }
        prev_el.copy_from_slice(&d.el);
        prev_gap = d.gap;
        prev_delta = d.delta;
        prev_normal = d.normal_sum;
        std::mem::swap(&mut y, &mut w.y1);
        prev_closing = com_closing(&y);
        if recompute {
            dynamics::eval(m, &y, &mem, door, &mut w.d, &mut f0);
            w.evals += 1;
            prev_gap = w.d.gap;
        } else if cut.is_some() {
            // Cut at a spring's peak: a characteristic is continuous where
            // its memory is committed (the unloading branch starts at the
            // peak's force), so the derivative at the cut, taken before the
            // commit, is the one after it, up to the split's round-off in the
            // motion; only the zone-energy split of the peaked element moves
            // (its spring power is ~0 at the peak). Tested in
            // `dynamics::tests::committing_at_the_shares_keeps_the_forces`.
            f0.copy_from_slice(&w.dyi);
        } else {
            f0.copy_from_slice(&w.k[6]);
        }
        t = t1;
        if let (Some(after), Some(end)) = (sol.end_after_contact, metrics.contact_end_s) {
            // Without a hip impact yet, the dummy may still reach the door: run on.
            if door {
                t_stop = t_end.min(end + after).max(t);
            }
        }
        if cut.is_none() {
            let e = err.max(1e-10);
            let fac = (0.9 * e.powf(-0.2 + 0.04 * 0.75) * err_prev.powf(0.04))
                .clamp(0.2, if last_rejected { 1.0 } else { 5.0 });
            h *= fac;
        }
        err_prev = err.max(1e-4);
        last_rejected = false;
    }

    // Final bookkeeping.
    (
        metrics.peak_contact_force_time_s,
        metrics.peak_contact_force_n,
    ) = peak_force.best;
    metrics.peak_station_intrusion_m = peak_station.best.1;
    for (zm, p) in metrics.zones.iter_mut().zip(&peak_zone) {
        (zm.peak_time_s, zm.peak_intrusion_m) = p.best;
    }
    let ke1 = dynamics::kinetic_energy(m, &y);
    let seat = dynamics::seat_energy(m, &y) - dynamics::seat_energy(m, &y0);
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
    metrics.energy = EnergyLedger {
        imbalance_j: ledger.kinetic_energy_lost_j - sum,
        ..ledger
    };
    metrics.kinetic_energy_lost_j = ke0 - ke1;
    metrics.energy_absorbed_j = zone_work + y[idx::Q_VISC];
    metrics.a_zone_energy_j = zone_a;
    for j in 0..nb {
        metrics.zones[j].energy_j = zone_b[j];
        metrics.zones[j].residual_intrusion_m = w.d.zone_p_b[j] / m.b.zones[j].width_m;
    }
    if metrics.contact_end_s.is_none() && metrics.contact_start_s.is_some() {
        metrics.warnings.push(format!(
            "contact still on at the end of the run ({t:.4} s): delta-V taken there"
        ));
    }
    let v1 = v_at_end.unwrap_or([speed(&y, 0), speed(&y, 1)]);
    let dv = |k: usize| ((v1[k].0 - v0[k].0).powi(2) + (v1[k].1 - v0[k].1).powi(2)).sqrt();
    metrics.delta_v_a_mps = dv(0);
    metrics.delta_v_b_mps = dv(1);
    if let (Some(s), Some(e)) = (metrics.contact_start_s, metrics.contact_end_s) {
        metrics.contact_duration_s = Some(e - s);
    }
    if metrics.end_of_compression_s.is_none() {
        metrics.warnings.push("no minimum of the COG distance within the run: contour taken at the largest total deformation".into());
        metrics.contour_end_of_compression_m = max_total_b.2;
    }
    metrics.max_zone_time_to_200mm_s = metrics
        .zones
        .iter()
        .filter_map(|z| z.time_to_200mm_s)
        .min_by(|a, b| a.total_cmp(b));
    if metrics.hip_impact_time_s.is_none() {
        metrics
            .warnings
            .push(format!("the door did not reach the hip within {t:.4} s"));
    }
    metrics.rhs_evaluations = w.evals + w.probe.evals;
    metrics.partial_evaluations = w.probe.element_evals;
    Ok(RunOutput { metrics, history })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn root_finds_a_crossing_on_the_end_side_within_the_tolerance() {
        // sin(t) - 0.5 crosses at pi/6, from below to above.
        let exact = std::f64::consts::FRAC_PI_6;
        let f = |t: f64| t.sin() - 0.5;
        // The root from `guess` and the number of evaluations it took.
        let counted = |guess: f64| {
            let mut calls = 0;
            let t = root(
                |t| {
                    calls += 1;
                    f(t)
                },
                0.0,
                f(0.0),
                1.0,
                f(1.0),
                guess,
            );
            (t, calls)
        };
        for guess in [f64::NAN, 0.52, 0.9] {
            let (t, calls) = counted(guess);
            assert!(
                (t - exact).abs() <= ROOT_TOL_S,
                "guess {guess}: {t} vs {exact}"
            );
            assert!(f(t) >= 0.0, "on the end's side of the crossing");
            assert!(calls < 20, "guess {guess}: {calls} evaluations");
        }
        // A guess within 1e-6 of the root: the bracket closes in a few calls.
        let (_, calls) = counted(exact + 1e-6);
        assert!(calls <= 5, "{calls} evaluations from a close guess");
        // Falling the other way: the time returned has the end's (negative) sign.
        let g = |t: f64| 0.5 - t.sin();
        let t = root(g, 0.0, g(0.0), 1.0, g(1.0), f64::NAN);
        assert!((t - exact).abs() <= ROOT_TOL_S && g(t) <= 0.0);
    }

    #[test]
    fn hermite_peak_is_exact_for_a_cubic() {
        // q(t) = 1 + 3 t - t^3 on [0, 2]: q'(t) = 3 - 3 t^2, peak q(1) = 3.
        let q = |t: f64| 1.0 + 3.0 * t - t.powi(3);
        let dq = |t: f64| 3.0 - 3.0 * t * t;
        let (s, v) = hermite_peak(q(0.0), dq(0.0), q(2.0), dq(2.0), 2.0).unwrap();
        assert!(
            (s - 0.5).abs() < 1e-14 && (v - 3.0).abs() < 1e-14,
            "{s} {v}"
        );
        // A peak at the step's end (rate exactly 0 there).
        let (s, v) = hermite_peak(q(0.0), dq(0.0), q(1.0), dq(1.0), 1.0).unwrap();
        assert!(
            (s - 1.0).abs() < 1e-12 && (v - 3.0).abs() < 1e-12,
            "{s} {v}"
        );
    }

    #[test]
    fn rate_peak_does_not_depend_on_where_the_samples_fall() {
        // A smooth peak sampled on two different grids gives the same maximum.
        let q = |t: f64| (3.0 * t).sin();
        let dq = |t: f64| 3.0 * (3.0 * t).cos();
        let exact = (std::f64::consts::FRAC_PI_2 / 3.0, 1.0);
        for h in [0.07, 0.0531] {
            let mut p = RatePeak::new(0.0, q(0.0), dq(0.0));
            let mut sampled: f64 = q(0.0);
            let mut t = 0.0;
            while t < 1.0 {
                t += h;
                p.push(t, q(t), dq(t));
                sampled = sampled.max(q(t));
            }
            // Fourth order in the step (0.21 rad of the sine here): 5e-6,
            // where the best sample is off by up to 1e-3.
            assert!((p.best.1 - exact.1).abs() < 1e-5, "h {h}: {:?}", p.best);
            assert!((p.best.0 - exact.0).abs() < 1e-3, "h {h}: {:?}", p.best);
            assert!(
                exact.1 - sampled > 10.0 * (exact.1 - p.best.1).abs(),
                "h {h}"
            );
        }
    }

    #[test]
    fn brent_max_finds_a_kinked_maximum() {
        // An asymmetric peak with a kink at 0.3 (the shape of a force whose
        // springs start unloading there).
        let f = |t: f64| if t < 0.3 { t } else { 0.3 - 4.0 * (t - 0.3) };
        let (t, v) = brent_max(f, [(0.0, f(0.0)), (0.2, f(0.2)), (1.0, f(1.0))], 1e-10);
        assert!((t - 0.3).abs() < 1e-8 && (v - 0.3).abs() < 1e-8, "{t} {v}");
        let g = |t: f64| -(t - 0.123_456).powi(2);
        let mut calls = 0;
        let (t, _) = brent_max(
            |t| {
                calls += 1;
                g(t)
            },
            [(0.0, g(0.0)), (0.5, g(0.5)), (1.0, g(1.0))],
            1e-10,
        );
        assert!((t - 0.123_456).abs() < 1e-8, "{t}");
        // A parabola: the first step, through the three known points, lands
        // on the peak, and a few more close the bracket around it.
        assert!(calls <= 6, "{calls} calls");
    }
}
