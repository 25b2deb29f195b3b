//! `[constraints]`: the limits every run of a layout must meet. A limit is
//! a positive, finite value in its key's unit (the optimiser's constraint
//! is the relative excess `value / limit - 1`, which needs one); the flag
//! is a boolean, which the parse already checks.

use std::path::Path;

use super::{ConstraintsSpec, invalid};
use crate::RunError;

/// `[constraints]`: each limit given is positive and finite.
pub(super) fn check_constraints(path: &Path, c: &ConstraintsSpec) -> Result<(), RunError> {
    let limits = [
        (
            "constraints.max_peak_station_intrusion_m",
            c.max_peak_station_intrusion_m,
            "m",
        ),
        (
            "constraints.max_peak_contact_force_n",
            c.max_peak_contact_force_n,
            "N",
        ),
    ];
    for (key, limit, unit) in limits {
        if let Some(m) = limit
            && !(m > 0.0 && m.is_finite())
        {
            return Err(invalid(
                path,
                key,
                m,
                format!("a positive, finite limit in {unit}"),
            ));
        }
    }
    Ok(())
}
