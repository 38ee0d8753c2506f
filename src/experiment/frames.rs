//! The run's ParaView frames (`io::vtk`): one at the saturated state, then every
//! `output.vtk_every_s` of model time and at the run's end, with the grains' displacements
//! taken from their unwrapped centroids at the shaking's start (zero before it).

use crate::io::IoError;
use crate::io::vtk::{FluidView, Series};
use crate::sph::excess_pressure;
use crate::step::Simulation;
use glam::DVec3;
use std::path::Path;

/// What a checkpoint keeps of the frames: the times written, when the next is due, the
/// displacements' origin.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FramesState {
    times: Vec<f64>,
    next: f64,
    reference: Option<Vec<DVec3>>,
}

impl FramesState {
    /// Whether it fits a run of `grains` grains.
    pub fn fits(&self, grains: usize) -> bool {
        self.reference.as_ref().is_none_or(|r| r.len() == grains)
    }
}

/// The frames of one run (module doc); does nothing when the scenario asks for none.
pub struct Frames {
    series: Option<Series>,
    every: f64,
    next: f64,
    reference: Option<Vec<DVec3>>,
    /// The free surface of the fluid's mass (m) and the fluid's rest density (kg/m^3), for the
    /// excess pore pressure.
    surface: f64,
    rho0: f64,
    excess: Vec<f64>,
}

impl Frames {
    /// Frames into `folder/vtk` every `every` (s, model), if any.
    pub fn new(
        folder: &Path,
        every: Option<f64>,
        surface: f64,
        rho0: f64,
    ) -> Result<Frames, IoError> {
        let series = match every {
            Some(_) => Some(Series::create(&folder.join("vtk"))?),
            None => None,
        };
        Ok(Frames {
            series,
            every: every.unwrap_or(f64::INFINITY),
            next: f64::NEG_INFINITY,
            reference: None,
            surface,
            rho0,
            excess: Vec::new(),
        })
    }

    /// What a checkpoint keeps of them.
    pub fn state(&self) -> FramesState {
        FramesState {
            times: self
                .series
                .as_ref()
                .map_or(Vec::new(), |s| s.times().to_vec()),
            next: self.next,
            reference: self.reference.clone(),
        }
    }

    /// The frames of a resumed run from what its checkpoint kept (the index rewritten to the
    /// frames written by then).
    pub fn restore(
        folder: &Path,
        every: Option<f64>,
        surface: f64,
        rho0: f64,
        state: FramesState,
    ) -> Result<Frames, IoError> {
        let mut f = Frames::new(folder, None, surface, rho0)?;
        if every.is_some() {
            f.series = Some(Series::restore(&folder.join("vtk"), state.times, true)?);
            f.every = every.unwrap_or(f64::INFINITY);
        }
        f.next = state.next;
        f.reference = state.reference;
        Ok(f)
    }

    /// Takes the grains' present unwrapped centroids as the displacements' origin.
    pub fn set_reference(&mut self, sim: &Simulation) {
        let st = sim.dem().state();
        let l = sim.dem().config().domain.lengths();
        self.reference = Some(
            (0..st.len())
                .map(|a| {
                    let p = st.periods[a];
                    st.position[a] + DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) * l
                })
                .collect(),
        );
    }

    /// Writes a frame if one is due at the present time.
    pub fn due(&mut self, sim: &Simulation) -> Result<(), IoError> {
        if sim.time() >= self.next - 0.5 * sim.dt() {
            self.write(sim)?;
        }
        Ok(())
    }

    /// Writes a frame now (and counts the next from here).
    pub fn write(&mut self, sim: &Simulation) -> Result<(), IoError> {
        let Some(series) = self.series.as_mut() else {
            return Ok(());
        };
        if series.last_time() == Some(sim.time()) {
            return Ok(());
        }
        let f = sim.fluid();
        let g = sim.gravity();
        self.excess.clear();
        self.excess.extend(
            (0..f.len()).map(|i| {
                excess_pressure(f.pressure[i], f.position[i].z, self.rho0, g, self.surface)
            }),
        );
        let fluid = FluidView {
            fluid: f,
            excess: &self.excess,
        };
        series.write(
            sim.time(),
            sim.dem(),
            self.reference.as_deref(),
            Some(fluid),
        )?;
        self.next = sim.time() + self.every;
        Ok(())
    }

    /// Frames written so far.
    pub fn len(&self) -> usize {
        self.series.as_ref().map_or(0, Series::len)
    }

    /// Whether none was written.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
