# navigation suite: panda, family 'shelf', seed 3014 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 49 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[1] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 182 mm; OMPL RRTConnect + IK goal: clear, 2.20 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.22874, 0.00831, -0.42321, -2.24066, -0.07121, 1.9425, 0.92507]
target: {position: [0.6611, -0.2259, 0.7386]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3301, 0.8997, 0.02], position: [0.6702, 0.0016, 0.2506], rpy: [0.0, 0.0, 0.0941]}
  - {type: box, size: [0.3301, 0.8997, 0.02], position: [0.6702, 0.0016, 0.6043], rpy: [0.0, 0.0, 0.0941]}
  - {type: box, size: [0.3301, 0.8997, 0.02], position: [0.6702, 0.0016, 0.9579], rpy: [0.0, 0.0, 0.0941]}
  - {type: box, size: [0.02, 0.8997, 0.7273], position: [0.8246, 0.0161, 0.6043], rpy: [0.0, 0.0, 0.0941]}
  - {type: box, size: [0.3301, 0.02, 0.7273], position: [0.7115, -0.4363, 0.6043], rpy: [0.0, 0.0, 0.0941]}
  - {type: box, size: [0.3301, 0.02, 0.7273], position: [0.6289, 0.4395, 0.6043], rpy: [0.0, 0.0, 0.0941]}
