# The Panda of the MotionBenchMaker problems (benchmarks/bench_mbm.py): robots/panda.yaml with
# the fingers locked open at 0.065 m, as in every MBM start state and grasp goal (beyond the URDF's
# 0.04 m limit: locked values are not limited), and the pairs the MBM scenes' allowed collision
# matrix allows, so its scenes load (docs/moveit.md).
name: panda
urdf: example-robot-data:panda_description/urdf/panda.urdf
srdf: example-robot-data:panda_description/srdf/panda.srdf
joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4,
         panda_joint5, panda_joint6, panda_joint7]
locked: {panda_finger_joint1: 0.065, panda_finger_joint2: 0.065}
end_effector: panda_hand
sensors: [position, orientation]
disable_collisions:   # allowed by the MBM scenes' collision matrix, checked by the SRDF
  - [panda_link2, panda_link6]
postures:
  ready: [0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398]
limits:    # Franka's published joint limits (FCI documentation, "Robot and interface specifications")
  velocity: [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]          # rad/s (as the URDF)
  acceleration: [15, 7.5, 10, 12.5, 15, 20, 20]                     # rad/s^2
  jerk: [7500, 3750, 5000, 6250, 7500, 10000, 10000]                # rad/s^3
  source: "Franka FCI documentation, robot and interface specifications (joint space limits)"
map:
  elements: 20000
  postures: 200000
  epochs: 2
  rate: [0.3, 0.05]
  variance: [0.3, 0.05]
  order: 1
  batch: 4096
  neighbours: 32
  init: postures
  metric: pose          # eq. 1's norm weighted by how much each joint moves the hand
  fit: lstsq            # sensory values fitted by least squares on fresh postures
  select_variance: true # sigma^2 chosen on held-out postures, stored in the map file
  refine: 0.3           # 30 % of the elements placed where the error is largest
  seed: 0
