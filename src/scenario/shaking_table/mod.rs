//! The shaking-table experiment of paper Section 4 as one scenario (`quicksand-scenario-1`):
//! what a user writes, every value of Table 1 and NOTES a documented default, units in the key
//! names (mm, s, Pa, g; model or prototype as each key says). [`Scenario`] is plain data with
//! serde's names; [`Scenario::check`] refuses what cannot run (naming the key, the value and
//! what is allowed) and turns it into the builders' inputs ([`Plan`]: the deposit spec, the
//! saturation with its base motion, gravity, the phases' lengths). Reading the file, with the
//! line of each key, is `io::scenario`; running it is `experiment`.
//!
//! Centrifuge scaling (NOTES "Conventions"): the model runs at `gravity.g_level = N`; lengths
//! and times are `N` times larger in the prototype, accelerations and frequencies `N` times
//! smaller. Shaking keys are prototype values (as the paper gives them); grain and fluid keys
//! are model values (grain size is not scaled).

mod check;
mod deposit_keys;

use crate::coupling::exchange::GrainPressure;
use crate::dem::NormalModel;
pub use check::{Drainage, Plan, ScenarioError};
use serde::{Deserialize, Serialize};

/// The file format tag a scenario must carry.
pub const FORMAT: &str = "quicksand-scenario-1";

/// A scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Must be [`FORMAT`].
    pub format: String,
    /// A name for the run folder and the plots.
    #[serde(default = "default_name")]
    pub name: String,
    #[serde(default)]
    pub deposit: DepositKeys,
    #[serde(default)]
    pub contact: ContactKeys,
    #[serde(default)]
    pub fluid: FluidKeys,
    #[serde(default)]
    pub coupling: CouplingKeys,
    #[serde(default)]
    pub steps: StepKeys,
    #[serde(default)]
    pub gravity: GravityKeys,
    #[serde(default)]
    pub shaking: ShakingKeys,
    #[serde(default)]
    pub output: OutputKeys,
    #[serde(default)]
    pub estimate: EstimateKeys,
}

fn default_name() -> String {
    "experiment".to_string()
}

/// `[deposit]`: how the deposit is made (generated and settled dry, then re-settled under
/// buoyancy), or the saved deposit it starts from. Model units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DepositKeys {
    /// A saved deposit (`quicksand-deposit-1`, relative to the scenario's folder) to start from
    /// instead of generating one; its spec must match the keys below (which record how it was
    /// made). Empty: generate.
    pub file: String,
    /// Number of grains (NOTES: about 1.3e5 per litre of deposit at porosity 0.43).
    pub grains: usize,
    /// Periodic sides (mm); at least `2 x 2h` (NOTES "Small domains").
    pub side_x_mm: f64,
    pub side_y_mm: f64,
    /// Volume-equivalent diameters uniform by number (mm) (paper: 1.5-2.5).
    pub d_min_mm: f64,
    pub d_max_mm: f64,
    /// Wadell sphericity of the blocks (paper: about 0.98).
    pub sphericity: f64,
    /// Grain density (kg/m^3).
    pub density_kg_m3: f64,
    /// Seed of shapes and orientations.
    pub seed: u64,
    /// g-level of the dry settling.
    pub g_level: f64,
    /// Friction while settling (steers the porosity; Table 1's 0.5 gives about 0.45).
    pub friction: f64,
    /// PFC local damping while settling and re-settling, in [0, 1) (NOTES: preparation only).
    pub local_damping: f64,
    /// Rest criterion: settled when kinetic over released potential energy falls below this.
    pub ke_ratio: f64,
    /// DEM step of the settling (s).
    pub dt_s: f64,
    /// Give up settling after this many steps.
    pub max_steps: u64,
    /// DEM steps of the re-settling under the buoyant weight `g (1 - rho_f / rho_s)`.
    pub resettle_steps: u64,
    /// Copies of one column along x and y: `[1, 1]` settles the deposit whole; `[4, 4]`
    /// settles (and re-settles) a column of a sixteenth of the grains on a quarter of each
    /// side and repeats it with its contacts, at rest as the column was, for a sixteenth of
    /// the cost. The fabric then repeats with the column's period.
    pub tiles: [usize; 2],
}

impl Default for DepositKeys {
    fn default() -> Self {
        DepositKeys {
            file: String::new(),
            grains: 56_000,
            side_x_mm: 48.0,
            side_y_mm: 48.0,
            d_min_mm: 1.5,
            d_max_mm: 2.5,
            sphericity: 0.98,
            density_kg_m3: 2650.0,
            seed: 2026,
            g_level: 30.0,
            friction: 0.5,
            local_damping: 0.3,
            ke_ratio: 1e-8,
            dt_s: 6e-7,
            max_steps: 400_000,
            resettle_steps: 60_000,
            tiles: [1, 1],
        }
    }
}

/// `[contact]`: the linear contact law of Table 1, for grain-grain and grain-wall contacts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactKeys {
    /// Normal stiffness (N/m).
    pub kn_n_per_m: f64,
    /// Shear stiffness (N/m).
    pub ks_n_per_m: f64,
    /// Coulomb friction coefficient of the dynamic runs.
    pub friction: f64,
    /// Critical damping ratios of the normal and shear dashpots, in [0, 1).
    pub damping_normal: f64,
    pub damping_shear: f64,
    /// Rolling friction coefficient (spheres only, Table 1).
    pub rolling_friction: f64,
    /// What the normal spring of a block contact acts on: `"depth"`, the deepest point's depth
    /// (the paper's), or `"volume"`, the overlap volume over `V^(2/3)` of the smaller grain (a
    /// force that derives from a potential, [`crate::dem::NormalModel`]).
    pub normal_force: NormalModel,
}

impl Default for ContactKeys {
    fn default() -> Self {
        ContactKeys {
            kn_n_per_m: 5e5,
            ks_n_per_m: 5e5,
            friction: 0.5,
            damping_normal: 0.1,
            damping_shear: 0.0,
            rolling_friction: 0.2,
            normal_force: NormalModel::Depth,
        }
    }
}

/// `[fluid]`: the pore fluid (model units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FluidKeys {
    /// Free water above the highest grain (mm) (NOTES: 10).
    pub free_water_mm: f64,
    /// Particle spacing `dp` and smoothing length `h` (mm) (paper: 4 and 5).
    pub dp_mm: f64,
    pub h_mm: f64,
    /// Dynamic viscosity (Pa s): 0.6 in the model stands for 0.02 in the prototype (coarse
    /// sand's permeability); higher values stand for less permeable soils.
    pub viscosity_pa_s: f64,
    /// Reference density (kg/m^3).
    pub density_kg_m3: f64,
    /// Speed of sound (m/s): physics, `K_f = rho c_s^2` (NOTES: about 500).
    pub sound_speed_m_s: f64,
}

impl Default for FluidKeys {
    fn default() -> Self {
        FluidKeys {
            free_water_mm: 10.0,
            dp_mm: 4.0,
            h_mm: 5.0,
            viscosity_pa_s: 0.6,
            density_kg_m3: 1000.0,
            sound_speed_m_s: 500.0,
        }
    }
}

/// `[coupling]`: the exchange's options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CouplingKeys {
    /// Lowest porosity Eq. 10 may return, in (0, 1).
    pub porosity_floor: f64,
    /// How the excess pore pressure reaches the grains: `"drag"` (Eq. 25 as printed, through
    /// `F_D / n` alone) or `"gradient"` (the drag plus the pressure's push, the adjoint of
    /// Eq. 10; [`GrainPressure`]).
    pub grain_pressure: GrainPressure,
}

impl Default for CouplingKeys {
    fn default() -> Self {
        CouplingKeys {
            porosity_floor: 0.1,
            grain_pressure: GrainPressure::Drag,
        }
    }
}

/// `[steps]`: time steps (model) and the relaxation before shaking.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StepKeys {
    /// DEM step (s) (paper: 6e-7).
    pub dt_dem_s: f64,
    /// DEM sub-steps per SPH step, `N` (Section 2.4).
    pub substeps: u32,
    /// Coupled relaxation of the saturated deposit before shaking (ms, model).
    pub relax_ms: f64,
    /// An SPH step that the drag relaxation times do not allow (a layer that densifies, a
    /// viscous fluid) is split into up to this many shorter coupled steps instead of stopping
    /// the run; 1 stops it. The run reports how many steps it split.
    pub max_split: u32,
}

impl Default for StepKeys {
    fn default() -> Self {
        StepKeys {
            dt_dem_s: 6e-7,
            substeps: 2,
            relax_ms: 2.0,
            max_split: 16,
        }
    }
}

/// `[gravity]`: the g-level of the dynamic phases (the centrifuge scale `N`) and the slope.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GravityKeys {
    /// g-level (paper: 30).
    pub g_level: f64,
    /// Slope (degrees): gravity tilted toward +x, the shaking direction (paper: 0 and 2).
    pub slope_deg: f64,
}

impl Default for GravityKeys {
    fn default() -> Self {
        GravityKeys {
            g_level: 30.0,
            slope_deg: 0.0,
        }
    }
}

/// `[shaking]`: the base motion along x, in prototype units (NOTES "Shaking"). The envelope's
/// breakpoints must fall on whole half periods of the sine, else the base drifts (`shaking`
/// module doc).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShakingKeys {
    /// Acceleration amplitude (g, prototype) (paper: 0.01 and 0.25).
    pub amplitude_g: f64,
    /// Frequency (Hz, prototype) (paper: 3; 3-6 for amplification).
    pub frequency_hz: f64,
    /// Ends of the ramp-up, the hold and the ramp-down (s, prototype) (paper: 4.5, 12, 13).
    pub ramp_up_end_s: f64,
    pub hold_end_s: f64,
    pub ramp_down_end_s: f64,
    /// Time simulated after the shaking ends, for the pore pressure to dissipate (s,
    /// prototype).
    pub post_shaking_s: f64,
}

impl Default for ShakingKeys {
    fn default() -> Self {
        ShakingKeys {
            amplitude_g: 0.25,
            frequency_hz: 3.0,
            ramp_up_end_s: 4.5,
            hold_end_s: 12.0,
            ramp_down_end_s: 13.0,
            post_shaking_s: 2.0,
        }
    }
}

/// `[output]`: what is recorded and how often.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputKeys {
    /// Record the time histories every this much model time (s) (paper: 0.0006).
    pub record_every_s: f64,
    /// Depths below the deposit's surface of the measurement slabs (m, prototype) (NOTES:
    /// 0.6, 1.8, 3.0, 4.2, 4.8).
    pub depths_m: Vec<f64>,
    /// Thickness of each slab (mm, model).
    pub slab_mm: f64,
    /// Radius of the measurement spheres centred on the column's axis at `depths_m` (mm,
    /// model; the paper's 20); 0 measures in slabs of `slab_mm` over the whole section
    /// instead, for a column too narrow for a sphere (its diameter must be under the periodic
    /// side).
    pub sphere_radius_mm: f64,
    /// Take a profile over the whole column (excess pore pressure, `r_u`, lateral
    /// displacement) every this much model time (s), from the saturated state on.
    pub profile_every_s: f64,
    /// Thickness of the profiles' slices (mm, model; at least the particle spacing). Two
    /// spacings, the default, hold two rows of fluid particles: one row alone carries the
    /// pressure's row-to-row alternation, which a liquefied layer shows at 6-16 % of its
    /// excess (`measure::pressure`).
    pub profile_slice_mm: f64,
    /// Write a ParaView frame (grains, fluid, contacts; `io::vtk`) every this much model time
    /// (s), from the saturated state on, and at the end; 0 writes none. A frame of 2,200 blocks is
    /// about 9 MB.
    pub vtk_every_s: f64,
    /// Write a checkpoint of the coupled phases (`quicksand resume RUN_DIR` continues from
    /// it, bit for bit) every this much model time (s); 0 writes none by model time.
    pub checkpoint_every_s: f64,
    /// ... and every this many seconds of wall time; 0 writes none by wall time. A
    /// checkpoint does not change the run: any cadence gives the same results.
    pub checkpoint_wall_s: f64,
}

impl Default for OutputKeys {
    fn default() -> Self {
        OutputKeys {
            record_every_s: 0.0006,
            depths_m: vec![0.6, 1.8, 3.0, 4.2, 4.8],
            slab_mm: 8.0,
            sphere_radius_mm: 20.0,
            profile_every_s: 0.01,
            profile_slice_mm: 8.0,
            vtk_every_s: 0.0,
            checkpoint_every_s: 0.0,
            checkpoint_wall_s: 600.0,
        }
    }
}

/// `[estimate]`: values used only for what the run prints before it starts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimateKeys {
    /// The skeleton's constrained modulus M (MPa) for the drainage time `0.85 H^2 / c_v`
    /// (NOTES "Drainage"): about 60 for the paper's column; the consolidation case measured
    /// 6.7 on a 19 mm deposit at 30 g (M grows with the effective stress).
    pub constrained_modulus_mpa: f64,
}

impl Default for EstimateKeys {
    fn default() -> Self {
        EstimateKeys {
            constrained_modulus_mpa: 20.0,
        }
    }
}
