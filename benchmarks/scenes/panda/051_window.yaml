# navigation suite: panda, family 'window', seed 5054 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 47 cm from the target; the straight joint motion to an IK goal collides (panda_link7 - obstacles[3] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 156 mm; OMPL RRTConnect + IK goal: clear, 6.78 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.07897, -0.71353, -0.06145, -1.90763, 0.01198, 1.55041, 0.75094]
target: {position: [0.6046, -0.07, 0.4165]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.025, 0.4253, 1.1], position: [0.5307, -0.458, 0.45], rpy: [0.0, 0.0, 0.0567]}
  - {type: box, size: [0.025, 0.5525, 1.1], position: [0.4791, 0.4516, 0.45], rpy: [0.0, 0.0, 0.0567]}
  - {type: box, size: [0.025, 0.4222, 0.3614], position: [0.5067, -0.035, 0.0807], rpy: [0.0, 0.0, 0.0567]}
  - {type: box, size: [0.025, 0.4222, 0.4279], position: [0.5067, -0.035, 0.7861], rpy: [0.0, 0.0, 0.0567]}
