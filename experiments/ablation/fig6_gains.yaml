description: >
  How the gains of eq. 5 and the feed-forward of estimate changes (the feed-forward variant, an
  extension beyond the paper) trade the ZMP's peak while a load goes in against the recovery and
  against an object dropped in at once: the paper's Fig. 6 on both models, with its 0.5 s transfers
  and with the 2 kg object put in and taken out at once (docs/mecom.md, "Choosing the gains").
  JVRC-1 is read from the shared models folder next to the repository, as in the tests. 24 runs of
  32 s simulated.
base: ../paper/fig6_control_augmentation.yaml
time_limit: 1800
variants:
  model:
    mahru: {}
    jvrc1: {plant.simbody_humanoid.model: ../../../shared/models/jvrc1/jvrc1.urdf, controller.com_zmp.support_leg: right_leg}
  load:
    transfer: {}
    at_once: {"plant.simbody_humanoid.payloads[3].duration": 0.0, "plant.simbody_humanoid.payloads[4].duration": 0.0}
  gains:
    # K_G = 2, K_z = 1, 30 % fed forward, braking as hard as speeding up (the earlier defaults).
    kg2_kz1_symmetric:
      controller.com_zmp: {k_com: 2.0, k_zmp: 1.0, augmentation_feedforward: 0.3, feedforward_braking_budget: 0.005}
    kg2_kz1:
      controller.com_zmp: {k_com: 2.0, k_zmp: 1.0, augmentation_feedforward: 0.3}
    kg1.2_kz0.4:
      controller.com_zmp: {k_com: 1.2, k_zmp: 0.4, augmentation_feedforward: 0.2}
    # The paper experiments' gains with 40 % and with 20 % fed forward (the feed-forward variant).
    kg1_kz0.3_ff0.4:
      controller.com_zmp: {augmentation_feedforward: 0.4}
    kg1_kz0.3_ff0.2:
      controller.com_zmp: {augmentation_feedforward: 0.2}
    # The paper's method alone, as the paper experiments run it (and the defaults): no feed-forward.
    kg1_kz0.3: {}
seeds: [1]
