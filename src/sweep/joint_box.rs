//! The joint-error box `[-eps, eps]^3`: its vertices, and where in it a point lies.
//!
//! A vertex is numbered by its sign bits: bit `j` of `k` set means joint `j` at `+eps`, clear
//! at `-eps`; so vertex `k` and vertex `7 - k` are opposite. Every method walks the vertices
//! in this order, so that ties are broken the same way everywhere.

/// The sign pattern of vertex `k`: `s_j = +1` where bit `j` of `k` is set, else `-1`.
///
/// ```
/// use rotacc::sweep::joint_box::VERTEX_SIGNS;
/// assert_eq!(VERTEX_SIGNS[0], [-1.0, -1.0, -1.0]);
/// assert_eq!(VERTEX_SIGNS[0b101], [1.0, -1.0, 1.0]);
/// ```
pub const VERTEX_SIGNS: [[f64; 3]; 8] = {
    let mut signs = [[0.0; 3]; 8];
    let mut k = 0;
    while k < 8 {
        let mut j = 0;
        while j < 3 {
            signs[k][j] = if k >> j & 1 == 1 { 1.0 } else { -1.0 };
            j += 1;
        }
        k += 1;
    }
    signs
};

/// The vertex of the box `[-eps, eps]^3` with sign pattern `s`, `eps s`.
#[inline]
pub fn vertex(eps: f64, s: &[f64; 3]) -> [f64; 3] {
    s.map(|x| x * eps)
}

/// The number of vertex `offsets` of the box `[-eps, eps]^3`, `None` for any other point.
#[inline]
pub fn vertex_index(eps: f64, offsets: &[f64; 3]) -> Option<usize> {
    let mut index = 0;
    for (j, d) in offsets.iter().enumerate() {
        if *d == eps {
            index |= 1 << j;
        } else if *d != -eps {
            return None;
        }
    }
    Some(index)
}

/// Where in the box `[-eps, eps]^3` a maximum was reached, by the number of joint offsets
/// at an end of their interval: 3 corner, 2 edge, 1 face, 0 inside.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum BoxLocation {
    /// All three joints at an end.
    Corner,
    /// Two joints at an end.
    Edge,
    /// One joint at an end.
    Face,
    /// No joint at an end.
    Inside,
}

impl BoxLocation {
    /// All four, in order.
    pub const ALL: [BoxLocation; 4] = [BoxLocation::Corner, BoxLocation::Edge, BoxLocation::Face, BoxLocation::Inside];

    /// The location of joint offsets `offsets` in the box `[-eps, eps]^3`: an offset is at an
    /// end where `|d| = eps` exactly (every method puts its ends there exactly).
    ///
    /// ```
    /// use rotacc::sweep::BoxLocation;
    /// assert_eq!(BoxLocation::of(&[0.1, -0.1, 0.1], 0.1), BoxLocation::Corner);
    /// assert_eq!(BoxLocation::of(&[0.1, 0.05, 0.0], 0.1), BoxLocation::Face);
    /// ```
    pub fn of(offsets: &[f64; 3], eps: f64) -> Self {
        match offsets.iter().filter(|d| d.abs() == eps).count() {
            3 => BoxLocation::Corner,
            2 => BoxLocation::Edge,
            1 => BoxLocation::Face,
            _ => BoxLocation::Inside,
        }
    }

    /// `"corner"`, `"edge"`, `"face"`, `"inside"`.
    pub fn name(self) -> &'static str {
        match self {
            BoxLocation::Corner => "corner",
            BoxLocation::Edge => "edge",
            BoxLocation::Face => "face",
            BoxLocation::Inside => "inside",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertices_are_numbered_by_their_sign_bits() {
        let eps = 0.25;
        for (k, s) in VERTEX_SIGNS.iter().enumerate() {
            let v = vertex(eps, s);
            assert_eq!(vertex_index(eps, &v), Some(k));
            assert_eq!(VERTEX_SIGNS[7 - k], s.map(|x| -x), "opposite of {k}");
            assert_eq!(BoxLocation::of(&v, eps), BoxLocation::Corner);
        }
        assert_eq!(vertex_index(eps, &[eps, 0.0, eps]), None);
    }
}
