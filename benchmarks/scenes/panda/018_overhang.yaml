# navigation suite: panda, family 'overhang', seed 2000 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 38 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[0] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 348 mm; OMPL RRTConnect + IK goal: clear, 9.32 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.00649, -0.16992, -0.2119, -1.92742, -0.20355, 1.92675, 0.86874]
target: {position: [0.6175, -0.1432, 0.2112]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.4002, 0.7141, 0.0227], position: [0.6273, -0.2303, 0.3549], rpy: [0.0, 0.0, 0.0751]}
  - {type: cylinder, radius: 0.025, length: 0.4435, position: [0.8215, -0.5437, 0.1218], rpy: [0.0, 0.0, 0.0751]}
  - {type: cylinder, radius: 0.025, length: 0.4435, position: [0.7724, 0.1086, 0.1218], rpy: [0.0, 0.0, 0.0751]}
