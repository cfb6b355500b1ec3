# navigation suite: panda, family 'shelf', seed 3011 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 41 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[2] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 231 mm; OMPL RRTConnect + IK goal: clear, 7.33 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.25197, -0.41632, 0.24236, -1.91286, 0.11596, 1.94379, 0.69393]
target: {position: [0.6822, 0.2411, 0.4217]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.312, 0.7645, 0.02], position: [0.6715, 0.2399, 0.2937], rpy: [0.0, 0.0, 0.347]}
  - {type: box, size: [0.312, 0.7645, 0.02], position: [0.6715, 0.2399, 0.5805], rpy: [0.0, 0.0, 0.347]}
  - {type: box, size: [0.312, 0.7645, 0.02], position: [0.6715, 0.2399, 0.8672], rpy: [0.0, 0.0, 0.347]}
  - {type: box, size: [0.02, 0.7645, 0.5935], position: [0.8089, 0.2896, 0.5805], rpy: [0.0, 0.0, 0.347]}
  - {type: box, size: [0.312, 0.02, 0.5935], position: [0.7981, -0.1101, 0.5805], rpy: [0.0, 0.0, 0.347]}
  - {type: box, size: [0.312, 0.02, 0.5935], position: [0.5449, 0.59, 0.5805], rpy: [0.0, 0.0, 0.347]}
