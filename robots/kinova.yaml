# Kinova Jaco 2 (j2s6s200) from example-robot-data: 6 joints, joints 1, 4 and 6 continuous
# (the whole circle, [-pi, pi], by default), fingers fixed in the URDF. Collada meshes.
name: kinova
urdf: example-robot-data:kinova_description/robots/kinova.urdf
srdf: example-robot-data:kinova_description/srdf/kinova.srdf
joints: [j2s6s200_joint_1, j2s6s200_joint_2, j2s6s200_joint_3, j2s6s200_joint_4,
         j2s6s200_joint_5, j2s6s200_joint_6]
end_effector: j2s6s200_end_effector
sensors: [position, orientation]
postures:
  home: [0.0, 2.9, 1.3, -2.07, 1.4, 0.0]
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
