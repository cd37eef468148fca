//! The Khepera's body as KSim moves it: kinematics with motor noise, and the wall collisions
//! of its ring of 8 probe points.

use super::bitmap::{Bitmap, pixel_of};
use crate::math::sin_cos;
use crate::seed::Rng;
#[cfg(target_arch = "x86_64")]
use crate::seed::lanes::Lanes;
use rand::RngExt;
#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;
use std::f64::consts::PI;

/// The robot's centre (mm) and heading (radians, counter-clockwise on screen, in [-pi, pi]).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub alpha: f64,
}

/// Motor commands, each an integer in -10..=10. KSim's motor 0 is the right wheel and
/// motor 1 the left \[ksim\]; the fields are named so that the order never matters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Motors {
    pub left: i32,
    pub right: i32,
}

impl Motors {
    /// The largest motor command in either direction. \[ksim\]
    pub const MAX: i32 = 10;

    pub const fn new(left: i32, right: i32) -> Self {
        Motors { left, right }
    }

    /// Commands given by a user: each must be in -10..=10.
    pub fn checked(left: i32, right: i32) -> Result<Self, String> {
        for n in [left, right] {
            if !(-Self::MAX..=Self::MAX).contains(&n) {
                return Err(format!("speed {n} is outside -10..10"));
            }
        }
        Ok(Motors { left, right })
    }

    /// Both commands held to -10..=10.
    pub fn clamped(self) -> Self {
        Motors {
            left: self.left.clamp(-Self::MAX, Self::MAX),
            right: self.right.clamp(-Self::MAX, Self::MAX),
        }
    }
}

/// The forward-motion noise factors n1 and n2 are `0.9 + k / 1000` with k uniform in 0..200
/// (KSim's `0.9 + Rnd(200) / 1000.0`): 200 steps of 0.001 in [0.9, 1.099]. \[ksim\]
static MOTION_NOISE: Noise<200> = Noise::new(0.9, 1000.0);
/// The turning noise factor n3 is `0.95 + k / 1000` with k uniform in 0..100 (KSim's
/// `0.95 + Rnd(100) / 1000.0`). \[ksim\]
static TURN_NOISE: Noise<100> = Noise::new(0.95, 1000.0);
/// dtheta = (m_right - m_left) / TURN_DIVISOR, applied twice per step. \[ksim\]
const TURN_DIVISOR: f64 = 200.0;
/// Forward motion per step = (m_right + m_left) / SPEED_DIVISOR mm. \[ksim\]
const SPEED_DIVISOR: f64 = 4.0;

/// The collision probes, in pixels from the robot's pixel, in KSim's testing order:
/// west, north-west, north, north-east, east, south-east, south, south-west (y downwards),
/// on a ring of 15 pixels = 30 mm. \[ksim\]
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

/// Normalise an angle into [-pi, pi] as KSim's `NormRad` does: subtract 2 pi while above
/// pi, add it while below -pi. \[ksim\] (Both ends are kept: -pi stays -pi.)
#[inline(always)]
pub fn wrap(mut a: f64) -> f64 {
    while a > PI {
        a -= 2.0 * PI;
    }
    while a < -PI {
        a += 2.0 * PI;
    }
    a
}

/// One of KSim's noise factors, `base + Rnd(N) / scale`: an integer k uniform in 0..N,
/// scaled. Its N values are worked out once, at compile time, by the same IEEE operations
/// (`base + k / scale`), so that a draw looks one up in place of a division.
pub(super) struct Noise<const N: usize> {
    values: [f64; N],
}

impl<const N: usize> Noise<N> {
    pub(super) const fn new(base: f64, scale: f64) -> Self {
        let mut values = [0.0; N];
        let mut k = 0;
        while k < N {
            values[k] = base + k as f64 / scale;
            k += 1;
        }
        Noise { values }
    }

    /// A factor: k drawn as `rng.random_range(0..N)` (a `u32` range, KSim's `Rnd(N)`).
    #[inline(always)]
    pub(super) fn draw(&self, rng: &mut Rng) -> f64 {
        self.values[rng.random_range(0..N as u32) as usize]
    }

    /// The number of values, N.
    #[cfg(target_arch = "x86_64")]
    pub(super) const fn len(&self) -> usize {
        N
    }

    /// The factors for 4 values of k side by side, one in each 64-bit lane.
    ///
    /// # Safety
    /// The machine must have AVX2, and each k must be below N.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn at_lanes(&self, k: __m256i) -> __m256d {
        // SAFETY: each k is below N, the table's length.
        unsafe { _mm256_i64gather_pd::<8>(self.values.as_ptr(), k) }
    }

    /// A factor for each of 4 generators side by side, each drawn as [`draw`](Self::draw)
    /// draws it, generator `l`'s in lane `l`.
    ///
    /// # Safety
    /// The machine must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub(super) fn draw_lanes(&self, lanes: &mut Lanes) -> __m256d {
        let k = lanes.below(_mm256_set1_epi64x(N as i64), _mm256_set1_epi64x(-1));
        // SAFETY: each k is drawn from 0..N.
        unsafe { self.at_lanes(k) }
    }
}

/// KSim's noise factors of a step's motion, n1 and n2 forward and n3 turning, drawn in that
/// order; all 1 when noise is off (`rng` is `None`).
#[inline(always)]
pub(super) fn motion_noise(rng: Option<&mut Rng>) -> (f64, f64, f64) {
    match rng {
        Some(r) => (
            MOTION_NOISE.draw(r),
            MOTION_NOISE.draw(r),
            TURN_NOISE.draw(r),
        ),
        None => (1.0, 1.0, 1.0),
    }
}

/// [`motion_noise`] of 4 generators side by side: each draws what it draws alone.
///
/// # Safety
/// The machine must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) fn motion_noise_lanes(lanes: &mut Lanes) -> [(f64, f64, f64); 4] {
    let mut factors = [[0.0; 4]; 3];
    let drawn = [
        MOTION_NOISE.draw_lanes(lanes),
        MOTION_NOISE.draw_lanes(lanes),
        TURN_NOISE.draw_lanes(lanes),
    ];
    for (factors, drawn) in factors.iter_mut().zip(drawn) {
        // SAFETY: `factors` holds 4 f64s.
        unsafe { _mm256_storeu_pd(factors.as_mut_ptr(), drawn) };
    }
    std::array::from_fn(|l| (factors[0][l], factors[1][l], factors[2][l]))
}

/// The pose after one step of KSim's kinematics (`SolveEffectors`), before collisions;
/// `rng` is `None` when noise is off (every factor 1).
#[inline(always)]
pub fn kinematics(pose: Pose, m: Motors, rng: Option<&mut Rng>) -> Pose {
    kinematics_by(pose, m, motion_noise(rng), sin_cos)
}

/// [`kinematics`] with the noise factors `(n1, n2, n3)` of [`motion_noise`], its sine and
/// cosine by `trig` (which must give [`sin_cos`]'s bits).
#[inline(always)]
pub(super) fn kinematics_by(
    pose: Pose,
    m: Motors,
    (n1, n2, n3): (f64, f64, f64),
    trig: impl FnOnce(f64) -> (f64, f64),
) -> Pose {
    let dtheta = f64::from(m.right - m.left) / TURN_DIVISOR * n3;
    let mut alpha = wrap(pose.alpha + dtheta);
    let forward = f64::from(m.right + m.left);
    let (s, c) = trig(alpha);
    // KSim's order of operations, ((m0 + m1) * n1 * cos) / 4, for the same bits.
    let x = pose.x + forward * n1 * c / SPEED_DIVISOR;
    let y = pose.y - forward * n2 * s / SPEED_DIVISOR;
    alpha = wrap(alpha + dtheta);
    Pose { x, y, alpha }
}

/// The probes' reach from the robot's pixel along either axis, pixels: a robot whose pixel's
/// clearance (see [`Bitmap::clearance`]) is beyond it has every probe on a free pixel.
const PROBE_REACH: u8 = 15;

const _: () = {
    let mut k = 0;
    while k < PROBES.len() {
        let (dx, dy) = PROBES[k];
        assert!(dx.abs() <= PROBE_REACH as i32 && dy.abs() <= PROBE_REACH as i32);
        k += 1;
    }
};

/// The first of the 8 probes, in testing order, that lies on a wall pixel.
#[inline(always)]
fn first_hit(bitmap: &Bitmap, x: f64, y: f64) -> Option<usize> {
    let (i, j) = pixel_of(x, y);
    if bitmap.clearance(i, j) > PROBE_REACH {
        return None;
    }
    PROBES
        .iter()
        .position(|&(dx, dy)| bitmap.occupied(i + dx, j + dy))
}

/// Whether no probe of a robot centred at (x, y) lies on a wall.
pub(crate) fn probes_clear(bitmap: &Bitmap, x: f64, y: f64) -> bool {
    first_hit(bitmap, x, y).is_none()
}

/// The two probes whose hit undoes a move, for the new heading, by KSim's rule
/// (`TestCollision`): `h = (short)(0.5 + 4 alpha / pi)`, C's conversion toward zero, wrapped
/// into 0..7; the probes are `h` and `h + 4`. \[ksim\]
///
/// This is KSim's code, quirks included, and what the paper's runs used. Probe i lies at
/// angle pi - i pi/4, so the index runs the other way round from the heading: for headings
/// near 0, pi/2 and pi the pair is the one ahead and behind, but on diagonal headings it is
/// the perpendicular diagonal; and truncation toward zero moves negative headings by one
/// sector (h = 0 covers (-3 pi/8, pi/8)).
fn undoing_probes(alpha: f64) -> (usize, usize) {
    let h = (0.5 + 4.0 * alpha / PI) as i32;
    let h = h.rem_euclid(8) as usize;
    (h, (h + 4) % 8)
}

/// Resolve the walls after a move from `old` to `new` (KSim's `TestCollision`, SPEC 3).
///
/// The first probe (in testing order) on a wall decides: if it is one of the two
/// `undoing_probes`, the move is undone (old position and heading); otherwise the robot
/// slides, taking its old position shifted 1 mm away from the probe's side and keeping its
/// new heading. \[ksim\] KSim keeps the slid position even when a probe of it lies on a wall,
/// which lets the robot creep into a corner a millimetre at a time. With
/// `refuse_blocked_slides` (a world option, off by default: a departure from KSim) such a
/// slide is refused instead and the robot keeps its old position with the new heading.
#[inline(always)]
pub fn collide(bitmap: &Bitmap, old: Pose, new: Pose, refuse_blocked_slides: bool) -> Pose {
    let Some(hit) = first_hit(bitmap, new.x, new.y) else {
        return new;
    };
    let (front, back) = undoing_probes(new.alpha);
    if hit == front || hit == back {
        return old;
    }
    // KSim's `ox - offset / 11`: C's integer division, so 1 mm along each axis the probe
    // leans on.
    let (dx, dy) = PROBES[hit];
    let (x, y) = (old.x - f64::from(dx / 11), old.y - f64::from(dy / 11));
    if refuse_blocked_slides && !probes_clear(bitmap, x, y) {
        Pose {
            alpha: new.alpha,
            ..old
        }
    } else {
        Pose {
            x,
            y,
            alpha: new.alpha,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::khepera::{World, WorldParams};
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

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
    fn headings_wrap_into_the_closed_circle_as_ksim_normalises_them() {
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-PI), -PI);
        assert_eq!(wrap(PI + 0.1), PI + 0.1 - 2.0 * PI);
        assert_eq!(wrap(-PI - 0.1), -PI - 0.1 + 2.0 * PI);
        assert_eq!(wrap(7.0 * PI), 7.0 * PI - 2.0 * PI - 2.0 * PI - 2.0 * PI);
        let p = kinematics(pose(0.0, 0.0, PI - 0.05), Motors::new(-10, 10), None);
        assert!(p.alpha >= -PI && p.alpha <= PI && p.alpha < 0.0);
    }

    #[test]
    fn a_noise_factor_is_its_division_and_its_draw() {
        // The table, worked out at compile time, holds what the division gives at run time.
        let (base, scale) = (std::hint::black_box(0.9), std::hint::black_box(1000.0));
        for (k, &value) in MOTION_NOISE.values.iter().enumerate() {
            assert_eq!(value.to_bits(), (base + k as f64 / scale).to_bits(), "{k}");
        }
        // A draw takes k as the rule does: the same generator's same range.
        let (mut a, mut b) = (
            crate::seed::Seed::new(4).rng(),
            crate::seed::Seed::new(4).rng(),
        );
        for _ in 0..1000 {
            let k = b.random_range(0..100u32);
            assert_eq!(TURN_NOISE.draw(&mut a), 0.95 + f64::from(k) / 1000.0);
        }
    }

    #[test]
    fn noise_factors_are_ksims_steps_of_a_thousandth() {
        let mut rng = crate::seed::Seed::new(3).rng();
        let mut seen = std::collections::BTreeSet::new();
        for _ in 0..5000 {
            let n = MOTION_NOISE.draw(&mut rng);
            let k = ((n - 0.9) * 1000.0).round();
            assert_eq!(n, 0.9 + k / 1000.0);
            assert!((0.0..200.0).contains(&k), "{n}");
            seen.insert(k as u32);
            let t = TURN_NOISE.draw(&mut rng);
            assert!((0.95..=1.0491).contains(&t), "{t}");
        }
        assert_eq!((seen.first(), seen.last()), (Some(&0), Some(&199)));
        for _ in 0..1000 {
            let p = kinematics(pose(0.0, 0.0, 0.0), Motors::new(10, 10), Some(&mut rng));
            assert!((4.5..5.5).contains(&p.x), "{}", p.x);
            let p = kinematics(pose(0.0, 0.0, 0.0), Motors::new(10, -10), Some(&mut rng));
            assert!((-0.21..=-0.19).contains(&p.alpha), "{}", p.alpha);
        }
    }

    #[test]
    fn the_undoing_probes_are_ksims_mirrored_and_truncated_index() {
        assert_eq!(undoing_probes(FRAC_PI_2), (2, 6)); // north: north and south
        assert_eq!(undoing_probes(0.0), (0, 4)); // east: west and east
        assert_eq!(undoing_probes(PI), (4, 0)); // west
        assert_eq!(undoing_probes(-PI), (5, 1)); // (short)(-3.5) = -3
        // South: (short)(0.5 - 2) = -1, so south-west and north-east, not south and north.
        assert_eq!(undoing_probes(-FRAC_PI_2), (7, 3));
        // North-east: the index runs the other way, so north-west and south-east.
        assert_eq!(undoing_probes(FRAC_PI_4 + 0.1), (1, 5));
        assert_eq!(undoing_probes(-3.0 * FRAC_PI_4), (6, 2));
        // Truncation toward zero: h = 0 from -3 pi/8 to pi/8.
        assert_eq!(undoing_probes(-0.35 * PI), (0, 4));
        assert_eq!(undoing_probes(-0.38 * PI), (7, 3));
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
        assert_eq!(collide(w.bitmap(), old, new, false), old);
    }

    #[test]
    fn grazing_a_wall_slides_a_millimetre_away_from_it() {
        let w = smooth();
        // Facing north, hugging the left wall: the west probe hits, which is to the side.
        let old = pose(411.0, 500.0, FRAC_PI_2 + 0.3);
        assert!(probes_clear(w.bitmap(), old.x, old.y));
        let new = kinematics(old, Motors::new(10, 10), None);
        assert!(!probes_clear(w.bitmap(), new.x, new.y));
        let after = collide(w.bitmap(), old, new, false);
        assert_eq!((after.x, after.y, after.alpha), (412.0, 500.0, new.alpha));
    }

    #[test]
    fn a_free_move_is_kept() {
        let w = smooth();
        let old = pose(500.0, 500.0, 1.0);
        let new = kinematics(old, Motors::new(7, 3), None);
        assert_eq!(collide(w.bitmap(), old, new, false), new);
        assert_eq!(collide(w.bitmap(), old, new, true), new);
    }

    #[test]
    fn ksim_keeps_a_slide_onto_a_wall_and_the_option_refuses_it() {
        let w = smooth();
        // The west probe is on the left wall already (pixel 189 is wall): the slide 1 mm
        // east leaves it there.
        let old = pose(408.5, 500.0, FRAC_PI_2);
        assert!(!probes_clear(w.bitmap(), old.x, old.y));
        let new = kinematics(old, Motors::new(10, 10), None);
        let ksim = collide(w.bitmap(), old, new, false);
        assert_eq!((ksim.x, ksim.y, ksim.alpha), (409.5, 500.0, new.alpha));
        assert!(!probes_clear(w.bitmap(), ksim.x, ksim.y));
        let refused = collide(w.bitmap(), old, new, true);
        assert_eq!(
            (refused.x, refused.y, refused.alpha),
            (408.5, 500.0, new.alpha)
        );
    }
}
