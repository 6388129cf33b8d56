//! Centroidal quantities: mass, centre of mass, its velocity, centroidal momentum and its rate.

use nalgebra::Vector3;

use crate::DynError;
use crate::model::{Configuration, DynData, DynModel, Tangent, check_finite};
use crate::rnea::{Loads, base_rotation, rnea_unchecked};
use crate::spatial::{Force, Transform};

/// The robot's centroidal state, all in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Centroidal {
    /// Total mass (kg).
    pub mass: f64,
    /// Centre of mass (m, world).
    pub com: Vector3<f64>,
    /// Velocity of the centre of mass (m/s, world).
    pub com_velocity: Vector3<f64>,
    /// Linear momentum (kg.m/s, world).
    pub linear_momentum: Vector3<f64>,
    /// Angular momentum about the centre of mass (kg.m^2/s, world axes).
    pub angular_momentum: Vector3<f64>,
    /// Rate of the linear momentum (N, world): the net external force less gravity's.
    pub linear_momentum_rate: Vector3<f64>,
    /// Rate of the angular momentum about the centre of mass (N.m, world axes).
    pub angular_momentum_rate: Vector3<f64>,
}

/// Centroidal quantities at configuration `q`, velocity `v` and acceleration `a`: what the
/// foot-force distributor needs (the momentum rate is what the feet must supply, with gravity).
pub fn centroidal(
    model: &DynModel,
    data: &mut DynData,
    q: &Configuration,
    v: &Tangent,
    a: &Tangent,
) -> Result<Centroidal, DynError> {
    model.check_configuration(q)?;
    check_finite("velocity", v.as_slice())?;
    check_finite("acceleration", a.as_slice())?;
    // Without gravity, the base row of the recursion is the rate of the whole robot's spatial
    // momentum (base frame, about the base origin).
    rnea_unchecked(
        model,
        data,
        q,
        v,
        a,
        Loads {
            gravity: false,
            feet: None,
        },
    );
    let rate = Force {
        linear: data.tau.fixed_rows::<3>(0).into_owned(),
        angular: data.tau.fixed_rows::<3>(3).into_owned(),
    };
    let base_velocity = crate::spatial::Motion {
        linear: v.fixed_rows::<3>(0).into_owned(),
        angular: v.fixed_rows::<3>(3).into_owned(),
    };
    let mut momentum = model.base.momentum(&base_velocity);
    let mut first_moment = model.base.mass * model.base.com;
    for (leg, bodies) in model.legs.iter().zip(&data.legs) {
        let mut in_base = Transform::identity();
        for (link, body) in leg.links.iter().zip(bodies) {
            in_base = in_base.compose(&body.parent_to_body);
            momentum = momentum + in_base.force_to_parent(&link.momentum(&body.velocity));
            first_moment += link.mass * in_base.point_to_parent(&link.com);
        }
    }
    let mass = model.total_mass();
    let base = Transform {
        rotation: base_rotation(q).to_rotation_matrix().into_inner(),
        translation: q.fixed_rows::<3>(0).into_owned(),
    };
    let com = base.point_to_parent(&(first_moment / mass));
    // World coordinates about the world origin, then about the centre of mass.
    let about_com = |f: &Force| {
        let world = base.force_to_parent(f);
        (world.linear, world.angular - com.cross(&world.linear))
    };
    let (linear_momentum, angular_momentum) = about_com(&momentum);
    let (linear_momentum_rate, angular_momentum_rate) = about_com(&rate);
    Ok(Centroidal {
        mass,
        com,
        com_velocity: linear_momentum / mass,
        linear_momentum,
        angular_momentum,
        linear_momentum_rate,
        angular_momentum_rate,
    })
}
