# navigation suite: panda, family 'pillars', seed 1003 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 78 cm from the target; the straight joint motion to an IK goal collides (panda_link5 - obstacles[0] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 493 mm; OMPL RRTConnect + IK goal: clear, 2.65 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.23312, 0.03103, 0.16395, -1.90053, 0.15249, 1.83567, 0.88665]
target: {position: [0.3526, -0.5332, 0.4669]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: cylinder, radius: 0.0466, length: 0.9434, position: [0.4039, -0.2512, 0.4217], rpy: [0.0, 0.0, -0.3122]}
  - {type: cylinder, radius: 0.0384, length: 0.9434, position: [0.3875, -0.3742, 0.4217], rpy: [0.0, 0.0, -0.3122]}
