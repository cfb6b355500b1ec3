# navigation suite: panda, family 'bin', seed 4009 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 52 cm from the target; the straight joint motion to an IK goal collides (panda_hand - obstacles[5] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 494 mm; OMPL RRTConnect + IK goal: clear, 1.50 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.17491, 0.31185, 0.11179, -2.04419, 0.02103, 2.16164, 0.82222]
target: {position: [0.39, -0.3302, 0.2186]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.655, 0.7322, 0.04], position: [0.4756, -0.2565, 0.0507], rpy: [0.0, 0.0, -0.1515]}
  - {type: box, size: [0.3911, 0.4684, 0.0181], position: [0.4756, -0.2565, 0.0797], rpy: [0.0, 0.0, -0.1515]}
  - {type: box, size: [0.0181, 0.4684, 0.1886], position: [0.2912, -0.2284, 0.175], rpy: [0.0, 0.0, -0.1515]}
  - {type: box, size: [0.0181, 0.4684, 0.1886], position: [0.66, -0.2847, 0.175], rpy: [0.0, 0.0, -0.1515]}
  - {type: box, size: [0.355, 0.0181, 0.1886], position: [0.4416, -0.4791, 0.175], rpy: [0.0, 0.0, -0.1515]}
  - {type: box, size: [0.355, 0.0181, 0.1886], position: [0.5096, -0.034, 0.175], rpy: [0.0, 0.0, -0.1515]}
