# The paper's 2-dof planar arm (section 3): unit links, rotation about z.
# Map settings are the paper's: M=200, 4000 postures x 10 presentations,
# eta 0.3 -> 0.05, sigma^2 0.2 -> 0.004 rad^2, over its "restricted area".
name: planar2
urdf: urdf/planar2.urdf
joints: [joint1, joint2]
end_effector: hand
sensors: [position]
range:                       # radians: q1 in [-30, 120] deg, q2 in [10, 150] deg
  joint1: [-0.5235988, 2.0943951]
  joint2: [0.1745329, 2.6179939]
postures:
  home: [0.0, 1.5707963]
map:
  elements: 200
  postures: 4000
  epochs: 10
  rate: [0.3, 0.05]
  variance: [0.2, 0.004]
  seed: 0
