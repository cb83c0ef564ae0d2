//! The replay as one self-contained HTML page (assets/viewer.html): the replay's JSON inside it, a
//! canvas, and the viewer's script; no network, no external file. It opens from the file system.

use super::Replay;

const TEMPLATE: &str = include_str!("../../assets/viewer.html");
const SLOT: &str = "/*REPLAY_JSON*/";
/// Where the page's per-robot table takes [`crate::behaviour::NEAR_GOAL`] from.
const NEAR_GOAL_SLOT: &str = "/*NEAR_GOAL*/";

impl Replay {
    /// The viewer page with this replay in it.
    pub fn to_html(&self) -> String {
        // inside <script> only "</" could end the element early; "<\/" is the same JSON string
        let data = self.to_json().replace("</", "<\\/");
        // the constant first: the replay's JSON could hold the other slot's text
        let near = format!("{:?}", crate::behaviour::NEAR_GOAL);
        TEMPLATE.replacen(NEAR_GOAL_SLOT, &near, 1).replacen(SLOT, &data, 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_template_has_one_slot_and_no_outside_reference() {
        assert_eq!(TEMPLATE.matches(SLOT).count(), 1);
        assert_eq!(TEMPLATE.matches(NEAR_GOAL_SLOT).count(), 1);
        for outside in ["http:", "https:", "src=", "href=", "@import", "url("] {
            assert!(!TEMPLATE.contains(outside), "the viewer must not load {outside}");
        }
    }
}
