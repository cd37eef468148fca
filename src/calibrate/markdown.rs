//! A search's record as Markdown, [`markdown`]: its search, plan and objective, every candidate
//! in one table, best first, and the best candidate against the aims.
//!
//! Made from the record alone; a record of a search this build does not know is shown as one
//! of the current search.

use super::aims::{
    AIM_B_FACTOR, AIM_B_HARD, AIM_B_SHAPE, AIM_B_WITHIN, AIM_CENTRE_MARGIN, AIM_FIVE_AMONG,
    AIM_OVERALL_GAP, AIM_RANK_CORRELATION, AIM_WITHIN_TWO_SD, Aims,
};
use super::method::Method;
use super::objective::{B_FLOOR, PAPER_RUNS, SD_FLOOR};
use super::record::{Calibration, Candidate};

/// "1st", "2nd", "3rd", "4th".
fn ordinal(n: usize) -> String {
    let suffix = match n {
        1 => "st",
        2 => "nd",
        3 => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}

/// The search as a Markdown table, best first, and its best candidate against the aims.
pub fn markdown(c: &Calibration) -> String {
    let method = c.method().unwrap_or(Method::CURRENT);
    let space = method.space();
    let objective = match method {
        Method::ColumnA => {
            format!("mean over positions of ((A - paper A) / max(paper B, {SD_FLOOR}))^2")
        }
        Method::ColumnsAB => format!(
            "mean over positions of ((A - paper A) / max(paper B, {SD_FLOOR}))^2, plus the mean \
             over positions of ((ln max(B, {B_FLOOR}) - ln paper B) / s)^2 with s^2 = \
             1/(2 ({PAPER_RUNS} - 1)) + 1/(2 ({} - 1)), the sampling variance of the log of \
             an sd of the paper's {PAPER_RUNS} runs and of ours",
            c.plan.runs
        ),
    };
    let mut s = format!(
        "# Calibration\n\n{}; {} runs per candidate, {} generations of {}, seed {}. \
         Objective: {objective}.\n\n",
        c.method, c.plan.runs, c.plan.generations, c.population, c.plan.seed
    );
    s.push_str("| candidate | generation | ");
    for d in space {
        s.push_str(&format!("{} | ", d.key));
    }
    s.push_str(
        "objective | overall | within 2 sd | rank corr. | A4 - max(A0, A8) | 5's place | aims met \
         | column A, positions 0-8 | column B, positions 0-8 |\n|",
    );
    s.push_str(&"---|".repeat(space.len() + 11));
    s.push('\n');
    let mut order: Vec<&Candidate> = c.candidates.iter().collect();
    order.sort_by(|a, b| a.objective.total_cmp(&b.objective));
    let list = |v: &[f64]| {
        let v: Vec<String> = v.iter().map(|v| format!("{v:.0}")).collect();
        if v.is_empty() {
            "–".to_owned()
        } else {
            v.join(", ")
        }
    };
    for k in order {
        s.push_str(&format!("| {} | {} | ", k.index, k.generation));
        for v in &k.point {
            s.push_str(&format!("{v:.2} | "));
        }
        let aims = Aims::of(k);
        s.push_str(&format!(
            "{:.2} | {:.1} | {} | {} | {:.0} | {} | {} | {} | {} |\n",
            k.objective,
            k.overall,
            k.within_two_sd,
            k.rank_correlation
                .map_or_else(|| "–".to_owned(), |r| format!("{r:.2}")),
            aims.centre_margin,
            aims.five_place,
            aims.met().iter().filter(|&&m| m).count(),
            list(&k.column_a),
            list(&k.column_b),
        ));
    }
    if let Some(best) = c.best() {
        let aims = Aims::of(best);
        let [
            within,
            overall,
            rank,
            centre,
            five,
            b_within,
            b_hard,
            b_shape,
        ] = aims.met().map(|m| if m { "met" } else { "missed" });
        s.push_str(&format!(
            "\n## The best candidate ({}) against the aims\n\n\
             - at least {AIM_WITHIN_TWO_SD} of 9 positions within two of the paper's sds: {} ({within});\n\
             - the overall mean within {AIM_OVERALL_GAP} of 313.5: {:+.1} ({overall});\n\
             - rank correlation at least {AIM_RANK_CORRELATION}: {} ({rank});\n\
             - A4 above both A0 and A8 by at least {AIM_CENTRE_MARGIN}: by {:.1} ({centre});\n\
             - position 5 among the {AIM_FIVE_AMONG} hardest: it is the {} hardest ({five}).\n",
            best.index,
            aims.within_two_sd,
            aims.overall_gap,
            aims.rank_correlation
                .map_or_else(|| "–".to_owned(), |r| format!("{r:.2}")),
            aims.centre_margin,
            ordinal(aims.five_place),
        ));
        if let Some((within_b, hard, shape)) = aims.b {
            s.push_str(&format!(
                "- at least {AIM_B_WITHIN} of 9 positions' B within a factor of {AIM_B_FACTOR} of the paper's: {within_b} ({b_within});\n\
                 - B on positions 3, 5 and 6 each at least {AIM_B_HARD}: the least is {hard:.1} ({b_hard});\n\
                 - the mean of B3, B5 and B6 at least {AIM_B_SHAPE} times that of B0, B4 and B8: {shape:.2} times ({b_shape}).\n"
            ));
        }
    }
    s
}
