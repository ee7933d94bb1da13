description: >
  The paper's three conditions (experiments/paper/fig4, fig5, fig6) as one sweep, for the golden
  metrics: fig4 and fig5 differ from fig6 only in the estimator and the controller, so each is a
  variant of fig6 (same model, schedule, noise and seed; the physics of the three files).
  tests/golden/paper_metrics.json holds their metrics; scripts/update-golden regenerates it.
base: ../../experiments/paper/fig6_control_augmentation.yaml
variants:
  condition:
    fig4_no_control: {estimator.type: none, controller.type: hold_posture}
    fig5_control_no_augmentation: {estimator.type: none, controller.com_zmp.augmentation: false}
    fig6_control_augmentation: {}
