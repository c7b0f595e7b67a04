//! The six gains of a reach with the built-in fields.

use pmp_chain::OptionError;

/// The gains of a reach by the built-in fields, with C = I and B = 1: the position target's
/// approach K₁/B (Eq. 4) and stiffness K₂ (Eq. 7), the pose target's K₃/B (Eq. 16) and
/// stiffness K₄ (Eq. 17), and the range-of-motion barrier's K_RoM and γ (Eq. 10).
///
/// `Default` is [`Gains::PAPER`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// K₁/B: rate of the position target's approach, per unit of gate progress σ.
    pub k1: f64,
    /// K₂: stiffness of the position field (N/m on the tip).
    pub k2: f64,
    /// K₃/B: rate of the pose target's approach.
    pub k3: f64,
    /// K₄: stiffness of the pose field (on the Rodrigues vector).
    pub k4: f64,
    /// K_RoM: strength of the range-of-motion barrier.
    pub k_rom: f64,
    /// γ: sharpness of the barrier; it acts within (range)/γ of each limit.
    pub gamma: f64,
}

impl Gains {
    /// The paper's gains (§5): K₁ = 1, K₂ = 50, K₃ = 1, K₄ = 15, K_RoM = 1, γ = 50.
    pub const PAPER: Gains = Gains { k1: 1.0, k2: 50.0, k3: 1.0, k4: 15.0, k_rom: 1.0, gamma: 50.0 };

    /// Checks the gains of a pose reach: all six finite and > 0.
    pub fn check(&self) -> Result<(), OptionError> {
        self.check_position()?;
        OptionError::positive("k3", self.k3)?;
        OptionError::positive("k4", self.k4)?;
        Ok(())
    }

    /// Checks the gains of a position reach (K₃, K₄ unused): K₁, K₂, K_RoM and γ finite and > 0.
    pub fn check_position(&self) -> Result<(), OptionError> {
        OptionError::positive("k1", self.k1)?;
        OptionError::positive("k2", self.k2)?;
        OptionError::positive("k_rom", self.k_rom)?;
        OptionError::positive("gamma", self.gamma)?;
        Ok(())
    }
}

impl Default for Gains {
    fn default() -> Self {
        Self::PAPER
    }
}
