//! The grain-fluid pairs of the exchange, kept between steps in a list with a skin.
//!
//! Every pass of the exchange (Eq. 10 at the fluid, Eqs. 20-21 at the grains, Eq. 26 back onto
//! the fluid) sums over the pairs of a fluid particle and a grain (or ghost grain) closer than
//! the kernel's support `2h`. The list holds every pair closer than `2h + skin` when it was
//! built, and is rebuilt once a fluid particle or a grain has moved more than `skin / 2` since:
//! until then no pair can have come within `2h` unlisted. A pair further than `2h` weighs
//! exactly zero, so the listed pairs outside the support add nothing.
//!
//! Each pair's vector is the nearest periodic image of the difference of the two wrapped
//! positions ([`Nearest`]), and the exchange requires every periodic side to be at least `4h`, so that a
//! pair meets through one image only. The lists are in a canonical order, fluid-major
//! (each fluid particle's grain slots ascending) and grain-major (each slot's fluid particles
//! ascending), so every sum runs in an order that depends neither on the thread count nor on
//! when the list was last built: the same state gives the same bits after a restore, whose
//! first step rebuilds the list.

use crate::domain::Domain;
use glam::DVec3;
use rayon::prelude::*;

/// The skin of the pair list over the smoothing length `h`. The list holds
/// `(1 + skin / 2h)^3` times the pairs inside the support; a rebuild, once something has moved
/// `skin / 2` (0.25 mm: about 2,000 steps of a deposit shaken at 0.13 m/s), costs a few
/// passes.
pub(crate) const PAIR_SKIN: f64 = 0.1;

/// The nearest periodic image of a difference of two wrapped positions (m), which is under
/// a period along each periodic axis: one compare per side in place of
/// [`Domain::min_image`]'s rounding (a library call on baseline x86-64), with the same bits
/// wherever the two differ by other than half a period.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Nearest {
    half: DVec3,
    len: DVec3,
}

impl Nearest {
    pub(crate) fn new(domain: &Domain) -> Nearest {
        let len = domain.lengths();
        let p = domain.periodic();
        let half = |k: usize| if p[k] { 0.5 * len[k] } else { f64::INFINITY };
        Nearest {
            half: DVec3::new(half(0), half(1), half(2)),
            len,
        }
    }

    #[inline(always)]
    pub(crate) fn of(&self, mut d: DVec3) -> DVec3 {
        if d.x > self.half.x {
            d.x -= self.len.x;
        } else if d.x < -self.half.x {
            d.x += self.len.x;
        }
        if d.y > self.half.y {
            d.y -= self.len.y;
        } else if d.y < -self.half.y {
            d.y += self.len.y;
        }
        if d.z > self.half.z {
            d.z -= self.len.z;
        } else if d.z < -self.half.z {
            d.z += self.len.z;
        }
        d
    }
}

/// The pairs within `2h + skin` at the last build, in both orders.
#[derive(Debug, Default)]
pub(crate) struct PairList {
    /// Fluid-major: the pairs of fluid particle `i` are `f_start[i]..f_start[i + 1]`, their
    /// grain slots (grains, then ghosts) in `slot`.
    pub(crate) f_start: Vec<u32>,
    pub(crate) slot: Vec<u32>,
    /// The fluid particle of each fluid-major pair.
    pub(crate) fluid: Vec<u32>,
    /// Grain-major: the pairs of slot `s` are `g_start[s]..g_start[s + 1]`, each as its index
    /// in the fluid-major arrays (`g_pair`) and its fluid particle (`g_fluid`).
    pub(crate) g_start: Vec<u32>,
    pub(crate) g_pair: Vec<u32>,
    pub(crate) g_fluid: Vec<u32>,
    /// Positions at the build (m): fluid, and the real grains (ghosts follow them).
    fx0: Vec<DVec3>,
    gx0: Vec<DVec3>,
    /// Builds so far.
    pub(crate) builds: u64,
}

impl PairList {
    /// Whether the list must be built for fluid at `fx` and real grains at `gx` (wrapped, m):
    /// never built, other counts, or something moved more than `skin / 2` since.
    pub(crate) fn stale(&self, near: &Nearest, fx: &[DVec3], gx: &[DVec3], skin: f64) -> bool {
        if self.builds == 0 || fx.len() != self.fx0.len() || gx.len() != self.gx0.len() {
            return true;
        }
        let limit = 0.25 * skin * skin;
        let moved = |x: &[DVec3], x0: &[DVec3]| {
            x.par_iter()
                .zip(x0)
                .any(|(a, b)| near.of(*a - *b).length_squared() > limit)
        };
        moved(fx, &self.fx0) || moved(gx, &self.gx0)
    }

    /// Builds the list for fluid at `fx` and slots at `slots` (wrapped, m; the first `n_real`
    /// are grains, the rest their ghosts), pairs closer than `reach` (m).
    pub(crate) fn build(
        &mut self,
        domain: &Domain,
        fx: &[DVec3],
        slots: &[DVec3],
        n_real: usize,
        reach: f64,
    ) {
        let bins = Bins::new(domain, slots, reach);
        let nearest = Nearest::new(domain);
        let reach2 = reach * reach;
        let per_fluid: Vec<Vec<u32>> = fx
            .par_iter()
            .map(|&x| {
                let mut near = Vec::new();
                bins.for_each_near(x, |s| {
                    if nearest.of(x - slots[s as usize]).length_squared() < reach2 {
                        near.push(s);
                    }
                });
                near.sort_unstable();
                near
            })
            .collect();
        self.f_start.clear();
        self.slot.clear();
        self.fluid.clear();
        self.f_start.push(0);
        for (i, near) in per_fluid.iter().enumerate() {
            self.slot.extend_from_slice(near);
            self.fluid.extend(std::iter::repeat_n(i as u32, near.len()));
            self.f_start.push(self.slot.len() as u32);
        }
        // The transpose, filled in fluid order: each slot's pairs by fluid index ascending.
        let ns = slots.len();
        self.g_start.clear();
        self.g_start.resize(ns + 1, 0);
        for &s in &self.slot {
            self.g_start[s as usize + 1] += 1;
        }
        for s in 0..ns {
            self.g_start[s + 1] += self.g_start[s];
        }
        let mut fill: Vec<u32> = self.g_start[..ns].to_vec();
        self.g_pair.clear();
        self.g_pair.resize(self.slot.len(), 0);
        self.g_fluid.clear();
        self.g_fluid.resize(self.slot.len(), 0);
        for i in 0..fx.len() {
            for k in self.f_start[i]..self.f_start[i + 1] {
                let s = self.slot[k as usize] as usize;
                let at = fill[s] as usize;
                self.g_pair[at] = k;
                self.g_fluid[at] = i as u32;
                fill[s] += 1;
            }
        }
        self.fx0.clear();
        self.fx0.extend_from_slice(fx);
        self.gx0.clear();
        self.gx0.extend_from_slice(&slots[..n_real]);
        self.builds += 1;
    }

    /// Pairs listed.
    pub(crate) fn len(&self) -> usize {
        self.slot.len()
    }
}

/// Slots binned in cells at least `reach` wide, for the build's search. A periodic axis of
/// fewer than three cells is searched whole (each cell once), which the nearest-image test
/// needs when the side is under three reaches; heights outside the domain go to its end cells.
struct Bins {
    lo: DVec3,
    size: DVec3,
    n: [usize; 3],
    periodic: [bool; 3],
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Bins {
    fn new(domain: &Domain, x: &[DVec3], reach: f64) -> Bins {
        let (lo, len) = (domain.lo(), domain.lengths());
        let mut n = [1usize; 3];
        let mut size = DVec3::ZERO;
        for k in 0..3 {
            n[k] = ((len[k] / reach).floor() as usize).max(1);
            size[k] = len[k] / n[k] as f64;
        }
        let mut b = Bins {
            lo,
            size,
            n,
            periodic: domain.periodic(),
            start: vec![0; n[0] * n[1] * n[2] + 1],
            items: vec![0; x.len()],
        };
        let cells: Vec<usize> = x.iter().map(|p| b.flat(b.cell(*p))).collect();
        for &c in &cells {
            b.start[c + 1] += 1;
        }
        for c in 0..b.start.len() - 1 {
            b.start[c + 1] += b.start[c];
        }
        let mut fill: Vec<u32> = b.start.clone();
        for (s, &c) in cells.iter().enumerate() {
            b.items[fill[c] as usize] = s as u32;
            fill[c] += 1;
        }
        b
    }

    fn cell(&self, x: DVec3) -> [usize; 3] {
        let mut c = [0usize; 3];
        for k in 0..3 {
            let f = ((x[k] - self.lo[k]) / self.size[k]).floor();
            c[k] = f.clamp(0.0, (self.n[k] - 1) as f64) as usize;
        }
        c
    }

    fn flat(&self, c: [usize; 3]) -> usize {
        (c[2] * self.n[1] + c[1]) * self.n[0] + c[0]
    }

    /// Calls `f` with every slot in the cells around `x`'s, each once.
    fn for_each_near(&self, x: DVec3, mut f: impl FnMut(u32)) {
        let c = self.cell(x);
        let range = |k: usize| -> Vec<usize> {
            let n = self.n[k];
            if self.periodic[k] && n < 3 {
                (0..n).collect()
            } else if self.periodic[k] {
                vec![(c[k] + n - 1) % n, c[k], (c[k] + 1) % n]
            } else {
                (c[k].saturating_sub(1)..=(c[k] + 1).min(n - 1)).collect()
            }
        };
        let (rx, ry, rz) = (range(0), range(1), range(2));
        for &z in &rz {
            for &y in &ry {
                for &xx in &rx {
                    let cell = self.flat([xx, y, z]);
                    for &s in &self.items[self.start[cell] as usize..self.start[cell + 1] as usize]
                    {
                        f(s);
                    }
                }
            }
        }
    }
}
