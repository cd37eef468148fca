//! The search spaces: each search's parameters ([`Dimension`]s, with their plausible ranges
//! and the steps their values are rounded to), [`SPACE_A`] and [`SPACE_AB`]; where each search
//! starts, [`START_A`] and [`START_AB`]; and CMA-ES's coordinates as a point of the searched
//! parameters, [`point_of`].
//!
//! Every range is 0 to 1 in the coordinates and folded back at its edges (a triangle wave), so
//! every coordinate CMA-ES samples is a value inside its range, rounded to its step; inside the
//! ranges `coordinates_of` is the inverse of [`point_of`]. A point is in its space's order, and
//! the records keep points so: [`SPACE_AB`] is [`SPACE_A`] with `box_lift` appended, and
//! reordering a space would change what the committed records mean.

/// One parameter of the search: its name, its plausible range, and the step its values are
/// rounded to (so that a chosen world reads as it was tried).
#[derive(Clone, Copy, Debug)]
pub struct Dimension {
    pub key: &'static str,
    pub low: f64,
    pub high: f64,
    pub step: f64,
}

const fn dim(key: &'static str, low: f64, high: f64, step: f64) -> Dimension {
    Dimension {
        key,
        low,
        high,
        step,
    }
}

/// The parameters the second calibration searched ([`Method::ColumnA`]) and their plausible
/// ranges. \[default: all of them\]
/// - `robot_slot`, `box_slot`: the side slots' offsets from the centre line (SPEC 6), as
///   shares of the widest offset at which every start still fits off the walls. At 1 the
///   robot's probes or the box touch the wall's jutting bricks;
/// - `start_gap`: box ahead of robot by 60 to 260 mm (touching is 57.5 mm at the largest
///   box), wider than the first search's 100 to 160, whose best sat at 158;
/// - `box_radius`: 15 to 30 mm, a box of a Khepera's size (55 mm across) or smaller;
/// - `box_grip`: the robot-box friction coefficient, 0 (SPEC's frictionless contact) to 2;
/// - `right_wall.tilt_deg`: the turn of the right wall's rough bricks, 0 to 45 degrees (three
///   of KSim's 15 degree steps);
/// - `right_wall.turned`: the share of the right wall's bricks that are turned
///   ([`rough_pattern`]), 0 to 1;
/// - `right_wall.friction`: 0 to 0.9 of a sliding push lost;
/// - `left_wall.tilt_share`, `left_wall.turned_share`, `left_wall.friction_share`: the left
///   wall's tilt, number of turned bricks and friction as shares of the right wall's.
///
/// [`Method::ColumnA`]: crate::calibrate::Method::ColumnA
/// [`rough_pattern`]: crate::khepera::rough_pattern
pub const SPACE_A: [Dimension; 11] = [
    dim("robot_slot", 0.0, 1.0, 0.01),
    dim("box_slot", 0.0, 1.0, 0.01),
    dim("start_gap", 60.0, 260.0, 1.0),
    dim("box_radius", 15.0, 30.0, 0.5),
    dim("box_grip", 0.0, 2.0, 0.05),
    dim("right_wall.tilt_deg", 0.0, 45.0, 0.5),
    dim("right_wall.turned", 0.0, 1.0, 0.01),
    dim("right_wall.friction", 0.0, 0.9, 0.01),
    dim("left_wall.tilt_share", 0.0, 1.0, 0.01),
    dim("left_wall.turned_share", 0.0, 1.0, 0.01),
    dim("left_wall.friction_share", 0.0, 1.0, 0.01),
];

/// Where the second calibration started: about the best world of the first search (the
/// two-stage random search over seven parameters, `calibration/random-search.json`,
/// candidate 32, objective 2.80), in these coordinates: its 24 mm slots are about 0.27 and
/// 0.26 of the widest that fit (89.75 and 93.75 mm in its world), 9 of the right wall's 18
/// bricks are turned and 4 of the left's, its left friction is 0.77 of the right's. It was
/// fitted to column A alone; it started from SPEC's guesses (slots 70 mm, gap 130, radius
/// 20, tilt 15, frictions 0.25 and 0.5, no grip). \[default\]
pub const START_A: [f64; 11] = [
    0.27, 0.26, 158.0, 26.0, 0.25, 24.0, 0.5, 0.13, 1.0, 0.44, 0.77,
];

/// The third calibration's space ([`Method::ColumnsAB`]): the second's, and `box_lift`, how
/// far a box sliding along a wall may be lifted past its juts a step, 0 to 10 mm in KSim's
/// quarter steps (10 lets it ride past a brick turned by 45 degrees; beyond that a rough
/// wall hardly holds a box). The diagnosis (docs/REPRODUCTION.md, section 2) found the
/// spread over runs of the hard positions moved by the box's size and grip, the start gap
/// and the robot's slots, and by lift only where boxes start near a wall, so the whole space
/// is kept. \[default\]
///
/// [`Method::ColumnsAB`]: crate::calibrate::Method::ColumnsAB
pub const SPACE_AB: [Dimension; 12] = [
    SPACE_A[0],
    SPACE_A[1],
    SPACE_A[2],
    SPACE_A[3],
    SPACE_A[4],
    SPACE_A[5],
    SPACE_A[6],
    SPACE_A[7],
    SPACE_A[8],
    SPACE_A[9],
    SPACE_A[10],
    dim("box_lift", 0.0, 10.0, 0.25),
];

/// Where the third calibration starts: the second's best world (candidate 119, today's
/// default world), its lift at the default 2 mm. \[default\]
pub const START_AB: [f64; 12] = [
    0.19, 0.28, 151.0, 25.0, 0.15, 27.5, 0.6, 0.14, 0.21, 0.26, 0.99, 2.0,
];

/// A coordinate folded into 0..1: the identity inside, mirrored at each edge (a triangle
/// wave of period 2).
fn fold(x: f64) -> f64 {
    let y = x.rem_euclid(2.0);
    if y <= 1.0 { y } else { 2.0 - y }
}

/// CMA-ES's coordinates as the searched parameters of `space`: folded into their ranges and
/// rounded to their steps.
pub fn point_of(space: &[Dimension], coordinates: &[f64]) -> Vec<f64> {
    space
        .iter()
        .zip(coordinates)
        .map(|(d, &x)| {
            let v = d.low + fold(x) * (d.high - d.low);
            // Divided by the inverse step, so that 0.01 steps print as two decimals.
            ((v / d.step).round() / d.step.recip()).clamp(d.low, d.high)
        })
        .collect()
}

/// The coordinates of a point of the searched parameters (the inverse of [`point_of`]
/// inside the ranges).
pub(super) fn coordinates_of(space: &[Dimension], point: &[f64]) -> Vec<f64> {
    space
        .iter()
        .zip(point)
        .map(|(d, &v)| (v - d.low) / (d.high - d.low))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folding_keeps_every_coordinate_in_range() {
        for (x, t) in [
            (0.3, 0.3),
            (1.2, 0.8),
            (-0.25, 0.25),
            (2.5, 0.5),
            (-1.5, 0.5),
        ] {
            assert!((fold(x) - t).abs() < 1e-12, "{x}");
        }
        let p = point_of(
            &SPACE_AB,
            &[
                -3.7, 9.1, 0.5, 1.0, 0.0, 0.33, 1.5, -0.5, 2.0, 0.999, 0.001, 7.3,
            ],
        );
        for (d, v) in SPACE_AB.iter().zip(&p) {
            assert!((d.low..=d.high).contains(v), "{} = {v}", d.key);
        }
    }
}
