//! Reports: Table 1 from the records (Markdown, CSV), and figures (SVG) drawn from traces
//! and fitness histories.

pub mod chart;
pub mod figure;
pub mod figures;
pub mod table;

/// Text made safe inside SVG (XML) markup.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
