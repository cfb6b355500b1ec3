# PAL TIAGo's arm from example-robot-data: 7 arm joints; torso, head, wheels (continuous)
# and the hand locked at 0. Collada meshes. No SRDF: the three pairs below touch at every
# posture (found in 300 random postures; the start-posture check names such pairs).
name: tiago
urdf: example-robot-data:tiago_description/robots/tiago.urdf
joints: [arm_1_joint, arm_2_joint, arm_3_joint, arm_4_joint, arm_5_joint, arm_6_joint,
         arm_7_joint]
end_effector: arm_tool_link
sensors: [position, orientation]
disable_collisions: [[torso_fixed_column_link, arm_1_link], [arm_6_link, arm_tool_link],
                     [arm_6_link, wrist_ft_link]]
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
