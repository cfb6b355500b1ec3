# navigation suite: panda, family 'pillars', seed 1002 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 77 cm from the target; the straight joint motion to an IK goal collides (panda_link5 - obstacles[0] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 523 mm; OMPL RRTConnect + IK goal: clear, 4.79 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.41619, 0.18023, 0.26597, -2.02736, 0.19113, 2.01991, 0.7062]
target: {position: [0.3346, -0.4011, 0.4165]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: cylinder, radius: 0.0321, length: 0.9696, position: [0.3709, -0.0093, 0.4348], rpy: [0.0, 0.0, -0.1192]}
  - {type: cylinder, radius: 0.0454, length: 0.9696, position: [0.3584, -0.1488, 0.4348], rpy: [0.0, 0.0, -0.1192]}
  - {type: cylinder, radius: 0.0313, length: 0.9696, position: [0.3676, -0.1772, 0.4348], rpy: [0.0, 0.0, -0.1192]}
