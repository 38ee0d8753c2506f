//! The shaking table's base motion (paper Section 4, NOTES "Conventions"): one signal, the
//! prescribed acceleration `a(t) = A env(t) sin(2 pi f (t - t_0))` along a direction, and its
//! closed-form integrals, the velocity and displacement that the DEM base wall and the SPH base
//! dummies both follow ([`BaseMotion`]). Model units (m, s, m/s^2, Hz).
//!
//! The envelope is linear by pieces: 0 -> 1 from the start to `ramp_up_end`, 1 until
//! `hold_end`, 1 -> 0 until `ramp_down_end`, 0 after ([`Envelope`]). The table starts at rest at
//! its origin, `v(t_0) = 0` and `u(t_0) = 0` (a table cannot jump), and each piece's velocity and
//! displacement are the exact integrals of the previous piece's end values. That fixes every
//! constant; what remains free is where the breakpoints fall. On a linear ramp of length `T`
//! the velocity is `A [sin(wt) / w^2 - t cos(wt) / w] / T`, and at its end it carries, besides
//! the hold's `-A cos(wt) / w`, a constant `A sin(wT) / (w^2 T)`: a mean velocity, which drifts
//! the table away by that much per second of hold. It vanishes when `f T` is a whole number of
//! half periods, and so does the velocity left after the ramp-down. So the breakpoints must
//! lie on half periods, and neither ramp may be empty (a step to or from full amplitude leaves
//! a velocity of order `A / w`): [`BaseMotion::drift`] is the mean velocity a choice leaves,
//! and the scenario refuses any but zero. The paper's envelope does: 4.5, 12 and 13 s at 3 to 6 Hz (prototype)
//! are all whole half periods. The displacement then keeps a constant offset of at most
//! `4 A / (w^3 T)` during the hold (a shift of the centre, not a drift).

use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// Breakpoints of the linear envelope, as times (s) after the start of shaking.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Envelope {
    /// End of the ramp from 0 to 1 (s).
    pub ramp_up_end: f64,
    /// End of the constant amplitude (s).
    pub hold_end: f64,
    /// End of the ramp from 1 to 0 (s); the envelope is 0 after it.
    pub ramp_down_end: f64,
}

impl Envelope {
    /// The envelope's value at time `tau` (s) after the start, in [0, 1].
    pub fn at(&self, tau: f64) -> f64 {
        let [a, b, c] = [self.ramp_up_end, self.hold_end, self.ramp_down_end];
        if tau <= 0.0 || tau >= c {
            0.0
        } else if tau < a {
            tau / a
        } else if tau <= b {
            1.0
        } else {
            (c - tau) / (c - b)
        }
    }

    /// The pieces `(start, end, p, q)` on which the envelope is `p + q tau`.
    fn pieces(&self) -> [(f64, f64, f64, f64); 4] {
        let [a, b, c] = [self.ramp_up_end, self.hold_end, self.ramp_down_end];
        let down = if c > b { 1.0 / (c - b) } else { 0.0 };
        let up = if a > 0.0 { 1.0 / a } else { 0.0 };
        [
            (0.0, a, 0.0, up),
            (a, b, 1.0, 0.0),
            (b, c, c * down, -down),
            (c, f64::INFINITY, 0.0, 0.0),
        ]
    }

    /// Whether the breakpoints are ordered, finite and non-negative, with a positive end.
    pub fn is_valid(&self) -> bool {
        let [a, b, c] = [self.ramp_up_end, self.hold_end, self.ramp_down_end];
        [a, b, c].iter().all(|v| v.is_finite()) && 0.0 <= a && a <= b && b <= c && c > 0.0
    }
}

/// The prescribed base motion: acceleration amplitude `amplitude` (m/s^2) at `frequency` (Hz)
/// along the unit `direction`, under `envelope`, starting at model time `start` (s). Before the
/// start the base is at rest at its origin. A plain value: the integrals are evaluated from the
/// definition at every call (a few dozen trigonometric evaluations, once per step).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BaseMotion {
    pub amplitude: f64,
    pub frequency: f64,
    pub direction: DVec3,
    pub envelope: Envelope,
    pub start: f64,
}

/// Displacement (m), velocity (m/s) and acceleration (m/s^2) along the direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    pub displacement: f64,
    pub velocity: f64,
    pub acceleration: f64,
}

impl BaseMotion {
    /// A base at rest (zero amplitude), for a run that does not shake.
    pub fn none() -> BaseMotion {
        BaseMotion {
            amplitude: 0.0,
            frequency: 0.0,
            direction: DVec3::X,
            envelope: Envelope {
                ramp_up_end: 0.0,
                hold_end: 0.0,
                ramp_down_end: 1.0,
            },
            start: 0.0,
        }
    }

    /// The motion along the direction at model time `t` (s).
    pub fn at(&self, t: f64) -> Kinematics {
        let tau = t - self.start;
        if tau <= 0.0 || self.amplitude == 0.0 {
            return Kinematics {
                displacement: 0.0,
                velocity: 0.0,
                acceleration: 0.0,
            };
        }
        let w = TAU * self.frequency;
        let (mut v0, mut u0) = (0.0, 0.0);
        for (t0, t1, p, q) in self.envelope.pieces() {
            if t1 <= t0 {
                continue;
            }
            if tau <= t1 {
                return Kinematics {
                    velocity: v0 + self.velocity_gain(w, p, q, t0, tau),
                    displacement: u0 + self.displacement_gain(w, p, q, t0, tau, v0),
                    acceleration: self.amplitude * (p + q * tau) * (w * tau).sin(),
                };
            }
            let dv = self.velocity_gain(w, p, q, t0, t1);
            u0 += self.displacement_gain(w, p, q, t0, t1, v0);
            v0 += dv;
        }
        unreachable!("the last piece is unbounded")
    }

    /// The motion as vectors: displacement (m), velocity (m/s), acceleration (m/s^2).
    pub fn vectors(&self, t: f64) -> [DVec3; 3] {
        let k = self.at(t);
        [
            self.direction * k.displacement,
            self.direction * k.velocity,
            self.direction * k.acceleration,
        ]
    }

    /// The velocity gained from `t0` to `t` on a piece `p + q tau` of the envelope:
    /// `A int_t0^t (p + q s) sin(ws) ds`.
    fn velocity_gain(&self, w: f64, p: f64, q: f64, t0: f64, t: f64) -> f64 {
        // Primitives: int sin(ws) = -cos(ws)/w, int s sin(ws) = sin(ws)/w^2 - s cos(ws)/w.
        let c = |s: f64| -(w * s).cos() / w;
        let s1 = |s: f64| (w * s).sin() / (w * w) - s * (w * s).cos() / w;
        self.amplitude * (p * (c(t) - c(t0)) + q * (s1(t) - s1(t0)))
    }

    /// The displacement gained from `t0` to `t` on that piece, starting at velocity `v0`.
    fn displacement_gain(&self, w: f64, p: f64, q: f64, t0: f64, t: f64, v0: f64) -> f64 {
        let c = |s: f64| -(w * s).cos() / w;
        let s1 = |s: f64| (w * s).sin() / (w * w) - s * (w * s).cos() / w;
        // Primitives of the two above: -sin(ws)/w^2 and -2 cos(ws)/w^3 - s sin(ws)/w^2.
        let ci = |s: f64| -(w * s).sin() / (w * w);
        let s2 = |s: f64| -2.0 * (w * s).cos() / (w * w * w) - s * (w * s).sin() / (w * w);
        let d = t - t0;
        v0 * d
            + self.amplitude
                * (p * (ci(t) - ci(t0) - c(t0) * d) + q * (s2(t) - s2(t0) - s1(t0) * d))
    }

    /// The mean velocity (m/s) that the breakpoints leave over the hold, `A sin(w T_up) /
    /// (w^2 T_up)`, and the velocity left after the ramp-down: zero (to round-off) when every
    /// breakpoint is a whole number of half periods (module doc). The larger in magnitude.
    pub fn drift(&self) -> f64 {
        if self.amplitude == 0.0 {
            return 0.0;
        }
        let w = TAU * self.frequency;
        let e = self.envelope;
        let hold = if e.ramp_up_end > 0.0 {
            self.amplitude * (w * e.ramp_up_end).sin() / (w * w * e.ramp_up_end)
        } else {
            // A step to full amplitude: the hold's mean velocity is `A cos(0) / w`.
            self.amplitude / w
        };
        let end = self.at(self.start + e.ramp_down_end).velocity;
        if hold.abs() >= end.abs() { hold } else { end }
    }

    /// Peak velocity (m/s) and displacement (m) of the steady sine at full amplitude, `A / w`
    /// and `A / w^2`.
    pub fn peaks(&self) -> (f64, f64) {
        let w = TAU * self.frequency;
        (self.amplitude / w, self.amplitude / (w * w))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_model(f_proto: f64) -> BaseMotion {
        // 0.25 g at 30 g: prototype times / 30, frequency and acceleration x 30.
        BaseMotion {
            amplitude: 0.25 * 9.81 * 30.0,
            frequency: f_proto * 30.0,
            direction: DVec3::X,
            envelope: Envelope {
                ramp_up_end: 4.5 / 30.0,
                hold_end: 12.0 / 30.0,
                ramp_down_end: 13.0 / 30.0,
            },
            start: 0.01,
        }
    }

    /// `int_a^b f` by 8-point Gauss-Legendre on `n` equal panels: independent of the closed
    /// form.
    fn gauss(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
        // Nodes and weights of 8-point Gauss-Legendre on [-1, 1] (symmetric pairs).
        const X: [f64; 4] = [
            0.183_434_642_495_649_8,
            0.525_532_409_916_329,
            0.796_666_477_413_626_7,
            0.960_289_856_497_536_3,
        ];
        const W: [f64; 4] = [
            0.362_683_783_378_362,
            0.313_706_645_877_887_3,
            0.222_381_034_453_374_5,
            0.101_228_536_290_376_3,
        ];
        let h = (b - a) / n as f64;
        (0..n)
            .map(|k| {
                let m = a + (k as f64 + 0.5) * h;
                let r = 0.5 * h;
                (0..4)
                    .map(|i| W[i] * (f(m - r * X[i]) + f(m + r * X[i])))
                    .sum::<f64>()
                    * r
            })
            .sum()
    }

    #[test]
    fn velocity_and_displacement_are_the_integrals_of_the_signal() {
        let m = paper_model(3.0);
        let acc = |t: f64| m.at(t).acceleration;
        // Quadrature panels aligned with the breakpoints so the kinks fall on panel edges.
        let e = m.envelope;
        let marks = [
            0.0,
            m.start,
            m.start + e.ramp_up_end,
            m.start + e.hold_end,
            m.start + e.ramp_down_end,
            0.5,
        ];
        let (vp, up) = m.peaks();
        // The reference sums 1,600 panels of 8 nodes: its own round-off is about 1e-13 of the
        // peaks, and its truncation (degree 15 on 1/20 of a period) far below that.
        let mut v = 0.0;
        let mut u = 0.0;
        for w in marks.windows(2) {
            // Substeps inside each piece: compare at many interior points.
            let k = 40;
            for j in 0..k {
                let a = w[0] + (w[1] - w[0]) * j as f64 / k as f64;
                let b = w[0] + (w[1] - w[0]) * (j + 1) as f64 / k as f64;
                // u(b) = u(a) + v(a) (b - a) + int_a^b (b - s) a(s) ds.
                u += v * (b - a) + gauss(|s| (b - s) * acc(s), a, b, 8);
                v += gauss(acc, a, b, 8);
                let exact = m.at(b);
                assert!(
                    (exact.velocity - v).abs() < 1e-12 * vp,
                    "t {b}: v {} against {v}",
                    exact.velocity
                );
                assert!(
                    (exact.displacement - u).abs() < 1e-12 * up,
                    "t {b}: u {} against {u}",
                    exact.displacement
                );
            }
        }
    }

    #[test]
    fn the_papers_envelope_does_not_drift_and_an_off_period_one_does() {
        for f in [3.0, 4.0, 5.0, 6.0] {
            let m = paper_model(f);
            let (vp, up) = m.peaks();
            assert!(m.drift().abs() < 1e-12 * vp, "{f} Hz: drift {}", m.drift());
            // After the end the table is at rest, near its origin (within the offset bound).
            let end = m.at(m.start + m.envelope.ramp_down_end + 0.05);
            assert!(end.velocity.abs() < 1e-12 * vp);
            let bound = 4.0 * m.amplitude / ((TAU * m.frequency).powi(3) * m.envelope.ramp_up_end);
            assert!(end.displacement.abs() <= bound + 1e-12 * up, "{f} Hz");
            // Mean velocity over the hold's whole periods is zero.
            let t0 = m.start + m.envelope.ramp_up_end;
            let cycles = 10.0;
            let mean = gauss(|t| m.at(t).velocity, t0, t0 + cycles / m.frequency, 400)
                / (cycles / m.frequency);
            assert!(mean.abs() < 1e-10 * vp, "{f} Hz: mean velocity {mean}");
        }
        // A ramp of 4.4 s at 3 Hz ends 0.2 of a period off: the hold drifts at the predicted
        // mean velocity.
        let mut m = paper_model(3.0);
        m.envelope.ramp_up_end = 4.4 / 30.0;
        let t0 = m.start + m.envelope.ramp_up_end;
        let period = 1.0 / m.frequency;
        let mean = gauss(|t| m.at(t).velocity, t0, t0 + 10.0 * period, 400) / (10.0 * period);
        assert!(m.drift().abs() > 1e-3 * m.peaks().0);
        assert!(
            (mean - m.drift()).abs() < 1e-9 * m.peaks().0,
            "{mean} {}",
            m.drift()
        );
    }

    #[test]
    fn before_the_start_and_without_amplitude_the_base_is_at_rest() {
        let m = paper_model(3.0);
        assert_eq!(m.at(0.0).velocity, 0.0);
        assert_eq!(m.at(m.start).displacement, 0.0);
        assert_eq!(BaseMotion::none().at(1.0).displacement, 0.0);
        // Starts smoothly: the velocity grows from zero, no jump.
        let dt = 1e-7;
        let k = m.at(m.start + dt);
        assert!(k.velocity.abs() < m.amplitude * dt * dt * 1e3);
        assert_eq!(m.envelope.at(0.5 * m.envelope.ramp_up_end), 0.5);
        assert!(m.envelope.is_valid());
    }
}
