//! The measures of a run: turning-circle and zig-zag parameters, the IMO MSC.137(76)
//! criteria.

use crate::simulate::adaptive::Dense;
use crate::simulate::integrate::Vec7;
use crate::simulate::model::State;
use crate::simulate::run::Run;
use serde::Serialize;

/// Interpolated time at which `f` (monotone near the crossing) reaches `level`.
pub(super) fn crossing(
    states: &[State],
    f: impl Fn(&State) -> f64,
    level: f64,
) -> Option<(usize, f64)> {
    for i in 1..states.len() {
        let (a, b) = (f(&states[i - 1]), f(&states[i]));
        if (a - level) * (b - level) <= 0.0 && a != b {
            return Some((i, (level - a) / (b - a)));
        }
    }
    None
}

pub(super) fn lerp(a: f64, b: f64, w: f64) -> f64 {
    a + w * (b - a)
}

/// Turning-circle measures (SI), from the execute point in the original-heading frame.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct TurningMetrics {
    /// Advance at 90° heading change \[m\].
    pub advance_m: Option<f64>,
    /// Transfer at 90° \[m\].
    pub transfer_m: Option<f64>,
    /// Tactical diameter (transfer at 180°) \[m\].
    pub tactical_diameter_m: Option<f64>,
    /// Steady turning diameter 2U/|r| at the end \[m\].
    pub turning_diameter_m: f64,
    /// Steady drift angle β \[deg\].
    pub drift_deg: f64,
    /// Speed loss U/U0 at the end.
    pub speed_ratio: f64,
    /// Steady yaw rate \[rad/s\].
    pub r_steady_rad_s: f64,
    /// Steady r' = rL/U.
    pub r_prime: f64,
    /// Time to 90° \[s\].
    pub time_90_s: Option<f64>,
    /// Time to 180° \[s\].
    pub time_180_s: Option<f64>,
    /// Advance / L.
    pub advance_l: Option<f64>,
    /// Tactical diameter / L.
    pub tactical_diameter_l: Option<f64>,
    /// Turning diameter / L.
    pub turning_diameter_l: f64,
}

/// Where the ship is when its heading has changed by `deg` degrees towards the turn
/// (the side its last heading lies on): (t, x0, y0), located on the adaptive run's
/// continuous output, else between the two states around it. None when the heading
/// never changes that much. The measures and the track's marks both read it.
pub fn turn_point(run: &Run, deg: f64) -> Option<(f64, f64, f64)> {
    let st = &run.states;
    let last = st.last()?;
    let side = if last.psi < 0.0 { -1.0 } else { 1.0 };
    if let Some(d) = &run.dense {
        return d
            .crossing(|y| side * y[2], deg.to_radians(), 0.0)
            .map(|(t, y)| (t, y[0], y[1]));
    }
    crossing(st, |s: &State| side * s.psi, deg.to_radians()).map(|(i, w)| {
        let (a, b) = (&st[i - 1], &st[i]);
        (lerp(a.t, b.t, w), lerp(a.x0, b.x0, w), lerp(a.y0, b.y0, w))
    })
}

/// Measures of a turning circle.
pub fn turning_metrics(run: &Run, lpp: f64, u0: f64) -> TurningMetrics {
    let st = &run.states;
    let last = st.last().expect("a run has states");
    // Heading change towards the turn, positive.
    let side = if last.psi < 0.0 { -1.0 } else { 1.0 };
    let at = |deg: f64| turn_point(run, deg).map(|(t, x0, y0)| (t, x0, side * y0));
    let p90 = at(90.0);
    let p180 = at(180.0);
    let u = last.speed();
    let d = 2.0 * u / last.r.abs();
    TurningMetrics {
        advance_m: p90.map(|p| p.1),
        transfer_m: p90.map(|p| p.2),
        tactical_diameter_m: p180.map(|p| p.2),
        turning_diameter_m: d,
        drift_deg: last.drift().to_degrees(),
        speed_ratio: u / u0,
        r_steady_rad_s: last.r,
        r_prime: last.r * lpp / u,
        time_90_s: p90.map(|p| p.0),
        time_180_s: p180.map(|p| p.0),
        advance_l: p90.map(|p| p.1 / lpp),
        tactical_diameter_l: p180.map(|p| p.2 / lpp),
        turning_diameter_l: d / lpp,
    }
}

/// Zig-zag measures.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ZigZagMetrics {
    /// First overshoot angle \[deg\].
    pub overshoot1_deg: Option<f64>,
    /// Second overshoot angle \[deg\].
    pub overshoot2_deg: Option<f64>,
    /// Initial turning time: time to the first heading check \[s\].
    pub initial_turning_time_s: Option<f64>,
    /// Track reached along the initial course at the first check \[m\].
    pub track_at_first_check_m: Option<f64>,
    /// Track / L.
    pub track_at_first_check_l: Option<f64>,
}

/// Measures of a zig-zag with reversal heading `heading` \[rad\], first rudder `angle`:
/// on the dense output where the run has one (the checks as roots of the heading, the
/// overshoots at the roots of r), else from the states.
pub fn zigzag_metrics(run: &Run, angle: f64, heading: f64, lpp: f64) -> ZigZagMetrics {
    if let Some(d) = &run.dense {
        return dense_zigzag(d, angle, heading, lpp);
    }
    let st = &run.states;
    let first = -angle.signum();
    let turned = |s: &State| first * s.psi; // positive towards the first turn
    let first_check = crossing(st, turned, heading).map(|(i, w)| {
        let (a, b) = (&st[i - 1], &st[i]);
        (i, lerp(a.t, b.t, w), lerp(a.x0, b.x0, w))
    });
    // Overshoots: the heading's extreme beyond ±heading after each check, until the
    // heading comes back through the check value on the other side.
    let mut overshoots = Vec::new();
    if let Some((i0, _, _)) = first_check {
        let mut sign = 1.0;
        let mut i = i0;
        while overshoots.len() < 2 {
            let mut peak = f64::NEG_INFINITY;
            let mut j = i;
            while j < st.len() && sign * turned(&st[j]) > -heading {
                peak = peak.max(sign * turned(&st[j]));
                j += 1;
            }
            if j >= st.len() {
                break;
            }
            overshoots.push((peak - heading).to_degrees());
            sign = -sign;
            i = j;
        }
    }
    ZigZagMetrics::of(&overshoots, first_check.map(|c| (c.1, c.2)), lpp)
}

impl ZigZagMetrics {
    /// The measures from the overshoots \[deg\] found and the first check's time \[s\]
    /// and track \[m\].
    fn of(overshoots: &[f64], first_check: Option<(f64, f64)>, lpp: f64) -> Self {
        ZigZagMetrics {
            overshoot1_deg: overshoots.first().copied(),
            overshoot2_deg: overshoots.get(1).copied(),
            initial_turning_time_s: first_check.map(|c| c.0),
            track_at_first_check_m: first_check.map(|c| c.1),
            track_at_first_check_l: first_check.map(|c| c.1 / lpp),
        }
    }
}

/// IMO MSC.137(76) criteria that a run can be judged by.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Criterion {
    /// What is judged.
    pub name: String,
    /// The measured value.
    pub value: f64,
    /// The limit.
    pub limit: f64,
    /// value ≤ limit.
    pub pass: bool,
}

/// The first-overshoot limit of the 10°/10° zig-zag for L/V \[s\] (MSC.137(76) 5.4).
pub fn imo_overshoot1_10(l_over_v: f64) -> f64 {
    if l_over_v < 10.0 {
        10.0
    } else if l_over_v < 30.0 {
        5.0 + 0.5 * l_over_v
    } else {
        20.0
    }
}

/// The second-overshoot limit of the 10°/10° zig-zag for L/V \[s\].
pub fn imo_overshoot2_10(l_over_v: f64) -> f64 {
    if l_over_v < 10.0 {
        25.0
    } else if l_over_v < 30.0 {
        17.5 + 0.75 * l_over_v
    } else {
        40.0
    }
}

/// The criteria that apply to a turning circle (advance ≤ 4.5 L, tactical ≤ 5 L; the
/// standard asks for the maximum rudder angle, 35° on most ships).
pub fn imo_turning(m: &TurningMetrics) -> Vec<Criterion> {
    let mut out = Vec::new();
    if let Some(a) = m.advance_l {
        out.push(Criterion {
            name: "advance / L ≤ 4.5".into(),
            value: a,
            limit: 4.5,
            pass: a <= 4.5,
        });
    }
    if let Some(t) = m.tactical_diameter_l {
        out.push(Criterion {
            name: "tactical diameter / L ≤ 5".into(),
            value: t,
            limit: 5.0,
            pass: t <= 5.0,
        });
    }
    out
}

/// The criteria that apply to a zig-zag of `angle_deg`/`heading_deg`.
pub fn imo_zigzag(
    m: &ZigZagMetrics,
    angle_deg: f64,
    heading_deg: f64,
    l_over_v: f64,
) -> Vec<Criterion> {
    let mut out = Vec::new();
    let is = |a: f64, b: f64| (a.abs() - b).abs() < 1e-9;
    if is(angle_deg, 10.0) && is(heading_deg, 10.0) {
        if let Some(o) = m.overshoot1_deg {
            let l = imo_overshoot1_10(l_over_v);
            out.push(Criterion {
                name: "10/10 first overshoot [deg]".into(),
                value: o,
                limit: l,
                pass: o <= l,
            });
        }
        if let Some(o) = m.overshoot2_deg {
            let l = imo_overshoot2_10(l_over_v);
            out.push(Criterion {
                name: "10/10 second overshoot [deg]".into(),
                value: o,
                limit: l,
                pass: o <= l,
            });
        }
        if let Some(t) = m.track_at_first_check_l {
            out.push(Criterion {
                name: "initial turning: track to 10° / L ≤ 2.5".into(),
                value: t,
                limit: 2.5,
                pass: t <= 2.5,
            });
        }
    }
    if is(angle_deg, 20.0) && is(heading_deg, 20.0) {
        if let Some(o) = m.overshoot1_deg {
            out.push(Criterion {
                name: "20/20 first overshoot [deg]".into(),
                value: o,
                limit: 25.0,
                pass: o <= 25.0,
            });
        }
    }
    out
}

/// [`zigzag_metrics`] on the dense output.
fn dense_zigzag(d: &Dense, angle: f64, heading: f64, lpp: f64) -> ZigZagMetrics {
    let first = -angle.signum();
    let first_check = d.crossing(|y| first * y[2], heading, 0.0);
    let mut overshoots = Vec::new();
    if let Some((t0, _)) = first_check {
        let (mut sign, mut from) = (1.0, t0);
        while overshoots.len() < 2 {
            let turned = |y: &Vec7| sign * first * y[2];
            // The heading comes back through the check value on the other side.
            let Some((next, _)) = d.crossing(turned, -heading, from) else {
                break;
            };
            let peak = d
                .roots(|y| y[5], from, next)
                .iter()
                .map(|(_, y)| turned(y))
                .fold(heading, f64::max);
            overshoots.push((peak - heading).to_degrees());
            sign = -sign;
            from = next;
        }
    }
    ZigZagMetrics::of(&overshoots, first_check.map(|c| (c.0, c.1[0])), lpp)
}
