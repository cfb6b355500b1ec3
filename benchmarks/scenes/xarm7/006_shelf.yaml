# navigation suite: xarm7, family 'shelf', seed 3016 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 64 cm from the target; the straight joint motion to an IK goal collides (link7 - obstacles[1] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 222 mm; OMPL RRTConnect + IK goal: clear, 11.94 s
robot: ../../../robots/xarm7.yaml
map: ../../../maps/xarm7.npz
start: [-0.10142, -0.37195, -0.14276, 1.11958, -0.07356, 1.0588, 0.12946]
target: {position: [0.4747, 0.4406, 0.2337]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3002, 0.7489, 0.0175], position: [0.5783, 0.2471, 0.1359], rpy: [0.0, 0.0, 0.2937]}
  - {type: box, size: [0.3002, 0.7489, 0.0175], position: [0.5783, 0.2471, 0.3857], rpy: [0.0, 0.0, 0.2937]}
  - {type: box, size: [0.3002, 0.7489, 0.0175], position: [0.5783, 0.2471, 0.6355], rpy: [0.0, 0.0, 0.2937]}
  - {type: box, size: [0.0175, 0.7489, 0.5171], position: [0.7136, 0.288, 0.3857], rpy: [0.0, 0.0, 0.2937]}
  - {type: box, size: [0.3002, 0.0175, 0.5171], position: [0.6841, -0.1029, 0.3857], rpy: [0.0, 0.0, 0.2937]}
  - {type: box, size: [0.3002, 0.0175, 0.5171], position: [0.4724, 0.5971, 0.3857], rpy: [0.0, 0.0, 0.2937]}
