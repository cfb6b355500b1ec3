# Universal Robots UR10 from example-robot-data: 6 joints, tool flange frame.
name: ur10
urdf: example-robot-data:ur_description/urdf/ur10_robot.urdf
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
limits:    # UR10 datasheet: base and shoulder 120 deg/s, elbow and wrists 180 deg/s (the URDF says
           # 2.16-3.2 rad/s); no published joint acceleration or jerk: the conservative defaults
  velocity: [2.0944, 2.0944, 3.1416, 3.1416, 3.1416, 3.1416]
  source: "UR10 technical specifications (joint speeds); acceleration, jerk: defaults"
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
