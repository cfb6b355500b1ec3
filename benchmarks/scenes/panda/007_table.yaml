# navigation suite: panda, family 'table', seed 12 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 49 cm from the target; the straight joint motion to an IK goal collides (panda_link5 - obstacles[7] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 192 mm; OMPL RRTConnect + IK goal: clear, 2.12 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.4677, 0.46263, -0.77635, -2.02595, -0.28739, 2.19974, 0.6757]
target: {position: [0.5916, -0.2697, 0.2343]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.4269, 0.7875, 0.03], position: [0.5936, -0.1511, 0.0634], rpy: [0.0, 0.0, -0.2492]}
  - {type: box, size: [0.04, 0.04, 0.3484], position: [0.3261, -0.4583, -0.1258], rpy: [0.0, 0.0, -0.2492]}
  - {type: box, size: [0.04, 0.04, 0.3484], position: [0.5055, 0.2467, -0.1258], rpy: [0.0, 0.0, -0.2492]}
  - {type: box, size: [0.04, 0.04, 0.3484], position: [0.6817, -0.5488, -0.1258], rpy: [0.0, 0.0, -0.2492]}
  - {type: box, size: [0.04, 0.04, 0.3484], position: [0.8611, 0.1562, -0.1258], rpy: [0.0, 0.0, -0.2492]}
  - {type: cylinder, radius: 0.0465, length: 0.1862, position: [0.5587, -0.3989, 0.1715], rpy: [0.0, 0.0, -0.2492]}
  - {type: box, size: [0.0975, 0.0553, 0.2142], position: [0.618, -0.1582, 0.1855], rpy: [0.0, 0.0, 0.0073]}
  - {type: box, size: [0.1156, 0.0954, 0.232], position: [0.4413, -0.3745, 0.1944], rpy: [0.0, 0.0, 0.1224]}
