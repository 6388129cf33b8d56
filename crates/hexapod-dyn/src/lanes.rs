//! The six legs side by side, one per lane of a SIMD vector. The legs share their structure
//! (three revolute joints about z, hung from the base), so an algorithm written on lanes runs
//! on all six legs at once, for the price of one. Lanes past the sixth hold zeros in every
//! gathered value (masses, inertias, placements, even rotations), so whatever an algorithm
//! computes there is zero and adds nothing to a sum over the lanes.

use hexapod_kin::NUM_LEGS;
use nalgebra::{Matrix3, Vector3};
use std::ops::{Add, AddAssign, Mul, Sub};
use wide::f64x8;

use crate::spatial::{Composite, Transform};

/// One number per leg.
pub(crate) type Lanes = f64x8;

/// Number of lanes of [`Lanes`].
pub(crate) const LANES: usize = 8;
const _: () = assert!(NUM_LEGS <= LANES, "one lane per leg");

/// The per-leg values `value(k)` of the six legs, zero on the padding lanes.
pub(crate) fn gather(value: impl Fn(usize) -> f64) -> Lanes {
    Lanes::new(std::array::from_fn(|k| {
        if k < NUM_LEGS { value(k) } else { 0.0 }
    }))
}

/// Sine and cosine of each joint angle of the six legs: `joints` leg-major (coxa, femur,
/// tibia of leg 1, then leg 2...), the result by joint.
#[inline]
pub(crate) fn joint_sin_cos(joints: &[f64]) -> [(Lanes, Lanes); 3] {
    std::array::from_fn(|j| gather(|k| joints[3 * k + j]).sin_cos())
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
    /// The per-leg vectors `value(k)`, zero on the padding lanes.
    fn gather(value: impl Fn(usize) -> Vector3<f64>) -> Self {
        Self {
            x: gather(|k| value(k).x),
            y: gather(|k| value(k).y),
            z: gather(|k| value(k).z),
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

/// The pose of a child frame in its parent, per lane (see [`crate::spatial::Transform`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TransformLanes {
    /// Orientation of the child frame in the parent frame.
    pub(crate) rotation: Mat3,
    /// Child origin in parent coordinates (m).
    pub(crate) translation: Vec3,
}

impl TransformLanes {
    /// The per-leg transforms `value(k)`, zero on the padding lanes.
    pub(crate) fn gather(value: impl Fn(usize) -> Transform) -> Self {
        Self {
            rotation: Mat3 {
                columns: std::array::from_fn(|c| {
                    Vec3::gather(|k| value(k).rotation.column(c).into_owned())
                }),
            },
            translation: Vec3::gather(|k| value(k).translation),
        }
    }

    /// A force given in child coordinates, in parent coordinates (moment about the parent's
    /// origin).
    #[inline(always)]
    pub(crate) fn force_to_parent(&self, f: &ForceLanes) -> ForceLanes {
        let linear = self.rotation.mul_vec(&f.linear);
        ForceLanes {
            linear,
            angular: self.rotation.mul_vec(&f.angular) + self.translation.cross(&linear),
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
    /// The per-leg composites `value(k)`, zero on the padding lanes.
    pub(crate) fn gather(value: impl Fn(usize) -> Composite) -> Self {
        let entry = |i: usize, j: usize| gather(|k| value(k).inertia[(i, j)]);
        Self {
            mass: gather(|k| value(k).mass),
            first_moment: Vec3::gather(|k| value(k).first_moment),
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

    /// The same bodies seen from the parent of `x`: rotated into the parent's axes
    /// (`R I R^T`), then moved to the parent's origin.
    #[inline(always)]
    pub(crate) fn in_parent(&self, x: &TransformLanes) -> Self {
        let r = &x.rotation;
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
        .shifted(&x.translation)
    }

    /// [`CompositeLanes::in_parent`] for a frame turned about the parent's z axis by the angle
    /// of sine and cosine `(s, c)` and placed at `p`: the rotation touches five entries.
    #[inline(always)]
    pub(crate) fn in_parent_about_z(&self, (s, c): (Lanes, Lanes), p: &Vec3) -> Self {
        let i = &self.inertia;
        let h = &self.first_moment;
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
        let first_moment = Vec3 {
            x: c * h.x - s * h.y,
            y: s * h.x + c * h.y,
            z: h.z,
        };
        Self {
            mass: self.mass,
            first_moment,
            inertia,
        }
        .shifted(p)
    }

    /// The same bodies about the point `-p` of this frame's axes, by the parallel-axis rule
    /// `I_P = I_O + m (|p|^2 1 - p p^T) + 2 (p.h) 1 - p h^T - h p^T`.
    #[inline(always)]
    fn shifted(&self, p: &Vec3) -> Self {
        let m = self.mass;
        let h = &self.first_moment;
        let mp = *p * m;
        let diagonal = mp.dot(p) + (p.dot(h) + p.dot(h));
        // Entry (a, b) of m p p^T + p h^T + h p^T.
        let outer =
            |pa: Lanes, mpa: Lanes, ha: Lanes, pb: Lanes, hb: Lanes| mpa * pb + pa * hb + ha * pb;
        let mut inertia = self.inertia;
        inertia += Sym3 {
            xx: diagonal - outer(p.x, mp.x, h.x, p.x, h.x),
            yy: diagonal - outer(p.y, mp.y, h.y, p.y, h.y),
            zz: diagonal - outer(p.z, mp.z, h.z, p.z, h.z),
            xy: -outer(p.x, mp.x, h.x, p.y, h.y),
            xz: -outer(p.x, mp.x, h.x, p.z, h.z),
            yz: -outer(p.y, mp.y, h.y, p.z, h.z),
        };
        Self {
            mass: m,
            first_moment: *h + mp,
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

impl AddAssign for CompositeLanes {
    #[inline(always)]
    fn add_assign(&mut self, o: CompositeLanes) {
        self.mass += o.mass;
        self.first_moment = self.first_moment + o.first_moment;
        self.inertia += o.inertia;
    }
}
