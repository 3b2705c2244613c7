//! `veer reproduce` writes every figure of the article it redraws and a summary of the scenarios.
mod support;

#[test]
fn reproduce_writes_figures_and_summary() {
    let out = std::env::temp_dir().join(format!("veer-reproduce-{}", std::process::id()));
    let scenarios = format!("{}/scenarios", env!("CARGO_MANIFEST_DIR"));
    let status = support::veer_command()
        .args(["reproduce", "--out"])
        .arg(&out)
        .args(["--scenarios", &scenarios])
        .status()
        .unwrap();
    assert!(status.success());
    for fig in [
        "fig03-kalman-positions",
        "fig04-kalman-error",
        "fig05-ukf-estimate",
        "fig06-ukf-error",
        "fig08-small-static",
        "fig09-small-static-convergence",
        "fig10-large-static",
        "fig10b-large-static-convergence",
        "fig11-uniform-moving",
        "fig11b-uniform-moving-convergence",
        "fig12-accelerating",
        "fig12b-accelerating-convergence",
        "fig13-geo-mast-and-survey-drone",
        "fig14-geo-qgc-mission-with-adsb-traffic",
        "fig15-uniform-moving-closed-loop",
        "fig16-accelerating-closed-loop",
    ] {
        let svg = std::fs::read_to_string(out.join(format!("{fig}.svg"))).unwrap();
        // Every figure's main series (prediction, estimate, error, planned path, best
        // cost) is drawn in red.
        assert!(
            svg.starts_with("<svg") && svg.contains("stroke=\"#FF0000\""),
            "{fig} has no data series"
        );
    }
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    // Two presets per article scenario and the two geographic ones, every one replanned.
    assert_eq!(summary.matches("| Replanned |").count(), 10, "{summary}");
    assert!(
        summary.contains("| airliner, paraglider-area |"),
        "{summary}"
    );
    assert!(summary.contains("~200") && summary.contains("~600"));
    // Both closed loops arrive without touching the truth.
    assert_eq!(summary.matches("| true | false |").count(), 2, "{summary}");
    std::fs::remove_dir_all(&out).ok();
}
