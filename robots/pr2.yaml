# Willow Garage PR2's right arm from example-robot-data: 7 joints (forearm and wrist roll
# continuous), torso, head, left arm and grippers locked at 0.
name: pr2
urdf: example-robot-data:pr2_description/urdf/pr2.urdf
srdf: example-robot-data:pr2_description/srdf/pr2.srdf
joints: [r_shoulder_pan_joint, r_shoulder_lift_joint, r_upper_arm_roll_joint,
         r_elbow_flex_joint, r_forearm_roll_joint, r_wrist_flex_joint, r_wrist_roll_joint]
end_effector: r_gripper_tool_frame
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
