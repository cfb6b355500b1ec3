# navigation suite: ur5, family 'overhang', seed 2002 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 41 cm from the target; the straight joint motion to an IK goal collides (wrist_3_link - obstacles[0] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 212 mm; OMPL RRTConnect + IK goal: clear, 3.24 s
robot: ../../../robots/ur5.yaml
map: ../../../maps/ur5.npz
start: [-0.02026, -1.23492, 1.28081, -1.68262, -1.51777, -0.1103]
target: {position: [0.5263, 0.2753, 0.0376]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.2782, 0.7504, 0.0188], position: [0.5465, 0.2562, 0.2171], rpy: [0.0, 0.0, 0.3888]}
  - {type: cylinder, radius: 0.0219, length: 0.3862, position: [0.7833, -0.024, 0.0146], rpy: [0.0, 0.0, 0.3888]}
  - {type: cylinder, radius: 0.0219, length: 0.3862, position: [0.5187, 0.6219, 0.0146], rpy: [0.0, 0.0, 0.3888]}
