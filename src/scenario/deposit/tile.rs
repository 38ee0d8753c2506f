//! Tiling of a settled periodic deposit: `nx x ny` copies side by side across its periodic
//! faces make a valid deposit of `nx ny` times the grains (contacts across a face of the
//! original box become contacts between neighbouring tiles), with the contact history carried
//! over pair by pair if wanted. Positions are shifted by whole box sides (m); nothing else is
//! computed.

use super::Deposit;
use crate::dem::law::ContactHistory;
use crate::dem::{ContactKey, DemError, GrainState, SavedContacts};
use crate::domain::Domain;
use glam::DVec3;

impl Deposit {
    /// The deposit repeated `nx x ny` times in x and y: a valid dense deposit of `nx ny` times
    /// the grains in a periodic box `nx x ny` times as large (the original box is periodic, so
    /// contacts across its faces become contacts between neighbouring tiles). Grain `k` of tile
    /// `t = tx + nx ty` gets index and id `t N + k` (`N` grains per tile; ids `t (max id + 1) +
    /// id`) and the deposit's shape; the library is the deposit's.
    pub fn tiled(&self, nx: usize, ny: usize) -> Result<(Domain, GrainState), DemError> {
        if nx == 0 || ny == 0 {
            return Err(DemError::Parameter {
                name: "tiles per side",
                value: nx.min(ny) as f64,
                allowed: "must be at least 1",
            });
        }
        let (lo, hi) = (self.domain.lo(), self.domain.hi());
        let len = hi - lo;
        let domain = Domain::new(
            lo,
            DVec3::new(lo.x + nx as f64 * len.x, lo.y + ny as f64 * len.y, hi.z),
            [true, true, false],
        )?;
        let span = self.state.id.iter().max().map_or(0, |m| m + 1);
        let mut st = GrainState::default();
        for ty in 0..ny {
            for tx in 0..nx {
                let t = (tx + nx * ty) as u64;
                let shift = DVec3::new(tx as f64 * len.x, ty as f64 * len.y, 0.0);
                let s = &self.state;
                st.id.extend(s.id.iter().map(|&i| t * span + i));
                st.shape.extend_from_slice(&s.shape);
                st.position.extend(s.position.iter().map(|&x| x + shift));
                st.periods.extend(s.periods.iter().map(|_| [0; 3]));
                st.orientation.extend_from_slice(&s.orientation);
                st.velocity.extend_from_slice(&s.velocity);
                st.angular_velocity.extend_from_slice(&s.angular_velocity);
                st.mass.extend_from_slice(&s.mass);
                st.inertia.extend_from_slice(&s.inertia);
                st.force.extend_from_slice(&s.force);
                st.torque.extend_from_slice(&s.torque);
                st.external_force.extend_from_slice(&s.external_force);
                st.external_torque.extend_from_slice(&s.external_torque);
                st.odometer.extend_from_slice(&s.odometer);
            }
        }
        Ok((domain, st))
    }

    /// The deposit repeated `nx x ny` times with its contact history ([`Deposit::tiled`] and
    /// [`Deposit::tiled_contacts`]): every copy's grains feel the forces of the original's
    /// (to the rounding of the shifted positions), so a deposit at rest stays at rest, and
    /// its record of a buoyant re-settling holds for the copies. The spec is the original's
    /// with the sides, grains and [`DepositSpec::tiles`](super::DepositSpec::tiles)
    /// multiplied; the report (height, porosity, coordination, base load over weight) is the
    /// original's, which periodicity makes the copies' too.
    pub fn tiled_at_rest(&self, nx: usize, ny: usize) -> Result<Deposit, DemError> {
        let (domain, state) = self.tiled(nx, ny)?;
        let contacts = self.tiled_contacts(nx, ny)?;
        let mut spec = self.spec.clone();
        spec.side = [domain.lengths().x, domain.lengths().y];
        spec.grains = state.len();
        spec.tiles = [spec.tiles[0] * nx, spec.tiles[1] * ny];
        Ok(Deposit {
            spec,
            domain,
            library: self.library.clone(),
            state,
            report: self.report,
            contacts,
            resettled: self.resettled,
        })
    }

    /// The saved contact history of [`Deposit::tiled`]`(nx, ny)`: every contact of the
    /// periodic deposit in every tile, so that the tiled deposit starts with its shear springs
    /// loaded as the original's (without them it sags and rings while they take up load
    /// again). A contact of ids `a < b` whose separation crosses `m` small-box periods (`m =
    /// k + P_b - P_a` for key shift `k` and the grains' periods `P`) joins `a` of tile
    /// `(tx, ty)` to `b` of tile `(tx + m_x, ty + m_y)` taken modulo the tiles, across
    /// `floor((tx + m_x) / nx)` (and alike in y) periods of the tiled box. Keys whose ids come
    /// out in the other order are swapped, with the shift and the history negated (the history
    /// is that of body 2 relative to body 1). Wall contacts repeat per tile.
    pub fn tiled_contacts(&self, nx: usize, ny: usize) -> Result<SavedContacts, DemError> {
        if nx == 0 || ny == 0 {
            return Err(DemError::Parameter {
                name: "tiles per side",
                value: nx.min(ny) as f64,
                allowed: "must be at least 1",
            });
        }
        let s = &self.state;
        let n = s.len();
        let span = s.id.iter().max().map_or(0, |m| m + 1);
        let index: std::collections::HashMap<u64, usize> =
            s.id.iter().enumerate().map(|(k, &id)| (id, k)).collect();
        let (nx_i, ny_i) = (nx as i64, ny as i64);
        let mut pairs = Vec::with_capacity(self.contacts.pairs.len() * nx * ny);
        for &(key, hist) in &self.contacts.pairs {
            let (Some(&ia), Some(&ib)) = (index.get(&key.a), index.get(&key.b)) else {
                return Err(DemError::State(format!(
                    "saved contact of ids {} and {} names a grain the deposit lacks",
                    key.a, key.b
                )));
            };
            let (pa, pb) = (s.periods[ia], s.periods[ib]);
            let m = [
                (key.shift[0] + pb[0] - pa[0]) as i64,
                (key.shift[1] + pb[1] - pa[1]) as i64,
            ];
            for ty in 0..ny_i {
                for tx in 0..nx_i {
                    let (bx, by) = (tx + m[0], ty + m[1]);
                    let t_a = (tx + nx_i * ty) as u64;
                    let t_b = (bx.rem_euclid(nx_i) + nx_i * by.rem_euclid(ny_i)) as u64;
                    let shift = [
                        bx.div_euclid(nx_i) as i32,
                        by.div_euclid(ny_i) as i32,
                        key.shift[2] + pb[2] - pa[2],
                    ];
                    let (a, b) = (t_a * span + key.a, t_b * span + key.b);
                    pairs.push(if a < b {
                        (ContactKey { a, b, shift }, hist)
                    } else {
                        (
                            ContactKey {
                                a: b,
                                b: a,
                                shift: shift.map(|v| -v),
                            },
                            ContactHistory {
                                shear: -hist.shear,
                                roll: -hist.roll,
                            },
                        )
                    });
                }
            }
        }
        pairs.sort_unstable_by_key(|p| p.0);
        let mut walls = Vec::with_capacity(self.contacts.walls.len() * nx * ny);
        for t in 0..nx * ny {
            walls.extend(
                self.contacts
                    .walls
                    .iter()
                    .map(|&(k, w, h)| ((t * n) as u32 + k, w, h)),
            );
        }
        Ok(SavedContacts { pairs, walls })
    }
}
