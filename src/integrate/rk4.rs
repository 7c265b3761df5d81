//! Classic fourth-order Runge–Kutta at a fixed step, with cubic Hermite dense output.

use super::{Dense, OdeSystem, Stepper, Trial};

/// Fixed-step RK4 with step `dt` (s). Steps are shortened only to land on breakpoints,
/// events and the end time.
pub(crate) struct Rk4 {
    pub dt: f64,
}

impl<const N: usize> Stepper<N> for Rk4 {
    fn first_step<S: OdeSystem<N>>(&mut self, _: &S, _: f64, _: &[f64; N], _: &[f64; N]) -> (f64, u64) {
        (self.dt, 0)
    }

    fn attempt<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64; N],
        k1: &[f64; N],
        h: f64,
        out: &mut Trial<N, S::Aux>,
    ) -> u64 {
        let mut tmp = [0.0; N];
        let mut k2 = [0.0; N];
        let mut k3 = [0.0; N];
        let mut k4 = [0.0; N];
        let half = 0.5 * h;
        for i in 0..N {
            tmp[i] = y[i] + half * k1[i];
        }
        sys.rhs(t + half, &tmp, &mut k2);
        for i in 0..N {
            tmp[i] = y[i] + half * k2[i];
        }
        sys.rhs(t + half, &tmp, &mut k3);
        for i in 0..N {
            tmp[i] = y[i] + h * k3[i];
        }
        sys.rhs(t + h, &tmp, &mut k4);
        let sixth = h / 6.0;
        for i in 0..N {
            out.y1[i] = y[i] + sixth * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        // f at the step end: the next step's first stage, so it costs nothing extra.
        out.aux1 = sys.rhs(t + h, &out.y1, &mut out.f1);
        out.dense = Dense::hermite(t, h, y, k1, &out.y1, &out.f1);
        out.err = 0.0;
        4
    }

    fn control(&mut self, _h: f64, _err: f64) -> (f64, bool) {
        (self.dt, true)
    }

    fn restart(&mut self) {}
}
