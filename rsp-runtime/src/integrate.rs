//! Fixed-step integration.

use nalgebra::SVector;

/// One classical fourth-order Runge–Kutta step of `dy/dt = f(t, y)` from time `t` [s]
/// over `dt` [s], through [`Rk4Step`].
///
/// `f` is fallible so that a model error at any stage ends the step; nothing allocates.
pub fn rk4<const N: usize, E>(
    t: f64,
    y: &SVector<f64, N>,
    dt: f64,
    mut f: impl FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
) -> Result<SVector<f64, N>, E> {
    let mut step = Rk4Step::new(t, y, dt);
    loop {
        let (time, state) = step.stage();
        if let Some(end) = step.feed(&f(time, &state)?) {
            return Ok(end);
        }
    }
}

/// One classical RK4 step taken a stage at a time, for a caller that evaluates the stages
/// of many systems together (a lockstep simulation batching its plants): ask
/// [`Rk4Step::stage`] where the next derivative is wanted, hand it to [`Rk4Step::feed`],
/// four times. [`rk4`] runs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4Step<const N: usize> {
    t: f64,
    dt: f64,
    y: SVector<f64, N>,
    /// `k1`, `k2`, `k3` as they are fed.
    k: [SVector<f64, N>; 3],
    /// Stages fed so far, 0 to 3.
    fed: usize,
}

impl<const N: usize> Rk4Step<N> {
    /// The step of `dy/dt = f(t, y)` from time `t` [s] and state `y` over `dt` [s].
    pub fn new(t: f64, y: &SVector<f64, N>, dt: f64) -> Self {
        Self {
            t,
            dt,
            y: *y,
            k: [SVector::zeros(); 3],
            fed: 0,
        }
    }

    /// The time [s] and state at which the next stage's derivative is wanted:
    /// `(t, y)`, `(t + dt/2, y + k1·dt/2)`, `(t + dt/2, y + k2·dt/2)`, `(t + dt, y + k3·dt)`.
    pub fn stage(&self) -> (f64, SVector<f64, N>) {
        let half = 0.5 * self.dt;
        let [k1, k2, k3] = &self.k;
        match self.fed {
            0 => (self.t, self.y),
            1 => (self.t + half, self.y + k1 * half),
            2 => (self.t + half, self.y + k2 * half),
            _ => (self.t + self.dt, self.y + k3 * self.dt),
        }
    }

    /// Takes the derivative at [`Rk4Step::stage`]; after the fourth, the state at
    /// `t + dt`.
    pub fn feed(&mut self, derivative: &SVector<f64, N>) -> Option<SVector<f64, N>> {
        let [k1, k2, k3] = &mut self.k;
        match self.fed {
            0 => *k1 = *derivative,
            1 => *k2 = *derivative,
            2 => *k3 = *derivative,
            _ => return Some(self.y + (*k1 + (*k2 + *k3) * 2.0 + derivative) * (self.dt / 6.0)),
        }
        self.fed += 1;
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_is_fourth_order_on_exponential_decay() {
        // dy/dt = -y from 1 over 1 s: global error ~ C dt^4.
        let error = |steps: usize| {
            let dt = 1.0 / steps as f64;
            let mut y = SVector::<f64, 1>::new(1.0);
            for _ in 0..steps {
                y = rk4(0.0, &y, dt, |_, y| Ok::<_, ()>(-y)).unwrap();
            }
            (y.x - (-1.0f64).exp()).abs()
        };
        let ratio = error(10) / error(20);
        assert!((ratio - 16.0).abs() < 1.0, "{ratio}");
    }

    #[test]
    fn the_stagewise_step_is_the_written_out_tableau_bit_for_bit() {
        // A nonlinear, time-varying system, against the tableau written out by hand.
        let f = |t: f64, y: &SVector<f64, 2>| SVector::<f64, 2>::new(y.y, -y.x.sin() + t.cos());
        let (t, dt) = (0.3, 0.01);
        let y = SVector::<f64, 2>::new(0.4, -0.2);
        let half = 0.5 * dt;
        let k1 = f(t, &y);
        let k2 = f(t + half, &(y + k1 * half));
        let k3 = f(t + half, &(y + k2 * half));
        let k4 = f(t + dt, &(y + k3 * dt));
        let want = y + (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0);
        let got = rk4(t, &y, dt, |t, y| Ok::<_, ()>(f(t, y))).unwrap();
        assert_eq!(got, want);
        let mut step = Rk4Step::new(t, &y, dt);
        for stage in 0..4 {
            let (time, state) = step.stage();
            let end = step.feed(&f(time, &state));
            assert_eq!(end.is_some(), stage == 3);
            if let Some(end) = end {
                assert_eq!(end, want);
            }
        }
    }
}
