//! Solid shapes: the walls of a channel, a pore, an obstacle, as sets of points in space.
//!
//! A [`Shape`] answers one question, whether a point is inside it ([`Shape::contains`]); the
//! fluid turns a shape into solid nodes (those whose position is inside, node `(x, y, z)` at
//! `(x, y, z) a`), and the force field into a repulsive wall for the beads
//! ([`Shape::distance`], the distance from a point outside to the surface). Lengths are in
//! whatever unit the points are: a [`crate::scene::Scene`] takes shapes in its own units and
//! converts them with [`Shape::scaled`].

/// A solid region of space (lengths in the unit of the points it is asked about).
///
/// ```
/// use lbmd::shapes::Shape;
/// // A slit: solid below z = 1.5 and above z = 10.5.
/// let walls = Shape::union([Shape::half_space([0.0, 0.0, 1.0], 1.5), Shape::half_space([0.0, 0.0, -1.0], -10.5)]);
/// assert!(walls.contains([3.0, 7.0, 1.0]) && walls.contains([0.0, 0.0, 11.0]));
/// assert!(!walls.contains([0.0, 0.0, 6.0]));
/// assert!((walls.distance([0.0, 0.0, 3.0]) - 1.5).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Shape {
    /// The points `r` with `n . r < offset` (`n` normalised when built): the solid side of a
    /// plane whose outward normal (into the fluid) is `n`.
    HalfSpace {
        /// Unit normal pointing out of the solid.
        normal: [f64; 3],
        /// `n . r` on the plane.
        offset: f64,
    },
    /// The points with `lower < n . r < upper`: a solid layer between two parallel planes.
    Slab {
        /// Unit normal of the planes.
        normal: [f64; 3],
        /// `n . r` on the lower plane.
        lower: f64,
        /// `n . r` on the upper plane.
        upper: f64,
    },
    /// The points closer than `radius` to the infinite line through `centre` along `axis`.
    Cylinder {
        /// A point on the axis.
        centre: [f64; 3],
        /// Unit direction of the axis.
        axis: [f64; 3],
        /// Radius.
        radius: f64,
    },
    /// The points closer than `radius` to `centre`.
    Sphere {
        /// Centre.
        centre: [f64; 3],
        /// Radius.
        radius: f64,
    },
    /// The axis-aligned box `lower < r < upper` (componentwise).
    Cuboid {
        /// Lower corner.
        lower: [f64; 3],
        /// Upper corner.
        upper: [f64; 3],
    },
    /// The points inside any of the shapes.
    Union(Vec<Shape>),
    /// The points outside the shape: `complement(cylinder)` is a pipe's wall.
    Complement(Box<Shape>),
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let n = dot(v, v).sqrt();
    v.map(|x| x / n)
}

impl Shape {
    /// The solid side `n . r < offset` of a plane (`normal` need not be normalised; it points
    /// from the solid into the fluid).
    pub fn half_space(normal: [f64; 3], offset: f64) -> Self {
        let n = dot(normal, normal).sqrt();
        Shape::HalfSpace { normal: normal.map(|x| x / n), offset: offset / n }
    }
    /// The layer `lower < n . r < upper` (`normal` need not be normalised).
    pub fn slab(normal: [f64; 3], lower: f64, upper: f64) -> Self {
        let n = dot(normal, normal).sqrt();
        Shape::Slab { normal: normal.map(|x| x / n), lower: lower / n, upper: upper / n }
    }
    /// The infinite cylinder of `radius` around the line through `centre` along `axis`.
    pub fn cylinder(centre: [f64; 3], axis: [f64; 3], radius: f64) -> Self {
        Shape::Cylinder { centre, axis: unit(axis), radius }
    }
    /// The ball of `radius` around `centre`.
    pub fn sphere(centre: [f64; 3], radius: f64) -> Self {
        Shape::Sphere { centre, radius }
    }
    /// The box between the corners `lower` and `upper`.
    pub fn cuboid(lower: [f64; 3], upper: [f64; 3]) -> Self {
        Shape::Cuboid { lower, upper }
    }
    /// The union of `shapes`.
    pub fn union(shapes: impl IntoIterator<Item = Shape>) -> Self {
        Shape::Union(shapes.into_iter().collect())
    }
    /// Everything outside `self`.
    #[must_use = "returns a new shape"]
    pub fn complement(self) -> Self {
        Shape::Complement(Box::new(self))
    }

    /// The signed distance from `r` to the surface: negative inside, positive outside. Exact
    /// for every shape but a union's complement and a cuboid's inside, where it is a bound of
    /// the right sign (what a wall potential needs: [`Shape::distance`]).
    pub fn signed_distance(&self, r: [f64; 3]) -> f64 {
        match self {
            Shape::HalfSpace { normal, offset } => dot(*normal, r) - offset,
            Shape::Slab { normal, lower, upper } => {
                let s = dot(*normal, r);
                (lower - s).max(s - upper)
            }
            Shape::Cylinder { centre, axis, radius } => {
                let d: [f64; 3] = std::array::from_fn(|a| r[a] - centre[a]);
                let along = dot(d, *axis);
                (dot(d, d) - along * along).max(0.0).sqrt() - radius
            }
            Shape::Sphere { centre, radius } => {
                let d: [f64; 3] = std::array::from_fn(|a| r[a] - centre[a]);
                dot(d, d).sqrt() - radius
            }
            Shape::Cuboid { lower, upper } => {
                let q: [f64; 3] = std::array::from_fn(|a| (lower[a] - r[a]).max(r[a] - upper[a]));
                let outside = q.map(|x| x.max(0.0));
                let inside = q.iter().copied().fold(f64::NEG_INFINITY, f64::max).min(0.0);
                dot(outside, outside).sqrt() + inside
            }
            Shape::Union(shapes) => shapes.iter().map(|s| s.signed_distance(r)).fold(f64::INFINITY, f64::min),
            Shape::Complement(s) => -s.signed_distance(r),
        }
    }

    /// Whether `r` is inside (strictly: a point on the surface is outside).
    pub fn contains(&self, r: [f64; 3]) -> bool {
        self.signed_distance(r) < 0.0
    }

    /// The distance from `r` outside to the surface, 0 inside: what a wall potential of the
    /// force field is a function of.
    pub fn distance(&self, r: [f64; 3]) -> f64 {
        self.signed_distance(r).max(0.0)
    }

    /// The outward unit normal at `r` (the gradient of [`Shape::signed_distance`], by central
    /// differences of `h`): the direction a wall pushes a bead.
    pub fn normal(&self, r: [f64; 3], h: f64) -> [f64; 3] {
        let g: [f64; 3] = std::array::from_fn(|a| {
            let (mut p, mut m) = (r, r);
            p[a] += h;
            m[a] -= h;
            (self.signed_distance(p) - self.signed_distance(m)) / (2.0 * h)
        });
        let n = dot(g, g).sqrt();
        if n > 0.0 { g.map(|x| x / n) } else { [0.0; 3] }
    }

    /// The same shape with every length multiplied by `factor` (> 0): a shape in the scene's
    /// units turned into node coordinates with `1 / a`.
    #[must_use = "returns a new shape"]
    pub fn scaled(&self, factor: f64) -> Self {
        let s = |v: [f64; 3]| v.map(|x| x * factor);
        match self {
            Shape::HalfSpace { normal, offset } => Shape::HalfSpace { normal: *normal, offset: offset * factor },
            Shape::Slab { normal, lower, upper } => {
                Shape::Slab { normal: *normal, lower: lower * factor, upper: upper * factor }
            }
            Shape::Cylinder { centre, axis, radius } => {
                Shape::Cylinder { centre: s(*centre), axis: *axis, radius: radius * factor }
            }
            Shape::Sphere { centre, radius } => Shape::Sphere { centre: s(*centre), radius: radius * factor },
            Shape::Cuboid { lower, upper } => Shape::Cuboid { lower: s(*lower), upper: s(*upper) },
            Shape::Union(shapes) => Shape::Union(shapes.iter().map(|x| x.scaled(factor)).collect()),
            Shape::Complement(x) => Shape::Complement(Box::new(x.scaled(factor))),
        }
    }

    /// Whether every number in it is finite and every radius and normal is usable.
    pub(crate) fn is_valid(&self) -> bool {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        match self {
            Shape::HalfSpace { normal, offset } => finite(normal) && offset.is_finite(),
            Shape::Slab { normal, lower, upper } => finite(normal) && lower.is_finite() && upper.is_finite(),
            Shape::Cylinder { centre, axis, radius } => finite(centre) && finite(axis) && radius.is_finite(),
            Shape::Sphere { centre, radius } => finite(centre) && radius.is_finite(),
            Shape::Cuboid { lower, upper } => finite(lower) && finite(upper),
            Shape::Union(shapes) => shapes.iter().all(Shape::is_valid),
            Shape::Complement(x) => x.is_valid(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The signed distance of every shape is negative inside, positive outside, and the exact
    /// distance at points whose nearest surface point is known.
    #[test]
    fn distances_of_the_shapes() {
        let c = Shape::cylinder([5.0, 5.0, 0.0], [0.0, 0.0, 2.0], 3.0);
        assert!((c.signed_distance([5.0, 9.0, 17.0]) - 1.0).abs() < 1e-12);
        assert!((c.signed_distance([5.0, 5.0, 1.0]) + 3.0).abs() < 1e-12);
        let pipe = c.clone().complement();
        assert!(pipe.contains([5.0, 9.0, 1.0]) && !pipe.contains([5.0, 6.0, 1.0]));
        let b = Shape::cuboid([0.0; 3], [2.0, 4.0, 6.0]);
        assert!((b.signed_distance([3.0, 5.0, 3.0]) - 2f64.sqrt()).abs() < 1e-12);
        assert!((b.signed_distance([1.0, 1.0, 3.0]) + 1.0).abs() < 1e-12);
        let s = Shape::slab([0.0, 2.0, 0.0], 2.0, 4.0); // 1 < y < 2
        assert!(s.contains([0.0, 1.5, 0.0]) && !s.contains([0.0, 2.5, 0.0]));
        assert!((s.signed_distance([0.0, 2.5, 0.0]) - 0.5).abs() < 1e-12);
        let ball = Shape::sphere([1.0; 3], 1.0).scaled(2.0);
        assert!((ball.signed_distance([2.0, 2.0, 6.0]) - 2.0).abs() < 1e-12);
        let n = Shape::half_space([0.0, 0.0, 1.0], 1.0).normal([0.0, 0.0, 3.0], 1e-6);
        assert!((n[2] - 1.0).abs() < 1e-9);
    }
}
