# navigation suite: ur5, family 'window', seed 5000 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 39 cm from the target; the straight joint motion to an IK goal collides (wrist_3_link - obstacles[3] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 200 mm; OMPL RRTConnect + IK goal: clear, 3.65 s
robot: ../../../robots/ur5.yaml
map: ../../../maps/ur5.npz
start: [-0.46424, -2.0015, 1.51718, -1.51567, -1.83967, 0.01435]
target: {position: [0.4951, -0.2475, 0.3527]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.0245, 0.4578, 0.9614], position: [0.2554, -0.5458, 0.3023], rpy: [0.0, 0.0, -0.4447]}
  - {type: box, size: [0.0245, 0.4563, 0.9614], position: [0.5851, 0.1462, 0.3023], rpy: [0.0, 0.0, -0.4447]}
  - {type: box, size: [0.0245, 0.3094, 0.3874], position: [0.4204, -0.1995, 0.0153], rpy: [0.0, 0.0, -0.4447]}
  - {type: box, size: [0.0245, 0.3094, 0.3138], position: [0.4204, -0.1995, 0.6261], rpy: [0.0, 0.0, -0.4447]}
