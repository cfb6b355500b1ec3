# Franka Emika Panda from example-robot-data: 7 arm joints, fingers locked, hand frame.
name: panda
urdf: example-robot-data:panda_description/urdf/panda.urdf
srdf: example-robot-data:panda_description/srdf/panda.srdf
joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4,
         panda_joint5, panda_joint6, panda_joint7]
locked: {panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}
end_effector: panda_hand
sensors: [position, orientation]
postures:
  ready: [0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398]
map:
  elements: 20000
  postures: 200000
  epochs: 2
  rate: [0.3, 0.05]
  variance: [0.3, 0.05]
  order: 1
  batch: 2048
  neighbours: 32
  init: postures
  seed: 0
