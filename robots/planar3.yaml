# A 3-dof planar arm with unit links (the paper's Figure 4 experiments, 900 elements).
name: planar3
urdf: urdf/planar3.urdf
joints: [joint1, joint2, joint3]
end_effector: hand
sensors: [position]
range:                       # radians
  joint1: [-0.5235988, 2.0943951]
  joint2: [0.1745329, 2.6179939]
  joint3: [0.1745329, 2.6179939]
postures:
  home: [0.0, 1.0471976, 1.0471976]
map:
  elements: 900
  postures: 20000
  epochs: 10
  rate: [0.3, 0.05]
  variance: [0.2, 0.004]
  order: 1
  batch: 20           # mini-batched eq. 2 (same accuracy, ~4x faster; see tests)
  seed: 0
