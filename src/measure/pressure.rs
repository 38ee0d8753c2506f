//! The excess pore pressure of a volume, taken at its centre's height.
//!
//! NOTES defines it as the mean SPH pressure minus hydrostatic over the fluid inside. The
//! particles lie in rows one spacing `dp` apart, so the mean belongs to the particles' mean
//! height, not the centre's: a slab two spacings thick holds two rows, whose mean height is
//! anywhere within `dp / 2` of its centre. The reference `r_u` divides by (the contact stress,
//! or the buoyant weight above) belongs to the centre. At shallow depth the difference is a
//! large part of the ratio: `dp / 2` is 2 mm against 5 mm of soil above the quick scenario's
//! shallowest slab. So each particle's excess is fitted by least squares as a linear function
//! of its height, and the fit is read at the centre. Where the particles hardly spread in
//! height (one row), the fit has no slope to speak of and the mean is taken.

/// Sums for the least-squares line `e = a + b dz` through particles at heights `dz` (m)
/// above a volume's centre with excess pressures `e` (Pa).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct CentreFit {
    n: f64,
    z: f64,
    e: f64,
    zz: f64,
    ze: f64,
}

impl CentreFit {
    pub(crate) fn add(&mut self, dz: f64, e: f64) {
        self.n += 1.0;
        self.z += dz;
        self.e += e;
        self.zz += dz * dz;
        self.ze += dz * e;
    }

    /// Particles added.
    pub(crate) fn count(&self) -> u32 {
        self.n as u32
    }

    /// The fit at the centre (Pa): the line's value at `dz = 0` where the heights' standard
    /// deviation is at least `spread` (m), the mean otherwise; NaN without particles.
    pub(crate) fn at_centre(&self, spread: f64) -> f64 {
        if self.n == 0.0 {
            return f64::NAN;
        }
        let (zm, em) = (self.z / self.n, self.e / self.n);
        let szz = self.zz - self.n * zm * zm;
        if szz < self.n * spread * spread {
            return em;
        }
        let b = (self.ze - self.n * zm * em) / szz;
        em - b * zm
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_is_read_at_the_centre_and_one_row_gives_its_mean() {
        // Two rows, 4 mm apart, off-centre by 1.3 mm: a line through them is read exactly.
        let line = |dz: f64| 1500.0 - 2.9e4 * dz;
        let mut fit = CentreFit::default();
        for k in 0..25 {
            for z in [-0.0007, 0.0033] {
                // A jitter of the heights changes nothing for a line.
                let dz = z + 1e-5 * ((k * 7 % 5) as f64 - 2.0);
                fit.add(dz, line(dz));
            }
        }
        assert_eq!(fit.count(), 50);
        assert!((fit.at_centre(0.001) - line(0.0)).abs() < 1e-9 * line(0.0));
        // One row with a jitter: the mean, not an extrapolation on a jitter's slope.
        let mut row = CentreFit::default();
        let mut sum = 0.0;
        for k in 0..25 {
            let dz = 0.0017 + 1e-5 * ((k * 3 % 7) as f64 - 3.0);
            let e = line(dz) + if k % 2 == 0 { 40.0 } else { -40.0 };
            row.add(dz, e);
            sum += e;
        }
        assert!((row.at_centre(0.001) - sum / 25.0).abs() < 1e-9 * sum);
        assert!(CentreFit::default().at_centre(0.001).is_nan());
    }
}
