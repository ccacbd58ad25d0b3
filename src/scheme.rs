//! The MPS operators a run uses, one choice per stage: the textbook code's (Koshizuka, Shibata
//! & Murotani 2014) or the improved ones of the later literature. A scene picks a preset with
//! `[mps] scheme = "textbook" | "improved"` and may override single operators (`source`,
//! `gradient`, `laplacian`, `surface`, `walls`, `wall_velocity`, `wall_arrival`,
//! `negative_pressure`, `regularisation`, `surface_pressure`, `collision_model`). docs/schemes.md gives each
//! option's paper and equation.

use serde::{Deserialize, Serialize};

/// Declares an option enum with its scene-file names, which serde, the command line and the
/// labels of results all use.
macro_rules! named_options {
    ($(#[$doc:meta])* $name:ident { $($(#[$vdoc:meta])* $variant:ident = $text:literal),+ $(,)? }) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
        pub enum $name {
            $($(#[$vdoc])* #[serde(rename = $text)] $variant),+
        }

        impl $name {
            pub const NAMES: &'static [&'static str] = &[$($text),+];

            pub fn name(self) -> &'static str {
                match self {
                    $($name::$variant => $text),+
                }
            }
        }

        impl std::str::FromStr for $name {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                match s {
                    $($text => Ok($name::$variant),)+
                    _ => Err(format!(
                        "unknown {} '{s}': expected {}",
                        stringify!($name).to_lowercase(),
                        Self::NAMES.join(", ")
                    )),
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

pub(crate) use named_options;

named_options!(
    /// A named set of operators.
    Preset {
        /// The textbook code's algorithm, exactly.
        Textbook = "textbook",
        /// The combination that keeps still water still and stays stable on impact
        /// (docs/schemes.md).
        Improved = "improved",
    }
);

named_options!(
    /// The right-hand side of the pressure Poisson equation.
    Source {
        /// `gamma (n* - n0) / (n0 dt^2)`: the density deviation (textbook).
        Density = "density",
        /// `-(1 / (n0 dt)) Dn/Dt` from the velocities (Khayyer & Gotoh 2009, "HS").
        HigherOrder = "hs",
        /// `-(1/dt) div u* + gamma_m (n* - n0) / (n0 dt^2)` (Tanaka & Masunaga 2010; Kondo &
        /// Koshizuka 2011).
        Mixed = "mixed",
        /// HS plus the two error-compensating terms (Khayyer & Gotoh 2011, "ECS").
        ErrorCompensating = "ecs",
    }
);

named_options!(
    /// The pressure gradient of the correction step.
    Gradient {
        /// `(d/n0) sum (p_j - p_hat_i) r_ij w / r^2` (textbook).
        Textbook = "textbook",
        /// `(d/n0) sum (p_i + p_j - p_hat_i - p_hat_j) r_ij w / r^2` (Khayyer & Gotoh 2008).
        Cmps = "cmps",
        /// `C_i (d/n0) sum (p_j - p_i) r_ij w / r^2` with the corrective matrix `C_i`: exact
        /// for linear fields (Khayyer & Gotoh 2011; Duan et al. 2017).
        Corrected = "corrected",
    }
);

named_options!(
    /// The Laplacian of the pressure Poisson equation (and of the viscosity).
    Laplacian {
        /// `(2d / (lambda n0)) sum (p_j - p_i) w` (textbook).
        Textbook = "textbook",
        /// `(c3 / n0) sum (p_j - p_i) re / r^3` (Khayyer & Gotoh 2010, "HL"; the 3D
        /// coefficient `c3` calibrated on the lattice like lambda).
        HigherOrder = "hl",
    }
);

named_options!(
    /// Which particles are free surface (Dirichlet p = 0).
    Surface {
        /// `n < beta n0` (textbook).
        Density = "density",
        /// `n < beta n0` and an asymmetric neighbourhood: the centroid of the neighbours lies
        /// more than `0.2 l0` from the particle (neighbour-distribution test).
        Distribution = "distribution",
    }
);

named_options!(
    /// The pressure condition of wall particles (`[mps] walls`).
    WallPressure {
        /// Wall particles are unknowns; dummies only fill the number density (textbook).
        Solved = "solved",
        /// Wall particles are unknowns, and dummy neighbours mirror the pressure of the
        /// particle whose row it is plus the hydrostatic difference (a Neumann condition),
        /// so the wall rows see whole neighbourhoods and hold hydrostatic pressure exactly.
        SolvedMirroredDummies = "neumann",
        /// Only fluid particles are unknowns. Wall and dummy neighbours mirror the fluid
        /// particle's pressure plus the hydrostatic difference (a Neumann condition), and after
        /// the solve their pressure is extrapolated from the fluid around them.
        MirroredFromFluid = "hydrostatic",
    }
);

named_options!(
    /// What the velocity terms of the source (the divergence, `Dn/Dt`) take for wall and dummy
    /// neighbours.
    WallVelocity {
        /// Their own velocity, zero: a fluid particle moving into a wall compresses its
        /// neighbourhood, as its number density says.
        Rest = "rest",
        /// Nothing: they are left out of the sums, as if they moved with the particle. With
        /// hydrostatic walls this leaves a wall-normal motion of the wall-adjacent fluid that
        /// the divergence does not see and the number density does, which grew by about
        /// 0.3 % a step in still water (docs/schemes.md).
        Ignored = "ignored",
    }
);

named_options!(
    /// How a fluid particle arriving at a wall is stopped (`crate::stages::arrival`).
    WallArrival {
        /// Within the step in which it becomes an unknown, as the projection does: the tip of
        /// a thin front is free surface until the walls' number density makes it an unknown
        /// close to the wall.
        Step = "step",
        /// Over its crossing time: while it approaches a wall within reach it is an unknown,
        /// and the walls' part of its velocity terms asks for the share `min(1, a dt / g)` of
        /// its approach `a` over the gap `g` to its resting distance.
        CrossingTime = "crossing-time",
    }
);

named_options!(
    /// What happens to negative pressures after the solve.
    NegativePressure {
        /// Set to zero (textbook).
        Clamp = "clamp",
        /// Kept (tension is physical in impact rebounds), down to the cavitation floor
        /// [`CAVITATION_GAUGE_PRESSURE`].
        Keep = "keep",
        /// Kept down to `-rho |g| l0`, the pressure of one particle layer: enough for the
        /// small tensions that hold still water still (clamping them makes it diverge), too
        /// little for the spurious bulk tension of a violent flow, where kept pressures reach
        /// the cavitation floor and pull out jets (docs/schemes.md).
        Bounded = "bounded",
    }
);

/// The lowest gauge pressure water holds before it cavitates: the vapour pressure (2,339 Pa
/// at 20 C) less one standard atmosphere (101,325 Pa).
pub const CAVITATION_GAUGE_PRESSURE: f64 = 2_339.0 - 101_325.0;

impl NegativePressure {
    /// The lowest pressure a particle keeps after the solve (Pa), given one particle layer's
    /// hydrostatic pressure `rho |g| l0`.
    pub fn floor(self, layer_pressure: f64) -> f64 {
        match self {
            NegativePressure::Clamp => 0.0,
            NegativePressure::Keep => CAVITATION_GAUGE_PRESSURE,
            NegativePressure::Bounded => -layer_pressure,
        }
    }
}

named_options!(
    /// Particle regularisation for long runs.
    Regularisation {
        None = "none",
        /// Fickian shifting along minus the gradient of the number density with a constant
        /// diffusion, none at the free surface (Lind et al. 2012).
        Shifting = "shifting",
        /// Shifting as `shifting`, but within the number-density radius of a geometry wall
        /// without its component along the wall's normal: it regularises along the wall and
        /// no longer moves water towards or away from it, as Khayyer, Gotoh & Shimizu 2017
        /// treat the free surface. Wall particles keep the full shift (docs/schemes.md,
        /// "Shifting along the walls only").
        ShiftingAlongWalls = "shifting-along-walls",
    }
);

named_options!(
    /// The collision stage (step 4), which keeps particles from clustering.
    CollisionModel {
        /// Approaching pairs closer than the scene's `collision.distance` exchange momentum
        /// with its `restitution` (textbook).
        Textbook = "textbook",
        /// The collision term of the dynamic particle collision (Jandaghian, Siaben &
        /// Shakibaeinia 2022, after the dynamic stabilisation of Tsuruta, Khayyer & Gotoh
        /// 2013): every approaching pair closer than l0 loses `k_ij / 2` of its normal relative
        /// velocity per particle, `k_ij = min(1, sqrt(l0 / r - 1))`: fully inelastic below
        /// l0 / 2, fading to nothing at l0. The scene's collision keys are not read.
        Dynamic = "dynamic",
    }
);

named_options!(
    /// The pressure given to free-surface particles.
    SurfacePressure {
        /// p = 0 at the particle (textbook).
        Zero = "zero",
        /// p = rho |g . n| l0 / 2 on upward-facing surfaces: zero pressure at the top edge of
        /// a particle's l0 cube, not at its centre.
        HalfSpacing = "half-spacing",
    }
);

/// The operators of one run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scheme {
    pub source: Source,
    pub gradient: Gradient,
    pub laplacian: Laplacian,
    pub surface: Surface,
    pub walls: WallPressure,
    pub wall_velocity: WallVelocity,
    pub wall_arrival: WallArrival,
    pub negative_pressure: NegativePressure,
    pub regularisation: Regularisation,
    pub surface_pressure: SurfacePressure,
    pub collision: CollisionModel,
}

impl Scheme {
    pub const TEXTBOOK: Scheme = Scheme {
        source: Source::Density,
        gradient: Gradient::Textbook,
        laplacian: Laplacian::Textbook,
        surface: Surface::Density,
        walls: WallPressure::Solved,
        wall_velocity: WallVelocity::Rest,
        wall_arrival: WallArrival::Step,
        negative_pressure: NegativePressure::Clamp,
        regularisation: Regularisation::None,
        surface_pressure: SurfacePressure::Zero,
        collision: CollisionModel::Textbook,
    };

    /// The most accurate combination found by `mps study` (docs/schemes.md says why).
    pub const IMPROVED: Scheme = Scheme {
        source: Source::Mixed,
        gradient: Gradient::Corrected,
        laplacian: Laplacian::Textbook,
        surface: Surface::Distribution,
        walls: WallPressure::MirroredFromFluid,
        wall_velocity: WallVelocity::Rest,
        wall_arrival: WallArrival::Step,
        negative_pressure: NegativePressure::Bounded,
        regularisation: Regularisation::ShiftingAlongWalls,
        surface_pressure: SurfacePressure::HalfSpacing,
        collision: CollisionModel::Dynamic,
    };

    pub fn preset(preset: Preset) -> Self {
        match preset {
            Preset::Textbook => Self::TEXTBOOK,
            Preset::Improved => Self::IMPROVED,
        }
    }
}
