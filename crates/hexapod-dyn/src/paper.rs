//! The paper's Eq. 10 for one leg with its hip fixed: `tau = M(q) ddq + B(q) [dq dq] +
//! C(q) [dq^2] + G(q)`, computed from the model, and the paper's closed forms of `M` and `G`
//! (as printed, and as corrected in `docs/paper-errata.md`) under its simplifying
//! assumptions.

use hexapod_kin::LegId;
use nalgebra::{Matrix3, Vector3};

use crate::model::{DynModel, GRAVITY};
use crate::spatial::RigidInertia;
use crate::{DynError, leg_mass_matrix, leg_rnea};

/// The terms of Eq. 10 for one leg at one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegTerms {
    /// Mass matrix `M` (kg.m^2).
    pub mass_matrix: Matrix3<f64>,
    /// Coriolis coefficients `B` (N.m.s^2): columns multiply `dq1 dq2`, `dq1 dq3`, `dq2 dq3`.
    pub coriolis: Matrix3<f64>,
    /// Centrifugal coefficients `C` (N.m.s^2): columns multiply `dq1^2`, `dq2^2`, `dq3^2`.
    pub centrifugal: Matrix3<f64>,
    /// Gravity torques `G` (N.m).
    pub gravity: Vector3<f64>,
}

/// The terms of Eq. 10 of `leg` at angles `q` (rad), computed from the model by the recursion:
/// `C e_k = h(q, e_k) - G`, `B (e_i + e_j) = h(q, e_i + e_j) - G - C e_i - C e_j`.
pub fn leg_terms(model: &DynModel, leg: LegId, q: &Vector3<f64>) -> Result<LegTerms, DynError> {
    let zero = Vector3::zeros();
    let h = |v: &Vector3<f64>| leg_rnea(model, leg, q, v, &zero, None);
    let gravity = h(&zero)?;
    let mut centrifugal = Matrix3::zeros();
    for k in 0..3 {
        let column = h(&Vector3::ith(k, 1.0))? - gravity;
        centrifugal.set_column(k, &column);
    }
    let mut coriolis = Matrix3::zeros();
    for (column, (i, j)) in [(0, 1), (0, 2), (1, 2)].into_iter().enumerate() {
        let both = h(&(Vector3::ith(i, 1.0) + Vector3::ith(j, 1.0)))?;
        coriolis.set_column(
            column,
            &(both - gravity - centrifugal.column(i) - centrifugal.column(j)),
        );
    }
    Ok(LegTerms {
        mass_matrix: leg_mass_matrix(model, leg, q)?,
        coriolis,
        centrifugal,
        gravity,
    })
}

/// The parameters of the paper's closed form: each link a rod with its centre of gravity at
/// half its length on the link axis and a diagonal inertia in its DH frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RodLeg {
    /// Link lengths `L1, L2, L3` (coxa, femur, tibia; m).
    pub lengths: [f64; 3],
    /// Masses `m1, m2, m3` (kg).
    pub masses: [f64; 3],
    /// Diagonal inertias `(Ixx, Iyy, Izz)` of each link about its centre, DH-frame axes (kg.m^2).
    pub inertias: [Vector3<f64>; 3],
}

impl RodLeg {
    /// The rod parameters of `leg` of `model`: its lengths and masses, and the diagonal of each
    /// link's inertia in its DH frame.
    pub fn from_model(model: &DynModel, leg: LegId) -> Self {
        let l = model.robot().leg(leg).lengths;
        let links = &model.legs[leg.index()].links;
        Self {
            lengths: [l.coxa, l.femur, l.tibia],
            masses: links.map(|link| link.mass),
            inertias: links.map(|link| link.inertia.diagonal()),
        }
    }

    /// `model` with every leg link replaced by this leg's rods, so that the recursion can be
    /// run under the paper's assumptions.
    pub fn apply_to(&self, model: &DynModel) -> DynModel {
        model.with_leg_links(&std::array::from_fn(|j| RigidInertia {
            mass: self.masses[j],
            com: Vector3::new(self.lengths[j] / 2.0, 0.0, 0.0),
            inertia: Matrix3::from_diagonal(&self.inertias[j]),
        }))
    }

    /// `M` and `G` of Eq. 10 as corrected in `docs/paper-errata.md` (tibia angle as in Table 1,
    /// `t23 = t2 + t3`), at angles `q` (rad), with gravity `GRAVITY`.
    pub fn corrected(&self, q: &Vector3<f64>) -> (Matrix3<f64>, Vector3<f64>) {
        let [l1, l2, l3] = self.lengths;
        let [m1, m2, m3] = self.masses;
        let [i1, i2, i3] = self.inertias;
        let (t2, t3) = (q[1], q[2]);
        let t23 = t2 + t3;
        let (s2, c2, s23, c23, c3) = (t2.sin(), t2.cos(), t23.sin(), t23.cos(), t3.cos());
        let m11 = i1.z
            + i2.x * s2 * s2
            + i2.y * c2 * c2
            + i3.x * s23 * s23
            + i3.y * c23 * c23
            + m1 * l1 * l1 / 4.0
            + m2 * (2.0 * l1 + l2 * c2).powi(2) / 4.0
            + m3 * (2.0 * l1 + 2.0 * l2 * c2 + l3 * c23).powi(2) / 4.0;
        let m22 = i2.z
            + i3.z
            + m2 * l2 * l2 / 4.0
            + m3 * l2 * l2
            + m3 * l2 * l3 * c3
            + m3 * l3 * l3 / 4.0;
        let m23 = i3.z + m3 * l3 * (2.0 * l2 * c3 + l3) / 4.0;
        let m33 = i3.z + m3 * l3 * l3 / 4.0;
        let g = GRAVITY;
        let gravity = Vector3::new(
            0.0,
            g * (m2 * l2 * c2 + m3 * (2.0 * l2 * c2 + l3 * c23)) / 2.0,
            g * m3 * l3 * c23 / 2.0,
        );
        (leg_mass_matrix_of(m11, m22, m23, m33), gravity)
    }

    /// `M` and `G` of Eq. 10 as printed in the paper, at angles `q` in this crate's convention
    /// (the paper measures the tibia angle the other way, so its `theta3` is `-q[2]` here).
    pub fn printed(&self, q: &Vector3<f64>) -> (Matrix3<f64>, Vector3<f64>) {
        let [l1, l2, l3] = self.lengths;
        let [m1, m2, m3] = self.masses;
        let [i1, i2, i3] = self.inertias;
        let (t2, t3) = (q[1], -q[2]);
        let c2 = t2.cos();
        let m11 = i2.x + i3.x / 2.0 + i3.y / 2.0 - i1.z
            + (i2.y - i2.x) * c2 * c2
            + (2.0 * t2 - 2.0 * t3).cos() / 2.0 * (i3.y - i3.x + l3 * l3 * m3 / 8.0)
            + l3 * l3 * m3 / 8.0
            + l1 * l1 * (m1 / 4.0 + m2 + m3)
            + l1 * l2 * c2 * (m2 + m3)
            + l3 * m3 * (l2 * t3.cos() / 2.0 + l1 * (t2 - t3).cos());
        let m22 = i2.z + l2 * l2 * (m2 / 4.0 + m3) + l3 * m3 * (l3 / 4.0 + l2 * t3.cos());
        let m23 = i3.z + l3 * m3 * (l3 / 4.0 + l2 * t3.cos() / 2.0);
        let m33 = i3.z + l3 * l3 * m3 / 4.0;
        let g = GRAVITY;
        let gravity = Vector3::new(
            0.0,
            g * l2 * m2 * c2 / 2.0 + g * l2 * m3 * c2 + g * l3 * m3 * (t2 - t3).cos() / 2.0,
            g * l3 * m3 * (t2 - t3).cos() / 2.0,
        );
        (leg_mass_matrix_of(m11, m22, m23, m33), gravity)
    }
}

/// The leg mass matrix from its four distinct entries: the coxa decouples from the femur and
/// tibia (`m12 = m13 = 0`) in the paper's form.
fn leg_mass_matrix_of(m11: f64, m22: f64, m23: f64, m33: f64) -> Matrix3<f64> {
    #[rustfmt::skip]
    let m = Matrix3::new(
        m11, 0.0, 0.0,
        0.0, m22, m23,
        0.0, m23, m33,
    );
    m
}
