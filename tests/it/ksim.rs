//! islands against the Khepera Simulator 2.0's own code: fixtures answered by KSim's
//! `robot.c` (made with `tools/ksim-fixtures`), every reading and every pose reproduced
//! exactly, in a rough and a smooth world.

use islands::khepera::robot::{collide, kinematics};
use islands::khepera::sensors::{Disc, read};
use islands::khepera::{Motors, Pose, World, WorldParams};
use std::path::PathBuf;

/// A box no sensor can see (KSim has none): radius 0 covers no pixel centre.
const NO_BOX: Disc = Disc {
    x: -1.0e6,
    y: -1.0e6,
    r: 0.0,
};

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/ksim")
}

fn world(name: &str) -> World {
    let path = dir().join(format!("{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap();
    World::new(&WorldParams::from_toml(&text).unwrap()).unwrap()
}

/// A fixture's data lines, split into fields, after checking that it was made on this
/// world's bitmap.
fn fixture(kind: &str, name: &str, world: &World) -> Vec<Vec<String>> {
    let path = dir().join(format!("{kind}-{name}.txt"));
    let text = std::fs::read_to_string(&path).unwrap();
    let digest = format!("digest {:016x})", world.bitmap().digest());
    assert!(
        text.lines().next().unwrap().contains(&digest),
        "{}: made on another bitmap than {name}.toml's ({digest}): regenerate the \
         fixtures with tools/ksim-fixtures/regenerate.sh",
        path.display()
    );
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split_whitespace().map(str::to_owned).collect())
        .collect()
}

fn pose(fields: &[String]) -> Pose {
    let f = |k: usize| fields[k].parse::<f64>().unwrap();
    Pose {
        x: f(0),
        y: f(1),
        alpha: f(2),
    }
}

#[test]
fn every_sensor_reading_is_ksims() {
    for name in ["rough", "smooth"] {
        let w = world(name);
        let lines = fixture("sensors", name, &w);
        assert!(lines.len() >= 1000, "{name}: {} poses", lines.len());
        let (mut seen, mut differ) = (0, Vec::new());
        for fields in &lines {
            let p = pose(fields);
            let want: Vec<u16> = fields[3..11].iter().map(|v| v.parse().unwrap()).collect();
            let got = read(w.bitmap(), &NO_BOX, p, None);
            seen += want.iter().filter(|&&v| v > 0).count();
            if got[..] != want[..] {
                differ.push(format!("{p:?}: islands {got:?}, KSim {want:?}"));
            }
        }
        assert!(
            differ.is_empty(),
            "{name}: {} of {} poses differ, e.g. {}",
            differ.len(),
            lines.len(),
            differ[0]
        );
        // The poses must make the sensors work: most of them see a wall.
        assert!(
            seen * 4 > lines.len() * 8,
            "{name}: only {seen} readings see a wall"
        );
    }
}

#[test]
fn every_step_of_motion_and_collision_is_ksims() {
    for name in ["rough", "smooth"] {
        let w = world(name);
        let lines = fixture("steps", name, &w);
        assert!(lines.len() >= 1000, "{name}: {} steps", lines.len());
        let (mut collisions, mut differ) = (0, Vec::new());
        for fields in &lines {
            let old = pose(fields);
            let m = Motors::new(fields[3].parse().unwrap(), fields[4].parse().unwrap());
            let want = pose(&fields[5..8]);
            let free = kinematics(old, m, None);
            let got = collide(w.bitmap(), old, free, false);
            collisions += usize::from(free != want);
            let bits = |p: Pose| [p.x.to_bits(), p.y.to_bits(), p.alpha.to_bits()];
            if bits(got) != bits(want) {
                differ.push(format!("{old:?} {m:?}: islands {got:?}, KSim {want:?}"));
            }
        }
        assert!(
            differ.is_empty(),
            "{name}: {} of {} steps differ, e.g. {}",
            differ.len(),
            lines.len(),
            differ[0]
        );
        // The steps must exercise the collision rule, not only free motion.
        assert!(
            collisions * 5 > lines.len(),
            "{name}: only {collisions} of {} steps collide",
            lines.len()
        );
    }
}
