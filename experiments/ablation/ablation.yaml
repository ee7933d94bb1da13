description: >
  The ablation study (docs/ablation.md): estimator x resolver x controller x payload mass x
  scenario, three seeds. Every arm of one seed sees the same sensor noise (each sensor draws from
  its own named random stream). 522 runs of 10 s simulated: a cluster job (docs/sweeps.md);
  ablation_quick.yaml is the subset that docs/ablation.md shows.
  Of them, the DCM baseline's rows (docs/dcm.md) are 90.
base: standing.yaml
time_limit: 1800
grid:
  estimator.type: [none, static_wrench, ceres_inertial, oracle]
  controller.com_zmp.resolver: [mecom, whole_body]
  plant.simbody_humanoid.payloads[0].mass: [0.5, 1.0, 2.0, 3.0, 4.0, 6.0]
variants:
  controller:
    augmented: {controller.type: com_zmp, controller.com_zmp.augmentation: true}
    # The feed-forward variant: augmentation, and a fifth of each change of the estimate taken
    # back at once within ZMP budgets (an extension beyond the paper: docs/mecom.md).
    augmented_feedforward: {controller.type: com_zmp, controller.com_zmp.augmentation: true, controller.com_zmp.augmentation_feedforward: 0.2}
    no_augmentation: {controller.type: com_zmp, controller.com_zmp.augmentation: false}
    # The "previous approach" of the paper: the measured ZMP deviation slowly shifts the CoM reference.
    reference_shift: {controller.type: com_zmp, controller.com_zmp.augmentation: false, controller.com_zmp.reference: shift}
    # The force-based alternative: the measured hand wrench shifts the CoM reference so that its
    # moment about the ZMP reference balances (hrpsys' AutoBalancer with hand forces).
    wrench_offset: {controller.type: com_zmp, controller.com_zmp.augmentation: false, controller.com_zmp.reference: wrench_offset}
    hold_posture: {controller.type: hold_posture}
    # --- DCM baseline (docs/dcm.md): the LIPM/DCM stabiliser through the same MECoM resolver,
    # with and without augmentation, next to com_zmp's two rows above. ---
    dcm_augmented: {controller.type: dcm_stabilizer, controller.dcm_stabilizer.augmentation: true}
    dcm_no_augmentation: {controller.type: dcm_stabilizer, controller.dcm_stabilizer.augmentation: false}
    # --- end of the DCM baseline ---
  scenario:
    standing: {}
    # The basket arm swings (shoulder and elbow) from t = 1 s on, through the load and the unload.
    # Only hold_posture can script an arm: com_zmp holds its arms' joints or their hands in space.
    moving_arm:
      controller.hold_posture.sinusoids:
        - {joint: r_shoulder_pitch, amplitude: 0.15, frequency: 0.4, start: 1.0}
        - {joint: r_elbow, amplitude: 0.15, frequency: 0.3, start: 1.0}
seeds: 3
exclude:
  # Without augmentation the estimate changes nothing: one estimator (none) stands for all.
  - {controller: [no_augmentation, reference_shift, wrench_offset, hold_posture], estimator.type: [static_wrench, ceres_inertial, oracle]}
  # hold_posture has no resolver.
  - {controller: hold_posture, controller.com_zmp.resolver: whole_body}
  - {controller: [augmented, augmented_feedforward, no_augmentation, reference_shift, wrench_offset], scenario: moving_arm}
  # --- DCM baseline: MECoM only (the resolver axis sets com_zmp's key); one estimator without
  # augmentation; the DCM stabiliser, like com_zmp, cannot script the arm. 90 runs. ---
  - {controller: [dcm_augmented, dcm_no_augmentation], controller.com_zmp.resolver: whole_body}
  - {controller: dcm_no_augmentation, estimator.type: [static_wrench, ceres_inertial, oracle]}
  - {controller: [dcm_augmented, dcm_no_augmentation], scenario: moving_arm}
  # --- end of the DCM baseline ---
