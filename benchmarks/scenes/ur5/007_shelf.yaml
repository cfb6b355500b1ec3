# navigation suite: ur5, family 'shelf', seed 3011 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 36 cm from the target; the straight joint motion to an IK goal collides (wrist_3_link - obstacles[1] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 304 mm; OMPL RRTConnect + IK goal: clear, 10.88 s
robot: ../../../robots/ur5.yaml
map: ../../../maps/ur5.npz
start: [0.29592, -1.78179, 1.5725, -1.57043, -1.49907, 0.04952]
target: {position: [0.6151, 0.2176, 0.2775]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.2727, 0.6682, 0.0175], position: [0.6057, 0.2165, 0.1657], rpy: [0.0, 0.0, 0.347]}
  - {type: box, size: [0.2727, 0.6682, 0.0175], position: [0.6057, 0.2165, 0.4163], rpy: [0.0, 0.0, 0.347]}
  - {type: box, size: [0.2727, 0.6682, 0.0175], position: [0.6057, 0.2165, 0.6669], rpy: [0.0, 0.0, 0.347]}
  - {type: box, size: [0.0175, 0.6682, 0.5187], position: [0.7257, 0.2599, 0.4163], rpy: [0.0, 0.0, 0.347]}
  - {type: box, size: [0.2727, 0.0175, 0.5187], position: [0.7164, -0.0895, 0.4163], rpy: [0.0, 0.0, 0.347]}
  - {type: box, size: [0.2727, 0.0175, 0.5187], position: [0.4951, 0.5225, 0.4163], rpy: [0.0, 0.0, 0.347]}
