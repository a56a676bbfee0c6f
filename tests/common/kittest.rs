//! egui_kittest helpers shared by the panel tests.

use egui::accesskit::{Action, ActionData, ActionRequest, Role};
use egui_kittest::kittest::{NodeT, Queryable};
use egui_kittest::Harness;

/// Set a slider's value as a screen reader would (the AccessKit SetValue action), then run.
pub fn set_value<S>(h: &mut Harness<'static, S>, label: &str, value: f64) {
    let (target_node, target_tree) = h.get_by_role_and_label(Role::Slider, label).accesskit_node().locate();
    h.event(egui::Event::AccessKitActionRequest(ActionRequest {
        action: Action::SetValue,
        target_node,
        target_tree,
        data: Some(ActionData::NumericValue(value)),
    }));
    h.run();
}
