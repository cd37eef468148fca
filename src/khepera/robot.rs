//! The Khepera's body as KSim moves it: kinematics with motor noise, and the wall collisions
//! of its ring of 8 probe points.

use super::world::{Bitmap, pixel_of};
use crate::seed::Rng;
use rand::RngExt;
use std::f64::consts::{FRAC_PI_4, PI};

/// The robot's centre (mm) and heading (radians, counter-clockwise on screen, in (-pi, pi]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub alpha: f64,
}

/// Motor commands, each an integer in -10..=10. KSim's motor 0 is the right wheel and
/// motor 1 the left [ksim]; the fields are named so that the order never matters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Motors {
    pub left: i32,
    pub right: i32,
}

impl Motors {
    /// The largest motor command in either direction. [ksim]
    pub const MAX: i32 = 10;

    pub const fn new(left: i32, right: i32) -> Self {
        Motors { left, right }
    }

    /// Both commands held to -10..=10.
    pub fn clamped(self) -> Self {
        Motors {
            left: self.left.clamp(-Self::MAX, Self::MAX),
            right: self.right.clamp(-Self::MAX, Self::MAX),
        }
    }
}

/// The range of the forward-motion noise factors n1 and n2: uniform in [0.9, 1.1). [ksim]
const MOTION_NOISE: (f64, f64) = (0.9, 1.1);
/// The range of the turning noise factor n3: uniform in [0.95, 1.05). [ksim]
const TURN_NOISE: (f64, f64) = (0.95, 1.05);
/// dtheta = (m_right - m_left) / TURN_DIVISOR, applied twice per step. [ksim]
const TURN_DIVISOR: f64 = 200.0;
/// Forward motion per step = (m_right + m_left) / SPEED_DIVISOR mm. [ksim]
const SPEED_DIVISOR: f64 = 4.0;

/// The collision probes, in pixels from the robot's pixel, in KSim's testing order:
/// west, north-west, north, north-east, east, south-east, south, south-west (y downwards),
/// on a ring of 15 pixels = 30 mm. [ksim]
pub const PROBES: [(i32, i32); 8] = [
    (-15, 0),
    (-11, -11),
    (0, -15),
    (11, -11),
    (15, 0),
    (11, 11),
    (0, 15),
    (-11, 11),
];

/// Wrap an angle to (-pi, pi].
#[inline(always)]
pub fn wrap(a: f64) -> f64 {
    if a > PI {
        a - 2.0 * PI
    } else if a <= -PI {
        a + 2.0 * PI
    } else {
        a
    }
}

/// The pose after one step of KSim's kinematics, before collisions; `rng` is `None` when
/// noise is off (every factor 1).
#[inline(always)]
pub fn kinematics(pose: Pose, m: Motors, rng: Option<&mut Rng>) -> Pose {
    let (n1, n2, n3) = match rng {
        Some(r) => (
            r.random_range(MOTION_NOISE.0..MOTION_NOISE.1),
            r.random_range(MOTION_NOISE.0..MOTION_NOISE.1),
            r.random_range(TURN_NOISE.0..TURN_NOISE.1),
        ),
        None => (1.0, 1.0, 1.0),
    };
    let dtheta = f64::from(m.right - m.left) / TURN_DIVISOR * n3;
    let mut alpha = wrap(pose.alpha + dtheta);
    let forward = f64::from(m.right + m.left) / SPEED_DIVISOR;
    let (s, c) = alpha.sin_cos();
    let x = pose.x + forward * n1 * c;
    let y = pose.y - forward * n2 * s;
    alpha = wrap(alpha + dtheta);
    Pose { x, y, alpha }
}

/// The first of the 8 probes, in testing order, that lies on a wall pixel.
#[inline(always)]
fn first_hit(bitmap: &Bitmap, x: f64, y: f64) -> Option<usize> {
    let (i, j) = pixel_of(x, y);
    PROBES
        .iter()
        .position(|&(dx, dy)| bitmap.occupied(i + dx, j + dy))
}

/// Whether no probe of a robot centred at (x, y) lies on a wall.
pub fn probes_clear(bitmap: &Bitmap, x: f64, y: f64) -> bool {
    first_hit(bitmap, x, y).is_none()
}

/// The probes straight ahead of and straight behind a heading, rounded to the nearest of
/// the 8 directions.
fn fore_and_aft(alpha: f64) -> (usize, usize) {
    // Compass index h: 0 east, 1 north-east, 2 north, ... counter-clockwise on screen.
    let h = (alpha / FRAC_PI_4).round().rem_euclid(8.0) as usize;
    // Probe i points at angle pi - i pi/4, so heading h is probe (4 - h) mod 8.
    let ahead = (12 - h) % 8;
    (ahead, (ahead + 4) % 8)
}

/// Resolve the walls after a move from `old` to `new` (KSim's rule, SPEC 3).
///
/// The first probe (in testing order) on a wall decides: straight ahead or behind, the move
/// is undone; otherwise the robot slides, taking its old position shifted 1 mm away from the
/// probe's side and keeping its new heading. KSim keeps the slid position even when a probe
/// of it lies on a wall; here such a slide is refused and the robot keeps its old position
/// (with the new heading, which probes do not depend on). [default] This keeps the invariant
/// that no probe of the robot ever ends a step on a wall, where KSim lets the robot creep
/// into a corner a millimetre at a time.
#[inline(always)]
pub fn collide(bitmap: &Bitmap, old: Pose, new: Pose) -> Pose {
    let Some(hit) = first_hit(bitmap, new.x, new.y) else {
        return new;
    };
    let (ahead, behind) = fore_and_aft(new.alpha);
    if hit == ahead || hit == behind {
        return old;
    }
    let (dx, dy) = PROBES[hit];
    let (x, y) = (old.x - f64::from(dx / 11), old.y - f64::from(dy / 11));
    if probes_clear(bitmap, x, y) {
        Pose {
            x,
            y,
            alpha: new.alpha,
        }
    } else {
        Pose {
            alpha: new.alpha,
            ..old
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::khepera::{World, WorldParams};
    use std::f64::consts::FRAC_PI_2;

    fn pose(x: f64, y: f64, alpha: f64) -> Pose {
        Pose { x, y, alpha }
    }

    #[test]
    fn full_speed_moves_five_mm_and_a_spin_turns_a_fifth_of_a_radian() {
        let p = kinematics(pose(500.0, 500.0, FRAC_PI_2), Motors::new(10, 10), None);
        assert!((p.x - 500.0).abs() < 1e-9 && (p.y - 495.0).abs() < 1e-12);
        assert_eq!(p.alpha, FRAC_PI_2);
        // Left forward, right backward turns clockwise on screen: alpha falls.
        let p = kinematics(pose(500.0, 500.0, 0.0), Motors::new(10, -10), None);
        assert!((p.alpha + 0.2).abs() < 1e-12);
        assert_eq!((p.x, p.y), (500.0, 500.0));
        // The move happens between the two half-turns.
        let p = kinematics(pose(0.0, 0.0, 0.0), Motors::new(0, 10), None);
        let half: f64 = 10.0 / 200.0;
        assert!((p.x - 2.5 * half.cos()).abs() < 1e-12 && (p.y + 2.5 * half.sin()).abs() < 1e-12);
        assert!((p.alpha - 2.0 * half).abs() < 1e-12);
    }

    #[test]
    fn headings_wrap_into_the_half_open_circle() {
        assert_eq!(wrap(PI), PI);
        assert!((wrap(-PI) - PI).abs() < 1e-12);
        assert!((wrap(PI + 0.1) - (-PI + 0.1)).abs() < 1e-12);
        let p = kinematics(pose(0.0, 0.0, PI - 0.05), Motors::new(-10, 10), None);
        assert!(p.alpha > -PI && p.alpha <= PI && p.alpha < 0.0);
    }

    #[test]
    fn noise_scales_motion_within_its_ranges() {
        let mut rng = crate::seed::Seed::new(3).rng();
        for _ in 0..1000 {
            let p = kinematics(pose(0.0, 0.0, 0.0), Motors::new(10, 10), Some(&mut rng));
            assert!((4.5..5.5).contains(&p.x), "{}", p.x);
            let p = kinematics(pose(0.0, 0.0, 0.0), Motors::new(10, -10), Some(&mut rng));
            assert!((-0.21..=-0.19).contains(&p.alpha), "{}", p.alpha);
        }
    }

    #[test]
    fn the_probe_ahead_follows_the_heading() {
        assert_eq!(fore_and_aft(FRAC_PI_2), (2, 6)); // facing north
        assert_eq!(fore_and_aft(0.0), (4, 0)); // east
        assert_eq!(fore_and_aft(PI), (0, 4)); // west
        assert_eq!(fore_and_aft(-FRAC_PI_2), (6, 2)); // south
        assert_eq!(fore_and_aft(FRAC_PI_4 + 0.1), (3, 7)); // north-east
        assert_eq!(fore_and_aft(-3.0 * FRAC_PI_4), (7, 3)); // south-west
    }

    fn smooth() -> World {
        World::new(&WorldParams::default().with_smooth_walls()).unwrap()
    }

    #[test]
    fn driving_head_on_into_a_wall_undoes_the_move() {
        let w = smooth();
        // Facing west towards the left wall's face at x = 380; the west probe is 30 mm out.
        let old = pose(412.5, 500.0, PI);
        let new = kinematics(old, Motors::new(10, 10), None);
        assert_eq!(collide(w.bitmap(), old, new), old);
    }

    #[test]
    fn grazing_a_wall_slides_a_millimetre_away_from_it() {
        let w = smooth();
        // Facing north, hugging the left wall: the west probe hits, which is to the side.
        let old = pose(411.0, 500.0, FRAC_PI_2 + 0.3);
        assert!(probes_clear(w.bitmap(), old.x, old.y));
        let new = kinematics(old, Motors::new(10, 10), None);
        assert!(!probes_clear(w.bitmap(), new.x, new.y));
        let after = collide(w.bitmap(), old, new);
        assert_eq!((after.x, after.y, after.alpha), (412.0, 500.0, new.alpha));
    }

    #[test]
    fn a_free_move_is_kept() {
        let w = smooth();
        let old = pose(500.0, 500.0, 1.0);
        let new = kinematics(old, Motors::new(7, 3), None);
        assert_eq!(collide(w.bitmap(), old, new), new);
    }
}
