//! What a step refuses, each error naming the field or the particle and what is allowed:
//! inputs of the wrong length or out of range before it ([`check_inputs`]), a state that
//! diverged ([`check_finite`]) or a particle on a wall's solid side ([`check_walls`]) after
//! it.

use crate::sph::SphError;
use crate::sph::state::FluidState;
use crate::sph::wall::WallSet;
use rayon::prelude::*;

/// The first field whose length differs from the particle count, or the first particle with
/// a porosity outside `(0, 1]`, a non-finite external force or (with a porosity field) a
/// non-finite porosity gradient, as an error: what the coupling rewrites between steps.
pub(super) fn check_inputs(state: &FluidState) -> Result<(), SphError> {
    let nf = state.len();
    for (field, got) in [
        ("position", state.position.len()),
        ("velocity", state.velocity.len()),
        ("mass", state.mass.len()),
        ("superficial_density", state.superficial_density.len()),
        ("porosity", state.porosity.len()),
        ("external_force", state.external_force.len()),
        ("acceleration", state.acceleration.len()),
        ("density_rate", state.density_rate.len()),
    ] {
        if got != nf {
            return Err(SphError::LengthMismatch {
                field,
                expected: nf,
                got,
            });
        }
    }
    let field = !state.porosity_gradient.is_empty();
    if field && state.porosity_gradient.len() != nf {
        return Err(SphError::LengthMismatch {
            field: "porosity_gradient (empty for carried porosity)",
            expected: nf,
            got: state.porosity_gradient.len(),
        });
    }
    // The inputs the coupling rewrites between steps.
    let bad = (0..nf).into_par_iter().position_first(|i| {
        let n = state.porosity[i];
        !(n.is_finite()
            && n > 0.0
            && n <= 1.0
            && state.external_force[i].is_finite()
            && (!field || state.porosity_gradient[i].is_finite()))
    });
    if let Some(i) = bad {
        let n = state.porosity[i];
        if field && !state.porosity_gradient[i].is_finite() {
            return Err(SphError::BadValue {
                field: "porosity_gradient",
                id: state.id[i],
                value: state.porosity_gradient[i].max_element(),
                allowed: "must be finite",
            });
        }
        return Err(if n.is_finite() && n > 0.0 && n <= 1.0 {
            SphError::BadValue {
                field: "external_force",
                id: state.id[i],
                value: state.external_force[i].max_element(),
                allowed: "must be finite",
            }
        } else {
            SphError::BadValue {
                field: "porosity",
                id: state.id[i],
                value: n,
                allowed: "must lie in (0, 1]",
            }
        });
    }
    Ok(())
}

/// The first particle with a non-finite velocity, density or position, as an error.
pub(super) fn check_finite(state: &FluidState) -> Result<(), SphError> {
    let bad = (0..state.len()).into_par_iter().position_first(|i| {
        !(state.velocity[i].is_finite()
            && state.position[i].is_finite()
            && state.superficial_density[i].is_finite()
            && state.superficial_density[i] > 0.0)
    });
    if let Some(i) = bad {
        let (field, value) = if !state.position[i].is_finite() {
            ("position", state.position[i].max_element())
        } else if !state.velocity[i].is_finite() {
            ("velocity", state.velocity[i].max_element())
        } else {
            ("superficial_density", state.superficial_density[i])
        };
        return Err(SphError::BadValue {
            field,
            id: state.id[i],
            value,
            allowed: "must stay finite (and the density positive): the run diverged; reduce dt",
        });
    }
    Ok(())
}

/// The first fluid particle on or behind a wall plane, as an error.
pub(super) fn check_walls(state: &FluidState, walls: &WallSet) -> Result<(), SphError> {
    for w in 0..walls.walls().len() {
        let bad = state
            .position
            .par_iter()
            .position_first(|x| walls.signed_distance(w, *x) <= 0.0);
        if let Some(i) = bad {
            return Err(SphError::InsideWall {
                id: state.id[i],
                wall: w,
                distance: walls.signed_distance(w, state.position[i]),
            });
        }
    }
    Ok(())
}
