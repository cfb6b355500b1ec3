# navigation suite: panda, family 'overhang', seed 2002 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 42 cm from the target; the straight joint motion to an IK goal collides (panda_rightfinger - obstacles[0] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_leftfinger - obstacles[0] (box)); OMPL RRTConnect + IK goal: clear, 3.34 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.125, 0.38284, 0.02486, -1.47095, 0.0843, 2.18674, 0.66272]
target: {position: [0.581, 0.3063, 0.1472]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3183, 0.8586, 0.0215], position: [0.6041, 0.2844, 0.2926], rpy: [0.0, 0.0, 0.3888]}
  - {type: cylinder, radius: 0.025, length: 0.3819, position: [0.875, -0.0361, 0.0909], rpy: [0.0, 0.0, 0.3888]}
  - {type: cylinder, radius: 0.025, length: 0.3819, position: [0.5723, 0.7029, 0.0909], rpy: [0.0, 0.0, 0.3888]}
