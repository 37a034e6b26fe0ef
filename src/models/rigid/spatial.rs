//! Spatial vectors in body coordinates (Featherstone, *Rigid Body Dynamics Algorithms*, 2008,
//! ch. 2): a motion (ω, v) is a body's angular velocity and the velocity of the body-fixed point at
//! its frame's origin; a force (n, f) is a moment about that origin and a force; a rigid-body
//! inertia is (m, h = m c, Ī) with c the centre of mass and Ī the rotational inertia about the
//! origin. Everything is generic over [`Real`] so the same code runs on `f64` and on duals.

use nalgebra::{Matrix3, Vector3};

use super::scalar::Real;

/// A spatial motion vector (ω, v), rad/s and m/s (or their rates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<T: Real> {
    pub w: Vector3<T>,
    pub v: Vector3<T>,
}

/// A spatial force vector (n, f), N·m about the frame origin and N.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Force<T: Real> {
    pub n: Vector3<T>,
    pub f: Vector3<T>,
}

/// A rigid-body (or composite) inertia about a frame's origin: mass m (kg), first moment
/// h = m c (kg·m), rotational inertia Ī about the origin (kg·m²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia<T: Real> {
    pub m: T,
    pub h: Vector3<T>,
    pub i: Matrix3<T>,
}

/// The placement of a child frame in its parent: `rot` has the child's axes as columns in parent
/// coordinates, `pos` is the child origin in parent coordinates (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform<T: Real> {
    pub rot: Matrix3<T>,
    pub pos: Vector3<T>,
}

/// [a]×, the matrix of a × ·.
pub fn skew<T: Real>(a: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -a.z, a.y, a.z, z, -a.x, -a.y, a.x, z)
}

/// A constant vector in any scalar.
pub fn lift3<T: Real>(v: &Vector3<f64>) -> Vector3<T> {
    v.map(T::from_f64)
}

/// A constant matrix in any scalar.
pub fn lift33<T: Real>(m: &Matrix3<f64>) -> Matrix3<T> {
    m.map(T::from_f64)
}

impl<T: Real> Motion<T> {
    pub fn zero() -> Self {
        Self {
            w: Vector3::zeros(),
            v: Vector3::zeros(),
        }
    }

    /// The motion `self` scaled by `s`.
    pub fn scale(&self, s: T) -> Self {
        Self {
            w: self.w * s,
            v: self.v * s,
        }
    }

    pub fn add(&self, o: &Self) -> Self {
        Self {
            w: self.w + o.w,
            v: self.v + o.v,
        }
    }

    /// m × m₂ = (ω × ω₂, ω × v₂ + v × ω₂) (Featherstone eq. 2.31).
    pub fn cross_motion(&self, o: &Self) -> Self {
        Self {
            w: self.w.cross(&o.w),
            v: self.w.cross(&o.v) + self.v.cross(&o.w),
        }
    }

    /// m ×* f = (ω × n + v × f, ω × f) (Featherstone eq. 2.32).
    pub fn cross_force(&self, f: &Force<T>) -> Force<T> {
        Force {
            n: self.w.cross(&f.n) + self.v.cross(&f.f),
            f: self.w.cross(&f.f),
        }
    }

    /// The power pairing m · f = ω·n + v·f.
    pub fn dot(&self, f: &Force<T>) -> T {
        self.w.dot(&f.n) + self.v.dot(&f.f)
    }
}

impl<T: Real> Force<T> {
    pub fn zero() -> Self {
        Self {
            n: Vector3::zeros(),
            f: Vector3::zeros(),
        }
    }

    pub fn add_assign(&mut self, o: &Self) {
        self.n += o.n;
        self.f += o.f;
    }

    pub fn sub_assign(&mut self, o: &Self) {
        self.n -= o.n;
        self.f -= o.f;
    }
}

impl<T: Real> Inertia<T> {
    pub fn zero() -> Self {
        Self {
            m: T::zero(),
            h: Vector3::zeros(),
            i: Matrix3::zeros(),
        }
    }

    /// A body of mass `m` with its centre of mass at `c` and rotational inertia `i_c` about the
    /// centre of mass (frame axes): Ī = I_c − m [c]×² (the parallel-axis theorem).
    pub fn from_com(m: f64, c: &Vector3<f64>, i_c: &Matrix3<f64>) -> Inertia<f64> {
        let s = skew(c);
        Inertia {
            m,
            h: c * m,
            i: i_c - s * s * m,
        }
    }

    /// I m = (Ī ω + h × v, m v − h × ω): the momentum of a body moving with m.
    pub fn apply(&self, m: &Motion<T>) -> Force<T> {
        Force {
            n: self.i * m.w + self.h.cross(&m.v),
            f: m.v * self.m - self.h.cross(&m.w),
        }
    }

    pub fn add_assign(&mut self, o: &Self) {
        self.m += o.m;
        self.h += o.h;
        self.i += o.i;
    }

    /// ½ mᵀ I m, J.
    pub fn kinetic_energy(&self, m: &Motion<T>) -> T {
        m.dot(&self.apply(m)) * T::from_f64(0.5)
    }
}

impl<T: Real> Transform<T> {
    pub fn identity() -> Self {
        Self {
            rot: Matrix3::identity(),
            pos: Vector3::zeros(),
        }
    }

    /// A constant transform in any scalar.
    pub fn lift(t: &Transform<f64>) -> Self {
        Self {
            rot: lift33(&t.rot),
            pos: lift3(&t.pos),
        }
    }

    /// `self` followed by `o` (o's frame placed in self's child frame).
    pub fn then(&self, o: &Self) -> Self {
        Self {
            rot: self.rot * o.rot,
            pos: self.pos + self.rot * o.pos,
        }
    }

    /// A parent-coordinate motion in child coordinates: ω_c = Rᵀ ω, v_c = Rᵀ (v + ω × p).
    pub fn motion_to_child(&self, m: &Motion<T>) -> Motion<T> {
        let rt = self.rot.transpose();
        Motion {
            w: rt * m.w,
            v: rt * (m.v + m.w.cross(&self.pos)),
        }
    }

    /// A child-coordinate motion in parent coordinates: ω_p = R ω, v_p = R v + p × ω_p.
    pub fn motion_to_parent(&self, m: &Motion<T>) -> Motion<T> {
        let w = self.rot * m.w;
        Motion {
            w,
            v: self.rot * m.v + self.pos.cross(&w),
        }
    }

    /// A child-coordinate force in parent coordinates: f_p = R f, n_p = R n + p × f_p.
    pub fn force_to_parent(&self, f: &Force<T>) -> Force<T> {
        let fp = self.rot * f.f;
        Force {
            n: self.rot * f.n + self.pos.cross(&fp),
            f: fp,
        }
    }

    /// A child-coordinate inertia about the child origin, about the parent origin in parent
    /// coordinates: with Ī′ = R Ī Rᵀ and h′ = R h, Ī_p = Ī′ − m [p]×² − [p]×[h′]× − [h′]×[p]×
    /// and h_p = h′ + m p (the parallel-axis theorem for a shifted origin).
    ///
    /// With [a]×[b]× = b aᵀ − (a·b) 1 the shift is a sum of outer products:
    /// Ī_p = Ī′ + m (|p|² 1 − p pᵀ) + 2 (p·h′) 1 − h′ pᵀ − p h′ᵀ.
    pub fn inertia_to_parent(&self, i: &Inertia<T>) -> Inertia<T> {
        let h = self.rot * i.h;
        let p = &self.pos;
        let diagonal = p.dot(p) * i.m + p.dot(&h) * T::from_f64(2.0);
        let mut shifted = self.rot * i.i * self.rot.transpose();
        for r in 0..3 {
            for c in 0..3 {
                shifted[(r, c)] -= p[r] * p[c] * i.m + h[r] * p[c] + p[r] * h[c];
            }
            shifted[(r, r)] += diagonal;
        }
        Inertia {
            m: i.m,
            h: h + p * i.m,
            i: shifted,
        }
    }

    /// A point given in child coordinates, in parent coordinates.
    pub fn point_to_parent(&self, p: &Vector3<T>) -> Vector3<T> {
        self.pos + self.rot * p
    }
}

/// Rodrigues' rotation by `angle` about the unit `axis`: cos q 1 + sin q [a]× + (1 − cos q) a aᵀ.
pub fn rotation<T: Real>(axis: &Vector3<T>, angle: T) -> Matrix3<T> {
    let (s, c) = (angle.sin(), angle.cos());
    let (a, v) = (axis, T::one() - c);
    Matrix3::new(
        c + a.x * a.x * v,
        a.x * a.y * v - a.z * s,
        a.x * a.z * v + a.y * s,
        a.y * a.x * v + a.z * s,
        c + a.y * a.y * v,
        a.y * a.z * v - a.x * s,
        a.z * a.x * v - a.y * s,
        a.z * a.y * v + a.x * s,
        c + a.z * a.z * v,
    )
}
