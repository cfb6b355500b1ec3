# UFactory xArm7 from example-robot-data: 7 joints, end-effector frame link_eef.
name: xarm7
urdf: example-robot-data:xarm_description/urdf/xarm7.urdf
joints: [joint1, joint2, joint3, joint4, joint5, joint6, joint7]
end_effector: link_eef
sensors: [position, orientation]
postures:
  home: [0.0, -0.5, 0.0, 0.8, 0.0, 1.3, 0.0]
limits:    # UFACTORY xArm user manual, technical specifications: maximum joint speed 180 deg/s;
           # no joint acceleration or jerk limit is published: the conservative defaults apply
  velocity: 3.1416
  source: "UFACTORY xArm user manual 8.1 (maximum joint speed 180 deg/s); acceleration, jerk: defaults"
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
