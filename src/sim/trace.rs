//! Time histories at a fixed output rate, sampled on each step's dense output (not on the
//! integration grid), so the trace rate is independent of the step size.

use super::{body, RunSystem};
use crate::integrate::{OdeSystem, Step};
use crate::model::vehicle::{ix, load_transfer_ratios, roll_index, Aux};

/// Name, unit and meaning of each trace column, in order. Names carry their units.
pub const TRACE_COLUMNS: [(&str, &str, &str); 19] = [
    ("t_s", "s", "Time from the start of the run."),
    ("delta_deg", "deg", "Road-wheel steering angle, positive to the left."),
    ("roll_deg", "deg", "Roll angle of the sprung mass, positive left side up (ISO 8855 axes)."),
    ("roll_rate_deg_s", "deg/s", "Roll rate of the sprung mass."),
    ("pitch_deg", "deg", "Pitch angle of the sprung mass, positive nose up."),
    ("heave_m", "m", "Heave z_s of the sprung mass, upward positive."),
    ("ri", "1", "Roll index: the whole vehicle's load-transfer ratio."),
    ("ltr_front", "1", "Load-transfer ratio of the front axle."),
    ("ltr_rear", "1", "Load-transfer ratio of the rear axle."),
    ("fz_fl_n", "N", "Vertical tyre force, front left."),
    ("fz_fr_n", "N", "Vertical tyre force, front right."),
    ("fz_rl_n", "N", "Vertical tyre force, rear left."),
    ("fz_rr_n", "N", "Vertical tyre force, rear right."),
    ("ay_g", "g", "Lateral acceleration of the body."),
    ("yaw_rate_deg_s", "deg/s", "Yaw rate, positive to the left."),
    ("vy_m_s", "m/s", "Lateral velocity in body axes, positive to the left."),
    ("x_m", "m", "Position of the centre of gravity along the ground's X axis."),
    ("y_m", "m", "Position of the centre of gravity along the ground's Y axis."),
    ("yaw_deg", "deg", "Heading: the yaw angle from the ground's X axis."),
];

/// The columns a trace gains where forward speed is a state of the run, after
/// [`TRACE_COLUMNS`].
pub const SPEED_COLUMNS: [(&str, &str, &str); 2] = [
    ("speed_kmh", "km/h", "Forward speed v_x of the body."),
    (
        "ax_g",
        "g",
        "Longitudinal acceleration of the body a_x = v̇_x − r v_y, positive forward (0 while the speed is held).",
    ),
];

/// Number of trace columns.
pub const N_TRACE_COLUMNS: usize = TRACE_COLUMNS.len();

/// A recorded time history: one vector per column of [`TRACE_COLUMNS`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    /// Column data, same order as [`TRACE_COLUMNS`].
    pub columns: Vec<Vec<f64>>,
}

impl Trace {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// Whether no sample was taken.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The column called `name`, if any.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let i = match SPEED_COLUMNS.iter().position(|(n, ..)| *n == name) {
            Some(j) => N_TRACE_COLUMNS + j,
            None => TRACE_COLUMNS.iter().position(|(n, ..)| *n == name)?,
        };
        self.columns.get(i).map(Vec::as_slice)
    }
}

/// Samples the solution at t = k / rate.
pub(crate) struct TraceRecorder {
    rate_hz: f64,
    next: u64,
    columns: Vec<Vec<f64>>,
}

impl TraceRecorder {
    pub fn new(rate_hz: f64, t_end_s: f64) -> Self {
        // Reserve the whole trace up front: nothing allocates while integrating.
        let n = (t_end_s * rate_hz).floor() as usize + 2;
        Self { rate_hz, next: 0, columns: (0..N_TRACE_COLUMNS).map(|_| Vec::with_capacity(n)).collect() }
    }

    /// The same recorder also sampling [`SPEED_COLUMNS`].
    pub fn with_speed(mut self) -> Self {
        let n = self.columns[0].capacity();
        self.columns.extend(SPEED_COLUMNS.iter().map(|_| Vec::with_capacity(n)));
        self
    }

    fn time_of(&self, k: u64) -> f64 {
        k as f64 / self.rate_hz
    }

    /// Appends one sample of state `y` at time `t` with outputs `aux`.
    pub fn sample<const N: usize>(&mut self, sys: &RunSystem<'_, N>, t: f64, y: &[f64; N], aux: &Aux) {
        let fz = sys.vehicle.tyre_loads_n(body(y));
        let ltr = load_transfer_ratios(&fz);
        let g = sys.vehicle.params().gravity_m_per_s2;
        let row: [f64; N_TRACE_COLUMNS] = [
            t,
            aux.delta_rad.to_degrees(),
            y[ix::PHI].to_degrees(),
            y[ix::PHI_DOT].to_degrees(),
            y[ix::THETA].to_degrees(),
            y[ix::ZS],
            roll_index(&fz),
            ltr[0],
            ltr[1],
            fz[0],
            fz[1],
            fz[2],
            fz[3],
            aux.ay_m_per_s2 / g,
            y[ix::R].to_degrees(),
            y[ix::VY],
            y[ix::X],
            y[ix::Y],
            y[ix::PSI].to_degrees(),
        ];
        for (c, v) in self.columns.iter_mut().zip(row) {
            c.push(v);
        }
        if let Some(speed) = &sys.speed {
            self.columns[N_TRACE_COLUMNS].push(speed.vx(y) * 3.6);
            self.columns[N_TRACE_COLUMNS + 1].push(aux.ax_m_per_s2 / g);
        }
        self.next += 1;
    }

    /// Samples every output instant inside the step (t₀, t₁].
    pub fn record_step<const N: usize>(&mut self, sys: &RunSystem<'_, N>, s: &Step<'_, N, Aux>) {
        let tol = 1e-9 * s.t1.abs().max(1.0);
        loop {
            let t = self.time_of(self.next);
            if t > s.t1 + tol {
                break;
            }
            if (t - s.t1).abs() <= tol {
                self.sample(sys, t, s.y1, s.aux1);
            } else {
                let mut y = [0.0; N];
                s.dense.state(t, &mut y);
                let mut dy = [0.0; N];
                let aux = sys.rhs(t, &y, &mut dy);
                self.sample(sys, t, &y, &aux);
            }
        }
    }

    pub fn finish(self) -> Trace {
        Trace { columns: self.columns }
    }
}
