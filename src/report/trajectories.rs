//! The corridor and trajectories of robot and box, drawn as SVG in the layout of the paper's
//! Figure 3: one panel per starting position, three to a row.

use super::escape;
use crate::khepera::{
    Controller, Outcome, Pose, ROBOT_RADIUS, StartPosition, Trace, World, traced_trial,
};
use crate::seed::Seed;
use std::fmt::Write;

/// One panel: a starting position and what a controller did from it.
pub struct Panel {
    pub position: StartPosition,
    pub outcome: Outcome,
    pub trace: Trace,
}

impl Panel {
    /// One traced trial of `controller` from each of `positions`, position k with seed
    /// `seed.child(k)`.
    pub fn traced<C: Controller + ?Sized>(
        world: &World,
        controller: &mut C,
        positions: impl IntoIterator<Item = StartPosition>,
        seed: Seed,
    ) -> Vec<Panel> {
        positions
            .into_iter()
            .map(|position| {
                let (outcome, trace) =
                    traced_trial(world, controller, position, trial_seed(seed, position));
                Panel {
                    position,
                    outcome,
                    trace,
                }
            })
            .collect()
    }
}

/// The seed of the trial drawn from `position`: `seed`'s child of the position's number.
pub(super) fn trial_seed(seed: Seed, position: StartPosition) -> Seed {
    seed.child(position.index() as u64)
}

/// A colour of the drawings: written `#rrggbb` in SVG, painted by the frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Colour(pub u8, pub u8, pub u8);

impl std::fmt::Display for Colour {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// The robot and its path. \[default\]
pub(super) const ROBOT_COLOUR: Colour = Colour(0x1f, 0x5f, 0xbf);
/// The box and its path. \[default\]
pub(super) const BOX_COLOUR: Colour = Colour(0xd2, 0x69, 0x1e);
/// The bricks. \[default\]
pub(super) const WALL_COLOUR: Colour = Colour(0x77, 0x77, 0x77);
/// The floor around the corridor. \[default\]
pub(super) const FLOOR_COLOUR: Colour = Colour(0xfa, 0xfa, 0xfa);
/// The width of a path, mm. \[default\]
pub(super) const PATH_WIDTH: f64 = 2.5;
/// The width of the robot's and the box's outlines and of the robot's heading, mm.
/// \[default\]
pub(super) const OUTLINE_WIDTH: f64 = 3.0;

/// Margin around the corridor inside a panel, mm.
const MARGIN: f64 = 40.0;
/// Room above a panel for its label, mm.
const LABEL: f64 = 50.0;
/// Gap between panels, mm.
const GAP: f64 = 30.0;
/// Panels to a row, as in the paper's Figure 3.
const COLUMNS: usize = 3;
/// Width of the whole drawing, in SVG user units of the viewer (pixels).
const WIDTH_PX: f64 = 720.0;

/// The region a panel shows: the corridor and a margin around it, as (left, top, width,
/// height), mm.
pub(super) fn region(world: &World) -> (f64, f64, f64, f64) {
    let p = world.params();
    (
        p.corridor_left - MARGIN,
        p.corridor_top - MARGIN,
        p.corridor_right - p.corridor_left + 2.0 * MARGIN,
        p.corridor_bottom - p.corridor_top + 2.0 * MARGIN,
    )
}

/// Where the line of a robot's heading meets its rim, mm.
pub(super) fn heading_tip(robot: Pose) -> (f64, f64) {
    (
        robot.x + ROBOT_RADIUS * robot.alpha.cos(),
        robot.y - ROBOT_RADIUS * robot.alpha.sin(),
    )
}

/// Draw the panels under a title. The drawing uses KSim's frame (y downwards) directly, so
/// the box is pushed up the page as in the paper.
pub fn trajectories_svg(world: &World, title: &str, panels: &[Panel]) -> String {
    let (x0, y0, w, h) = region(world);
    let rows = panels.len().div_ceil(COLUMNS).max(1);
    let cols = panels.len().clamp(1, COLUMNS);
    let total_w = cols as f64 * (w + GAP) + GAP;
    let total_h = LABEL + rows as f64 * (h + LABEL + GAP) + GAP;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" width="{:.0}" height="{:.0}" viewBox="0 0 {total_w:.1} {total_h:.1}" font-family="sans-serif">"#,
        WIDTH_PX,
        WIDTH_PX * total_h / total_w
    );
    let _ = writeln!(
        s,
        r#"<rect width="100%" height="100%" fill="white"/><text x="{GAP}" y="{:.1}" font-size="32">{}</text>"#,
        LABEL * 0.7,
        escape(title)
    );
    let _ = writeln!(
        s,
        r#"<defs><clipPath id="panel"><rect x="{x0}" y="{y0}" width="{w}" height="{h}"/></clipPath><g id="walls" fill="{WALL_COLOUR}" stroke="none">"#
    );
    for b in world.bricks() {
        let pts: Vec<String> = b
            .corners()
            .iter()
            .map(|(x, y)| format!("{x:.2},{y:.2}"))
            .collect();
        let _ = writeln!(s, r#"<polygon points="{}"/>"#, pts.join(" "));
    }
    let _ = writeln!(s, "</g></defs>");
    let r = world.box_radius();
    for (n, panel) in panels.iter().enumerate() {
        let (col, row) = (n % COLUMNS, n / COLUMNS);
        let (ox, oy) = (
            GAP + col as f64 * (w + GAP),
            LABEL + GAP + row as f64 * (h + LABEL + GAP),
        );
        let _ = writeln!(
            s,
            r#"<g transform="translate({ox:.1} {oy:.1})"><text x="0" y="{:.1}" font-size="30">position {} <tspan font-size="24">F = {:.1}</tspan></text>"#,
            LABEL * 0.6,
            panel.position,
            panel.outcome.fitness
        );
        let _ = writeln!(
            s,
            r##"<g transform="translate({:.1} {:.1})" clip-path="url(#panel)"><rect x="{x0}" y="{y0}" width="{w}" height="{h}" fill="{FLOOR_COLOUR}" stroke="#ccc"/><use href="#walls" xlink:href="#walls"/>"##,
            -x0,
            LABEL - y0
        );
        let t = &panel.trace;
        let robot: Vec<(f64, f64)> = t.robot.iter().map(|p| (p.x, p.y)).collect();
        polyline(&mut s, &robot, ROBOT_COLOUR);
        polyline(&mut s, &t.boxes, BOX_COLOUR);
        if let (Some(&first), Some(&last)) = (t.robot.first(), t.robot.last()) {
            robot_circle(&mut s, first, true);
            robot_circle(&mut s, last, false);
        }
        if let (Some(first), Some(last)) = (t.boxes.first(), t.boxes.last()) {
            box_circle(&mut s, *first, r, true);
            box_circle(&mut s, *last, r, false);
        }
        let _ = writeln!(s, "</g></g>");
    }
    s.push_str("</svg>\n");
    s
}

fn polyline(s: &mut String, pts: &[(f64, f64)], colour: Colour) {
    let pts: Vec<String> = pts.iter().map(|(x, y)| format!("{x:.1},{y:.1}")).collect();
    let _ = writeln!(
        s,
        r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="{PATH_WIDTH}"/>"#,
        pts.join(" ")
    );
}

fn robot_circle(s: &mut String, robot: Pose, start: bool) {
    let dash = if start {
        r#" stroke-dasharray="6 4""#
    } else {
        ""
    };
    let (x, y) = (robot.x, robot.y);
    let (hx, hy) = heading_tip(robot);
    let _ = writeln!(
        s,
        r#"<circle cx="{x:.1}" cy="{y:.1}" r="{ROBOT_RADIUS}" fill="none" stroke="{ROBOT_COLOUR}" stroke-width="{OUTLINE_WIDTH}"{dash}/><line x1="{x:.1}" y1="{y:.1}" x2="{hx:.1}" y2="{hy:.1}" stroke="{ROBOT_COLOUR}" stroke-width="{OUTLINE_WIDTH}"/>"#
    );
}

fn box_circle(s: &mut String, (x, y): (f64, f64), r: f64, start: bool) {
    let dash = if start {
        r#" stroke-dasharray="5 3""#
    } else {
        ""
    };
    let _ = writeln!(
        s,
        r#"<circle cx="{x:.1}" cy="{y:.1}" r="{r}" fill="none" stroke="{BOX_COLOUR}" stroke-width="{OUTLINE_WIDTH}"{dash}/>"#
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::khepera::{Constant, Motors, WorldParams};

    #[test]
    fn a_drawing_has_a_panel_per_position_with_its_paths() {
        let w = World::new(&WorldParams::default()).unwrap();
        let positions = [0, 4, 8].map(|k| StartPosition::new(k).unwrap());
        let mut c = Constant(Motors::new(10, 10));
        let panels = Panel::traced(&w, &mut c, positions, Seed::new(1));
        let svg = trajectories_svg(&w, "a < b & c", &panels);
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
        assert!(svg.contains("a &lt; b &amp; c"));
        for k in [0, 4, 8] {
            assert!(svg.contains(&format!("position {k} ")), "panel {k}");
        }
        assert_eq!(svg.matches("<polyline").count(), 6);
        assert_eq!(svg.matches("<circle").count(), 12);
        assert_eq!(svg.matches("<polygon").count(), w.bricks().len());
    }
}
