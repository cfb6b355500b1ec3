# navigation suite: panda, family 'table', seed 7 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 37 cm from the target; the straight joint motion to an IK goal collides (panda_leftfinger - obstacles[0] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 124 mm; OMPL RRTConnect + IK goal: clear, 5.87 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.49695, 0.38036, 0.46554, -1.99042, 0.17456, 2.18614, 0.74378]
target: {position: [0.5103, 0.1613, 0.3182]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.4338, 0.775, 0.03], position: [0.6009, 0.0756, 0.1514], rpy: [0.0, 0.0, 0.1251]}
  - {type: box, size: [0.04, 0.04, 0.4364], position: [0.4601, -0.3025, -0.0818], rpy: [0.0, 0.0, 0.1251]}
  - {type: box, size: [0.04, 0.04, 0.4364], position: [0.3708, 0.407, -0.0818], rpy: [0.0, 0.0, 0.1251]}
  - {type: box, size: [0.04, 0.04, 0.4364], position: [0.8309, -0.2558, -0.0818], rpy: [0.0, 0.0, 0.1251]}
  - {type: box, size: [0.04, 0.04, 0.4364], position: [0.7417, 0.4536, -0.0818], rpy: [0.0, 0.0, 0.1251]}
  - {type: box, size: [0.0956, 0.0734, 0.2152], position: [0.5184, 0.0183, 0.274], rpy: [0.0, 0.0, 0.1278]}
  - {type: cylinder, radius: 0.0388, length: 0.2914, position: [0.4922, 0.3052, 0.312], rpy: [0.0, 0.0, 0.1251]}
  - {type: box, size: [0.1142, 0.094, 0.1772], position: [0.4968, -0.2441, 0.255], rpy: [0.0, 0.0, 0.1392]}
