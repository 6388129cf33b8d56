//! The joint-space mass matrix by the composite-rigid-body algorithm, run on the six legs at
//! once (one SIMD lane per leg, [`crate::lanes`]); and each leg's block at a fixed hip as the
//! exact Fourier series of that recursion in the femur and tibia angles.

use std::f64::consts::TAU;

use hexapod_kin::{LegId, NUM_LEGS};
use nalgebra::{Matrix3, Vector3};

use crate::DynError;
use crate::lanes::{
    CompositeLanes, ForceLanes, LANES, Lanes, Mat3, TransformLanes, gather, joint_sin_cos,
};
use crate::model::{Configuration, DynData, DynModel, LegModel, MassMatrix, check_finite};
use crate::spatial::Composite;
use crate::trig::leg_sin_cos;

/// What the mass matrix reads from the model, derived from its legs.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MassModel {
    /// The legs on lanes, for the recursion.
    lanes: LegLanes,
    /// Each leg's block at a fixed hip, as its Fourier series.
    series: [LegMassSeries; NUM_LEGS],
}

impl MassModel {
    /// The mass-matrix data of `legs`.
    pub(crate) fn new(legs: &[LegModel; NUM_LEGS]) -> Self {
        let lanes = LegLanes::new(legs);
        let series = LegMassSeries::fit(&lanes);
        Self { lanes, series }
    }
}

/// The six legs' mass properties and joint placements on lanes, as the recursion reads them.
#[derive(Debug, Clone, PartialEq)]
struct LegLanes {
    /// Placement of each joint frame in its parent link at zero angle.
    tree: [TransformLanes; 3],
    /// Each link's mass properties about its frame's origin.
    composites: [CompositeLanes; 3],
    /// For each joint whose placement turns only about z on every leg (the coxa's mounting
    /// yaw, the tibia's identity), the sine and cosine of that turn: its link then turns about
    /// z alone.
    placement_yaw: [Option<(Lanes, Lanes)>; 3],
}

impl LegLanes {
    /// The lanes of `legs`.
    fn new(legs: &[LegModel; NUM_LEGS]) -> Self {
        Self {
            tree: std::array::from_fn(|j| TransformLanes::gather(|k| legs[k].tree[j])),
            composites: std::array::from_fn(|j| {
                CompositeLanes::gather(|k| Composite::from_rigid(&legs[k].links[j]))
            }),
            placement_yaw: std::array::from_fn(|j| {
                let turns: Option<Vec<(f64, f64)>> = legs
                    .iter()
                    .map(|leg| z_turn(&leg.tree[j].rotation))
                    .collect();
                turns.map(|t| (gather(|k| t[k].0), gather(|k| t[k].1)))
            }),
        }
    }

    /// Pose of body `j` in its parent at the joint angle of sine and cosine `(s, c)`: the
    /// joint placement times the rotation about the joint's z axis.
    #[inline(always)]
    fn joint_transform(&self, j: usize, (s, c): (Lanes, Lanes)) -> TransformLanes {
        let [x, y, z] = self.tree[j].rotation.columns;
        TransformLanes {
            rotation: Mat3 {
                columns: [x * c + y * s, y * c - x * s, z],
            },
            translation: self.tree[j].translation,
        }
    }

    /// `composite` of body `j`, in its pose `x` at the joint angle of sine and cosine
    /// `(s, c)`, seen from the parent: about z alone where the placement turns only about z.
    #[inline(always)]
    fn in_parent(
        &self,
        j: usize,
        composite: &CompositeLanes,
        x: &TransformLanes,
        (s, c): (Lanes, Lanes),
    ) -> CompositeLanes {
        match self.placement_yaw[j] {
            // Placement Rz(a) times joint Rz(q): one turn by a + q.
            Some((sa, ca)) => {
                composite.in_parent_about_z((sa * c + ca * s, ca * c - sa * s), &x.translation)
            }
            None => composite.in_parent(x),
        }
    }

    /// The recursion on every leg at the joints' sines and cosines `trig` (by joint).
    #[inline(always)]
    fn crba(&self, trig: &[(Lanes, Lanes); 3]) -> LegsMassMatrix {
        let x: [TransformLanes; 3] = std::array::from_fn(|j| self.joint_transform(j, trig[j]));
        let mut composite = self.composites;
        for j in (1..3).rev() {
            let up = self.in_parent(j, &composite[j], &x[j], trig[j]);
            composite[j - 1] += up;
        }
        let mut block = [[Lanes::ZERO; 3]; 3];
        let mut columns = [ForceLanes::default(); 3];
        for j in 0..3 {
            let mut f = composite[j].times_z_rotation();
            block[j][j] = f.angular.z;
            for i in (0..j).rev() {
                f = x[i + 1].force_to_parent(&f);
                block[i][j] = f.angular.z;
                block[j][i] = f.angular.z;
            }
            columns[j] = x[0].force_to_parent(&f);
        }
        LegsMassMatrix {
            block,
            columns,
            in_base: self.in_parent(0, &composite[0], &x[0], trig[0]),
        }
    }
}

/// The six legs' parts of the mass matrix, by lane.
struct LegsMassMatrix {
    /// The 3x3 joint block (kg.m^2), by row and column.
    block: [[Lanes; 3]; 3],
    /// Each joint's column of the coupling to the base: a force at the base origin, base
    /// coordinates.
    columns: [ForceLanes; 3],
    /// The leg's composite inertia about the base origin, base axes.
    in_base: CompositeLanes,
}

/// The sine and cosine of `rotation` if it turns about z only (exactly), else `None`.
fn z_turn(rotation: &Matrix3<f64>) -> Option<(f64, f64)> {
    let (c, s) = (rotation[(0, 0)], rotation[(1, 0)]);
    #[rustfmt::skip]
    let about_z = Matrix3::new(
        c,   -s,  0.0,
        s,    c,  0.0,
        0.0, 0.0, 1.0,
    );
    (*rotation == about_z).then_some((s, c))
}

/// Number of harmonics of a leg's mass matrix in each of the femur and tibia angles: `1`,
/// `cos`, `sin` of the angle and of twice the angle.
const HARMONICS: usize = 5;

/// Samples per angle of the grid the series is fitted on: the discrete Fourier transform on
/// `N` equally spaced angles recovers harmonics of order up to `(N - 1) / 2` exactly.
const GRID: usize = HARMONICS;

/// The six distinct entries of a symmetric 3x3 block, as `(row, column)`.
const BLOCK_ENTRIES: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
const _: () = assert!(BLOCK_ENTRIES.len() <= LANES, "one lane per entry");

/// One leg's mass matrix at a fixed hip as a function of its joint angles, exactly. It does
/// not depend on the coxa angle (turning the whole leg about the fixed hip axis changes no
/// kinetic energy), and each link's rotation enters the recursion at most twice, so every
/// entry is a trigonometric polynomial of degree 2 in the femur angle and in the tibia angle:
/// 5 x 5 coefficients, which the discrete Fourier transform of the recursion sampled on a
/// 5 x 5 grid of angles gives exactly.
#[derive(Debug, Clone, PartialEq)]
struct LegMassSeries {
    /// `coefficients[a][b]`: the coefficient of femur harmonic `a` times tibia harmonic `b`,
    /// one lane per entry of [`BLOCK_ENTRIES`] (kg.m^2).
    coefficients: [[Lanes; HARMONICS]; HARMONICS],
}

/// The harmonics `[1, cos t, sin t, cos 2t, sin 2t]` of the angle `t` of sine and cosine
/// `(s, c)`.
#[inline(always)]
fn harmonics((s, c): (f64, f64)) -> [f64; HARMONICS] {
    [1.0, c, s, c * c - s * s, 2.0 * s * c]
}

impl LegMassSeries {
    /// The series of the six legs, from the recursion on the grid `2 pi m / 5`.
    fn fit(lanes: &LegLanes) -> [Self; NUM_LEGS] {
        let grid: [(f64, f64); GRID] =
            std::array::from_fn(|m| (TAU * m as f64 / GRID as f64).sin_cos());
        let splat = |(s, c): (f64, f64)| (Lanes::splat(s), Lanes::splat(c));
        let mut coefficients = [[[[0.0; LANES]; HARMONICS]; HARMONICS]; NUM_LEGS];
        for &femur in &grid {
            for &tibia in &grid {
                let trig = [splat((0.0, 1.0)), splat(femur), splat(tibia)];
                let block = lanes.crba(&trig).block.map(|row| row.map(Lanes::to_array));
                let (u, w) = (harmonics(femur), harmonics(tibia));
                for (k, leg) in coefficients.iter_mut().enumerate() {
                    for (a, row) in leg.iter_mut().enumerate() {
                        for (b, entries) in row.iter_mut().enumerate() {
                            // The constant harmonic has weight 1/N, the others 2/N.
                            let weight = |h: usize| if h == 0 { 1.0 } else { 2.0 };
                            let scale = weight(a) * weight(b) * u[a] * w[b] / (GRID * GRID) as f64;
                            for (e, &(i, j)) in BLOCK_ENTRIES.iter().enumerate() {
                                entries[e] += scale * block[i][j][k];
                            }
                        }
                    }
                }
            }
        }
        coefficients.map(|leg| Self {
            coefficients: leg.map(|row| row.map(Lanes::new)),
        })
    }

    /// The mass matrix at the femur and tibia angles of sines and cosines `femur`, `tibia`.
    #[inline(always)]
    fn evaluate(&self, femur: (f64, f64), tibia: (f64, f64)) -> Matrix3<f64> {
        let (u, w) = (harmonics(femur), harmonics(tibia));
        let mut sum = Lanes::ZERO;
        for (row, &ua) in self.coefficients.iter().zip(&u) {
            let mut partial = Lanes::ZERO;
            for (c, &wb) in row.iter().zip(&w) {
                partial = c.mul_add(Lanes::splat(wb), partial);
            }
            sum = partial.mul_add(Lanes::splat(ua), sum);
        }
        let entries = sum.to_array();
        let mut m = Matrix3::zeros();
        for (&(i, j), &value) in BLOCK_ENTRIES.iter().zip(&entries) {
            m[(i, j)] = value;
            m[(j, i)] = value;
        }
        m
    }
}

/// The mass matrix `M(q)` (NV x NV, symmetric positive definite; base rows and columns in the
/// base frame, `[linear; angular]`), also left in `data.mass_matrix`.
pub fn crba<'a>(
    model: &DynModel,
    data: &'a mut DynData,
    q: &Configuration,
) -> Result<&'a MassMatrix, DynError> {
    model.check_configuration(q)?;
    let legs = model.mass.lanes.crba(&joint_sin_cos(&q.as_slice()[7..]));
    let mut base = Composite::from_rigid(&model.base);
    base += legs.in_base.sum();
    let block = legs.block.map(|row| row.map(Lanes::to_array));
    let columns = legs.columns.map(|f| {
        let [x, y, z] = f.linear.to_arrays();
        let [nx, ny, nz] = f.angular.to_arrays();
        [x, y, z, nx, ny, nz]
    });
    let m = &mut data.mass_matrix;
    m.as_mut_slice().fill(0.0);
    m.fixed_view_mut::<6, 6>(0, 0).copy_from(&base.matrix());
    for k in 0..NUM_LEGS {
        let at = 6 + 3 * k;
        for j in 0..3 {
            for i in 0..3 {
                m[(at + i, at + j)] = block[i][j][k];
            }
            for (r, column) in columns[j].iter().enumerate() {
                m[(r, at + j)] = column[k];
                m[(at + j, r)] = column[k];
            }
        }
    }
    Ok(&data.mass_matrix)
}

/// Mass matrix (3x3, kg.m^2) of one leg with its hip fixed, at angles `q` (rad): the paper's
/// `M(Theta)` of Eq. 10.
pub fn leg_mass_matrix(
    model: &DynModel,
    leg: LegId,
    q: &Vector3<f64>,
) -> Result<Matrix3<f64>, DynError> {
    check_finite("leg angles", q.as_slice())?;
    let [_, femur, tibia] = leg_sin_cos(q.as_slice());
    Ok(model.mass.series[leg.index()].evaluate(femur, tibia))
}

#[cfg(test)]
mod tests {
    use super::*;
    use hexapod_kin::Robot;

    /// The series equals the recursion it was fitted to at angles off its grid: it holds every
    /// harmonic the recursion has. (That the true matrix ignores the coxa angle is checked
    /// against Newton-Euler in `tests/dynamics.rs`.)
    #[test]
    fn leg_series_equals_the_recursion() {
        let model = DynModel::new(&Robot::phantomx());
        for step in 0..50 {
            let t = step as f64;
            let q = Vector3::new(
                3.0 * (0.37 * t).sin(),
                2.5 * (0.71 * t).cos(),
                2.9 * (1.3 * t).sin(),
            );
            let trig = q.map(|angle| Lanes::splat(angle).sin_cos());
            let block = model.mass.lanes.crba(&[trig.x, trig.y, trig.z]).block;
            for leg in LegId::ALL {
                let series = leg_mass_matrix(&model, leg, &q).unwrap();
                let recursion = Matrix3::from_fn(|i, j| block[i][j].to_array()[leg.index()]);
                let error = (series - recursion).abs().max() / recursion.abs().max();
                assert!(error < 1e-13, "{leg:?} at {q:?}: relative error {error:e}");
            }
        }
    }
}
