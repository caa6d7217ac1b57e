//! How a force record's file is laid out: its columns, their units, the frame and the
//! axes its forces are given in, and what they are (hydrodynamic or totals).

/// The frame the record's forces are given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frame {
    /// Ship axes, moment about the ship-fixed origin.
    Ship,
    /// Solver (earth, carriage-following) axes, moment about the solver origin.
    Solver,
}

/// Column names of a record file.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    /// Time column.
    pub time: String,
    /// Surge force column.
    pub x: String,
    /// Sway force column.
    pub y: String,
    /// Yaw moment column.
    pub n: String,
    /// The sign each of X, Y, N is read with (−1 where `columns` says `-Fy`).
    pub signs: [f64; 3],
}

/// Factors that turn file values into SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitScale {
    /// Seconds per time unit.
    pub time: f64,
    /// Newton per force unit.
    pub force: f64,
    /// N·m per moment unit.
    pub moment: f64,
    /// Whether the manifest gave the time, force and moment units (else SI, or the
    /// units a CFD header states).
    pub given: [bool; 3],
}

/// How ship axes follow from a record's axes: ship axis i is `sign[i]` times record
/// axis `from[i]` (0 x, 1 y, 2 z). Both frames are right-handed, so a moment turns
/// like a force; pmm reads Fx, Fy and Mz, so ship z is the record's ±z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisMap {
    /// The record axis of each ship axis.
    pub from: [usize; 3],
    /// Its sign.
    pub sign: [f64; 3],
}

impl AxisMap {
    /// The record is in ship axes (x forward, y starboard, z down).
    pub const SHIP: AxisMap = AxisMap {
        from: [0, 1, 2],
        sign: [1.0, 1.0, 1.0],
    };

    /// A vector (force or position) from record axes to ship axes.
    pub fn vector(&self, v: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|i| self.sign[i] * v[self.from[i]])
    }

    /// `x = x, y = -y, z = -z`.
    pub fn describe(&self) -> String {
        ["x", "y", "z"]
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let s = if self.sign[i] < 0.0 { "-" } else { "" };
                format!("{a} = {s}{}", ["x", "y", "z"][self.from[i]])
            })
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The tested body's rigid-body data for dynamometer totals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Mass \[kg\].
    pub mass: f64,
    /// Yaw inertia about the origin \[kg m²\].
    pub izz: f64,
    /// x of the centre of gravity \[m\].
    pub xg: f64,
}

/// What a record's forces are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Forces {
    /// The hydrodynamic force on the hull (what CFD reports).
    Hydrodynamic,
    /// The force the model exerts on the dynamometer: hydrodynamic minus the body's
    /// rigid-body inertial force. With `body` pmm adds that force back; without it the
    /// record stays as it is and the identified set folds the rigid body in.
    Total {
        /// Mass, inertia and x_G of the tested body, when the manifest gives them.
        body: Option<Body>,
    },
}
