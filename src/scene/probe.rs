//! The `[[probe]]`s of a scene as the run samples them (`crate::probes` samples them).

use super::description::ProbeSpec;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ProbeKind {
    Pressure([f64; 3]),
    Level { x: f64, z: f64 },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    pub name: String,
    pub kind: ProbeKind,
}

impl Probe {
    /// A probe of a validated scene (`scene::validate` checked kind and coordinates).
    pub fn from_spec(spec: &ProbeSpec) -> Self {
        let kind = match (spec.kind.as_str(), spec.at.as_slice()) {
            ("level", &[x, z]) => ProbeKind::Level { x, z },
            (_, &[x, y, z]) => ProbeKind::Pressure([x, y, z]),
            _ => ProbeKind::Level {
                x: f64::NAN,
                z: f64::NAN,
            },
        };
        Probe {
            name: spec.name.trim().to_string(),
            kind,
        }
    }
}

/// What a probe needs of the scene: the radius and reference density of its kernel, the
/// spacing, and the vertical range a level gauge scans.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProbeGeometry {
    pub radius: f64,
    pub n0: f64,
    pub l0: f64,
    /// The floor's face (half a spacing above the tank's floor, where its wall layer lies)
    /// and the top of the domain (m).
    pub floor: f64,
    pub top: f64,
    /// `rho g` where the walls are geometry: a pressure probe then reads the fluid's pressure
    /// mirrored onto the probe point, `p_j + rho g . (x_s - x_j)`, as hydrostatic walls give
    /// wall particles theirs. `None` with wall particles, whose pressures it reads.
    pub mirror: Option<[f64; 3]>,
}
