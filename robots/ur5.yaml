# Universal Robots UR5 from example-robot-data: 6 joints, tool flange frame.
name: ur5
urdf: example-robot-data:ur_description/urdf/ur5_robot.urdf
joints: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint,
         wrist_1_joint, wrist_2_joint, wrist_3_joint]
end_effector: tool0
sensors: [position, orientation]
range:                      # a working box (the URDF allows +-2 pi on every joint)
  shoulder_pan_joint: [-3.1416, 3.1416]
  shoulder_lift_joint: [-3.1416, 0.0]
  elbow_joint: [-2.8, 2.8]
  wrist_1_joint: [-3.1416, 3.1416]
  wrist_2_joint: [-3.1416, 3.1416]
  wrist_3_joint: [-3.1416, 3.1416]
postures:
  home: [0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0]
limits:    # UR5 datasheet: 180 deg/s on every joint (the URDF's 3.15-3.2 rad/s); UR publishes
           # no joint acceleration or jerk limits: the toolkit's conservative defaults apply
  velocity: 3.1416
  source: "UR5 technical specifications (joint speed 180 deg/s); acceleration, jerk: defaults"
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
