# navigation suite: panda, family 'overhang', seed 2003 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 46 cm from the target; the straight joint motion to an IK goal collides (panda_leftfinger - obstacles[0] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_leftfinger - obstacles[0] (box)); OMPL RRTConnect + IK goal: clear, 4.67 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.20264, -0.18523, -0.20567, -1.72765, -0.08348, 2.04672, 0.91176]
target: {position: [0.6399, -0.0714, 0.2997]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3173, 0.6062, 0.0214], position: [0.6703, -0.0347, 0.4595], rpy: [0.0, 0.0, -0.2054]}
  - {type: cylinder, radius: 0.025, length: 0.5488, position: [0.7406, -0.3283, 0.1744], rpy: [0.0, 0.0, -0.2054]}
  - {type: cylinder, radius: 0.025, length: 0.5488, position: [0.852, 0.2064, 0.1744], rpy: [0.0, 0.0, -0.2054]}
