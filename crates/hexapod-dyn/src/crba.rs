//! The joint-space mass matrix by the composite-rigid-body algorithm, run on the six legs at
//! once (one SIMD lane per leg, [`crate::lanes`]); and each leg's block at a fixed hip as the
//! exact Fourier series of that recursion in the femur and tibia angles.

use std::f64::consts::TAU;

use hexapod_kin::{LegId, NUM_LEGS};
use nalgebra::{Matrix3, Vector3};

use crate::DynError;
use crate::lanes::{
    CHUNKS, CompositeLanes, ForceLanes, LANES, Lanes, Mat3, TransformLanes, gather, joint_sin_cos,
};
use crate::model::{Configuration, DynData, DynModel, LegModel, MassMatrix, check_finite};
use crate::spatial::{Composite, RigidInertia, x_turn, z_turn};
use crate::trig::leg_sin_cos;

/// What the mass matrix reads from the model, derived from its legs.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MassModel {
    /// The legs on lanes, for the recursion: leg `LANES * chunk + k` on lane `k` of
    /// `lanes[chunk]`.
    lanes: [LegLanes; CHUNKS],
    /// Each leg's block at a fixed hip, as its Fourier series.
    series: [LegMassSeries; NUM_LEGS],
    /// The base body's mass properties about its origin.
    base: Composite,
}

impl MassModel {
    /// The mass-matrix data of `legs` hung from `base`.
    pub(crate) fn new(base: &RigidInertia, legs: &[LegModel; NUM_LEGS]) -> Self {
        let lanes = std::array::from_fn(|chunk| LegLanes::new(legs, chunk));
        let series = LegMassSeries::fit(&lanes);
        Self {
            lanes,
            series,
            base: Composite::from_rigid(base),
        }
    }
}

/// The six legs' mass properties and joint placements on lanes, as the recursion reads them.
#[derive(Debug, Clone, PartialEq)]
struct LegLanes {
    /// Placement of each joint frame in its parent link at zero angle.
    tree: [TransformLanes; 3],
    /// Each link's mass properties about its frame's origin.
    composites: [CompositeLanes; 3],
    /// The rotation of each joint's placement, where it has a shape that costs less to apply
    /// than a general rotation on every leg.
    placements: [Placement; 3],
}

/// The rotation of a joint's placement in its parent link, on every leg.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Placement {
    /// A turn about z of sine and cosine `(s, c)` (the coxa's mounting yaw, the tibia's
    /// identity): with the joint's own turn about z, one turn by the sum of the angles.
    AboutZ((Lanes, Lanes)),
    /// A turn about x of sine and cosine `(s, c)` (the femur's DH twist): the joint's turn
    /// about z, then this one.
    AboutX((Lanes, Lanes)),
    /// Any other rotation.
    General,
}

/// The rotation of a body in its parent at the current joint angle (placement times joint
/// turn), in the cheapest form that [`Placement`] allows.
///
/// `General` is nine lanes against `ZThenX`'s four: with `f64x8` lanes (AVX-512) clippy finds
/// the variants' sizes too far apart. The value lives in registers for one joint of the
/// recursion and is never stored, so boxing it, as the lint suggests, would only add an
/// allocation to the hot loop.
#[allow(
    clippy::large_enum_variant,
    reason = "a register-held temporary of the recursion; boxing would allocate per joint"
)]
#[derive(Clone, Copy)]
enum BodyRotation {
    /// A turn about z of sine and cosine `(s, c)`.
    AboutZ((Lanes, Lanes)),
    /// The turn about z of sine and cosine `z`, then the turn about x of sine and cosine `x`.
    ZThenX {
        /// The joint's turn about z.
        z: (Lanes, Lanes),
        /// The placement's turn about x.
        x: (Lanes, Lanes),
    },
    /// A general rotation matrix.
    General(Mat3),
}

impl LegLanes {
    /// The lanes of chunk `chunk` of `legs`.
    fn new(legs: &[LegModel; NUM_LEGS], chunk: usize) -> Self {
        Self {
            tree: std::array::from_fn(|j| TransformLanes::gather(chunk, |k| legs[k].tree[j])),
            composites: std::array::from_fn(|j| {
                CompositeLanes::gather(chunk, |k| Composite::from_rigid(&legs[k].links[j]))
            }),
            placements: std::array::from_fn(|j| {
                let on_every_leg = |turn: fn(&Matrix3<f64>) -> Option<(f64, f64)>| {
                    let turns: Option<Vec<(f64, f64)>> =
                        legs.iter().map(|leg| turn(&leg.tree[j].rotation)).collect();
                    turns.map(|t| (gather(chunk, |k| t[k].0), gather(chunk, |k| t[k].1)))
                };
                if let Some(sc) = on_every_leg(z_turn) {
                    Placement::AboutZ(sc)
                } else if let Some(sc) = on_every_leg(x_turn) {
                    Placement::AboutX(sc)
                } else {
                    Placement::General
                }
            }),
        }
    }

    /// Rotation of body `j` in its parent at the joint angle of sine and cosine `(s, c)`:
    /// the joint placement times the rotation about the joint's z axis.
    #[inline(always)]
    fn body_rotation(&self, j: usize, (s, c): (Lanes, Lanes)) -> BodyRotation {
        match self.placements[j] {
            // Placement Rz(a) times joint Rz(q): one turn by a + q.
            Placement::AboutZ((sa, ca)) => BodyRotation::AboutZ((sa * c + ca * s, ca * c - sa * s)),
            Placement::AboutX(x) => BodyRotation::ZThenX { z: (s, c), x },
            Placement::General => {
                let [x, y, z] = self.tree[j].rotation.columns;
                BodyRotation::General(Mat3 {
                    columns: [x * c + y * s, y * c - x * s, z],
                })
            }
        }
    }

    /// `composite` of body `j`, whose rotation in its parent is `r`, seen from the parent.
    #[inline(always)]
    fn composite_to_parent(
        &self,
        j: usize,
        composite: &CompositeLanes,
        r: &BodyRotation,
    ) -> CompositeLanes {
        let rotated = match r {
            BodyRotation::AboutZ(sc) => composite.about_z(*sc),
            BodyRotation::ZThenX { z, x } => composite.about_z(*z).about_x(*x),
            BodyRotation::General(m) => composite.rotated(m),
        };
        rotated.shifted(&self.tree[j].translation)
    }

    /// A force on body `j` (its coordinates), whose rotation in its parent is `r`, in the
    /// parent's coordinates (moment about the parent's origin).
    #[inline(always)]
    fn force_to_parent(&self, j: usize, f: &ForceLanes, r: &BodyRotation) -> ForceLanes {
        let rotated = match r {
            BodyRotation::AboutZ(sc) => f.about_z(*sc),
            BodyRotation::ZThenX { z, x } => f.about_z(*z).about_x(*x),
            BodyRotation::General(m) => f.rotated(m),
        };
        rotated.moved(&self.tree[j].translation)
    }

    /// The recursion on every leg at the joints' sines and cosines `trig` (by joint).
    #[inline(always)]
    fn crba(&self, trig: &[(Lanes, Lanes); 3]) -> LegsMassMatrix {
        let r = [
            self.body_rotation(0, trig[0]),
            self.body_rotation(1, trig[1]),
            self.body_rotation(2, trig[2]),
        ];
        // Each body's subtree about its own frame, from the tibia up.
        let tibia = &self.composites[2];
        let femur = self.composites[1] + self.composite_to_parent(2, tibia, &r[2]);
        let coxa = self.composites[0] + self.composite_to_parent(1, &femur, &r[1]);
        // `I_j S_j` of each subtree in its joint's frame, then in the frames above it: the
        // moment about a joint's axis is an entry of the block, the force at the base origin
        // a column of the coupling.
        let f2 = tibia.times_z_rotation();
        let f1 = femur.times_z_rotation();
        let f0 = coxa.times_z_rotation();
        let f2_in_femur = self.force_to_parent(2, &f2, &r[2]);
        let f2_in_coxa = self.force_to_parent(1, &f2_in_femur, &r[1]);
        let f1_in_coxa = self.force_to_parent(1, &f1, &r[1]);
        let (m00, m11, m22) = (f0.angular.z, f1.angular.z, f2.angular.z);
        let (m01, m02, m12) = (
            f1_in_coxa.angular.z,
            f2_in_coxa.angular.z,
            f2_in_femur.angular.z,
        );
        LegsMassMatrix {
            block: [[m00, m01, m02], [m01, m11, m12], [m02, m12, m22]],
            columns: [
                self.force_to_parent(0, &f0, &r[0]),
                self.force_to_parent(0, &f1_in_coxa, &r[0]),
                self.force_to_parent(0, &f2_in_coxa, &r[0]),
            ],
            in_base: self.composite_to_parent(0, &coxa, &r[0]),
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

/// Number of harmonics of a leg's mass matrix in each of the femur and tibia angles: `1`,
/// `cos`, `sin` of the angle and of twice the angle.
const HARMONICS: usize = 5;

/// Samples per angle of the grid the series is fitted on: the discrete Fourier transform on
/// `N` equally spaced angles recovers harmonics of order up to `(N - 1) / 2` exactly.
const GRID: usize = HARMONICS;

/// The six distinct entries of a symmetric 3x3 block, as `(row, column)`.
const BLOCK_ENTRIES: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];

/// The lanes of a leg's series: one per entry of [`BLOCK_ENTRIES`].
type SeriesLanes = wide::f64x8;
const _: () = assert!(BLOCK_ENTRIES.len() <= 8, "one lane per entry");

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
    coefficients: [[SeriesLanes; HARMONICS]; HARMONICS],
}

/// The harmonics `[1, cos t, sin t, cos 2t, sin 2t]` of the angle `t` of sine and cosine
/// `(s, c)`.
#[inline(always)]
fn harmonics((s, c): (f64, f64)) -> [f64; HARMONICS] {
    [1.0, c, s, c * c - s * s, 2.0 * s * c]
}

impl LegMassSeries {
    /// The series of the six legs, from the recursion on the grid `2 pi m / 5`.
    fn fit(lanes: &[LegLanes; CHUNKS]) -> [Self; NUM_LEGS] {
        let grid: [(f64, f64); GRID] =
            std::array::from_fn(|m| (TAU * m as f64 / GRID as f64).sin_cos());
        let splat = |(s, c): (f64, f64)| (Lanes::splat(s), Lanes::splat(c));
        let mut coefficients = [[[[0.0; 8]; HARMONICS]; HARMONICS]; NUM_LEGS];
        for &femur in &grid {
            for &tibia in &grid {
                let trig = [splat((0.0, 1.0)), splat(femur), splat(tibia)];
                let blocks = lanes
                    .each_ref()
                    .map(|chunk| chunk.crba(&trig).block.map(|row| row.map(Lanes::to_array)));
                let (u, w) = (harmonics(femur), harmonics(tibia));
                for (leg, coefficients) in coefficients.iter_mut().enumerate() {
                    let (block, k) = (&blocks[leg / LANES], leg % LANES);
                    for (a, row) in coefficients.iter_mut().enumerate() {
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
            coefficients: leg.map(|row| row.map(SeriesLanes::new)),
        })
    }

    /// The mass matrix at the femur and tibia angles of sines and cosines `femur`, `tibia`.
    #[inline(always)]
    fn evaluate(&self, femur: (f64, f64), tibia: (f64, f64)) -> Matrix3<f64> {
        let (u, w) = (harmonics(femur), harmonics(tibia));
        let mut sum = SeriesLanes::ZERO;
        for (row, &ua) in self.coefficients.iter().zip(&u) {
            let mut partial = SeriesLanes::ZERO;
            for (c, &wb) in row.iter().zip(&w) {
                partial = c.mul_add(SeriesLanes::splat(wb), partial);
            }
            sum = partial.mul_add(SeriesLanes::splat(ua), sum);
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
    let joints = &q.as_slice()[7..];
    // Column-major, one array per column: indices the compiler can check once.
    let m = &mut data.mass_matrix.data.0;
    // The leg columns' rows of the other legs are zero; the lanes fill the rest.
    for column in &mut m[6..] {
        column[6..].fill(0.0);
    }
    let mut in_base: Option<CompositeLanes> = None;
    for (chunk, lanes) in model.mass.lanes.iter().enumerate() {
        let legs = lanes.crba(&joint_sin_cos(chunk, joints));
        in_base = Some(in_base.map_or(legs.in_base, |sum| sum + legs.in_base));
        // Array literals rather than `map`, whose closures are not always inlined.
        let [b0, b1, b2] = &legs.block;
        let to_array = |row: &[Lanes; 3]| [row[0].to_array(), row[1].to_array(), row[2].to_array()];
        let block = [to_array(b0), to_array(b1), to_array(b2)];
        let force = |f: &ForceLanes| {
            let ([x, y, z], [nx, ny, nz]) = (f.linear.to_arrays(), f.angular.to_arrays());
            [x, y, z, nx, ny, nz]
        };
        let [c0, c1, c2] = &legs.columns;
        let coupling = [force(c0), force(c1), force(c2)];
        for k in 0..LANES {
            let leg = LANES * chunk + k;
            if leg >= NUM_LEGS {
                break;
            }
            let at = 6 + 3 * leg;
            for j in 0..3 {
                for (r, row) in coupling[j].iter().enumerate() {
                    m[at + j][r] = row[k];
                    m[r][at + j] = row[k];
                }
                for (i, row) in block.iter().enumerate() {
                    m[at + j][at + i] = row[j][k];
                }
            }
        }
    }
    let mut base = model.mass.base;
    if let Some(legs) = in_base {
        base += legs.sum();
    }
    let base = base.matrix();
    for (column, source) in m.iter_mut().zip(base.column_iter()) {
        column[..6].copy_from_slice(source.as_slice());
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

    /// The PhantomX's placements take the cheap forms: the coxa's mounting yaw and the
    /// tibia's identity turn about z, the femur's DH twist about x.
    #[test]
    fn phantomx_placements_are_turns_about_z_and_x() {
        let model = DynModel::new(&Robot::phantomx());
        let placements = model.mass.lanes[0].placements;
        assert!(
            matches!(placements[0], Placement::AboutZ(_)),
            "{placements:?}"
        );
        assert!(
            matches!(placements[1], Placement::AboutX(_)),
            "{placements:?}"
        );
        assert!(
            matches!(placements[2], Placement::AboutZ(_)),
            "{placements:?}"
        );
    }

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
            let blocks = model
                .mass
                .lanes
                .each_ref()
                .map(|chunk| chunk.crba(&[trig.x, trig.y, trig.z]).block);
            for leg in LegId::ALL {
                let series = leg_mass_matrix(&model, leg, &q).unwrap();
                let (block, k) = (&blocks[leg.index() / LANES], leg.index() % LANES);
                let recursion = Matrix3::from_fn(|i, j| block[i][j].to_array()[k]);
                let error = (series - recursion).abs().max() / recursion.abs().max();
                assert!(error < 1e-13, "{leg:?} at {q:?}: relative error {error:e}");
            }
        }
    }
}
