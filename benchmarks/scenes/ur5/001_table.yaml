# navigation suite: ur5, family 'table', seed 1 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 54 cm from the target; the straight joint motion to an IK goal collides (forearm_link - obstacles[7] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 141 mm; OMPL RRTConnect + IK goal: clear, 9.29 s
robot: ../../../robots/ur5.yaml
map: ../../../maps/ur5.npz
start: [0.73599, -1.05906, 1.76103, -1.45285, -1.40699, -0.11524]
target: {position: [0.6019, -0.0167, 0.0957]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.474, 0.6799, 0.0262], position: [0.5558, 0.0066, -0.0416], rpy: [0.0, 0.0, 0.0118]}
  - {type: box, size: [0.035, 0.035, 0.2986], position: [0.3487, -0.3096, -0.204], rpy: [0.0, 0.0, 0.0118]}
  - {type: box, size: [0.035, 0.035, 0.2986], position: [0.3413, 0.3178, -0.204], rpy: [0.0, 0.0, 0.0118]}
  - {type: box, size: [0.035, 0.035, 0.2986], position: [0.7702, -0.3047, -0.204], rpy: [0.0, 0.0, 0.0118]}
  - {type: box, size: [0.035, 0.035, 0.2986], position: [0.7628, 0.3228, -0.204], rpy: [0.0, 0.0, 0.0118]}
  - {type: cylinder, radius: 0.0225, length: 0.2228, position: [0.6031, -0.1202, 0.0829], rpy: [0.0, 0.0, 0.0118]}
  - {type: box, size: [0.0618, 0.0581, 0.2261], position: [0.599, 0.0934, 0.0846], rpy: [0.0, 0.0, -0.0463]}
  - {type: cylinder, radius: 0.0377, length: 0.216, position: [0.4496, 0.2118, 0.0795], rpy: [0.0, 0.0, 0.0118]}
