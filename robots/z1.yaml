# Unitree Z1 from example-robot-data: 6 arm joints, gripper locked, gripper stator frame.
name: z1
urdf: example-robot-data:z1_description/urdf/z1.urdf
joints: [joint1, joint2, joint3, joint4, joint5, joint6]
locked: {jointGripper: 0.0}
end_effector: gripperStator
sensors: [position, orientation]
postures:
  home: [0.0, 1.0, -1.0, 0.0, 0.0, 0.0]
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
