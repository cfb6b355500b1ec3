# PAL TALOS's left arm (example-robot-data's talos_left_arm.urdf): 6 joints, gripper locked.
name: talos_arm
urdf: example-robot-data:talos_data/robots/talos_left_arm.urdf
joints: [arm_left_2_joint, arm_left_3_joint, arm_left_4_joint, arm_left_5_joint,
         arm_left_6_joint, arm_left_7_joint]
locked: {gripper_left_joint: 0.0}
end_effector: wrist_left_ft_tool_link
sensors: [position, orientation]
disable_collisions: [[arm_left_5_link, arm_left_7_link]]  # touching at every posture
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
