# Aldebaran Romeo's right arm from example-robot-data: 7 joints; legs, trunk, head, left arm
# and fingers locked at 0. Collada meshes.
name: romeo
urdf: example-robot-data:romeo_description/urdf/romeo.urdf
srdf: example-robot-data:romeo_description/srdf/romeo.srdf
joints: [RShoulderPitch, RShoulderYaw, RElbowRoll, RElbowYaw, RWristRoll, RWristYaw,
         RWristPitch]
end_effector: RHand
sensors: [position, orientation]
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
