//! Working modes: one sign per leg, `w_i = eps_i (u_i x v_i) / |u_i x v_i|`.

use crate::error::KinematicsError;
use std::fmt;
use std::str::FromStr;

/// A working mode, the signs `eps_i` of the three legs, labelled like `"+-+"`
/// (leg 1 first). Home is in `+++`.
///
/// ```
/// use rotacc::robot::WorkingMode;
/// let m: WorkingMode = "+-+".parse().unwrap();
/// assert_eq!(m.signs(), [1.0, -1.0, 1.0]);
/// assert_eq!(m.to_string(), "+-+");
/// assert!("++".parse::<WorkingMode>().is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct WorkingMode {
    /// Bit `i` set means leg `i` is `-`.
    minus: u8,
}

impl WorkingMode {
    /// `+++`, the mode of home.
    pub const HOME: WorkingMode = WorkingMode { minus: 0 };

    /// The eight modes, `+++` first, in binary order of the minus signs (leg 1 fastest).
    pub fn all() -> [WorkingMode; 8] {
        std::array::from_fn(|k| WorkingMode { minus: k as u8 })
    }

    /// The mode with the given signs (`true` = `+`).
    pub fn from_plus([a, b, c]: [bool; 3]) -> Self {
        WorkingMode { minus: (!a as u8) | ((!b as u8) << 1) | ((!c as u8) << 2) }
    }

    /// The mode whose signs are those of `products`; `None` if any is zero or NaN.
    pub fn from_products(products: [f64; 3]) -> Option<Self> {
        if products.iter().any(|p| p.is_nan() || *p == 0.0) {
            return None;
        }
        Some(Self::from_plus(products.map(|p| p > 0.0)))
    }

    /// `eps_i` as `+1.0` or `-1.0`.
    pub fn signs(self) -> [f64; 3] {
        [0, 1, 2].map(|i| self.sign(i))
    }

    /// `eps_i` of leg `i`.
    #[inline]
    pub fn sign(self, i: usize) -> f64 {
        if self.minus >> i & 1 == 1 { -1.0 } else { 1.0 }
    }

    /// `eps1 eps2 eps3`: the four assembly modes of one input share it.
    pub fn sign_product(self) -> f64 {
        if self.minus.count_ones().is_multiple_of(2) { 1.0 } else { -1.0 }
    }

    /// The mode of the configuration turned by the robot's three-fold symmetry (the rotation
    /// by 120 deg about (1,1,1), which takes leg i to leg i+1): `eps'_{i+1} = eps_i`, so
    /// `"abc"` becomes `"cab"`. In T&T angles that symmetry is `phi -> phi + 120 deg`.
    ///
    /// ```
    /// use rotacc::robot::WorkingMode;
    /// let m: WorkingMode = "+--".parse().unwrap();
    /// assert_eq!(m.rotated().to_string(), "-+-");
    /// assert_eq!(WorkingMode::HOME.rotated(), WorkingMode::HOME);
    /// ```
    pub fn rotated(self) -> WorkingMode {
        let plus = [0, 1, 2].map(|i| self.sign(i) > 0.0);
        WorkingMode::from_plus([plus[2], plus[0], plus[1]])
    }

    /// Index in [`WorkingMode::all`].
    pub fn index(self) -> usize {
        self.minus as usize
    }
}

impl fmt::Display for WorkingMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for i in 0..3 {
            f.write_str(if self.sign(i) > 0.0 { "+" } else { "-" })?;
        }
        Ok(())
    }
}

impl FromStr for WorkingMode {
    type Err = KinematicsError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || KinematicsError::BadModeLabel(s.to_owned());
        let chars: Vec<char> = s.chars().collect();
        if chars.len() != 3 {
            return Err(bad());
        }
        let mut plus = [false; 3];
        for (p, c) in plus.iter_mut().zip(&chars) {
            *p = match c {
                '+' => true,
                '-' => false,
                _ => return Err(bad()),
            };
        }
        Ok(Self::from_plus(plus))
    }
}
