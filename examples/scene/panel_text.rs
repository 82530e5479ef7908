//! Panel text the font can draw: every scene's labels are checked (a missing
//! glyph is drawn as nothing), and CI looks for the error in the logs.

use bevy::prelude::error;
use bevy_egui::egui;

/// Checks that the panel's font can draw every character of `s`: a missing
/// glyph is drawn as nothing (the macron of "h̄" was), so it is logged as an
/// error, which CI looks for in the scenes' logs.
pub fn check_drawable(ui: &egui::Ui, s: &str) {
    let font = egui::TextStyle::Body.resolve(ui.style());
    let ctx = ui.ctx();
    if !ctx.fonts_mut(|f| f.has_glyphs(&font, s)) {
        let missing: String = s
            .chars()
            .filter(|&c| !ctx.fonts_mut(|f| f.has_glyph(&font, c)))
            .collect();
        // Once per text, not every frame.
        static SEEN: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());
        let mut seen = SEEN.lock().unwrap_or_else(|e| e.into_inner());
        if !seen.iter().any(|t| t == s) {
            seen.push(s.to_string());
            error!("panel text {s:?} has characters the font cannot draw: {missing:?}");
        }
    }
}

/// A label in the panel, its text checked by [`check_drawable`].
pub fn label(ui: &mut egui::Ui, text: impl Into<egui::RichText>) {
    let text: egui::RichText = text.into();
    check_drawable(ui, text.text());
    ui.label(text);
}
