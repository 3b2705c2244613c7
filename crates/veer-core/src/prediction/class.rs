//! What motion the caller asks for, and what classification decides.

/// How the caller asks an obstacle's motion to be modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Motion {
    /// Decide from the track (DESIGN §3.3).
    #[default]
    Auto,
    /// Not moving.
    Static,
    /// Constant velocity (Kalman filter).
    Linear,
    /// Maneuvering (CTRA unscented filter).
    Maneuvering,
}

/// The class actually used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionClass {
    /// Not moving: σ = 0.
    Static,
    /// Constant velocity.
    Linear,
    /// Turning and/or accelerating.
    Maneuvering,
    /// Flying a timed path it declared (DESIGN §3.7).
    Intent,
}
