//! The world's unpublished parameters, in one documented struct that loads from TOML.
//!
//! Every number here is tagged \[default\] in SPEC: the paper does not publish it, so it is a
//! reasoned guess, open to calibration against the paper's column A (and only against it).
//! The committed defaults are `worlds/default.toml`, equal to [`WorldParams::default`].

use serde::{Deserialize, Serialize};

/// A KSim BRICK is a rectangle this thick, mm. \[ksim\]
pub const BRICK_THICKNESS: f64 = 20.0;
/// A KSim BRICK is a rectangle this long, mm. \[ksim\]
pub const BRICK_LENGTH: f64 = 50.0;

/// One wall of the corridor: its roughness and its friction against the box.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallParams {
    /// How far a rough brick is turned out of line, in degrees. \[default\] KSim's world editor
    /// turns bricks in 15 degree steps; SPEC's guess was 15 (a 20 x 50 mm brick then juts
    /// about 6 mm into the corridor); the calibration chose 27.5 for the right wall (about
    /// 10 mm) and 5.8 for the left.
    pub tilt_deg: f64,
    /// The wall's bricks from the top end of the corridor down, one character each: `.` a
    /// straight brick, `+` turned counter-clockwise (on screen) by `tilt_deg`, `-` clockwise.
    /// A pattern shorter than the wall repeats. \[default\] a fixed layout, never re-drawn per
    /// trial: the calibration turned 3 of the left wall's 18 bricks and 11 of the right's
    /// ("the walls, especially the right one, are rough" \[paper\]).
    pub pattern: String,
    /// The share of a tangential push that this wall's friction takes away when the box is
    /// pushed along it: 0 slides freely, 1 does not slide at all. \[default\] the paper says
    /// only that sliding the box along the rough walls "is difficult due to friction".
    pub friction: f64,
}

/// The world's parameters, every one unpublished (\[default\] in SPEC sections 2, 5 and 6).
///
/// The defaults of the parameters the calibration searched (the robot's and the box's slot
/// offsets, start gap, box radius, box grip, and each wall's tilt, turned bricks and
/// friction) are its best candidate against the paper's column A (`islands calibrate --runs
/// 16 --generations 12 --seed 1`, CMA-ES; its record is `calibration/cmaes-search.json`,
/// candidate 119). The rest are SPEC's reasoned guesses.
///
/// A world file may give any subset of them; the rest keep these defaults. A wall
/// (`[left_wall]`, `[right_wall]`), if given, gives all three of its keys.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WorldParams {
    /// x of the left wall's inner face, mm. \[default\] 380, so the corridor is 240 mm wide.
    pub corridor_left: f64,
    /// x of the right wall's inner face, mm. \[default\] 620.
    pub corridor_right: f64,
    /// y of the closed far (upper) end's inner face, mm. \[default\] 60.
    pub corridor_top: f64,
    /// y of the closed near (lower) end's inner face, mm. \[default\] 940.
    pub corridor_bottom: f64,
    /// The left wall. \[default\] calibrated: 3 of its 18 bricks turned by 5.775 degrees (0.21
    /// of the right wall's tilt), friction 0.1386 (0.99 of the right's; SPEC's guess 0.25).
    pub left_wall: WallParams,
    /// The right wall, the rougher one \[paper\]: more of its bricks are turned, and further.
    /// \[default\] calibrated: 11 of 18 turned by 27.5 degrees, friction 0.14 (SPEC's guess
    /// 0.5).
    pub right_wall: WallParams,
    /// Radius of the movable circular box, mm. \[default\] 25 (calibrated; SPEC's guess 20).
    pub box_radius: f64,
    /// Friction between the robot and the box: a robot pushing the box off-centre drags it
    /// along its own motion by up to this many times the depth of the push (Coulomb's rule,
    /// quasi-static). 0 is SPEC's frictionless contact, where the box is pushed only along
    /// the line of centres. \[default\] 0.15 (calibrated; SPEC's rule is 0).
    pub box_grip: f64,
    /// Lateral distance of the robot's left and right slots from the corridor's centre line,
    /// mm. \[default\] 17 (calibrated: 0.19 of the widest that fits; SPEC's guess 70).
    pub robot_slot_offset: f64,
    /// Lateral distance of the box's left and right slots from the centre line, mm.
    /// \[default\] 26.5 (calibrated: 0.28 of the widest that fits; SPEC's guess 70).
    pub box_slot_offset: f64,
    /// y of the robot's centre at the start, mm (it faces up the corridor). \[default\] 850.
    pub robot_start_y: f64,
    /// How far the box's centre starts ahead of the robot's, mm. \[default\] 151 (calibrated;
    /// SPEC's guess 130), so the box starts at y = 699.
    pub start_gap: f64,
    /// The simulator's sensor and motor noise \[ksim\]. On by default; off only for tests and
    /// for drawings that must be exactly repeatable.
    pub noise: bool,
    /// Refuse a wall slide that would leave a collision probe of the robot on a wall: the
    /// robot keeps its old position (with its new heading) instead. KSim keeps such a slide,
    /// which lets a robot creep into a corner a millimetre at a time \[ksim\]; `false`, KSim's
    /// rule, is the default. `true` is the slide rule this simulator used before it was
    /// matched against KSim's code (which also undid a move on other probes than KSim's),
    /// kept as an option for comparison. \[default\]
    pub refuse_blocked_slides: bool,
    /// How far a box sliding along a wall may be lifted off it in one step, along the
    /// wall's normal, to follow the wall past pixel steps and slopes, mm; a wall that rises
    /// more steeply than that stops the box. At the default a full-speed push (5 mm a step)
    /// follows slopes of up to about 22 degrees, and the jutting end of a turned brick stops
    /// it; more lets the box ride past the juts, at its wall's friction. A multiple of
    /// 0.25 mm, 0 to 20. \[default\] 2. Left out of files at the
    /// default, which keeps their bytes.
    #[serde(skip_serializing_if = "is_default_box_lift")]
    pub box_lift: f64,
}

/// The steps in which a sliding box is lifted off its wall, mm (see
/// [`WorldParams::box_lift`]). \[default\]
pub const BOX_LIFT_STEP: f64 = 0.25;

/// The most a sliding box may be lifted off its wall in one step, mm: more than a turned
/// brick juts at 45 degrees. \[default\]
pub const MAX_BOX_LIFT: f64 = 20.0;

/// [`WorldParams::box_lift`]'s default, mm. \[default\]
pub const DEFAULT_BOX_LIFT: f64 = 2.0;

fn is_default_box_lift(lift: &f64) -> bool {
    *lift == DEFAULT_BOX_LIFT
}

/// Left wall layout: 18 bricks, 3 of them turned ([`rough_pattern`]`(3, 18)`). \[default\]
const LEFT_PATTERN: &str = ".....+.....-.....+";
/// Right wall layout: 18 bricks, 11 of them turned ([`rough_pattern`]`(11, 18)`). \[default\]
const RIGHT_PATTERN: &str = ".+.-+.-.+-.+.-+.-+";

impl Default for WorldParams {
    fn default() -> Self {
        WorldParams {
            corridor_left: 380.0,
            corridor_right: 620.0,
            corridor_top: 60.0,
            corridor_bottom: 940.0,
            // The calibration's values as it computed them: the left wall's tilt and friction
            // are shares of the right wall's (0.21 x 27.5 and 0.99 x 0.14).
            left_wall: WallParams {
                tilt_deg: 5.7749999999999995,
                pattern: LEFT_PATTERN.to_owned(),
                friction: 0.1386,
            },
            right_wall: WallParams {
                tilt_deg: 27.5,
                pattern: RIGHT_PATTERN.to_owned(),
                friction: 0.14,
            },
            box_radius: 25.0,
            box_grip: 0.15,
            robot_slot_offset: 17.0,
            box_slot_offset: 26.5,
            robot_start_y: 850.0,
            start_gap: 151.0,
            noise: true,
            refuse_blocked_slides: false,
            box_lift: DEFAULT_BOX_LIFT,
        }
    }
}

pub use crate::param::ParamError;

/// A wall's pattern (see [`WallParams::pattern`]) of `bricks` bricks with `turned` of them
/// turned, spread as evenly as whole bricks allow (brick k is turned when
/// `floor((k + 1) turned / bricks)` passes a whole number), turned counter-clockwise and
/// clockwise in turn, the first `+`. \[default\] the calibration's way of setting a wall's
/// density of rough bricks with one number; KSim's world editor places bricks by hand.
pub fn rough_pattern(turned: usize, bricks: usize) -> String {
    let turned = turned.min(bricks);
    let mut sign = '+';
    (0..bricks)
        .map(|k| {
            if (k + 1) * turned / bricks > k * turned / bricks {
                let c = sign;
                sign = if sign == '+' { '-' } else { '+' };
                c
            } else {
                '.'
            }
        })
        .collect()
}

impl WorldParams {
    /// Parse a world file's text. Unknown keys are refused.
    pub fn from_toml(text: &str) -> Result<Self, toml::de::Error> {
        toml::from_str(text)
    }

    /// The parameters as a world file.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("world parameters always serialise")
    }

    /// Check every parameter's own range. Whether the starting poses fit the walls is checked
    /// when the world is built, which needs the bitmap.
    pub fn validate(&self) -> Result<(), ParamError> {
        let finite = [
            ("corridor_left", self.corridor_left),
            ("corridor_right", self.corridor_right),
            ("corridor_top", self.corridor_top),
            ("corridor_bottom", self.corridor_bottom),
            ("box_radius", self.box_radius),
            ("box_grip", self.box_grip),
            ("robot_slot_offset", self.robot_slot_offset),
            ("box_slot_offset", self.box_slot_offset),
            ("robot_start_y", self.robot_start_y),
            ("start_gap", self.start_gap),
            ("left_wall.tilt_deg", self.left_wall.tilt_deg),
            ("left_wall.friction", self.left_wall.friction),
            ("right_wall.tilt_deg", self.right_wall.tilt_deg),
            ("right_wall.friction", self.right_wall.friction),
            ("box_lift", self.box_lift),
        ];
        for (key, v) in finite {
            if !v.is_finite() {
                return Err(ParamError::new(key, v, "must be a finite number"));
            }
        }
        // The walls are 20 mm thick; leave them room inside the 1000 mm world.
        let lo = BRICK_THICKNESS;
        let hi = super::bitmap::WORLD_SIZE - lo;
        for (key, v) in [
            ("corridor_left", self.corridor_left),
            ("corridor_right", self.corridor_right),
            ("corridor_top", self.corridor_top),
            ("corridor_bottom", self.corridor_bottom),
        ] {
            if !(lo..=hi).contains(&v) {
                return Err(ParamError::new(
                    key,
                    v,
                    format!("must lie between {lo} and {hi} mm, inside the world"),
                ));
            }
        }
        let min_width = 2.0 * super::ROBOT_RADIUS + 20.0;
        if self.corridor_right - self.corridor_left < min_width {
            return Err(ParamError::new(
                "corridor_right",
                self.corridor_right,
                format!("must be at least {min_width} mm right of corridor_left"),
            ));
        }
        if self.corridor_bottom - self.corridor_top < 4.0 * super::ROBOT_RADIUS {
            return Err(ParamError::new(
                "corridor_bottom",
                self.corridor_bottom,
                "leaves too short a corridor below corridor_top",
            ));
        }
        if !(self.box_radius > 2.0 && self.box_radius <= 100.0) {
            return Err(ParamError::new(
                "box_radius",
                self.box_radius,
                "must be more than 2 and at most 100 mm",
            ));
        }
        if !(0.0..=2.0).contains(&self.box_grip) {
            return Err(ParamError::new(
                "box_grip",
                self.box_grip,
                "must lie between 0 and 2",
            ));
        }
        for (key, v) in [
            ("robot_slot_offset", self.robot_slot_offset),
            ("box_slot_offset", self.box_slot_offset),
        ] {
            if v < 0.0 {
                return Err(ParamError::new(key, v, "must not be negative"));
            }
        }
        let steps = self.box_lift / BOX_LIFT_STEP;
        if !(0.0..=MAX_BOX_LIFT).contains(&self.box_lift) || steps.fract() != 0.0 {
            return Err(ParamError::new(
                "box_lift",
                self.box_lift,
                format!("must be a multiple of {BOX_LIFT_STEP} mm from 0 to {MAX_BOX_LIFT}"),
            ));
        }
        let touching = super::ROBOT_RADIUS + self.box_radius;
        if self.start_gap <= touching {
            return Err(ParamError::new(
                "start_gap",
                self.start_gap,
                format!("must exceed robot radius + box radius = {touching} mm"),
            ));
        }
        for (name, wall) in [
            ("left_wall", &self.left_wall),
            ("right_wall", &self.right_wall),
        ] {
            if !(0.0..=45.0).contains(&wall.tilt_deg) {
                return Err(ParamError::new(
                    format!("{name}.tilt_deg"),
                    wall.tilt_deg,
                    "must lie between 0 and 45 degrees",
                ));
            }
            if !(0.0..=1.0).contains(&wall.friction) {
                return Err(ParamError::new(
                    format!("{name}.friction"),
                    wall.friction,
                    "must lie between 0 and 1",
                ));
            }
            if wall.pattern.is_empty() || !wall.pattern.chars().all(|c| ".+-".contains(c)) {
                return Err(ParamError::new(
                    format!("{name}.pattern"),
                    format!("{:?}", wall.pattern),
                    "must be a non-empty string of '.', '+' and '-'",
                ));
            }
        }
        Ok(())
    }

    /// The number of bricks in each side wall, from the far end down (the last may jut past
    /// the near end, under its closing row).
    pub fn wall_bricks(&self) -> usize {
        ((self.corridor_bottom - self.corridor_top) / BRICK_LENGTH).ceil() as usize
    }

    /// These parameters with both walls straight: no turned bricks. For the mirror tests.
    pub fn with_smooth_walls(mut self) -> Self {
        self.left_wall.pattern = ".".to_owned();
        self.right_wall.pattern = ".".to_owned();
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_committed_world_file_is_the_default() {
        let text = include_str!("../../worlds/default.toml");
        assert_eq!(
            WorldParams::from_toml(text).unwrap(),
            WorldParams::default()
        );
    }

    #[test]
    fn rough_patterns_spread_their_turned_bricks_and_alternate_them() {
        assert_eq!(rough_pattern(0, 6), "......");
        assert_eq!(rough_pattern(3, 6), ".+.-.+");
        assert_eq!(rough_pattern(6, 6), "+-+-+-");
        assert_eq!(rough_pattern(9, 6), "+-+-+-");
        for turned in 0..=18 {
            let p = rough_pattern(turned, 18);
            assert_eq!(p.len(), 18);
            assert_eq!(p.chars().filter(|&c| c != '.').count(), turned, "{p}");
            let signs: String = p.chars().filter(|&c| c != '.').collect();
            assert!(!signs.contains("++") && !signs.contains("--"), "{p}");
        }
        assert_eq!(WorldParams::default().wall_bricks(), 18);
    }

    #[test]
    fn toml_round_trips() {
        let p = WorldParams::default();
        assert_eq!(WorldParams::from_toml(&p.to_toml()).unwrap(), p);
    }

    #[test]
    fn a_misspelled_key_is_refused() {
        let err = WorldParams::from_toml("box_raduis = 20.0\n").unwrap_err();
        assert!(err.to_string().contains("box_raduis"), "{err}");
        let err = WorldParams::from_toml("[left_wall]\nfriction = 0.1\nfricton = 2\n");
        assert!(err.is_err());
    }

    #[test]
    fn a_partial_file_keeps_the_other_defaults() {
        let p = WorldParams::from_toml("box_radius = 25.0\n").unwrap();
        assert_eq!(p.box_radius, 25.0);
        assert_eq!(p.box_slot_offset, WorldParams::default().box_slot_offset);
    }

    #[test]
    fn out_of_range_values_are_named() {
        let mut p = WorldParams::default();
        p.right_wall.friction = 1.5;
        let e = p.validate().unwrap_err();
        assert_eq!(e.key, "right_wall.friction");
        assert_eq!(
            e.to_string(),
            "right_wall.friction = 1.5: must lie between 0 and 1"
        );

        let p = WorldParams {
            box_radius: f64::NAN,
            ..WorldParams::default()
        };
        assert_eq!(p.validate().unwrap_err().key, "box_radius");

        let p = WorldParams {
            box_grip: 2.5,
            ..WorldParams::default()
        };
        assert_eq!(
            p.validate().unwrap_err().to_string(),
            "box_grip = 2.5: must lie between 0 and 2"
        );

        let mut p = WorldParams::default();
        p.left_wall.pattern = "..x".into();
        assert_eq!(p.validate().unwrap_err().key, "left_wall.pattern");

        let p = WorldParams {
            start_gap: 40.0,
            ..WorldParams::default()
        };
        assert_eq!(p.validate().unwrap_err().key, "start_gap");

        for lift in [-0.25, 0.3, 20.25, f64::INFINITY] {
            let p = WorldParams {
                box_lift: lift,
                ..WorldParams::default()
            };
            assert_eq!(p.validate().unwrap_err().key, "box_lift", "{lift}");
        }
        let p = WorldParams {
            box_lift: 5.5,
            ..WorldParams::default()
        };
        assert_eq!(p.validate(), Ok(()));
        // Written only when it is not the default, and read back either way.
        assert!(p.to_toml().contains("box_lift = 5.5"));
        assert!(!WorldParams::default().to_toml().contains("box_lift"));
        assert_eq!(WorldParams::from_toml(&p.to_toml()).unwrap(), p);

        assert_eq!(WorldParams::default().validate(), Ok(()));
    }
}
