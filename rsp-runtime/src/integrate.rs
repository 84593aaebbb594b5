//! Fixed-step integration.

use nalgebra::SVector;

/// One classical fourth-order Runge–Kutta step of `dy/dt = f(t, y)` from time `t` [s]
/// over `dt` [s].
///
/// `f` is fallible so that a model error at any stage ends the step; nothing allocates.
pub fn rk4<const N: usize, E>(
    t: f64,
    y: &SVector<f64, N>,
    dt: f64,
    mut f: impl FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
) -> Result<SVector<f64, N>, E> {
    let k1 = f(t, y)?;
    rk4_from(t, y, &k1, dt, f)
}

/// [`rk4`] with its first stage `k1 = f(t, y)` already evaluated (by a caller that needs
/// more than the derivative at `(t, y)`); the same arithmetic, bit for bit.
pub fn rk4_from<const N: usize, E>(
    t: f64,
    y: &SVector<f64, N>,
    k1: &SVector<f64, N>,
    dt: f64,
    mut f: impl FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
) -> Result<SVector<f64, N>, E> {
    let half = 0.5 * dt;
    let k2 = f(t + half, &(y + k1 * half))?;
    let k3 = f(t + half, &(y + k2 * half))?;
    let k4 = f(t + dt, &(y + k3 * dt))?;
    Ok(y + (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0))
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
}
