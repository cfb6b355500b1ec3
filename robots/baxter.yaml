# Rethink Baxter's right arm from example-robot-data: 7 joints; the rest of the robot locked
# at 0, the gripper's left finger locked at 0.01 m (the right finger mimics it, at -0.01 m).
name: baxter
srdf: example-robot-data:baxter_description/srdf/baxter_manipulation.srdf
urdf: example-robot-data:baxter_description/urdf/baxter.urdf
joints: [right_s0, right_s1, right_e0, right_e1, right_w0, right_w1, right_w2]
locked: {r_gripper_l_finger_joint: 0.01}
end_effector: right_gripper
sensors: [position, orientation]
postures:
  home: [0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]
map:
  elements: 20000
  postures: 200000
  epochs: 2
  variance: [0.3, 0.05]
  order: 1
  batch: 4096
  neighbours: 32
  init: postures
  metric: pose
  fit: lstsq
  select_variance: true
  refine: 0.3
  seed: 0
