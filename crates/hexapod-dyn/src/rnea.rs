//! Recursive Newton-Euler inverse dynamics, floating base and fixed-hip leg.

use hexapod_kin::{LegId, NUM_LEGS};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use crate::DynError;
use crate::model::{BodyState, Configuration, DynData, DynModel, LegModel, Tangent, check_finite};
use crate::spatial::{Force, Motion, Transform};
use crate::trig::{LegSinCos, leg_sin_cos, robot_sin_cos};

/// Pose of body `j` of a leg in its parent at the joint angle whose sine and cosine are
/// `(s, c)`: the joint placement times the rotation about the joint's z axis.
#[inline]
pub(crate) fn joint_transform(leg: &LegModel, j: usize, (s, c): (f64, f64)) -> Transform {
    let r = &leg.tree[j].rotation;
    let (x, y) = (r.column(0), r.column(1));
    Transform {
        rotation: Matrix3::from_columns(&[x * c + y * s, y * c - x * s, r.column(2).into_owned()]),
        translation: leg.tree[j].translation,
    }
}

/// Both passes of the recursion over one leg, whose coxa hangs from a base moving with
/// `base_velocity` and `base_acceleration` (base coordinates, gravity folded into the
/// acceleration). `foot_load` is the force on the foot and the moment about the foot point
/// (N, N.m, base coordinates). Fills `bodies` and returns the joint torques (N.m) and the force
/// the leg applies to the base (base coordinates, about the base origin).
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn leg_pass(
    leg: &LegModel,
    base_velocity: &Motion,
    base_acceleration: &Motion,
    trig: &LegSinCos,
    v: &[f64],
    a: &[f64],
    foot_load: Option<(Vector3<f64>, Vector3<f64>)>,
    bodies: &mut [BodyState; 3],
) -> ([f64; 3], Force) {
    let mut parent_velocity = *base_velocity;
    let mut parent_acceleration = *base_acceleration;
    for j in 0..3 {
        let x = joint_transform(leg, j, trig[j]);
        let joint_velocity = Motion {
            linear: Vector3::zeros(),
            angular: Vector3::new(0.0, 0.0, v[j]),
        };
        let velocity = x.motion_to_child(&parent_velocity) + joint_velocity;
        let acceleration = x.motion_to_child(&parent_acceleration)
            + Motion {
                linear: Vector3::zeros(),
                angular: Vector3::new(0.0, 0.0, a[j]),
            }
            + velocity.cross_motion(&joint_velocity);
        let inertia = &leg.links[j];
        let force =
            inertia.momentum(&acceleration) + velocity.cross_force(&inertia.momentum(&velocity));
        bodies[j] = BodyState {
            parent_to_body: x,
            velocity,
            force,
        };
        (parent_velocity, parent_acceleration) = (velocity, acceleration);
    }
    if let Some((force, moment)) = foot_load {
        let [coxa, femur, tibia] = bodies.each_ref().map(|b| &b.parent_to_body.rotation);
        let to_tibia = coxa * femur * tibia;
        let local = to_tibia.tr_mul(&force);
        bodies[2].force = bodies[2].force
            - Force {
                linear: local,
                angular: leg.foot.cross(&local) + to_tibia.tr_mul(&moment),
            };
    }
    let mut tau = [0.0; 3];
    let mut to_base = Force::default();
    for j in (0..3).rev() {
        tau[j] = bodies[j].force.angular.z;
        let up = bodies[j].parent_to_body.force_to_parent(&bodies[j].force);
        if j > 0 {
            bodies[j - 1].force = bodies[j - 1].force + up;
        } else {
            to_base = up;
        }
    }
    (tau, to_base)
}

/// Rotation (body to world) of the base quaternion `(x, y, z, w)` at `q[3..7]`.
pub(crate) fn base_rotation(q: &Configuration) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[6], q[3], q[4], q[5]))
}

/// What the recursion includes besides inertia.
#[derive(Clone, Copy)]
pub(crate) struct Loads<'a> {
    /// Whether gravity acts.
    pub(crate) gravity: bool,
    /// What the ground applies at the feet, if anything.
    pub(crate) feet: Option<FootLoads<'a>>,
}

/// The ground's action on the six feet.
#[derive(Clone, Copy)]
pub(crate) struct FootLoads<'a> {
    /// Forces at the foot points (N, world).
    pub(crate) forces: &'a [Vector3<f64>; NUM_LEGS],
    /// Moments on the tibias about their foot points (N.m, world axes), if any.
    pub(crate) moments: Option<&'a [Vector3<f64>; NUM_LEGS]>,
}

impl<'a> Loads<'a> {
    /// Gravity and the foot forces `forces`, if given.
    pub(crate) fn gravity_and(forces: Option<&'a [Vector3<f64>; NUM_LEGS]>) -> Self {
        Loads {
            gravity: true,
            feet: forces.map(|forces| FootLoads {
                forces,
                moments: None,
            }),
        }
    }
}

/// The floating-base recursion; fills `data.legs` and `data.tau`. Inputs are checked by the
/// callers.
pub(crate) fn rnea_unchecked(
    model: &DynModel,
    data: &mut DynData,
    q: &Configuration,
    v: &Tangent,
    a: &Tangent,
    loads: Loads,
) {
    let rotation = base_rotation(q);
    let gravity = if loads.gravity {
        rotation.inverse_transform_vector(&model.gravity)
    } else {
        Vector3::zeros()
    };
    let base_velocity = Motion {
        linear: v.fixed_rows::<3>(0).into_owned(),
        angular: v.fixed_rows::<3>(3).into_owned(),
    };
    let base_acceleration = Motion {
        linear: a.fixed_rows::<3>(0) - gravity,
        angular: a.fixed_rows::<3>(3).into_owned(),
    };
    let base = &model.base;
    let mut base_force = base.momentum(&base_acceleration)
        + base_velocity.cross_force(&base.momentum(&base_velocity));
    let trig = robot_sin_cos(&q.as_slice()[7..]);
    for k in 0..NUM_LEGS {
        let rates = 6 + 3 * k..9 + 3 * k;
        let into_base = |v: &Vector3<f64>| rotation.inverse_transform_vector(v);
        let foot = loads.feet.map(|feet| {
            let moment = feet.moments.map_or(Vector3::zeros(), |n| into_base(&n[k]));
            (into_base(&feet.forces[k]), moment)
        });
        let (tau, to_base) = leg_pass(
            &model.legs[k],
            &base_velocity,
            &base_acceleration,
            &trig[k],
            &v.as_slice()[rates.clone()],
            &a.as_slice()[rates.clone()],
            foot,
            &mut data.legs[k],
        );
        data.tau.as_mut_slice()[rates].copy_from_slice(&tau);
        base_force = base_force + to_base;
    }
    data.tau
        .fixed_rows_mut::<6>(0)
        .copy_from(&base_force.to_vector());
}

/// Checks the inputs, then runs the recursion; the result is in `data.tau`.
fn rnea_checked<'a>(
    model: &DynModel,
    data: &'a mut DynData,
    q: &Configuration,
    v: &Tangent,
    a: &Tangent,
    loads: Loads,
) -> Result<&'a Tangent, DynError> {
    model.check_configuration(q)?;
    check_finite("velocity", v.as_slice())?;
    check_finite("acceleration", a.as_slice())?;
    if let Some(feet) = loads.feet {
        check_feet("foot forces", Some(feet.forces))?;
        check_feet("foot moments", feet.moments)?;
    }
    rnea_unchecked(model, data, q, v, a, loads);
    Ok(&data.tau)
}

/// Checks that the six vectors, if given, are finite; a bad entry is numbered as in the
/// (6, 3) array of them, row by row.
pub(crate) fn check_feet(
    what: &'static str,
    feet: Option<&[Vector3<f64>; NUM_LEGS]>,
) -> Result<(), DynError> {
    let values = feet.into_iter().flatten().flat_map(|f| f.iter().copied());
    for (index, value) in values.enumerate() {
        if !value.is_finite() {
            return Err(DynError::NonFinite { what, index, value });
        }
    }
    Ok(())
}

/// Inverse dynamics of the floating-base robot: the generalized forces `tau = M(q) a + h(q, v)`
/// (dim NV: base wrench in the base frame, then the 18 joint torques, N.m) that produce the
/// acceleration `a` at configuration `q` and velocity `v`, with gravity. The result is also in
/// `data.tau`.
pub fn rnea<'a>(
    model: &DynModel,
    data: &'a mut DynData,
    q: &Configuration,
    v: &Tangent,
    a: &Tangent,
) -> Result<&'a Tangent, DynError> {
    rnea_checked(model, data, q, v, a, Loads::gravity_and(None))
}

/// [`rnea`] with the ground's forces on the feet as external forces inside the recursion:
/// `foot_forces[k]` (N, world frame) acts on the robot at the foot point of leg k. Equals
/// `M a + h - sum_k J_k^T F_k` (the paper's Eq. 11 with `F` the force on the robot).
pub fn rnea_with_foot_forces<'a>(
    model: &DynModel,
    data: &'a mut DynData,
    q: &Configuration,
    v: &Tangent,
    a: &Tangent,
    foot_forces: &[Vector3<f64>; NUM_LEGS],
) -> Result<&'a Tangent, DynError> {
    rnea_checked(model, data, q, v, a, Loads::gravity_and(Some(foot_forces)))
}

/// [`rnea_with_foot_forces`] with a moment on each tibia as well: `foot_moments[k]` (N.m,
/// world axes) about leg k's foot point. A force `F` applied at a contact point `c` rather than
/// at the foot point `p` adds the moment `(c - p) x F`; a contact's torsional friction is
/// another. Equals `M a + h - sum_k (J_k^T F_k + J_wk^T n_k)`, `n_k = foot_moments[k]` and
/// `J_wk` the tibia's angular-velocity Jacobian (world axes).
#[allow(clippy::too_many_arguments)]
pub fn rnea_with_foot_wrenches<'a>(
    model: &DynModel,
    data: &'a mut DynData,
    q: &Configuration,
    v: &Tangent,
    a: &Tangent,
    foot_forces: &[Vector3<f64>; NUM_LEGS],
    foot_moments: &[Vector3<f64>; NUM_LEGS],
) -> Result<&'a Tangent, DynError> {
    let feet = FootLoads {
        forces: foot_forces,
        moments: Some(foot_moments),
    };
    let loads = Loads {
        gravity: true,
        feet: Some(feet),
    };
    rnea_checked(model, data, q, v, a, loads)
}

/// Nonlinear effects `h(q, v)`: Coriolis, centrifugal and gravity forces (dim NV), the
/// inverse dynamics at zero acceleration.
pub fn nonlinear_effects<'a>(
    model: &DynModel,
    data: &'a mut DynData,
    q: &Configuration,
    v: &Tangent,
) -> Result<&'a Tangent, DynError> {
    rnea(model, data, q, v, &Tangent::zeros())
}

/// Generalized gravity forces `g(q)` (dim NV), the inverse dynamics at rest.
pub fn gravity<'a>(
    model: &DynModel,
    data: &'a mut DynData,
    q: &Configuration,
) -> Result<&'a Tangent, DynError> {
    rnea(model, data, q, &Tangent::zeros(), &Tangent::zeros())
}

/// Inverse dynamics of one leg with its hip fixed and the body level (the paper's setting,
/// Eq. 10-11): joint torques (N.m) for angles `q`, rates `v` and accelerations `a` (rad, rad/s,
/// rad/s^2; coxa, femur, tibia), with gravity along the hip frame's -z and `foot_force` (N,
/// hip frame) the ground's force on the foot: `tau = M a + B [dq dq] + C [dq^2] + G - J^T F`.
pub fn leg_rnea(
    model: &DynModel,
    leg: LegId,
    q: &Vector3<f64>,
    v: &Vector3<f64>,
    a: &Vector3<f64>,
    foot_force: Option<&Vector3<f64>>,
) -> Result<Vector3<f64>, DynError> {
    for (what, x) in [
        ("leg angles", q),
        ("leg rates", v),
        ("leg accelerations", a),
    ] {
        check_finite(what, x.as_slice())?;
    }
    if let Some(f) = foot_force {
        check_finite("foot force", f.as_slice())?;
    }
    let foot = foot_force.map(|f| {
        (
            model.robot().leg(leg).hip_vector_to_body(f),
            Vector3::zeros(),
        )
    });
    let mut bodies = [BodyState::default(); 3];
    let (tau, _) = leg_pass(
        &model.legs[leg.index()],
        &Motion::default(),
        &Motion {
            linear: -model.gravity,
            angular: Vector3::zeros(),
        },
        &leg_sin_cos(q.as_slice()),
        v.as_slice(),
        a.as_slice(),
        foot,
        &mut bodies,
    );
    Ok(Vector3::from(tau))
}
