//! All 8 readings of a robot: the noiseless sums, by the vector path where the machine has
//! AVX2 and takes the pose, else by the scalar path, and none cast when no wall is within
//! reach and the box is far; then KSim's noise on them in sensor order. [`read`] for a pose,
//! [`read_at`] for a heading a trial keeps, [`read_scalar`] for the benchmarks, and the sums
//! alone for episodes that draw their noise together.
//!
//! Either path gives the same sums, so the same readings and the same draws.

#[cfg(target_arch = "x86_64")]
use super::avx2;
use super::heading::Heading;
use super::ksim::{Disc, SENSORS};
use super::noise::noisy;
use super::scalar::raw_reading;
use crate::khepera::bitmap::{Bitmap, pixel_of};
use crate::khepera::robot::Pose;
use crate::seed::Rng;

/// The noiseless sums of all 8 sensors for a robot at `heading`'s pose: by `avx2::sums`
/// with `vector` (see [`vector_path`]) when the pose is one it takes, else by
/// [`raw_reading`] a sensor at a time. Either way the same sums.
#[inline(always)]
fn raw_readings(
    bitmap: &Bitmap,
    the_box: &Disc,
    heading: &mut Heading,
    vector: bool,
) -> [u32; SENSORS] {
    // `vector` is true only on x86-64 machines with AVX2 (`vector_path`).
    #[cfg(target_arch = "x86_64")]
    if vector && avx2::takes(heading) {
        let mut sums = [0; SENSORS];
        // SAFETY: the machine has AVX2, and `takes` holds.
        unsafe { avx2::sums(bitmap, the_box, heading, &mut sums) };
        return sums;
    }
    #[cfg(not(target_arch = "x86_64"))]
    debug_assert!(!vector, "the vector path is x86-64's");
    std::array::from_fn(|k| raw_reading(bitmap, the_box, heading, k))
}

/// Whether the sensors work four at a time: on x86-64 machines with AVX2 (found once, at
/// the first reading). Either way the readings are the same.
#[inline(always)]
fn vector_path() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// No sample of any sensor can land farther from the robot's pixel than this many pixels
/// along either axis: sensors sit within 25.2 mm of the centre, samples within 58 mm of
/// their sensor, and truncation adds 2.5 pixels.
const ROBOT_SENSE_REACH: u8 = 45;
/// No sample's pixel centre can lie farther than this from the robot's centre, mm, so a box
/// farther than this plus its radius is seen by none: sensors sit within 25.2 mm of the
/// centre, samples within 58 mm of their sensor, and the truncations of the sensor's and the
/// sample's position and the step to the pixel's centre add under 5 mm along each axis.
const ROBOT_SENSE_RADIUS: f64 = 25.2 + 58.0 + 7.1;

/// All 8 readings for a robot at `pose`, with noise when a generator is given.
///
/// When no wall is within reach of the robot and the box is far from it, no sensor can see
/// anything: all read 0 before noise, as their rays would, without casting them.
#[inline]
pub fn read(bitmap: &Bitmap, the_box: &Disc, pose: Pose, rng: Option<&mut Rng>) -> [u16; SENSORS] {
    read_by(bitmap, the_box, &mut Heading::new(pose), rng, vector_path())
}

/// [`read`] for a robot at `heading`'s pose, whose sines and cosines it keeps.
#[inline(always)]
pub(in crate::khepera) fn read_at(
    bitmap: &Bitmap,
    the_box: &Disc,
    heading: &mut Heading,
    rng: Option<&mut Rng>,
) -> [u16; SENSORS] {
    read_by(bitmap, the_box, heading, rng, vector_path())
}

/// [`read`] by the scalar path whatever the machine: the same readings, for benchmarks to
/// set beside the vector path.
pub fn read_scalar(
    bitmap: &Bitmap,
    the_box: &Disc,
    pose: Pose,
    rng: Option<&mut Rng>,
) -> [u16; SENSORS] {
    read_by(bitmap, the_box, &mut Heading::new(pose), rng, false)
}

/// The noiseless sums of all 8 sensors for a robot at `heading`'s pose, on the vector
/// path (see [`vector_path`]) or not. When no wall is within reach of the robot and the
/// box is far from it, all are 0 without a ray cast.
#[inline(always)]
fn sums_by(bitmap: &Bitmap, the_box: &Disc, heading: &mut Heading, vector: bool) -> [u32; SENSORS] {
    let pose = heading.pose;
    let (ri, rj) = pixel_of(pose.x, pose.y);
    let walls = bitmap.clearance(ri, rj) <= ROBOT_SENSE_REACH;
    let (dx, dy) = (the_box.x - pose.x, the_box.y - pose.y);
    let sees_box = dx * dx + dy * dy < (ROBOT_SENSE_RADIUS + the_box.r).powi(2);
    if walls || sees_box {
        raw_readings(bitmap, the_box, heading, vector)
    } else {
        [0; SENSORS]
    }
}

/// The noiseless sums of [`read_at`]'s readings, for episodes that draw their noise
/// together ([`noisy_lanes`]).
///
/// [`noisy_lanes`]: super::noise::noisy_lanes
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(in crate::khepera) fn sums_at(
    bitmap: &Bitmap,
    the_box: &Disc,
    heading: &mut Heading,
) -> [u32; SENSORS] {
    sums_by(bitmap, the_box, heading, vector_path())
}

/// [`read`] for a robot at `heading`'s pose, on the vector path (see [`vector_path`]) or not.
#[inline(always)]
fn read_by(
    bitmap: &Bitmap,
    the_box: &Disc,
    heading: &mut Heading,
    rng: Option<&mut Rng>,
    vector: bool,
) -> [u16; SENSORS] {
    let sums = sums_by(bitmap, the_box, heading, vector);
    // The noise in sensor order, as KSim draws it (no sum draws anything). A loop, not
    // `array::map`, whose closure the compiler left out of line (this closure, called
    // once either way, is inlined). The draws are from a copy of the generator, put back
    // after: the copy's state stays in registers, where the episode's went to memory and
    // back at every draw.
    let noise = |mut rng: Option<&mut Rng>| {
        let mut readings = [0; SENSORS];
        for (reading, &sum) in readings.iter_mut().zip(&sums) {
            *reading = noisy(sum, rng.as_deref_mut());
        }
        readings
    };
    match rng {
        Some(rng) => {
            let mut local = rng.clone();
            let readings = noise(Some(&mut local));
            *rng = local;
            readings
        }
        None => noise(None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::khepera::sensors::heading::test_heading;
    use crate::khepera::sensors::ksim::{POSES, RAYS};
    use crate::khepera::{World, WorldParams};
    use std::f64::consts::PI;

    fn smooth() -> World {
        World::new(&WorldParams::default().with_smooth_walls()).unwrap()
    }

    const FAR_BOX: Disc = Disc {
        x: 500.0,
        y: 150.0,
        r: 20.0,
    };

    /// The reading the table gives for a sensor facing a wall head on: along direction 0 a
    /// sample (sx, sy) lands on pixel column px + sy, so each ray takes the value of its
    /// first sample with px + sy at or beyond the wall's first pixel column.
    fn expected_from_table(sensor_px: i32, wall_px: i32) -> u32 {
        RAYS.iter()
            .map(|ray| {
                ray.iter()
                    .find(|&&(_, sy, _)| sensor_px + i32::from(sy) >= wall_px)
                    .map_or(0, |&(_, _, v)| u32::from(v))
            })
            .sum()
    }

    #[test]
    fn a_sensor_facing_a_flat_wall_reads_what_the_table_gives() {
        let w = smooth();
        // The right wall's first pixel column is 310 (x = 620 mm). Sensor 2 faces forward,
        // 24.5 mm ahead of the centre; the robot faces east (alpha = 0).
        let mut seen = std::collections::BTreeSet::new();
        for tenth in 0..700 {
            let gap = f64::from(tenth) / 10.0; // mm from the sensor to the wall face
            let x = 620.0 - gap - 24.5;
            let pose = Pose {
                x,
                y: 500.0,
                alpha: 0.0,
            };
            for k in [2, 3] {
                let (xi, _, _) = POSES[k];
                let (px, _) = pixel_of(x + xi, 500.0);
                let want = expected_from_table(px, 310);
                for vector in [false, vector_path()] {
                    let got =
                        raw_readings(w.bitmap(), &FAR_BOX, &mut Heading::new(pose), vector)[k];
                    assert_eq!(got, want, "sensor {k} at gap {gap} mm, vector {vector}");
                    seen.insert(got);
                }
            }
        }
        // The sweep runs through every step of the table, from contact to out of range.
        assert!(seen.contains(&2946) && seen.contains(&0), "{seen:?}");
        assert!(seen.len() >= 10, "{seen:?}");
    }

    #[test]
    fn a_sensor_turned_away_from_the_wall_reads_nothing() {
        let w = smooth();
        let pose = Pose {
            x: 590.0,
            y: 500.0,
            alpha: PI,
        };
        let r = read(w.bitmap(), &FAR_BOX, pose, None);
        // The back sensors 6 and 7 face the right wall at 30.5 mm: both see it.
        assert_eq!(r[..6], [0; 6]);
        assert!(r[6] > 0 && r[6] == r[7]);
    }

    #[test]
    fn the_box_is_visible() {
        let w = smooth();
        let pose = Pose {
            x: 500.0,
            y: 500.0,
            alpha: PI / 2.0,
        };
        let near = Disc {
            x: 500.0,
            y: 450.0,
            r: 20.0,
        };
        let r = read(w.bitmap(), &near, pose, None);
        assert!(r[2] > 0 && r[3] > 0, "{r:?}");
        assert_eq!([r[0], r[5], r[6], r[7]], [0; 4]);
        let none = read(w.bitmap(), &FAR_BOX, pose, None);
        assert_eq!(none, [0; 8]);
    }

    #[test]
    fn the_shortcuts_change_no_reading() {
        use rand::RngExt;
        let w = World::new(&WorldParams::default()).unwrap();
        let mut rng = crate::seed::Seed::new(12).rng();
        let mut seen = 0;
        for _ in 0..20_000 {
            // Robots anywhere in the corridor and beyond its walls' faces, the box near them.
            // A quarter of them on whole or half mm, facing a multiple of pi/8, where
            // offsets land on whole pixels and truncation is at its most delicate.
            let grid = rng.random_range(0..4) == 0;
            let pose = if grid {
                Pose {
                    x: f64::from(rng.random_range(660..1340)) / 2.0,
                    y: f64::from(rng.random_range(40..1960)) / 2.0,
                    alpha: f64::from(rng.random_range(-7..=8)) * PI / 8.0,
                }
            } else {
                Pose {
                    x: rng.random_range(330.0..670.0),
                    y: rng.random_range(20.0..980.0),
                    alpha: rng.random_range(-PI..PI),
                }
            };
            let (d, a): (f64, f64) = (rng.random_range(20.0..110.0), rng.random_range(-PI..PI));
            let the_box = Disc {
                x: pose.x + d * a.cos(),
                y: pose.y + d * a.sin(),
                r: rng.random_range(10.0..35.0),
            };
            let fast = read(w.bitmap(), &the_box, pose, None);
            assert_eq!(read_scalar(w.bitmap(), &the_box, pose, None), fast);
            // Both paths: the vector one (where this machine has it) and the scalar one.
            let paths = [false, vector_path()]
                .map(|v| raw_readings(w.bitmap(), &the_box, &mut Heading::new(pose), v));
            for (k, &reading) in fast.iter().enumerate() {
                let plain = crate::khepera::reference::reading(w.bitmap(), &the_box, pose, k);
                for (sums, vector) in paths.iter().zip([false, vector_path()]) {
                    assert_eq!(
                        sums[k], plain,
                        "sensor {k} at {pose:?}, box {the_box:?}, vector {vector}"
                    );
                }
                assert_eq!(
                    u32::from(reading),
                    plain.min(1023),
                    "sensor {k} at {pose:?}"
                );
                seen += usize::from(plain > 0);
            }
        }
        assert!(seen > 20_000, "only {seen} readings saw anything");
    }

    #[test]
    fn a_kept_heading_reads_as_the_plain_rule_says() {
        use rand::RngExt;
        let w = World::new(&WorldParams::default()).unwrap();
        let mut rng = crate::seed::Seed::new(15).rng();
        let start = Pose {
            x: 500.0,
            y: 500.0,
            alpha: 0.0,
        };
        let mut kept = Heading::new(start);
        for n in 0..4_000 {
            // A heading kept over several moves, then a turn, as a trial keeps it.
            let alpha = test_heading(&mut rng, n);
            for _ in 0..6 {
                let pose = Pose {
                    x: rng.random_range(330.0..670.0),
                    y: rng.random_range(20.0..980.0),
                    alpha,
                };
                let (d, a): (f64, f64) = (rng.random_range(20.0..90.0), rng.random_range(-PI..PI));
                let the_box = Disc {
                    x: pose.x + d * a.cos(),
                    y: pose.y + d * a.sin(),
                    r: 20.0,
                };
                kept.at(pose);
                let plain: [u32; SENSORS] = std::array::from_fn(|k| {
                    crate::khepera::reference::reading(w.bitmap(), &the_box, pose, k)
                });
                for vector in [false, vector_path()] {
                    let sums = raw_readings(w.bitmap(), &the_box, &mut kept, vector);
                    assert_eq!(sums, plain, "{pose:?}, box {the_box:?}, vector {vector}");
                }
            }
        }
    }

    #[test]
    fn poses_off_the_frame_read_as_the_plain_rule_says() {
        let w = World::new(&WorldParams::default()).unwrap();
        let the_box = Disc {
            x: -40.0,
            y: 480.0,
            r: 20.0,
        };
        // Beyond the world's edge, where samples leave the vector path's frame and the
        // scalar path casts them; far off the world, which the vector path does not take;
        // and headings no step makes.
        let poses = [
            (-60.0, 500.0, 0.3),
            (1050.0, 20.0, 2.0),
            (-75.0, -75.0, -2.5),
            (3e6, 500.0, 0.3),
            (-2e9, 7e9, 1.0),
            (500.0, 500.0, f64::NAN),
            // Headings no step makes, far from normalised.
            (480.0, 500.0, 1000.5),
            (520.0, 400.0, -777.0),
        ];
        for pose in poses {
            let pose = Pose {
                x: pose.0,
                y: pose.1,
                alpha: pose.2,
            };
            let plain: [u32; SENSORS] = std::array::from_fn(|k| {
                crate::khepera::reference::reading(w.bitmap(), &the_box, pose, k)
            });
            for vector in [false, vector_path()] {
                let sums = raw_readings(w.bitmap(), &the_box, &mut Heading::new(pose), vector);
                assert_eq!(sums, plain, "{pose:?}, vector {vector}");
            }
        }
    }
}
