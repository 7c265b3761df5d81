//! The per-run summary and the observer that builds it.
//!
//! Peaks are not read off the step grid (at a 10 ms step that is off by ~1e-3
//! relative): where a quantity's rate changes sign inside a step, the stationary point is
//! located on the step's dense output and the quantity evaluated there. Rates come from
//! the state itself (φ̇, ż_u are states), so no extra evaluation is needed. The lateral
//! acceleration, which has no state rate, is refined by a parabola through three steps.

use super::lane::{LaneSummary, Watch};
use super::trace::{Trace, TraceRecorder};
use super::{RunSystem, SpeedState};
use crate::integrate::roots::first_crossing;
use crate::integrate::{Dense, Observer, Outcome, Step};
use crate::model::speed::STOP_SPEED_M_S;
use crate::model::vehicle::{ix, Aux, Vehicle};
use serde::{Deserialize, Serialize};

/// Everything a run reports, in the units its names say.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Peak |φ| (deg).
    pub peak_roll_deg: f64,
    /// Time of the peak |φ| (s).
    pub peak_roll_time_s: f64,
    /// Peak |RI| (roll index / whole-vehicle load transfer ratio, dimensionless).
    pub peak_ri: f64,
    /// Time of the peak |RI| (s).
    pub peak_ri_time_s: f64,
    /// Peak |LTR| of the front axle.
    pub peak_ltr_front: f64,
    /// Peak |LTR| of the rear axle.
    pub peak_ltr_rear: f64,
    /// Smallest tyre load per wheel, FL FR RL RR (N).
    pub min_fz_n: [f64; 4],
    /// Time the first wheel lifted (some F_z = 0) (s), if any did.
    pub wheel_lift_time_s: Option<f64>,
    /// Whether both wheels of one side lifted (|RI| = 1).
    pub rollover: bool,
    /// Time of rollover (s).
    pub rollover_time_s: Option<f64>,
    /// Peak |a_y| (g).
    pub peak_ay_g: f64,
    /// Peak |r| (deg/s).
    pub peak_yaw_rate_deg_s: f64,
    /// Peak |β| = |atan(v_y/v_x)| (deg).
    pub peak_sideslip_deg: f64,
    /// When a fishhook reversed its steer (s), if it did before the run ended.
    pub reversal_time_s: Option<f64>,
    /// Time the run ended (s): t_end, or the rollover time.
    pub t_final_s: f64,
    /// Right-hand-side evaluations spent.
    pub rhs_evals: u64,
    /// Accepted integration steps.
    pub steps: u64,
    /// How a closed-loop lane change went (cone strikes, path error, the driver's steer).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lane: Option<LaneSummary>,
    /// Accepted steps at whose end some loaded wheel was outside its tyre property
    /// file's ranges (load, slip, inclination, pressure); `None` without property files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tyre_outside_steps: Option<u64>,
    /// How forward speed went, where it is a state of the run (`None` at constant speed,
    /// where it stays the entry speed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<SpeedSummary>,
    /// Braking in a turn's measures at the onset of braking and 1 s after it, where the
    /// manoeuvre is braking in a turn.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub braking: Option<BrakingSummary>,
}

/// Braking in a turn (ISO 7975): the steady circle at the onset of braking t₀ and the
/// response at t₀ + 1 s, the standard's first time point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BrakingSummary {
    /// Yaw rate at the onset of braking (deg/s).
    pub yaw_rate_initial_deg_s: f64,
    /// Lateral acceleration at the onset, r·v_x (g).
    pub ay_initial_g: f64,
    /// Yaw rate 1 s after the onset (deg/s), if the run lasted that long.
    pub yaw_rate_1s_deg_s: Option<f64>,
    /// Yaw rate 1 s after the onset over the yaw rate that would keep the initial radius
    /// at the speed then, r(t₀+1) / (r(t₀) V(t₀+1)/V(t₀)): above 1 the car turns in.
    pub yaw_rate_ratio_1s: Option<f64>,
    /// Distance of the CG outside the initial circle 1 s after the onset (m): positive
    /// where the car runs wide.
    pub path_deviation_1s_m: Option<f64>,
    /// Forward speed 1 s after the onset (km/h).
    pub speed_1s_kmh: Option<f64>,
}

/// The braking-in-a-turn watch: the circle at t₀, the response at t₀ + 1 s.
#[derive(Debug, Clone, Copy)]
struct BrakingWatch {
    t0: f64,
    /// At t₀: yaw rate (rad/s), speed over ground (m/s), lateral acceleration r·v_x
    /// (m/s²), the centre (m) and radius (m) of the circle the CG runs on.
    initial: Option<(f64, f64, f64, [f64; 2], f64)>,
    /// At t₀ + 1 s: yaw rate, speed over ground, forward speed, CG position.
    later: Option<(f64, f64, f64, [f64; 2])>,
}

impl BrakingWatch {
    /// Reads the watched instants inside the step (t_a, t_b] on its dense output; `at` is
    /// the index of v_x.
    fn record<const N: usize>(&mut self, d: &Dense<N>, (ta, tb): (f64, f64), at: usize) {
        let state = |t: f64| {
            let (vx, vy) = (d.value(at, t), d.value(ix::VY, t));
            (d.value(ix::R, t), vx, vy, [d.value(ix::X, t), d.value(ix::Y, t)], d.value(ix::PSI, t))
        };
        if self.initial.is_none() && ta < self.t0 && self.t0 <= tb {
            let (r, vx, vy, p, psi) = state(self.t0);
            let v = vx.hypot(vy);
            let course = psi + vy.atan2(vx);
            let rho = v / r; // signed: positive turning left
            let centre = [p[0] - rho * course.sin(), p[1] + rho * course.cos()];
            self.initial = Some((r, v, r * vx, centre, rho.abs()));
        }
        let tn = self.t0 + 1.0;
        if self.initial.is_some() && self.later.is_none() && ta < tn && tn <= tb {
            let (r, vx, vy, p, _) = state(tn);
            self.later = Some((r, vx.hypot(vy), vx, p));
        }
    }

    fn finish(&self, g: f64) -> Option<BrakingSummary> {
        let (r0, v0, ay0, centre, radius) = self.initial?;
        let later = self.later;
        Some(BrakingSummary {
            yaw_rate_initial_deg_s: r0.to_degrees(),
            ay_initial_g: ay0 / g,
            yaw_rate_1s_deg_s: later.map(|l| l.0.to_degrees()),
            yaw_rate_ratio_1s: later.map(|l| l.0 / (r0 * l.1 / v0)),
            path_deviation_1s_m: later.map(|l| (l.3[0] - centre[0]).hypot(l.3[1] - centre[1]) - radius),
            speed_1s_kmh: later.map(|l| l.2 * 3.6),
        })
    }
}

/// Forward speed over a run whose speed is a state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpeedSummary {
    /// Speed where the run ended (km/h).
    pub final_kmh: f64,
    /// Lowest speed at the end of an integration step (km/h).
    pub min_kmh: f64,
    /// Speed at the peak |φ| (km/h).
    pub at_peak_roll_kmh: f64,
    /// When the car came to rest (speed below 3.6 km/h), ending the run (s).
    pub stopped_time_s: Option<f64>,
    /// Peak |a_x|, the longitudinal acceleration of the body a_x = v̇_x − r v_y, at the
    /// integration steps' ends (g): 0 while the program holds the speed.
    pub peak_ax_g: f64,
    /// A braking run's mean fully developed deceleration (m/s²), UN ECE R13's
    /// (v_b² − v_e²) / (25.92 (s_e − s_b)) between v_b = 0.8 v_0 and v_e = 0.1 v_0 (km/h, m)
    /// of the speed v_0 where braking begins; `None` for the other programs and where the
    /// speed did not fall to v_e before the run ended.
    pub mfdd_m_s2: Option<f64>,
}

/// The tracker's record of forward speed.
#[derive(Debug, Clone, Copy)]
struct SpeedTrack {
    /// Index of v_x in the run's state.
    at: usize,
    min: f64,
    last: f64,
    at_peak_roll: f64,
    /// Peak |v_y / v_x|: the side-slip angle's tangent, the speed being a state.
    slip: Peak,
    /// Peak |a_x| (m/s²) at the steps' ends: exact where braking's a_x is flat, where a
    /// parabola through the kinks of the braking ramp would overshoot.
    ax: Peak,
    /// The mean fully developed deceleration's interval, in a braking run.
    mfdd: Option<Mfdd>,
}

/// The mean fully developed deceleration of UN ECE Regulation No. 13, Annex 4, §1.1.2:
/// the deceleration averaged over distance between the speeds v_b = 0.8 v_0 and
/// v_e = 0.1 v_0, (v_b² − v_e²) / (2 (s_e − s_b)) in SI units, the distance s the
/// integral of the forward speed v_x, taken on each step's dense output.
#[derive(Debug, Clone, Copy)]
struct Mfdd {
    /// v_b and v_e (m/s).
    vb: f64,
    ve: f64,
    /// When the speed fell to v_b, then to v_e (s).
    tb: Option<f64>,
    te: Option<f64>,
    /// Distance travelled since t_b (m).
    s_m: f64,
}

impl Mfdd {
    /// The interval of a braking run from `v0` (m/s), the speed where braking begins.
    fn new(v0: f64) -> Self {
        Self { vb: 0.8 * v0, ve: 0.1 * v0, tb: None, te: None, s_m: 0.0 }
    }

    /// Takes in the step (t₀, t₁] of speed `v` (on the dense output).
    fn record(&mut self, v: &impl Fn(f64) -> f64, (t0, t1): (f64, f64)) {
        if self.te.is_some() {
            return;
        }
        let below = |level: f64| first_crossing(&|t| level - v(t), t0, t1).map(|(t, _)| t);
        if self.tb.is_none() {
            self.tb = below(self.vb);
        }
        let Some(tb) = self.tb else { return };
        self.te = below(self.ve);
        let (a, b) = (tb.max(t0), self.te.unwrap_or(t1));
        self.s_m += gauss_legendre_3(v, a, b);
    }

    /// The deceleration (m/s²), once the speed has fallen to v_e.
    fn finish(&self) -> Option<f64> {
        self.te.map(|_| (self.vb * self.vb - self.ve * self.ve) / (2.0 * self.s_m))
    }
}

/// ∫ f from `a` to `b` by three-point Gauss–Legendre: exact for polynomials of degree 5,
/// so for the dense output of either integrator.
fn gauss_legendre_3(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    let x = half * (0.6f64).sqrt();
    half * (5.0 * f(mid - x) + 8.0 * f(mid) + 5.0 * f(mid + x)) / 9.0
}

/// Names of the numeric metrics a calibration can target.
pub const METRICS: [&str; 12] = [
    "peak_roll_deg",
    "peak_ri",
    "peak_ltr_front",
    "peak_ltr_rear",
    "peak_ay_g",
    "peak_yaw_rate_deg_s",
    "peak_sideslip_deg",
    "min_fz_fl_n",
    "min_fz_fr_n",
    "min_fz_rl_n",
    "min_fz_rr_n",
    "peak_roll_time_s",
];

impl RunSummary {
    /// The metric called `name` (see [`METRICS`]).
    pub fn metric(&self, name: &str) -> Option<f64> {
        Some(match name {
            "peak_roll_deg" => self.peak_roll_deg,
            "peak_ri" => self.peak_ri,
            "peak_ltr_front" => self.peak_ltr_front,
            "peak_ltr_rear" => self.peak_ltr_rear,
            "peak_ay_g" => self.peak_ay_g,
            "peak_yaw_rate_deg_s" => self.peak_yaw_rate_deg_s,
            "peak_sideslip_deg" => self.peak_sideslip_deg,
            "min_fz_fl_n" => self.min_fz_n[0],
            "min_fz_fr_n" => self.min_fz_n[1],
            "min_fz_rl_n" => self.min_fz_n[2],
            "min_fz_rr_n" => self.min_fz_n[3],
            "peak_roll_time_s" => self.peak_roll_time_s,
            _ => return None,
        })
    }
}

/// Running maximum of |q| with the time it happened.
#[derive(Debug, Clone, Copy, Default)]
struct Peak {
    value: f64,
    time: f64,
}

impl Peak {
    #[inline]
    fn offer(&mut self, t: f64, q: f64) {
        if q.abs() > self.value {
            self.value = q.abs();
            self.time = t;
        }
    }
}

/// Running maximum of |q| of a quantity without a state rate, read at the steps' ends and
/// refined by a parabola through the last three.
#[derive(Debug, Clone, Copy)]
struct Parabolic {
    peak: Peak,
    /// The last two (t, q) points, for the parabola.
    hist: [(f64, f64); 2],
}

impl Default for Parabolic {
    fn default() -> Self {
        Self { peak: Peak::default(), hist: [(f64::NAN, f64::NAN); 2] }
    }
}

impl Parabolic {
    /// Takes the first point of the run.
    fn start(&mut self, t: f64, a: f64) {
        self.hist[1] = (t, a);
        self.peak.offer(t, a);
    }

    fn offer(&mut self, t: f64, a: f64) {
        self.peak.offer(t, a);
        let [(ta, a0), (tb, a1)] = self.hist;
        // A local maximum of |q| at the middle point: fit a parabola through the three.
        if a0.is_finite() && a1.abs() >= a0.abs() && a1.abs() >= a.abs() && a1.abs() > 0.0 {
            let (h0, h1) = (tb - ta, t - tb);
            let (d0, d1) = ((a1 - a0) / h0, (a - a1) / h1);
            let curv = (d1 - d0) / (h0 + h1); // q″/2
            if curv != 0.0 {
                // Slope at tb is (d0 h1 + d1 h0)/(h0 + h1); vertex where it cancels.
                let slope = (d0 * h1 + d1 * h0) / (h0 + h1);
                let dt = -slope / (2.0 * curv);
                if dt > -h0 && dt < h1 {
                    self.peak.offer(tb + dt, a1 + slope * dt + curv * dt * dt);
                }
            }
        }
        self.hist = [(tb, a1), (t, a)];
    }
}

/// Tyre loads, RI and LTR as functions of the wheel states, with their time rates.
struct Loads<'a> {
    vehicle: &'a Vehicle,
}

impl Loads<'_> {
    /// (F_z, dF_z/dt) per wheel from z_u, ż_u.
    #[inline]
    fn fz(&self, zu: [f64; 4], zu_d: [f64; 4]) -> ([f64; 4], [f64; 4]) {
        let fz0 = self.vehicle.static_loads_n();
        let kt = self.vehicle.tyre_stiffness_n_per_m();
        let mut f = [0.0; 4];
        let mut fd = [0.0; 4];
        for k in 0..4 {
            let raw = fz0[k] - kt * zu[k];
            if raw > 0.0 {
                f[k] = raw;
                fd[k] = -kt * zu_d[k];
            }
        }
        (f, fd)
    }

    /// (value, rate) of (r − l)/(r + l) given loads and their rates.
    #[inline]
    fn ratio(l: f64, r: f64, ld: f64, rd: f64) -> (f64, f64) {
        let s = l + r;
        if s <= 0.0 {
            return (0.0, 0.0);
        }
        let q = (r - l) / s;
        (q, ((rd - ld) - q * (rd + ld)) / s)
    }

    /// [RI, LTR_front, LTR_rear] and their rates.
    #[inline]
    fn indices(&self, zu: [f64; 4], zu_d: [f64; 4]) -> ([f64; 3], [f64; 3]) {
        let (f, fd) = self.fz(zu, zu_d);
        Self::indices_of(&f, &fd)
    }

    /// [RI, LTR_front, LTR_rear] and their rates from loads and load rates.
    #[inline]
    fn indices_of(f: &[f64; 4], fd: &[f64; 4]) -> ([f64; 3], [f64; 3]) {
        let (ri, ri_d) = Self::ratio(f[0] + f[2], f[1] + f[3], fd[0] + fd[2], fd[1] + fd[3]);
        let (lf, lf_d) = Self::ratio(f[0], f[1], fd[0], fd[1]);
        let (lr, lr_d) = Self::ratio(f[2], f[3], fd[2], fd[3]);
        ([ri, lf, lr], [ri_d, lf_d, lr_d])
    }

    #[inline]
    fn wheels_of<const N: usize>(y: &[f64; N]) -> ([f64; 4], [f64; 4]) {
        let [a, b, c, d] = ix::ZU;
        let [e, f, g, h] = ix::ZU_DOT;
        ([y[a], y[b], y[c], y[d]], [y[e], y[f], y[g], y[h]])
    }

    /// Bounds on each tyre load over a step, from the bounds of the wheel displacements.
    #[inline]
    fn fz_bounds<const N: usize>(&self, dense: &Dense<N>) -> ([f64; 4], [f64; 4]) {
        let fz0 = self.vehicle.static_loads_n();
        let kt = self.vehicle.tyre_stiffness_n_per_m();
        let mut lo = [0.0; 4];
        let mut hi = [0.0; 4];
        for k in 0..4 {
            let (z_lo, z_hi) = dense.bounds(ix::ZU[k]);
            lo[k] = (fz0[k] - kt * z_hi).max(0.0);
            hi[k] = (fz0[k] - kt * z_lo).max(0.0);
        }
        (lo, hi)
    }

    /// The largest |(r − l)/(r + l)| with l in [l_lo, l_hi] and r in [r_lo, r_hi]: the
    /// ratio rises with r and falls with l, so its extremes are at two corners.
    #[inline]
    fn ratio_bound(l: (f64, f64), r: (f64, f64)) -> f64 {
        let q = |l: f64, r: f64| if l + r > 0.0 { (r - l) / (r + l) } else { 0.0 };
        q(l.0, r.1).abs().max(q(l.1, r.0).abs()) + 1e-12
    }

    /// Bounds on |RI|, |LTR_front| and |LTR_rear| over a step.
    #[inline]
    fn index_bounds<const N: usize>(&self, dense: &Dense<N>) -> [f64; 3] {
        let (lo, hi) = self.fz_bounds(dense);
        [
            Self::ratio_bound((lo[0] + lo[2], hi[0] + hi[2]), (lo[1] + lo[3], hi[1] + hi[3])),
            Self::ratio_bound((lo[0], hi[0]), (lo[1], hi[1])),
            Self::ratio_bound((lo[2], hi[2]), (lo[3], hi[3])),
        ]
    }

    #[inline]
    fn wheels_at<const N: usize>(dense: &Dense<N>, t: f64) -> ([f64; 4], [f64; 4]) {
        let v = |i: usize| dense.value(i, t);
        let [a, b, c, d] = ix::ZU;
        let [e, f, g, h] = ix::ZU_DOT;
        ([v(a), v(b), v(c), v(d)], [v(e), v(f), v(g), v(h)])
    }
}

/// The observer that tracks peaks, events and (optionally) the trace.
pub struct Tracker<'a> {
    loads: Loads<'a>,
    vx: f64,
    g: f64,
    roll: Peak,
    indices: [Peak; 3],
    yaw_rate: Peak,
    vy: Peak,
    ay: Parabolic,
    min_fz: [f64; 4],
    /// Rates of [RI, LTR_f, LTR_r] at the start of the current step.
    index_rates: [f64; 3],
    trace: Option<TraceRecorder>,
    lane: Option<Watch>,
    /// Steps ending outside a tyre file's ranges, where the vehicle has tyre files.
    tyre_outside_steps: Option<u64>,
    speed: Option<SpeedTrack>,
    braking: Option<BrakingWatch>,
}

impl<'a> Tracker<'a> {
    /// A tracker for `vehicle`, recording a trace at `trace_rate_hz` if given.
    pub fn new(vehicle: &'a Vehicle, trace_rate_hz: Option<f64>, t_end_s: f64) -> Self {
        Self {
            loads: Loads { vehicle },
            vx: vehicle.vx_m_per_s(),
            g: vehicle.params().gravity_m_per_s2,
            roll: Peak::default(),
            indices: [Peak::default(); 3],
            yaw_rate: Peak::default(),
            vy: Peak::default(),
            ay: Parabolic::default(),
            min_fz: vehicle.static_loads_n(),
            index_rates: [0.0; 3],
            trace: trace_rate_hz.map(|r| TraceRecorder::new(r, t_end_s)),
            lane: None,
            tyre_outside_steps: vehicle.has_tyre_files().then_some(0),
            speed: None,
            braking: None,
        }
    }

    /// The same tracker also measuring braking in a turn, whose braking begins at `t0_s`
    /// (the run's speed must be a state: [`Tracker::with_speed`]).
    pub fn with_braking(self, t0_s: f64) -> Self {
        Self { braking: Some(BrakingWatch { t0: t0_s, initial: None, later: None }), ..self }
    }

    /// The same tracker for a run whose forward speed is the state `speed`; the trace
    /// gains `speed_kmh` and `ax_g`. A braking run measures its mean fully developed
    /// deceleration from the entry speed, which the program holds until braking begins.
    pub fn with_speed(self, speed: &SpeedState) -> Self {
        let (at, vx0) = (speed.at, speed.vx0_m_per_s);
        let braking = speed.program.mode == crate::model::speed::SpeedMode::Brake;
        let track = SpeedTrack {
            at,
            min: vx0,
            last: vx0,
            at_peak_roll: vx0,
            slip: Peak::default(),
            ax: Peak::default(),
            mfdd: braking.then(|| Mfdd::new(vx0)),
        };
        Self { speed: Some(track), trace: self.trace.map(TraceRecorder::with_speed), ..self }
    }

    /// The same tracker also judging a closed-loop lane change.
    pub fn with_lane(self, watch: Watch) -> Self {
        Self { lane: Some(watch), ..self }
    }

    /// Offers the interior stationary point of a quantity whose rate changes sign, if
    /// `reach()`, a safe bound on the quantity's magnitude over the step, could beat the
    /// peak so far (otherwise the search could not change the peak, and is skipped).
    #[inline]
    fn refine(
        peak: &mut Peak,
        (t0, t1): (f64, f64),
        (rate0, rate1): (f64, f64),
        reach: impl Fn() -> f64,
        rate: impl Fn(f64) -> f64,
        value: impl Fn(f64) -> f64,
    ) {
        if (rate0 > 0.0) != (rate1 > 0.0) && reach() > peak.value {
            if let Some((t, _)) = first_crossing(&rate, t0, t1) {
                peak.offer(t, value(t));
            }
        }
    }

    /// Builds the summary at the end of the run.
    pub fn finish<const N: usize>(
        self,
        sys: &RunSystem<'_, N>,
        out: &Outcome<N>,
    ) -> (RunSummary, Option<Trace>) {
        let rollover = sys.rollover_s.is_some();
        let mut ri = self.indices[0];
        if let Some(t) = sys.rollover_s {
            // Both wheels of one side are unloaded: |RI| is exactly 1 there.
            ri = Peak { value: 1.0, time: t };
        }
        let summary = RunSummary {
            peak_roll_deg: self.roll.value.to_degrees(),
            peak_roll_time_s: self.roll.time,
            peak_ri: ri.value,
            peak_ri_time_s: ri.time,
            peak_ltr_front: self.indices[1].value,
            peak_ltr_rear: self.indices[2].value,
            min_fz_n: std::array::from_fn(|k| if sys.ever_lifted[k] { 0.0 } else { self.min_fz[k] }),
            wheel_lift_time_s: sys.first_lift_s,
            rollover,
            rollover_time_s: sys.rollover_s,
            peak_ay_g: self.ay.peak.value / self.g,
            peak_yaw_rate_deg_s: self.yaw_rate.value.to_degrees(),
            peak_sideslip_deg: match &self.speed {
                Some(sp) => crate::model::lanes::atan1(sp.slip.value).to_degrees(),
                None => crate::model::lanes::atan1(self.vy.value / self.vx).to_degrees(),
            },
            reversal_time_s: sys.manoeuvre.reversal_time_s(&sys.progress).filter(|t| *t <= out.t),
            t_final_s: out.t,
            rhs_evals: out.stats.rhs_evals,
            steps: out.stats.steps,
            lane: self.lane.as_ref().map(|w| w.finish(rollover)),
            tyre_outside_steps: self.tyre_outside_steps,
            speed: self.speed.map(|sp| SpeedSummary {
                final_kmh: sp.last * 3.6,
                min_kmh: sp.min * 3.6,
                at_peak_roll_kmh: sp.at_peak_roll * 3.6,
                stopped_time_s: sys.stopped_s,
                peak_ax_g: sp.ax.value / self.g,
                mfdd_m_s2: sp.mfdd.and_then(|m| m.finish()),
            }),
            braking: self.braking.and_then(|b| b.finish(self.g)),
        };
        (summary, self.trace.map(TraceRecorder::finish))
    }

    /// Offers the values at a step end; returns the load indices' rates there.
    fn offer_point<const N: usize>(&mut self, t: f64, y: &[f64; N]) -> [f64; 3] {
        self.roll.offer(t, y[ix::PHI]);
        if let Some(sp) = &mut self.speed {
            let vx = y[sp.at];
            (sp.min, sp.last) = (sp.min.min(vx), vx);
            if self.roll.time == t {
                sp.at_peak_roll = vx;
            }
            sp.slip.offer(t, y[ix::VY] / vx);
        }
        self.yaw_rate.offer(t, y[ix::R]);
        self.vy.offer(t, y[ix::VY]);
        let (zu, zu_d) = Loads::wheels_of(y);
        let (fz, fz_d) = self.loads.fz(zu, zu_d);
        let (idx, rates) = Loads::indices_of(&fz, &fz_d);
        for (p, q) in self.indices.iter_mut().zip(idx) {
            p.offer(t, q);
        }
        for (m, f) in self.min_fz.iter_mut().zip(fz) {
            *m = m.min(f);
        }
        rates
    }
}

impl<'a, const N: usize> Observer<N, RunSystem<'a, N>> for Tracker<'a> {
    fn start(&mut self, sys: &RunSystem<'a, N>, t: f64, y: &[f64; N], f: &[f64; N], aux: &Aux) {
        self.index_rates = self.offer_point(t, y);
        self.ay.start(t, aux.ay_m_per_s2);
        if let Some(sp) = &mut self.speed {
            sp.ax.offer(t, aux.ax_m_per_s2);
        }
        if let Some(tr) = &mut self.trace {
            tr.sample(sys, t, y, aux);
        }
        if let Some(w) = &mut self.lane {
            w.start(t, y, f);
        }
    }

    fn step(&mut self, sys: &RunSystem<'a, N>, s: &Step<'_, N, Aux>) {
        let d = s.dense;
        let (t0, t1) = (s.t0, s.t1);
        let magnitude_bound = |i: usize| {
            let (lo, hi) = d.bounds(i);
            lo.abs().max(hi.abs())
        };
        let span = (t0, t1);
        let roll_time = self.roll.time;
        Self::refine(
            &mut self.roll,
            span,
            (s.y0[ix::PHI_DOT], s.y1[ix::PHI_DOT]),
            || magnitude_bound(ix::PHI),
            |t| d.value(ix::PHI_DOT, t),
            |t| d.value(ix::PHI, t),
        );
        if let Some(sp) = &mut self.speed {
            if self.roll.time != roll_time {
                sp.at_peak_roll = d.value(sp.at, self.roll.time);
            }
            let at = sp.at;
            let slip = |t: f64| d.value(ix::VY, t) / d.value(at, t);
            let slip_rate = |t: f64| {
                let (vy, vx) = (d.value(ix::VY, t), d.value(at, t));
                (d.rate(ix::VY, t) * vx - vy * d.rate(at, t)) / (vx * vx)
            };
            let bound = || magnitude_bound(ix::VY) / d.bounds(at).0.max(STOP_SPEED_M_S);
            Self::refine(&mut sp.slip, span, (slip_rate(t0), slip_rate(t1)), bound, slip_rate, slip);
            if let Some(m) = &mut sp.mfdd {
                m.record(&|t| d.value(at, t), span);
            }
            if let Some(b) = &mut self.braking {
                b.record(d, span, at);
            }
        }
        for (i, peak) in [(ix::R, &mut self.yaw_rate), (ix::VY, &mut self.vy)] {
            Self::refine(
                peak,
                span,
                (s.f0[i], s.f1[i]),
                || magnitude_bound(i),
                |t| d.rate(i, t),
                |t| d.value(i, t),
            );
        }

        let rates0 = self.index_rates;
        let rates1 = self.offer_point(t1, s.y1);
        self.index_rates = rates1;
        // The indices' bounds come from one pass over the wheels, taken only if one turns.
        let turns = (0..3).any(|j| (rates0[j] > 0.0) != (rates1[j] > 0.0));
        let reach = if turns { self.loads.index_bounds(d) } else { [0.0; 3] };
        for j in 0..3 {
            let loads = &self.loads;
            Self::refine(
                &mut self.indices[j],
                span,
                (rates0[j], rates1[j]),
                || reach[j],
                |t| {
                    let (zu, zd) = Loads::wheels_at(d, t);
                    loads.indices(zu, zd).1[j]
                },
                |t| {
                    let (zu, zd) = Loads::wheels_at(d, t);
                    loads.indices(zu, zd).0[j]
                },
            );
        }
        // Smallest load: where ż_u turns from rising to falling (z_u at a maximum).
        let fz0 = self.loads.vehicle.static_loads_n();
        let kt = self.loads.vehicle.tyre_stiffness_n_per_m();
        for (k, min_fz) in self.min_fz.iter_mut().enumerate() {
            let c = ix::ZU_DOT[k];
            // Searched only if the step's highest z_u could give a new smallest load.
            if s.y0[c] > 0.0 && s.y1[c] <= 0.0 && fz0[k] - kt * d.bounds(ix::ZU[k]).1 < *min_fz {
                if let Some((t, _)) = first_crossing(&|t| d.value(c, t), t0, t1) {
                    *min_fz = min_fz.min((fz0[k] - kt * d.value(ix::ZU[k], t)).max(0.0));
                }
            }
        }

        self.ay.offer(t1, s.aux1.ay_m_per_s2);
        if let Some(sp) = &mut self.speed {
            sp.ax.offer(t1, s.aux1.ax_m_per_s2);
        }
        if let Some(n) = &mut self.tyre_outside_steps {
            *n += u64::from(self.loads.vehicle.tyres_outside(crate::sim::body(s.y1), s.aux1.delta_rad) > 0);
        }
        if let Some(tr) = &mut self.trace {
            tr.record_step(sys, s);
        }
        if let Some(w) = &mut self.lane {
            w.record_step(s.dense, t1);
        }
    }
}
