//! The six legs side by side, one per lane of a SIMD vector. The legs share their structure
//! (three revolute joints about z, hung from the base), so an algorithm written on lanes runs
//! on several legs at once, for the price of one. The legs fill [`CHUNKS`] vectors of
//! [`LANES`] lanes: one `f64x8` where AVX-512 is enabled, else two `f64x4` (legs 1-4 and 5-6),
//! each a full AVX2 register, run one after the other (an `f64x8` there is two AVX2 halves
//! whose working set spills out of the sixteen registers). Lanes past the sixth leg hold
//! zeros in every gathered value (masses, inertias, placements, even rotations), so whatever
//! an algorithm computes there is zero and adds nothing to a sum over the lanes.

use hexapod_kin::NUM_LEGS;
use nalgebra::{Matrix3, Vector3};
use std::ops::{Add, AddAssign, Mul, Sub};

use crate::spatial::{Composite, Transform};

/// One number per leg of a chunk of legs.
#[cfg(target_feature = "avx512f")]
pub(crate) type Lanes = wide::f64x8;
/// One number per leg of a chunk of legs.
#[cfg(not(target_feature = "avx512f"))]
pub(crate) type Lanes = wide::f64x4;

/// Number of lanes of [`Lanes`].
pub(crate) const LANES: usize = size_of::<Lanes>() / size_of::<f64>();
/// Number of [`Lanes`] vectors that hold the six legs: leg `LANES * chunk + k` is lane `k` of
/// chunk `chunk`.
pub(crate) const CHUNKS: usize = NUM_LEGS.div_ceil(LANES);

/// The per-leg values `value(leg)` of the legs of chunk `chunk`, zero on the padding lanes.
#[inline(always)]
pub(crate) fn gather(chunk: usize, value: impl Fn(usize) -> f64) -> Lanes {
    Lanes::new(std::array::from_fn(|k| {
        let leg = LANES * chunk + k;
        if leg < NUM_LEGS { value(leg) } else { 0.0 }
    }))
}

/// Sine and cosine of each joint angle of the legs of chunk `chunk`: `joints` leg-major
/// (coxa, femur, tibia of leg 1, then leg 2...), the result by joint.
#[inline]
pub(crate) fn joint_sin_cos(chunk: usize, joints: &[f64]) -> [(Lanes, Lanes); 3] {
    let angles = |j: usize| gather(chunk, |leg| joints[3 * leg + j]);
    [
        angles(0).sin_cos(),
        angles(1).sin_cos(),
        angles(2).sin_cos(),
    ]
}

/// A 3-vector per lane.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Vec3 {
    /// x components.
    pub(crate) x: Lanes,
    /// y components.
    pub(crate) y: Lanes,
    /// z components.
    pub(crate) z: Lanes,
}

impl Vec3 {
    /// The per-leg vectors `value(leg)` of chunk `chunk`, zero on the padding lanes.
    fn gather(chunk: usize, value: impl Fn(usize) -> Vector3<f64>) -> Self {
        Self {
            x: gather(chunk, |k| value(k).x),
            y: gather(chunk, |k| value(k).y),
            z: gather(chunk, |k| value(k).z),
        }
    }

    /// Cross product `self x o`.
    #[inline(always)]
    fn cross(&self, o: &Vec3) -> Vec3 {
        Vec3 {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }

    /// Dot product.
    #[inline(always)]
    fn dot(&self, o: &Vec3) -> Lanes {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// `Rz v`, for `Rz` the turn about z of sine and cosine `(s, c)`.
    #[inline(always)]
    fn about_z(&self, (s, c): (Lanes, Lanes)) -> Vec3 {
        Vec3 {
            x: c * self.x - s * self.y,
            y: s * self.x + c * self.y,
            z: self.z,
        }
    }

    /// `Rx v`, for `Rx` the turn about x of sine and cosine `(s, c)`.
    #[inline(always)]
    fn about_x(&self, (s, c): (Lanes, Lanes)) -> Vec3 {
        Vec3 {
            x: self.x,
            y: c * self.y - s * self.z,
            z: s * self.y + c * self.z,
        }
    }

    /// The components `[x, y, z]`, each by lane.
    #[inline(always)]
    pub(crate) fn to_arrays(self) -> [[f64; LANES]; 3] {
        [self.x.to_array(), self.y.to_array(), self.z.to_array()]
    }

    /// The sum over the lanes.
    fn sum(&self) -> Vector3<f64> {
        Vector3::new(
            self.x.reduce_add(),
            self.y.reduce_add(),
            self.z.reduce_add(),
        )
    }
}

impl Add for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn add(self, o: Vec3) -> Vec3 {
        Vec3 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl Sub for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn sub(self, o: Vec3) -> Vec3 {
        Vec3 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl Mul<Lanes> for Vec3 {
    type Output = Vec3;
    #[inline(always)]
    fn mul(self, s: Lanes) -> Vec3 {
        Vec3 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
}

/// A 3x3 matrix per lane, by columns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Mat3 {
    /// The three columns.
    pub(crate) columns: [Vec3; 3],
}

impl Mat3 {
    /// `self v`.
    #[inline(always)]
    fn mul_vec(&self, v: &Vec3) -> Vec3 {
        let [a, b, c] = self.columns;
        a * v.x + b * v.y + c * v.z
    }

    /// Row `i`, as a vector.
    #[inline(always)]
    fn row(&self, i: usize) -> Vec3 {
        let pick = |v: &Vec3| [v.x, v.y, v.z][i];
        let [a, b, c] = &self.columns;
        Vec3 {
            x: pick(a),
            y: pick(b),
            z: pick(c),
        }
    }
}

/// A symmetric 3x3 matrix per lane: its six distinct entries.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sym3 {
    xx: Lanes,
    yy: Lanes,
    zz: Lanes,
    xy: Lanes,
    xz: Lanes,
    yz: Lanes,
}

impl Sym3 {
    /// `self v`.
    #[inline(always)]
    fn mul_vec(&self, v: &Vec3) -> Vec3 {
        Vec3 {
            x: self.xx * v.x + self.xy * v.y + self.xz * v.z,
            y: self.xy * v.x + self.yy * v.y + self.yz * v.z,
            z: self.xz * v.x + self.yz * v.y + self.zz * v.z,
        }
    }
}

impl AddAssign for Sym3 {
    #[inline(always)]
    fn add_assign(&mut self, o: Sym3) {
        self.xx += o.xx;
        self.yy += o.yy;
        self.zz += o.zz;
        self.xy += o.xy;
        self.xz += o.xz;
        self.yz += o.yz;
    }
}

/// A spatial force per lane (see [`crate::spatial::Force`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct ForceLanes {
    /// Force (N).
    pub(crate) linear: Vec3,
    /// Moment about the frame's origin (N.m).
    pub(crate) angular: Vec3,
}

impl ForceLanes {
    /// The force in the axes of a parent turned from this frame about their common z axis
    /// by the angle of sine and cosine `(s, c)`.
    #[inline(always)]
    pub(crate) fn about_z(&self, sc: (Lanes, Lanes)) -> ForceLanes {
        ForceLanes {
            linear: self.linear.about_z(sc),
            angular: self.angular.about_z(sc),
        }
    }

    /// The force in the axes of a parent turned from this frame about their common x axis
    /// by the angle of sine and cosine `(s, c)`.
    #[inline(always)]
    pub(crate) fn about_x(&self, sc: (Lanes, Lanes)) -> ForceLanes {
        ForceLanes {
            linear: self.linear.about_x(sc),
            angular: self.angular.about_x(sc),
        }
    }

    /// The force in the axes of a parent whose orientation from this frame is `r`.
    #[inline(always)]
    pub(crate) fn rotated(&self, r: &Mat3) -> ForceLanes {
        ForceLanes {
            linear: r.mul_vec(&self.linear),
            angular: r.mul_vec(&self.angular),
        }
    }

    /// The same force with its moment taken about the point `-p` (a parent's origin, for a
    /// frame at `p` in the parent's axes).
    #[inline(always)]
    pub(crate) fn moved(&self, p: &Vec3) -> ForceLanes {
        ForceLanes {
            linear: self.linear,
            angular: self.angular + p.cross(&self.linear),
        }
    }
}

/// The pose of a child frame in its parent, per lane (see [`crate::spatial::Transform`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TransformLanes {
    /// Orientation of the child frame in the parent frame.
    pub(crate) rotation: Mat3,
    /// Child origin in parent coordinates (m).
    pub(crate) translation: Vec3,
}

impl TransformLanes {
    /// The per-leg transforms `value(leg)` of chunk `chunk`, zero on the padding lanes.
    pub(crate) fn gather(chunk: usize, value: impl Fn(usize) -> Transform) -> Self {
        Self {
            rotation: Mat3 {
                columns: std::array::from_fn(|c| {
                    Vec3::gather(chunk, |k| value(k).rotation.column(c).into_owned())
                }),
            },
            translation: Vec3::gather(chunk, |k| value(k).translation),
        }
    }
}

/// Mass properties of a set of bodies about a frame's origin, per lane (see [`Composite`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CompositeLanes {
    /// Mass (kg).
    mass: Lanes,
    /// First moment of mass (kg.m), frame coordinates.
    first_moment: Vec3,
    /// Inertia about the frame's origin (kg.m^2), frame axes.
    inertia: Sym3,
}

impl CompositeLanes {
    /// The per-leg composites `value(leg)` of chunk `chunk`, zero on the padding lanes.
    pub(crate) fn gather(chunk: usize, value: impl Fn(usize) -> Composite) -> Self {
        let entry = |i: usize, j: usize| gather(chunk, |k| value(k).inertia[(i, j)]);
        Self {
            mass: gather(chunk, |k| value(k).mass),
            first_moment: Vec3::gather(chunk, |k| value(k).first_moment),
            inertia: Sym3 {
                xx: entry(0, 0),
                yy: entry(1, 1),
                zz: entry(2, 2),
                xy: entry(0, 1),
                xz: entry(0, 2),
                yz: entry(1, 2),
            },
        }
    }

    /// The same bodies in the axes of a parent turned from this frame about their common z
    /// axis by the angle of sine and cosine `(s, c)` (`Rz I Rz^T`): five entries change.
    #[inline(always)]
    pub(crate) fn about_z(&self, (s, c): (Lanes, Lanes)) -> Self {
        let i = &self.inertia;
        let (cc, ss, cs) = (c * c, s * s, c * s);
        let two_cs_xy = (cs + cs) * i.xy;
        let inertia = Sym3 {
            xx: cc * i.xx - two_cs_xy + ss * i.yy,
            yy: ss * i.xx + two_cs_xy + cc * i.yy,
            zz: i.zz,
            xy: cs * (i.xx - i.yy) + (cc - ss) * i.xy,
            xz: c * i.xz - s * i.yz,
            yz: s * i.xz + c * i.yz,
        };
        Self {
            mass: self.mass,
            first_moment: self.first_moment.about_z((s, c)),
            inertia,
        }
    }

    /// [`CompositeLanes::about_z`] about the x axis (`Rx I Rx^T`).
    #[inline(always)]
    pub(crate) fn about_x(&self, (s, c): (Lanes, Lanes)) -> Self {
        let i = &self.inertia;
        let (cc, ss, cs) = (c * c, s * s, c * s);
        let two_cs_yz = (cs + cs) * i.yz;
        let inertia = Sym3 {
            xx: i.xx,
            yy: cc * i.yy - two_cs_yz + ss * i.zz,
            zz: ss * i.yy + two_cs_yz + cc * i.zz,
            xy: c * i.xy - s * i.xz,
            xz: s * i.xy + c * i.xz,
            yz: cs * (i.yy - i.zz) + (cc - ss) * i.yz,
        };
        Self {
            mass: self.mass,
            first_moment: self.first_moment.about_x((s, c)),
            inertia,
        }
    }

    /// The same bodies in the axes of a parent whose orientation from this frame is `r`
    /// (`R I R^T`).
    #[inline(always)]
    pub(crate) fn rotated(&self, r: &Mat3) -> Self {
        // Row i of R I, then its dot with row j of R.
        let rows = [r.row(0), r.row(1), r.row(2)];
        let b = rows.map(|row| self.inertia.mul_vec(&row));
        let inertia = Sym3 {
            xx: b[0].dot(&rows[0]),
            yy: b[1].dot(&rows[1]),
            zz: b[2].dot(&rows[2]),
            xy: b[0].dot(&rows[1]),
            xz: b[0].dot(&rows[2]),
            yz: b[1].dot(&rows[2]),
        };
        Self {
            mass: self.mass,
            first_moment: r.mul_vec(&self.first_moment),
            inertia,
        }
    }

    /// The same bodies about the point `-p` of this frame's axes, by the parallel-axis rule
    /// `I_P = I_O + m (|p|^2 1 - p p^T) + 2 (p.h) 1 - p h^T - h p^T`, written with the
    /// moved first moment `h' = h + m p` as `I_O + (p.(h + h')) 1 - p h'^T - h p^T`.
    #[inline(always)]
    pub(crate) fn shifted(&self, p: &Vec3) -> Self {
        let h = &self.first_moment;
        let moved = *h + *p * self.mass;
        let diagonal = p.dot(&(*h + moved));
        let i = &self.inertia;
        let inertia = Sym3 {
            xx: i.xx + diagonal - (p.x * moved.x + h.x * p.x),
            yy: i.yy + diagonal - (p.y * moved.y + h.y * p.y),
            zz: i.zz + diagonal - (p.z * moved.z + h.z * p.z),
            xy: i.xy - (p.x * moved.y + h.x * p.y),
            xz: i.xz - (p.x * moved.z + h.x * p.z),
            yz: i.yz - (p.y * moved.z + h.y * p.z),
        };
        Self {
            mass: self.mass,
            first_moment: moved,
            inertia,
        }
    }

    /// `I S` for `S` a unit rotation about this frame's z axis (`[e_z x h; I e_z]`).
    #[inline(always)]
    pub(crate) fn times_z_rotation(&self) -> ForceLanes {
        let h = &self.first_moment;
        let i = &self.inertia;
        ForceLanes {
            linear: Vec3 {
                x: -h.y,
                y: h.x,
                z: Lanes::ZERO,
            },
            angular: Vec3 {
                x: i.xz,
                y: i.yz,
                z: i.zz,
            },
        }
    }

    /// All lanes' bodies together (the lanes share one frame).
    pub(crate) fn sum(&self) -> Composite {
        let i = &self.inertia;
        let (xy, xz, yz) = (i.xy.reduce_add(), i.xz.reduce_add(), i.yz.reduce_add());
        #[rustfmt::skip]
        let inertia = Matrix3::new(
            i.xx.reduce_add(), xy, xz,
            xy, i.yy.reduce_add(), yz,
            xz, yz, i.zz.reduce_add(),
        );
        Composite {
            mass: self.mass.reduce_add(),
            first_moment: self.first_moment.sum(),
            inertia,
        }
    }
}

impl Add for CompositeLanes {
    type Output = CompositeLanes;
    #[inline(always)]
    fn add(mut self, o: CompositeLanes) -> CompositeLanes {
        self += o;
        self
    }
}

impl AddAssign for CompositeLanes {
    #[inline(always)]
    fn add_assign(&mut self, o: CompositeLanes) {
        self.mass += o.mass;
        self.first_moment = self.first_moment + o.first_moment;
        self.inertia += o.inertia;
    }
}
