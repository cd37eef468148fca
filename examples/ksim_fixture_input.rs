//! The inputs of the KSim fixtures (see `tools/ksim-fixtures/README.md`): a world's bitmap,
//! robot poses whose sensors KSim reads, and steps of motion whose collisions KSim resolves.
//! Everything here is islands' own code; KSim's answers come from its own `robot.c`.
//!
//! ```text
//! ksim_fixture_input WORLD.toml digest          the bitmap's digest, in hex
//! ksim_fixture_input WORLD.toml bitmap          500 lines of 500 '0'/'1' (line = y pixel)
//! ksim_fixture_input WORLD.toml poses N SEED    N lines "x y alpha"
//! ksim_fixture_input WORLD.toml steps N SEED    N lines "x y alpha left right"
//! ```
//!
//! Poses come in four equal classes: anywhere in the corridor clear of the walls, near a wall
//! (within the sensors' reach), touching or pressing into a wall (as KSim's wall slides
//! leave a robot), and on whole or half millimetres facing a multiple of pi/8 (where
//! truncations are most delicate). Steps follow random drives (commands held for 1 to 25
//! steps) moved by islands' own KSim rules; every step that starts near a wall is kept, one
//! in ten of the others.

use islands::khepera::robot::{collide, kinematics};
use islands::khepera::{Bitmap, Motors, PIXEL, Pose, World, WorldParams};
use islands::seed::{Rng, Seed};
use rand::RngExt;
use std::f64::consts::PI;
use std::io::{BufWriter, Write};

/// The distance from (x, y) to the nearest wall pixel's centre, mm, searched up to `limit`.
fn wall_distance(bitmap: &Bitmap, x: f64, y: f64, limit: f64) -> f64 {
    let reach = (limit / PIXEL).ceil() as i32 + 1;
    let (ci, cj) = ((x / PIXEL) as i32, (y / PIXEL) as i32);
    let mut best = limit;
    for j in cj - reach..=cj + reach {
        for i in ci - reach..=ci + reach {
            if bitmap.occupied(i, j) {
                let (px, py) = ((f64::from(i) + 0.5) * PIXEL, (f64::from(j) + 0.5) * PIXEL);
                best = best.min(islands::math::hypot(px - x, py - y));
            }
        }
    }
    best
}

/// A point in the corridor's box, mm (the corridor of the fixture worlds, with a margin).
fn anywhere(rng: &mut Rng) -> (f64, f64) {
    (
        rng.random_range(380.0..620.0),
        rng.random_range(60.0..940.0),
    )
}

fn poses(world: &World, n: usize, rng: &mut Rng, out: &mut impl Write) -> std::io::Result<()> {
    let b = world.bitmap();
    // (nearest wall pixel at least, at most) in mm, and whether the pose is on the grid.
    let classes = [
        (28.0, 1000.0, false),
        (28.0, 90.0, false),
        (17.0, 32.0, false),
        (28.0, 90.0, true),
    ];
    for (c, &(near, far, grid)) in classes.iter().enumerate() {
        let count = n / classes.len() + usize::from(c < n % classes.len());
        let mut made = 0;
        while made < count {
            let (mut x, mut y) = anywhere(rng);
            let mut alpha = rng.random_range(-PI..PI);
            if grid {
                (x, y) = ((x * 2.0).round() / 2.0, (y * 2.0).round() / 2.0);
                alpha = f64::from(rng.random_range(-7..=8)) * PI / 8.0;
            }
            let d = wall_distance(b, x, y, far);
            if d < near || d >= far {
                continue;
            }
            writeln!(out, "{x:?} {y:?} {alpha:?}")?;
            made += 1;
        }
    }
    Ok(())
}

fn steps(world: &World, n: usize, rng: &mut Rng, out: &mut impl Write) -> std::io::Result<()> {
    let b = world.bitmap();
    let mut made = 0;
    while made < n {
        let (x, y) = anywhere(rng);
        if wall_distance(b, x, y, 31.0) < 31.0 {
            continue;
        }
        let mut pose = Pose {
            x,
            y,
            alpha: rng.random_range(-PI..PI),
        };
        let (mut hold, mut m) = (0, Motors::new(0, 0));
        for _ in 0..100 {
            if hold == 0 {
                hold = rng.random_range(1..=25);
                m = if rng.random_bool(0.5) {
                    Motors::new(rng.random_range(-10..=10), rng.random_range(-10..=10))
                } else {
                    Motors::new(rng.random_range(3..=10), rng.random_range(3..=10))
                };
            }
            hold -= 1;
            let near = wall_distance(b, pose.x, pose.y, 40.0) < 40.0;
            if made < n && (near || rng.random_range(0..10) == 0) {
                writeln!(
                    out,
                    "{:?} {:?} {:?} {} {}",
                    pose.x, pose.y, pose.alpha, m.left, m.right
                )?;
                made += 1;
            }
            pose = collide(b, pose, kinematics(pose, m, None), false);
        }
    }
    Ok(())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage =
        "usage: ksim_fixture_input WORLD.toml (digest | bitmap | poses N SEED | steps N SEED)";
    if args.len() < 3 {
        eprintln!("{usage}");
        std::process::exit(2);
    }
    let text = std::fs::read_to_string(&args[1]).unwrap_or_else(|e| {
        eprintln!("{}: {e}", args[1]);
        std::process::exit(2)
    });
    let world = WorldParams::from_toml(&text)
        .map_err(|e| e.to_string())
        .and_then(|p| World::new(&p).map_err(|e| e.to_string()))
        .unwrap_or_else(|e| {
            eprintln!("{}: {e}", args[1]);
            std::process::exit(2)
        });
    let count_and_seed = || -> (usize, Rng) {
        match (
            args.get(3).map(|s| s.parse()),
            args.get(4).map(|s| s.parse()),
        ) {
            (Some(Ok(n)), Some(Ok(seed))) => (n, Seed::new(seed).rng()),
            _ => {
                eprintln!("{usage}");
                std::process::exit(2)
            }
        }
    };
    let mut out = BufWriter::new(std::io::stdout().lock());
    let b = world.bitmap();
    let written = match args[2].as_str() {
        "digest" => writeln!(out, "{:016x}", b.digest()),
        "bitmap" => (0..500).try_for_each(|j| {
            let row: String = (0..500)
                .map(|i| if b.occupied(i, j) { '1' } else { '0' })
                .collect();
            writeln!(out, "{row}")
        }),
        "poses" => {
            let (n, mut rng) = count_and_seed();
            poses(&world, n, &mut rng, &mut out)
        }
        "steps" => {
            let (n, mut rng) = count_and_seed();
            steps(&world, n, &mut rng, &mut out)
        }
        _ => {
            eprintln!("{usage}");
            std::process::exit(2)
        }
    };
    if let Err(e) = written.and_then(|()| out.flush()) {
        eprintln!("stdout: {e}");
        std::process::exit(2);
    }
}
