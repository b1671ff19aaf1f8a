//! Angles with their unit in the type, so that an angle in degrees cannot be
//! passed where radians (or a plain number such as an exponent) are meant.

/// An angle in degrees (OpenGL's spot cutoff, a camera's field of view).
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd)]
pub struct Degrees(pub f32);

/// An angle in radians (glTF's spot cone angles and field of view).
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd)]
pub struct Radians(pub f32);

impl Degrees {
    /// The angle in radians, `d pi / 180` (in `f32`).
    #[must_use]
    pub fn to_radians(self) -> Radians {
        Radians(self.0.to_radians())
    }
}

impl Radians {
    /// The angle in degrees, `r 180 / pi` (in `f32`).
    #[must_use]
    pub fn to_degrees(self) -> Degrees {
        Degrees(self.0.to_degrees())
    }
}

impl From<Degrees> for Radians {
    fn from(d: Degrees) -> Self {
        d.to_radians()
    }
}

impl From<Radians> for Degrees {
    fn from(r: Radians) -> Self {
        r.to_degrees()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions() {
        assert_eq!(Radians::from(Degrees(180.0)).0, core::f32::consts::PI);
        assert_eq!(Degrees::from(Radians(core::f32::consts::FRAC_PI_2)).0, 90.0);
        assert_eq!(Degrees(45.0).to_radians().to_degrees(), Degrees(45.0));
    }
}
