# The double pendulum from example-robot-data. Its URDF gives both joints lower = upper = 0;
# position_limits replaces them.
name: double_pendulum
urdf: example-robot-data:double_pendulum_description/urdf/double_pendulum.urdf
joints: [joint1, joint2]
end_effector: link2
position_limits: {joint1: [-3.1416, 3.1416], joint2: [-2.8, 2.8]}
sensors: [position]
map:
  elements: 400
  postures: 8000
  epochs: 4
  order: 1
  fit: lstsq
  seed: 0
