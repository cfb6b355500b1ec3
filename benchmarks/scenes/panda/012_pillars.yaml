# navigation suite: panda, family 'pillars', seed 1006 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 69 cm from the target; the straight joint motion to an IK goal collides (panda_link5 - obstacles[0] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 432 mm; OMPL RRTConnect + IK goal: clear, 4.79 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.25589, -0.03406, -0.53779, -1.9543, -0.26086, 1.86277, 0.68678]
target: {position: [0.4878, 0.2599, 0.3505]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: cylinder, radius: 0.0449, length: 1.0544, position: [0.4008, -0.0502, 0.4772], rpy: [0.0, 0.0, -0.1631]}
  - {type: cylinder, radius: 0.0472, length: 1.0544, position: [0.4418, -0.0249, 0.4772], rpy: [0.0, 0.0, -0.1631]}
  - {type: cylinder, radius: 0.0285, length: 1.0544, position: [0.4615, 0.0333, 0.4772], rpy: [0.0, 0.0, -0.1631]}
