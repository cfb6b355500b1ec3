# navigation suite: panda, family 'overhang', seed 2004 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 39 cm from the target; the straight joint motion to an IK goal collides (panda_link5 - obstacles[0] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_leftfinger - obstacles[0] (box)); OMPL RRTConnect + IK goal: clear, 2.56 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.11228, -0.03216, 0.47172, -1.74396, 0.21755, 2.17398, 0.79484]
target: {position: [0.5179, 0.2413, 0.2393]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3876, 0.5743, 0.0205], position: [0.5462, 0.2365, 0.377], rpy: [0.0, 0.0, 0.1402]}
  - {type: cylinder, radius: 0.025, length: 0.4668, position: [0.7444, 0.0048, 0.1334], rpy: [0.0, 0.0, 0.1402]}
  - {type: cylinder, radius: 0.025, length: 0.4668, position: [0.6725, 0.514, 0.1334], rpy: [0.0, 0.0, 0.1402]}
