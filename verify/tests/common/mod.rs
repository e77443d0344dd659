//! Helpers shared by the integration tests of `fxt-verify`.

/// The paper robot's default scenario with `sets` (as `--model paper_robot --set …`).
pub fn paper_scenario(sets: &[String]) -> (fxt_verify::scenario::Scenario, String) {
    let r = fxt_verify::request::ScenarioRequest {
        model: Some("paper_robot".into()),
        patch: fxt_verify::request::ScenarioPatch {
            sets: sets.to_vec(),
            ..Default::default()
        },
        ..Default::default()
    }
    .resolve()
    .unwrap();
    (r.scenario, r.label)
}
