//! Fitness curves as SVG: the best fitness against births, one line per run, one panel per
//! protocol, side by side on the same scales.

use super::escape;
use std::fmt::Write;

/// One protocol's runs: each a sequence of (births, best fitness) points.
pub struct Curves {
    pub name: String,
    pub runs: Vec<Vec<(f64, f64)>>,
}

/// Panel size, in SVG user units.
const PANEL_W: f64 = 420.0;
const PANEL_H: f64 = 300.0;
/// Room for the axes' labels.
const LEFT: f64 = 60.0;
const BOTTOM: f64 = 45.0;
const TOP: f64 = 40.0;
const GAP: f64 = 30.0;
/// Run colours, cycled.
const COLOURS: [&str; 8] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf",
];

/// A "nice" step for about `n` ticks over `span`: 1, 2 or 5 times a power of ten.
fn tick_step(span: f64, n: f64) -> f64 {
    let raw = (span / n).max(f64::MIN_POSITIVE);
    let power = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * power)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * power)
}

/// Draw the panels; `target`, if given, is drawn as a dashed horizontal line in each.
pub fn fitness_svg(title: &str, panels: &[Curves], target: Option<f64>) -> String {
    let points = || panels.iter().flat_map(|p| p.runs.iter().flatten());
    let x_max = points().map(|p| p.0).fold(1.0, f64::max);
    let (mut y_min, mut y_max) = points()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.1), hi.max(p.1))
        });
    if let Some(t) = target {
        y_min = y_min.min(t);
        y_max = y_max.max(t);
    }
    if !y_min.is_finite() || !y_max.is_finite() {
        (y_min, y_max) = (0.0, 1.0);
    }
    let y_step = tick_step((y_max - y_min).max(1.0), 6.0);
    let (y_lo, y_hi) = (
        (y_min / y_step).floor() * y_step,
        (y_max / y_step).ceil() * y_step,
    );
    let y_hi = if y_hi > y_lo { y_hi } else { y_lo + y_step };
    let x_step = tick_step(x_max, 5.0);
    let x_hi = (x_max / x_step).ceil() * x_step;
    let sx = |x: f64| LEFT + x / x_hi * PANEL_W;
    let sy = |y: f64| TOP + (y_hi - y) / (y_hi - y_lo) * PANEL_H;

    let n = panels.len().max(1) as f64;
    let width = n * (LEFT + PANEL_W + GAP) + GAP;
    let height = TOP + PANEL_H + BOTTOM + 30.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif" font-size="13">"#
    );
    let _ = writeln!(
        s,
        r#"<rect width="100%" height="100%" fill="white"/><text x="{GAP}" y="22" font-size="17">{}</text>"#,
        escape(title)
    );
    for (k, panel) in panels.iter().enumerate() {
        let ox = GAP + k as f64 * (LEFT + PANEL_W + GAP);
        let _ = writeln!(s, r#"<g transform="translate({ox:.1} 10)">"#);
        let _ = writeln!(
            s,
            r##"<rect x="{LEFT}" y="{TOP}" width="{PANEL_W}" height="{PANEL_H}" fill="none" stroke="#999"/><text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="15">{}</text>"##,
            LEFT + PANEL_W / 2.0,
            TOP - 8.0,
            escape(&panel.name)
        );
        let mut y = y_lo;
        while y <= y_hi + y_step / 2.0 {
            let _ = writeln!(
                s,
                r##"<line x1="{LEFT}" x2="{:.1}" y1="{:.1}" y2="{:.1}" stroke="#eee"/><text x="{:.1}" y="{:.1}" text-anchor="end">{y}</text>"##,
                LEFT + PANEL_W,
                sy(y),
                sy(y),
                LEFT - 6.0,
                sy(y) + 4.0
            );
            y += y_step;
        }
        let mut x = 0.0;
        while x <= x_hi + x_step / 2.0 {
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{x}</text>"#,
                sx(x),
                TOP + PANEL_H + 18.0
            );
            x += x_step;
        }
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">births</text>"#,
            LEFT + PANEL_W / 2.0,
            TOP + PANEL_H + 38.0
        );
        if let Some(t) = target {
            let _ = writeln!(
                s,
                r##"<line x1="{LEFT}" x2="{:.1}" y1="{:.1}" y2="{:.1}" stroke="#444" stroke-dasharray="6 4"/>"##,
                LEFT + PANEL_W,
                sy(t),
                sy(t)
            );
        }
        for (r, run) in panel.runs.iter().enumerate() {
            let pts: Vec<String> = run
                .iter()
                .map(|&(x, y)| format!("{:.1},{:.1}", sx(x), sy(y)))
                .collect();
            let _ = writeln!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="1.5"/>"#,
                pts.join(" "),
                COLOURS[r % COLOURS.len()]
            );
        }
        let _ = writeln!(s, "</g>");
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_numbers() {
        assert_eq!(tick_step(4410.0, 5.0), 1000.0);
        assert_eq!(tick_step(400.0, 6.0), 100.0);
        assert_eq!(tick_step(30.0, 6.0), 5.0);
        assert_eq!(tick_step(1.0, 5.0), 0.2);
    }

    #[test]
    fn a_chart_has_a_line_per_run_and_a_panel_per_protocol() {
        let panels = [
            Curves {
                name: "standard".into(),
                runs: vec![
                    vec![(0.0, 10.0), (100.0, 200.0)],
                    vec![(0.0, 5.0), (50.0, 330.0)],
                ],
            },
            Curves {
                name: "islands & co".into(),
                runs: vec![vec![(0.0, 50.0), (2000.0, 310.0)]],
            },
        ];
        let svg = fitness_svg("t", &panels, Some(325.0));
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
        assert_eq!(svg.matches("<polyline").count(), 3);
        assert!(svg.contains(">standard<") && svg.contains("islands &amp; co"));
        assert_eq!(svg.matches("stroke-dasharray").count(), 2);
        // No NaN or infinity leaks into coordinates, even with no data at all.
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        let empty = fitness_svg("t", &[], None);
        assert!(!empty.contains("NaN") && !empty.contains("inf"));
    }
}
