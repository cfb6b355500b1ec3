# SO-101 (LeRobot) from example-robot-data: 5 arm joints, the jaw locked, gripper frame.
name: so101
urdf: example-robot-data:so_arm_description/urdf/so101.urdf
joints: [shoulder_pan, shoulder_lift, elbow_flex, wrist_flex, wrist_roll]
locked: {gripper: 0.0}
end_effector: gripper_frame_link
sensors: [position]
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
