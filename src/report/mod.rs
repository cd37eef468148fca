//! Reports: figures (SVG) drawn from traces and fitness histories.

pub mod chart;
pub mod figure;

/// Text made safe inside SVG (XML) markup.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
