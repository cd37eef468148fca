//! A point of a search's space as a world, [`world_at`]: the default world with the searched
//! parameters set, and the bisection that finds how wide a side slot may be.
//!
//! By construction the right wall is at least as rough as the left in every respect (the
//! left's tilt, turned bricks and friction are shares of the right's), and the side slots are
//! shares of the widest offset at which every start still fits (to `SLOT_STEP`, rounded down
//! to it), so that a point anywhere in a space is meant to be a world; [`world_at`] checks the
//! world it makes all the same. A parameter the space lacks (`box_lift`, in the second
//! search's) keeps the default world's value.

use super::space::Dimension;
use crate::khepera::{ParamError, World, WorldParams, rough_pattern};

/// The widest slot offsets are found to within this many mm; a slot's offset is rounded
/// down to a multiple of it. \[default\]
const SLOT_STEP: f64 = 0.25;

/// The widest offset, to [`SLOT_STEP`], at which `set` still gives a world that fits every
/// start; 0 if only the centre line does. Feasibility is taken as monotone in the offset (a
/// start farther out is nearer its wall).
fn widest_slot(w: &WorldParams, set: fn(&mut WorldParams, f64)) -> f64 {
    let fits = |offset: f64| {
        let mut w = w.clone();
        set(&mut w, offset);
        World::new(&w).is_ok()
    };
    let (mut lo, mut hi) = (0.0, 0.5 * (w.corridor_right - w.corridor_left));
    while hi - lo > SLOT_STEP {
        let mid = 0.5 * (lo + hi);
        if fits(mid) { lo = mid } else { hi = mid }
    }
    slot_floor(lo)
}

/// `offset` rounded down to a multiple of [`SLOT_STEP`].
fn slot_floor(offset: f64) -> f64 {
    (offset / SLOT_STEP).floor() * SLOT_STEP
}

/// The default world with the searched parameters of `space` set to `point` (in its order;
/// a parameter the space lacks keeps the default world's value), checked to be a world.
pub fn world_at(space: &[Dimension], point: &[f64]) -> Result<WorldParams, ParamError> {
    assert_eq!(space.len(), point.len(), "a point of every dimension");
    let get = |key: &str| {
        space
            .iter()
            .zip(point)
            .find(|(d, _)| d.key == key)
            .map(|(_, &v)| v)
    };
    let value = |key: &str| get(key).expect("every space has the second calibration's keys");
    let defaults = WorldParams::default();
    let mut w = WorldParams {
        start_gap: value("start_gap"),
        box_radius: value("box_radius"),
        box_grip: value("box_grip"),
        box_lift: get("box_lift").unwrap_or(defaults.box_lift),
        robot_slot_offset: 0.0,
        box_slot_offset: 0.0,
        ..defaults
    };
    let bricks = w.wall_bricks();
    let right_turned = (value("right_wall.turned") * bricks as f64).round() as usize;
    let left_turned = (value("left_wall.turned_share") * right_turned as f64).round() as usize;
    let tilt = value("right_wall.tilt_deg");
    let friction = value("right_wall.friction");
    w.right_wall.tilt_deg = tilt;
    w.right_wall.pattern = rough_pattern(right_turned, bricks);
    w.right_wall.friction = friction;
    w.left_wall.tilt_deg = value("left_wall.tilt_share") * tilt;
    w.left_wall.pattern = rough_pattern(left_turned, bricks);
    w.left_wall.friction = value("left_wall.friction_share") * friction;
    let robot_widest = widest_slot(&w, |w, v| w.robot_slot_offset = v);
    let box_widest = widest_slot(&w, |w, v| w.box_slot_offset = v);
    w.robot_slot_offset = slot_floor(value("robot_slot") * robot_widest);
    w.box_slot_offset = slot_floor(value("box_slot") * box_widest);
    World::new(&w)?;
    Ok(w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::{SPACE_AB, START_AB, point_of};

    #[test]
    fn the_third_search_starts_at_the_default_world() {
        assert_eq!(world_at(&SPACE_AB, &START_AB), Ok(WorldParams::default()));
    }

    #[test]
    fn every_point_is_a_world_and_the_right_wall_is_the_rougher() {
        let mut rng = crate::seed::Seed::new(5).rng();
        use rand::RngExt;
        // Every parameter at its low and its high edge, and a few points anywhere.
        let edges = [0.0, 1.0].map(|t| point_of(&SPACE_AB, &[t; SPACE_AB.len()]));
        let random = (0..4).map(|_| {
            let x: Vec<f64> = SPACE_AB
                .iter()
                .map(|_| rng.random_range(-0.5..1.5))
                .collect();
            point_of(&SPACE_AB, &x)
        });
        for p in edges.into_iter().chain(random) {
            let w = world_at(&SPACE_AB, &p).unwrap_or_else(|e| panic!("{p:?}: {e}"));
            let turned = |s: &str| s.chars().filter(|&c| c != '.').count();
            assert!(w.left_wall.tilt_deg <= w.right_wall.tilt_deg, "{p:?}");
            assert!(w.left_wall.friction <= w.right_wall.friction, "{p:?}");
            assert!(
                turned(&w.left_wall.pattern) <= turned(&w.right_wall.pattern),
                "{p:?}"
            );
            assert_eq!(w.box_lift, p[11]);
            // A full slot is as wide as fits: half a mm more does not.
            if p[1] == 1.0 {
                let wider = WorldParams {
                    box_slot_offset: w.box_slot_offset + 2.0 * SLOT_STEP,
                    ..w.clone()
                };
                assert!(World::new(&wider).is_err(), "{p:?}");
            }
        }
    }
}
