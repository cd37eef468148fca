//! Charts as SVG: fitness curves (the best fitness against births, one line per run, one
//! panel per protocol, side by side on the same scales); arms' medians and quartile bands on
//! one axis; and arms' final values as a strip plot.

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
/// Run and arm colours, cycled: Tableau's ten.
const COLOURS: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf",
    "#7f7f7f", "#bcbd22",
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

/// The scales of one or more panels side by side: round ticks over the data's range.
struct Scale {
    x_hi: f64,
    x_step: f64,
    y_lo: f64,
    y_hi: f64,
    y_step: f64,
}

impl Scale {
    /// Scales from 0 to `x_max` across and over `ys` (and `extra`) up; finite whatever the
    /// data (none at all, or not finite).
    fn new(x_max: f64, ys: impl Iterator<Item = f64>) -> Scale {
        let (mut y_min, mut y_max) = ys
            .filter(|y| y.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
                (lo.min(y), hi.max(y))
            });
        if !y_min.is_finite() || !y_max.is_finite() {
            (y_min, y_max) = (0.0, 1.0);
        }
        let y_step = tick_step((y_max - y_min).max(1.0), 6.0);
        let y_lo = (y_min / y_step).floor() * y_step;
        let y_hi = (y_max / y_step).ceil() * y_step;
        let y_hi = if y_hi > y_lo { y_hi } else { y_lo + y_step };
        let x_max = if x_max.is_finite() && x_max > 0.0 {
            x_max
        } else {
            1.0
        };
        let x_step = tick_step(x_max, 5.0);
        Scale {
            x_hi: (x_max / x_step).ceil() * x_step,
            x_step,
            y_lo,
            y_hi,
            y_step,
        }
    }

    fn sx(&self, x: f64) -> f64 {
        LEFT + x / self.x_hi * PANEL_W
    }

    fn sy(&self, y: f64) -> f64 {
        TOP + (self.y_hi - y) / (self.y_hi - self.y_lo) * PANEL_H
    }

    /// A panel's frame, title, horizontal grid and y ticks; x ticks labelled `x_label`, or
    /// none (`None`) where the x axis is not numeric.
    fn frame(&self, s: &mut String, name: &str, x_label: Option<&str>) {
        let _ = writeln!(
            s,
            r##"<rect x="{LEFT}" y="{TOP}" width="{PANEL_W}" height="{PANEL_H}" fill="none" stroke="#999"/><text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="15">{}</text>"##,
            LEFT + PANEL_W / 2.0,
            TOP - 8.0,
            escape(name)
        );
        let mut y = self.y_lo;
        while y <= self.y_hi + self.y_step / 2.0 {
            let _ = writeln!(
                s,
                r##"<line x1="{LEFT}" x2="{:.1}" y1="{:.1}" y2="{:.1}" stroke="#eee"/><text x="{:.1}" y="{:.1}" text-anchor="end">{y}</text>"##,
                LEFT + PANEL_W,
                self.sy(y),
                self.sy(y),
                LEFT - 6.0,
                self.sy(y) + 4.0
            );
            y += self.y_step;
        }
        let Some(label) = x_label else {
            return;
        };
        let mut x = 0.0;
        while x <= self.x_hi + self.x_step / 2.0 {
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{x}</text>"#,
                self.sx(x),
                TOP + PANEL_H + 18.0
            );
            x += self.x_step;
        }
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{label}</text>"#,
            LEFT + PANEL_W / 2.0,
            TOP + PANEL_H + 38.0
        );
    }

    /// A dashed horizontal line at `y`.
    fn level(&self, s: &mut String, y: f64) {
        let _ = writeln!(
            s,
            r##"<line x1="{LEFT}" x2="{:.1}" y1="{:.1}" y2="{:.1}" stroke="#444" stroke-dasharray="6 4"/>"##,
            LEFT + PANEL_W,
            self.sy(y),
            self.sy(y)
        );
    }
}

/// The SVG's opening, its white ground and its title, for `panels` panels.
fn open(title: &str, panels: usize, extra_width: f64) -> String {
    let n = panels.max(1) as f64;
    let width = n * (LEFT + PANEL_W + GAP) + GAP + extra_width;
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
    s
}

fn points(scale: &Scale, pts: &[(f64, f64)]) -> String {
    let pts: Vec<String> = pts
        .iter()
        .map(|&(x, y)| format!("{:.1},{:.1}", scale.sx(x), scale.sy(y)))
        .collect();
    pts.join(" ")
}

/// Draw the panels; `target`, if given, is drawn as a dashed horizontal line in each.
pub fn fitness_svg(title: &str, panels: &[Curves], target: Option<f64>) -> String {
    let all = || panels.iter().flat_map(|p| p.runs.iter().flatten());
    let x_max = all().map(|p| p.0).fold(1.0, f64::max);
    let scale = Scale::new(x_max, all().map(|p| p.1).chain(target));
    let mut s = open(title, panels.len(), 0.0);
    for (k, panel) in panels.iter().enumerate() {
        let ox = GAP + k as f64 * (LEFT + PANEL_W + GAP);
        let _ = writeln!(s, r#"<g transform="translate({ox:.1} 10)">"#);
        scale.frame(&mut s, &panel.name, Some("births"));
        if let Some(t) = target {
            scale.level(&mut s, t);
        }
        for (r, run) in panel.runs.iter().enumerate() {
            let _ = writeln!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="1.5"/>"#,
                points(&scale, run),
                COLOURS[r % COLOURS.len()]
            );
        }
        let _ = writeln!(s, "</g>");
    }
    s.push_str("</svg>\n");
    s
}

/// One arm's band: at each x, the median and the quartiles of its runs.
pub struct Band {
    pub name: String,
    /// (x, lower quartile, median, upper quartile), x increasing.
    pub points: Vec<(f64, f64, f64, f64)>,
}

/// All arms' bands on one panel: a line for the median, a shaded band between the
/// quartiles, a legend beside; `x_label` names the x axis.
pub fn band_svg(title: &str, x_label: &str, bands: &[Band]) -> String {
    let all = || bands.iter().flat_map(|b| b.points.iter());
    let x_max = all().map(|p| p.0).fold(1.0, f64::max);
    let scale = Scale::new(x_max, all().flat_map(|p| [p.1, p.3]));
    let mut s = open(title, 1, 200.0);
    let _ = writeln!(s, r#"<g transform="translate({GAP} 10)">"#);
    scale.frame(&mut s, "", Some(x_label));
    for (k, band) in bands.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let upper: Vec<(f64, f64)> = band.points.iter().map(|p| (p.0, p.3)).collect();
        let lower: Vec<(f64, f64)> = band.points.iter().rev().map(|p| (p.0, p.1)).collect();
        let median: Vec<(f64, f64)> = band.points.iter().map(|p| (p.0, p.2)).collect();
        let _ = writeln!(
            s,
            r#"<polygon points="{} {}" fill="{colour}" fill-opacity="0.15" stroke="none"/><polyline points="{}" fill="none" stroke="{colour}" stroke-width="2"/>"#,
            points(&scale, &upper),
            points(&scale, &lower),
            points(&scale, &median)
        );
        let ly = TOP + 10.0 + 20.0 * k as f64;
        let _ = writeln!(
            s,
            r#"<line x1="{:.1}" x2="{:.1}" y1="{ly:.1}" y2="{ly:.1}" stroke="{colour}" stroke-width="3"/><text x="{:.1}" y="{:.1}">{}</text>"#,
            LEFT + PANEL_W + 15.0,
            LEFT + PANEL_W + 35.0,
            LEFT + PANEL_W + 40.0,
            ly + 4.0,
            escape(&band.name)
        );
    }
    let _ = writeln!(s, "</g>");
    s.push_str("</svg>\n");
    s
}

/// Every arm's values as a column of dots (one per run) with a bar at the median: a strip
/// plot, the arms left to right.
pub fn strip_svg(title: &str, y_label: &str, arms: &[(String, Vec<f64>)]) -> String {
    let scale = Scale::new(1.0, arms.iter().flat_map(|a| a.1.iter().copied()));
    let mut s = open(title, 1, 0.0);
    let _ = writeln!(s, r#"<g transform="translate({GAP} 10)">"#);
    scale.frame(&mut s, y_label, None);
    let column = PANEL_W / arms.len().max(1) as f64;
    for (k, (name, values)) in arms.iter().enumerate() {
        let cx = LEFT + column * (k as f64 + 0.5);
        strip(
            &mut s,
            &scale,
            cx,
            column,
            values,
            COLOURS[k % COLOURS.len()],
        );
        let _ = writeln!(
            s,
            r#"<text x="{cx:.1}" y="{:.1}" text-anchor="end" transform="rotate(-30 {cx:.1} {:.1})">{}</text>"#,
            TOP + PANEL_H + 16.0,
            TOP + PANEL_H + 16.0,
            escape(name)
        );
    }
    let _ = writeln!(s, "</g>");
    s.push_str("</svg>\n");
    s
}

/// The share of a group's width its columns fill in a grouped strip plot, so that groups
/// stand apart.
const GROUP_FILL: f64 = 0.8;

/// A strip plot in groups: for each group (a position, say) a column of dots per series (an
/// arm), side by side in series order and coloured by series, with a bar at each column's
/// median and a legend of the series. `series[i].1[g]` are series i's values in group g.
pub fn grouped_strip_svg(
    title: &str,
    y_label: &str,
    groups: &[String],
    series: &[(String, Vec<Vec<f64>>)],
) -> String {
    let scale = Scale::new(
        1.0,
        series.iter().flat_map(|a| a.1.iter().flatten().copied()),
    );
    let mut s = open(title, 1, 160.0);
    let _ = writeln!(s, r#"<g transform="translate({GAP} 10)">"#);
    scale.frame(&mut s, y_label, None);
    let group = PANEL_W / groups.len().max(1) as f64;
    let column = GROUP_FILL * group / series.len().max(1) as f64;
    for (g, name) in groups.iter().enumerate() {
        let left = LEFT + group * (g as f64 + (1.0 - GROUP_FILL) / 2.0);
        for (i, (_, per_group)) in series.iter().enumerate() {
            let cx = left + column * (i as f64 + 0.5);
            let values = per_group.get(g).map_or(&[][..], Vec::as_slice);
            strip(
                &mut s,
                &scale,
                cx,
                column,
                values,
                COLOURS[i % COLOURS.len()],
            );
        }
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
            LEFT + group * (g as f64 + 0.5),
            TOP + PANEL_H + 18.0,
            escape(name)
        );
    }
    for (i, (name, _)) in series.iter().enumerate() {
        let y = TOP + 14.0 + 20.0 * i as f64;
        let _ = writeln!(
            s,
            r#"<circle cx="{:.1}" cy="{:.1}" r="5" fill="{}"/><text x="{:.1}" y="{:.1}">{}</text>"#,
            LEFT + PANEL_W + 24.0,
            y - 4.0,
            COLOURS[i % COLOURS.len()],
            LEFT + PANEL_W + 36.0,
            y,
            escape(name)
        );
    }
    let _ = writeln!(s, "</g>");
    s.push_str("</svg>\n");
    s
}

/// One column of a strip plot centred at `cx`, `width` wide: a dot per finite value, spread
/// a little across the column in their order to show each, and a bar at their median.
fn strip(s: &mut String, scale: &Scale, cx: f64, width: f64, values: &[f64], colour: &str) {
    for (i, &v) in values.iter().enumerate().filter(|(_, v)| v.is_finite()) {
        let jitter = ((i % 7) as f64 - 3.0) * width / 24.0;
        let _ = writeln!(
            s,
            r#"<circle cx="{:.1}" cy="{:.1}" r="3" fill="{colour}" fill-opacity="0.7"/>"#,
            cx + jitter,
            scale.sy(v)
        );
    }
    let mut sorted: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    sorted.sort_by(f64::total_cmp);
    if let Some(m) = quantile(&sorted, 0.5) {
        let _ = writeln!(
            s,
            r##"<line x1="{:.1}" x2="{:.1}" y1="{:.1}" y2="{:.1}" stroke="#222" stroke-width="2"/>"##,
            cx - width / 3.0,
            cx + width / 3.0,
            scale.sy(m),
            scale.sy(m)
        );
    }
}

/// The `q`-quantile of `sorted` values, interpolated linearly between order statistics
/// (type 7, as R and NumPy by default); `None` if there are none.
pub fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let h = (n - 1) as f64 * q;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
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

    #[test]
    fn bands_and_strips_draw_every_arm() {
        let bands = [
            Band {
                name: "a".into(),
                points: vec![(0.0, 1.0, 2.0, 3.0), (10.0, 4.0, 5.0, 6.0)],
            },
            Band {
                name: "b<c".into(),
                points: vec![(5.0, 1.0, 1.0, 1.0)],
            },
        ];
        let svg = band_svg("t", "episodes", &bands);
        assert_eq!(svg.matches("<polygon").count(), 2);
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert!(svg.contains(">a<") && svg.contains("b&lt;c") && svg.contains(">episodes<"));
        let arms = [
            ("x".to_owned(), vec![1.0, 2.0, 3.0]),
            ("y".to_owned(), vec![f64::NAN, 5.0]),
        ];
        let svg = strip_svg("t", "fitness", &arms);
        assert_eq!(svg.matches("<circle").count(), 4);
        assert_eq!(
            svg.matches("stroke-width=\"2\"").count(),
            2,
            "a median bar each"
        );
        let groups = ["0".to_owned(), "1".to_owned(), "2".to_owned()];
        let series = [
            ("a".to_owned(), vec![vec![1.0, 2.0], vec![3.0], vec![]]),
            ("b&b".to_owned(), vec![vec![4.0], vec![f64::INFINITY, 6.0]]),
        ];
        let grouped = grouped_strip_svg("t", "fitness", &groups, &series);
        // A dot a finite value and one in each legend entry; a bar a column with values.
        assert_eq!(grouped.matches("<circle").count(), 5 + 2);
        assert_eq!(grouped.matches("stroke-width=\"2\"").count(), 4);
        assert!(grouped.contains(">b&amp;b<") && grouped.contains(">2<"));
        for svg in [
            svg,
            grouped,
            band_svg("t", "e", &[]),
            strip_svg("t", "f", &[]),
            grouped_strip_svg("t", "f", &[], &[]),
        ] {
            assert!(!svg.contains("NaN") && !svg.contains("inf"), "{svg}");
        }
    }

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&v, 0.5), Some(2.5));
        assert_eq!(quantile(&v, 0.25), Some(1.75));
        assert_eq!(quantile(&v, 1.0), Some(4.0));
        assert_eq!(quantile(&[7.0], 0.75), Some(7.0));
        assert_eq!(quantile(&[], 0.5), None);
    }
}
