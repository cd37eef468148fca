//! The movable box: quasi-static pushing with a grip between robot and box, sliding along a
//! wall, and the robot held back by a box that cannot move (SPEC 5, plus the grip; the
//! paper's authors added the box to KSim and did not publish how, so the whole rule is
//! \[default\]).

use super::robot::{Pose, probes_clear};
use super::rules::Rules;
use super::world::World;
use crate::math::{hypot, sin_cos};

use super::params::BOX_LIFT_STEP;

/// How far the robot may overlap the box after a step, mm. Pushing leaves them exactly
/// touching; the tolerance only covers the rare fall-back to the robot's old position.
pub const OVERLAP_TOLERANCE: f64 = 1.0;

/// Resolve the box after the robot has moved from `old` to `robot` (walls already resolved).
///
/// If the robot now overlaps the box, the box is pushed along the line of centres just far
/// enough to touch, and dragged along the robot's motion across that line by the grip
/// between them (at most `box_grip` times the depth of the push). If that would put it into
/// a wall, it moves only by the tangential part of the push, reduced by the wall's friction,
/// lifted off the wall by up to the world's `box_lift` (2 mm by default) where the wall bends;
/// if that too is blocked it stays.
/// Then a robot still overlapping the box is set back along the line of centres to touching
/// distance, and if that would put the robot into a wall, it keeps its old position (and the
/// box too, if the two would overlap). The robot's own wall collisions ignore the box.
///
/// In three parts, [`aim`], [`slide`] and [`settle`], which episodes side by side take each
/// across all of them (`trial::Lockstep::advance`).
pub(super) fn push<R: Rules>(
    world: &World,
    old: Pose,
    old_box: (f64, f64),
    robot: Pose,
) -> (Pose, (f64, f64)) {
    let slid = aim(world, old, old_box, robot).map(|to| slide::<R>(world, old_box, to));
    settle(world, old, old_box, robot, slid)
}

/// The first part of [`push`]: where the robot at `robot` (from `old`) pushes the box at
/// `old_box` if no wall is in the way, or `None` if it does not reach the box.
#[inline(always)]
pub(super) fn aim(
    world: &World,
    old: Pose,
    old_box: (f64, f64),
    robot: Pose,
) -> Option<(f64, f64)> {
    let touching = world.touching();
    let (dx, dy) = (old_box.0 - robot.x, old_box.1 - robot.y);
    let d2 = dx * dx + dy * dy;
    if d2 >= touching * touching {
        return None;
    }
    let d = d2.sqrt();
    // Coincident centres cannot arise from a touching start, but have a direction anyway.
    let (ux, uy) = if d > 1e-9 {
        (dx / d, dy / d)
    } else {
        let (s, c) = sin_cos(robot.alpha);
        (c, -s)
    };
    // Friction at the contact drags the box along the robot's motion across the line of
    // centres, by at most box_grip times the depth of the push.
    let (mx, my) = (robot.x - old.x, robot.y - old.y);
    let normal = mx * ux + my * uy;
    let (tx, ty) = (mx - normal * ux, my - normal * uy);
    let t = hypot(tx, ty);
    let drag = if t > 1e-12 {
        (world.box_grip() * (touching - d) / t).min(1.0)
    } else {
        0.0
    };
    Some((
        robot.x + ux * touching + tx * drag,
        robot.y + uy * touching + ty * drag,
    ))
}

/// The last part of [`push`]: the robot at `robot` (from `old`) and the box pushed from
/// `old_box`, where [`slide`] left it (`slid`), or left where it was if [`aim`] found the
/// robot short of it (`None`).
#[inline(always)]
pub(super) fn settle(
    world: &World,
    old: Pose,
    old_box: (f64, f64),
    robot: Pose,
    slid: Option<(f64, f64)>,
) -> (Pose, (f64, f64)) {
    let Some(the_box) = slid else {
        return (robot, old_box);
    };
    let touching = world.touching();
    let (ex, ey) = (robot.x - the_box.0, robot.y - the_box.1);
    let e = hypot(ex, ey);
    if e >= touching {
        return (robot, the_box);
    }
    let back = Pose {
        x: the_box.0 + ex / e * touching,
        y: the_box.1 + ey / e * touching,
        alpha: robot.alpha,
    };
    if probes_clear(world.bitmap(), back.x, back.y) {
        return (back, the_box);
    }
    let kept = Pose {
        alpha: robot.alpha,
        ..old
    };
    let gap = hypot(kept.x - the_box.0, kept.y - the_box.1);
    if gap >= touching - OVERLAP_TOLERANCE {
        (kept, the_box)
    } else {
        (kept, old_box)
    }
}

/// Where a box at `from`, pushed towards `target`, ends up against the walls.
pub(super) fn slide<R: Rules>(world: &World, from: (f64, f64), target: (f64, f64)) -> (f64, f64) {
    let r = world.box_radius();
    let bitmap = world.bitmap();
    let Some((nx, ny)) = R::wall_normal(bitmap, target.0, target.1, r) else {
        return target;
    };
    let (px, py) = (target.0 - from.0, target.1 - from.1);
    let into = (px * nx + py * ny).min(0.0);
    let keep = 1.0 - world.friction(world.side(target.0));
    let moved = (
        from.0 + (px - into * nx) * keep,
        from.1 + (py - into * ny) * keep,
    );
    // The slide follows the wall as the normal sees it; where the wall bends away from
    // that (a gentle slope, the pixel steps of a straight face), lift the box off it a
    // little, in steps of BOX_LIFT_STEP up to the world's box_lift (a whole number of steps).
    let steps = (world.params().box_lift / BOX_LIFT_STEP) as u32;
    (0..=steps)
        .map(|k| {
            let lift = f64::from(k) * BOX_LIFT_STEP;
            (moved.0 + lift * nx, moved.1 + lift * ny)
        })
        .find(|&(x, y)| !R::disc_hits_wall(bitmap, x, y, r))
        .unwrap_or(from)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::khepera::WorldParams;
    use crate::khepera::rules::Fast;
    use std::f64::consts::FRAC_PI_2;

    /// Smooth walls of the given friction and a box of radius 20, so touching is 47.5 mm,
    /// without grip between robot and box.
    fn world(friction: f64) -> World {
        gripping(friction, 0.0)
    }

    fn gripping(friction: f64, grip: f64) -> World {
        let mut p = WorldParams::default().with_smooth_walls();
        p.box_radius = 20.0;
        p.box_grip = grip;
        p.left_wall.friction = friction;
        p.right_wall.friction = friction;
        World::new(&p).unwrap()
    }

    fn up(x: f64, y: f64) -> Pose {
        Pose {
            x,
            y,
            alpha: FRAC_PI_2,
        }
    }

    #[test]
    fn a_robot_clear_of_the_box_leaves_it() {
        let w = world(0.5);
        let (r, b) = push::<Fast>(&w, up(500.0, 600.0), (500.0, 500.0), up(500.0, 560.0));
        assert_eq!((r, b), (up(500.0, 560.0), (500.0, 500.0)));
    }

    #[test]
    fn a_head_on_push_moves_the_box_to_touching_distance() {
        let w = world(0.5);
        let (r, b) = push::<Fast>(&w, up(500.0, 550.0), (500.0, 500.0), up(500.0, 545.0));
        assert_eq!(r, up(500.0, 545.0));
        assert!((b.0 - 500.0).abs() < 1e-12 && (b.1 - 497.5).abs() < 1e-12);
    }

    #[test]
    fn an_off_centre_push_sends_the_box_sideways() {
        let w = world(0.5);
        let (_, b) = push::<Fast>(&w, up(490.0, 550.0), (500.0, 500.0), up(490.0, 545.0));
        assert!(b.0 > 500.0 && b.1 < 500.0, "{b:?}");
        assert!(((b.0 - 490.0).hypot(b.1 - 545.0) - 47.5).abs() < 1e-9);
    }

    #[test]
    fn grip_drags_an_off_centre_box_along_the_robots_motion_up_to_its_cone() {
        // The robot moves 5 mm up into a box to its upper right: the push is about 3.6 mm
        // deep, and the robot's motion across the line of centres about 3.4 mm.
        let (old, the_box) = (up(470.0, 545.0), (500.0, 508.0));
        let robot = up(470.0, 540.0);
        let at = |grip: f64| push::<Fast>(&gripping(0.5, grip), old, the_box, robot).1;
        let free = at(0.0);
        let (dx, dy) = (the_box.0 - robot.x, the_box.1 - robot.y);
        let (d, touching) = (dx.hypot(dy), 47.5);
        let (ux, uy) = (dx / d, dy / d);
        assert!((free.0 - (robot.x + ux * touching)).abs() < 1e-9);
        assert!((free.1 - (robot.y + uy * touching)).abs() < 1e-9);
        let across = 5.0 * ux;
        let depth = touching - d;
        for grip in [0.25, 0.5, 2.0] {
            let b = at(grip);
            let drag = (b.0 - free.0).hypot(b.1 - free.1);
            // Coulomb's cone: at most grip x depth, and never more than the motion itself
            // (a grip of 2 sticks).
            let expected = f64::min(grip * depth, across);
            assert!(
                (drag - expected).abs() < 1e-9,
                "{grip}: {drag} vs {expected}"
            );
            // Dragged up the corridor with the robot, and never into it.
            assert!(b.1 < free.1, "{b:?}");
            assert!((b.0 - robot.x).hypot(b.1 - robot.y) >= touching - 1e-9);
        }
        assert!(2.0 * depth > across);
    }

    #[test]
    fn a_box_against_a_wall_slides_along_it_slowed_by_friction() {
        // The box all but touches the left wall (its last pixel centre is x = 379) and is
        // pushed up and to the left, into it.
        let (bx, by) = (399.5, 500.0);
        let robot = up(bx + 20.0, by + 38.0);
        let old = up(robot.x, robot.y + 4.0);
        let slid = |f: f64| push::<Fast>(&world(f), old, (bx, by), robot).1;
        let free = slid(0.0);
        let rough = slid(0.5);
        assert!((free.0 - bx).abs() < 0.05, "{free:?}");
        assert!(
            free.1 < by - 3.0 && rough.1 < by && rough.1 > free.1,
            "{free:?} {rough:?}"
        );
        assert!(((by - rough.1) - 0.5 * (by - free.1)).abs() < 1e-9);
        assert_eq!(slid(1.0), (bx, by));
    }

    #[test]
    fn a_higher_lift_lets_a_box_ride_past_the_jutting_bricks() {
        // A box 1 mm off the rough right wall's face, pushed straight up along it by a robot
        // that drives 5 mm a step, for 60 steps.
        let travel = |lift: f64| {
            // Every other brick of the right wall turned by 24 degrees.
            let p = WorldParams {
                box_lift: lift,
                box_radius: 26.0,
                right_wall: crate::khepera::WallParams {
                    tilt_deg: 24.0,
                    pattern: "+.-.".to_owned(),
                    friction: 0.13,
                },
                ..WorldParams::default()
            };
            let w = World::new(&p).unwrap();
            let r = p.box_radius;
            let mut the_box = (p.corridor_right - r - 1.0, 600.0);
            let mut robot = up(the_box.0, the_box.1 + w.touching());
            for _ in 0..60 {
                let moved = up(robot.x, robot.y - 5.0);
                (robot, the_box) = push::<Fast>(&w, robot, the_box, moved);
            }
            600.0 - the_box.1
        };
        let (stuck, riding) = (travel(2.0), travel(12.0));
        // At the default the first jut stops it where it stands; lifted up to 12 mm a step it
        // rides past them all, nearly as far as the robot drives.
        assert!(stuck < 5.0, "{stuck}");
        assert!(riding > 250.0, "{riding}");
    }

    #[test]
    fn a_blocked_box_holds_the_robot_at_touching_distance() {
        // Box jammed into the corner of the left wall and the far end (y = 60).
        let w = world(1.0);
        let the_box = (401.0, 81.0);
        let robot = up(420.0, 118.0);
        let (r, b) = push::<Fast>(&w, up(420.0, 123.0), the_box, robot);
        assert_eq!(b, the_box);
        assert!(((r.x - b.0).hypot(r.y - b.1) - w.touching()).abs() < 1e-9);
    }
}
