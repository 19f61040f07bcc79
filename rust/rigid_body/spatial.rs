//! 6-D spatial algebra (Featherstone, *Rigid Body Dynamics Algorithms*, ch. 2),
//! in Pinocchio's layout: a motion is (linear, angular), a force (linear,
//! angular), both taken at the origin of the frame they are expressed in.
//!
//! Every type is a small stack value: nothing here allocates.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// `[x]×`, the matrix of `y ↦ x × y`.
#[inline]
pub fn skew(x: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -x.z, x.y, x.z, 0.0, -x.x, -x.y, x.x, 0.0)
}

/// A spatial motion vector: a body's twist or acceleration, or a joint's
/// motion subspace. Units: `linear` m/s (m/s² for an acceleration), `angular`
/// rad/s (rad/s²).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Linear velocity of the body point at the frame's origin.
    pub linear: Vector3<f64>,
    /// Angular velocity.
    pub angular: Vector3<f64>,
}

/// A spatial force vector: a force (N) and its moment about the frame's
/// origin (N m); also a momentum.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    /// The force (N).
    pub linear: Vector3<f64>,
    /// Its moment about the origin (N m).
    pub angular: Vector3<f64>,
}

/// What a motion and a force share as (linear, angular) pairs: one
/// definition for both types.
macro_rules! linear_angular_pair {
    ($t:ident, $what:literal) => {
        impl $t {
            #[doc = concat!("The zero ", $what, ".")]
            pub fn zero() -> Self {
                Self::default()
            }

            /// The sum `self + x`.
            #[inline]
            pub fn add(&self, x: &$t) -> $t {
                $t {
                    linear: self.linear + x.linear,
                    angular: self.angular + x.angular,
                }
            }

            /// As a 6-vector, linear part first.
            #[inline]
            pub fn to_vector(&self) -> Vector6<f64> {
                let (l, a) = (&self.linear, &self.angular);
                Vector6::new(l.x, l.y, l.z, a.x, a.y, a.z)
            }

            /// From a 6-vector, linear part first.
            #[inline]
            pub fn from_vector(v: &Vector6<f64>) -> $t {
                $t {
                    linear: Vector3::new(v[0], v[1], v[2]),
                    angular: Vector3::new(v[3], v[4], v[5]),
                }
            }
        }
    };
}

linear_angular_pair!(Motion, "motion");
linear_angular_pair!(Force, "force");

impl Motion {
    /// `self × m`, the motion cross product (the rate of change of `m`, fixed
    /// in a body moving with `self`).
    #[inline]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion {
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
            angular: self.angular.cross(&m.angular),
        }
    }

    /// `self ×* f`, the force cross product.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            linear: self.angular.cross(&f.linear),
            angular: self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
        }
    }

    /// `self · f`: the power of `f` along this motion (W, or N m for a unit
    /// joint axis).
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.linear.dot(&f.linear) + self.angular.dot(&f.angular)
    }

    /// `self` scaled by `s`.
    #[inline]
    pub fn scale(&self, s: f64) -> Motion {
        Motion {
            linear: self.linear * s,
            angular: self.angular * s,
        }
    }

    /// The matrix of `m ↦ self × m` on 6-vectors.
    pub fn cross_matrix(&self) -> Matrix6<f64> {
        let w = skew(&self.angular);
        let v = skew(&self.linear);
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&v);
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
        out
    }
}

impl Force {
    /// The matrix of `m ↦ m ×* self` on 6-vectors (Featherstone's `self ×̄`).
    /// It is skew-symmetric, which is what makes `D' - 2C` skew.
    pub fn cross_matrix_bar(&self) -> Matrix6<f64> {
        let f = skew(&self.linear);
        let n = skew(&self.angular);
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-f));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-f));
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-n));
        out
    }
}

/// A rigid transform (Pinocchio's SE3) from frame B to frame A: a point with
/// coordinates `x` in B has coordinates `rotation * x + translation` in A.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// B's axes in A's coordinates.
    pub rotation: Matrix3<f64>,
    /// B's origin in A's coordinates (m).
    pub translation: Vector3<f64>,
}

impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    /// The identity.
    pub fn identity() -> Self {
        Transform {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// URDF's `<origin xyz rpy>`: the rotation is `Rz(yaw) Ry(pitch) Rx(roll)`
    /// (fixed axes x, y, z in that order), angles in rad, `xyz` in m.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let (sr, cr) = rpy[0].sin_cos();
        let (sp, cp) = rpy[1].sin_cos();
        let (sy, cy) = rpy[2].sin_cos();
        let rotation = Matrix3::new(
            cy * cp,
            cy * sp * sr - sy * cr,
            cy * sp * cr + sy * sr,
            sy * cp,
            sy * sp * sr + cy * cr,
            sy * sp * cr - cy * sr,
            -sp,
            cp * sr,
            cp * cr,
        );
        Transform {
            rotation,
            translation: Vector3::from(xyz),
        }
    }

    /// A rotation by `angle` (rad) about the unit `axis`, by Rodrigues' formula.
    #[inline]
    pub fn rotation_about(axis: &Vector3<f64>, angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        let k = skew(axis);
        Transform {
            rotation: Matrix3::identity() + k * s + k * k * (1.0 - c),
            translation: Vector3::zeros(),
        }
    }

    /// A translation by `offset` (m).
    #[inline]
    pub fn translation_by(offset: Vector3<f64>) -> Self {
        Transform {
            rotation: Matrix3::identity(),
            translation: offset,
        }
    }

    /// `self * other`: from `other`'s source frame to `self`'s target frame.
    #[inline]
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// A point's coordinates in A from its coordinates in B.
    #[inline]
    pub fn point(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * x + self.translation
    }

    /// A motion expressed in B, expressed in A.
    #[inline]
    pub fn motion(&self, m: &Motion) -> Motion {
        let angular = self.rotation * m.angular;
        Motion {
            linear: self.rotation * m.linear + self.translation.cross(&angular),
            angular,
        }
    }

    /// A force expressed in B, expressed in A.
    #[inline]
    pub fn force(&self, f: &Force) -> Force {
        let linear = self.rotation * f.linear;
        Force {
            linear,
            angular: self.rotation * f.angular + self.translation.cross(&linear),
        }
    }

    /// An inertia expressed in B, expressed in A.
    #[inline]
    pub fn inertia(&self, y: &Inertia) -> Inertia {
        let rh = self.rotation * y.first_moment;
        let p = skew(&self.translation);
        let rh_x = skew(&rh);
        Inertia {
            mass: y.mass,
            first_moment: rh + self.translation * y.mass,
            rotational: self.rotation * y.rotational * self.rotation.transpose()
                - rh_x * p
                - p * rh_x
                - p * p * y.mass,
        }
    }
}

/// A spatial inertia in the additive form `(m, h, Ī)`: mass, first moment
/// `h = m c` (c the centre of mass) and rotational inertia `Ī` about the
/// frame's origin. Sums of bodies are sums of the three parts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inertia {
    /// Mass (kg).
    pub mass: f64,
    /// First moment of mass `m c` about the origin (kg m).
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the origin (kg m²).
    pub rotational: Matrix3<f64>,
}

impl Inertia {
    /// No mass.
    pub fn zero() -> Self {
        Self::default()
    }

    /// A body of `mass` (kg) with its centre at `com` (m) and rotational
    /// inertia `about_com` (kg m²) about the centre, in this frame's axes.
    pub fn from_com(mass: f64, com: Vector3<f64>, about_com: Matrix3<f64>) -> Self {
        let c = skew(&com);
        Inertia {
            mass,
            first_moment: com * mass,
            rotational: about_com - c * c * mass,
        }
    }

    /// The sum of two bodies (both in this frame).
    #[inline]
    pub fn add(&self, y: &Inertia) -> Inertia {
        Inertia {
            mass: self.mass + y.mass,
            first_moment: self.first_moment + y.first_moment,
            rotational: self.rotational + y.rotational,
        }
    }

    /// `I v`: the momentum of the body moving with `v`, or the force that
    /// gives it the acceleration `v` from rest.
    #[inline]
    pub fn apply(&self, v: &Motion) -> Force {
        Force {
            linear: v.linear * self.mass - self.first_moment.cross(&v.angular),
            angular: self.first_moment.cross(&v.linear) + self.rotational * v.angular,
        }
    }

    /// The 6 x 6 matrix of [`Inertia::apply`] on 6-vectors.
    pub fn matrix(&self) -> Matrix6<f64> {
        let h = skew(&self.first_moment);
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * self.mass));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-h));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&h);
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rotational);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Matrix6<f64>, b: &Matrix6<f64>) -> bool {
        (a - b).amax() < 1e-13
    }

    fn sample() -> (Transform, Inertia, Motion) {
        let x = Transform::from_xyz_rpy([0.3, -0.2, 0.5], [0.4, -1.1, 2.0]);
        let y = Inertia::from_com(
            2.5,
            Vector3::new(0.1, -0.3, 0.2),
            Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.2, 0.03, -0.02, 0.03, 0.25),
        );
        let v = Motion {
            linear: Vector3::new(0.7, -0.1, 0.4),
            angular: Vector3::new(-0.5, 0.9, 0.2),
        };
        (x, y, v)
    }

    #[test]
    fn rpy_is_z_then_y_then_x_about_fixed_axes() {
        let (r, p, y) = (0.4, -1.1, 2.0);
        let rz = Transform::rotation_about(&Vector3::z(), y).rotation;
        let ry = Transform::rotation_about(&Vector3::y(), p).rotation;
        let rx = Transform::rotation_about(&Vector3::x(), r).rotation;
        let got = Transform::from_xyz_rpy([0.0; 3], [r, p, y]).rotation;
        assert!((got - rz * ry * rx).amax() < 1e-15);
    }

    #[test]
    fn a_transformed_inertia_keeps_momentum_and_energy() {
        // Momentum is a force: transforming the body and its motion gives the
        // transformed momentum; the kinetic energy does not change.
        let (x, y, v) = sample();
        let h = x.force(&y.apply(&v));
        let h2 = x.inertia(&y).apply(&x.motion(&v));
        assert!((h.linear - h2.linear).amax() < 1e-14);
        assert!((h.angular - h2.angular).amax() < 1e-14);
        let e = v.dot(&y.apply(&v));
        let e2 = x.motion(&v).dot(&h2);
        assert!((e - e2).abs() < 1e-14);
    }

    #[test]
    fn the_matrices_are_the_operators() {
        let (_, y, v) = sample();
        let u = Motion {
            linear: Vector3::new(0.2, 0.3, -0.4),
            angular: Vector3::new(1.0, -0.6, 0.1),
        };
        let f = y.apply(&u);
        assert!((y.matrix() * u.to_vector() - y.apply(&u).to_vector()).amax() < 1e-14);
        assert!((v.cross_matrix() * u.to_vector() - v.cross(&u).to_vector()).amax() < 1e-14);
        assert!(
            (f.cross_matrix_bar() * u.to_vector() - u.cross_force(&f).to_vector()).amax() < 1e-14
        );
        // ×* is minus the transpose of ×.
        let vx = v.cross_matrix();
        let cf = Matrix6::from_fn(|i, j| {
            let mut e = Vector6::zeros();
            e[j] = 1.0;
            v.cross_force(&Force::from_vector(&e)).to_vector()[i]
        });
        assert!(close(&cf, &(-vx.transpose())));
        assert!(close(
            &f.cross_matrix_bar(),
            &(-f.cross_matrix_bar().transpose())
        ));
    }
}
