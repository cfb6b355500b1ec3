# navigation suite: xarm7, family 'bin', seed 4000 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 42 cm from the target; the straight joint motion to an IK goal collides (link6 - obstacles[4] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (link6 - obstacles[4] (box)); OMPL RRTConnect + IK goal: clear, 2.99 s
robot: ../../../robots/xarm7.yaml
map: ../../../maps/xarm7.npz
start: [-0.52343, 0.84311, -0.49133, 1.69059, 0.03364, 0.67541, -0.05057]
target: {position: [0.5599, -0.1303, 0.1109]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.6048, 0.5726, 0.035], position: [0.5086, -0.1201, -0.0209], rpy: [0.0, 0.0, -0.0454]}
  - {type: box, size: [0.3606, 0.3285, 0.0093], position: [0.5086, -0.1201, 0.0013], rpy: [0.0, 0.0, -0.0454]}
  - {type: box, size: [0.0093, 0.3285, 0.2128], position: [0.3331, -0.1121, 0.1118], rpy: [0.0, 0.0, -0.0454]}
  - {type: box, size: [0.0093, 0.3285, 0.2128], position: [0.684, -0.1281, 0.1118], rpy: [0.0, 0.0, -0.0454]}
  - {type: box, size: [0.342, 0.0093, 0.2128], position: [0.5013, -0.2795, 0.1118], rpy: [0.0, 0.0, -0.0454]}
  - {type: box, size: [0.342, 0.0093, 0.2128], position: [0.5158, 0.0393, 0.1118], rpy: [0.0, 0.0, -0.0454]}
