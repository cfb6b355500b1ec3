# navigation suite: ur5, family 'shelf', seed 3003 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 63 cm from the target; the straight joint motion to an IK goal collides (wrist_1_link - obstacles[1] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 615 mm; OMPL RRTConnect + IK goal: clear, 7.89 s
robot: ../../../robots/ur5.yaml
map: ../../../maps/ur5.npz
start: [-0.45529, -1.15234, 1.98975, -1.60868, -1.62744, 0.10333]
target: {position: [0.6341, -0.2149, 0.6525]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3024, 0.7053, 0.0175], position: [0.5955, -0.3453, -0.043], rpy: [0.0, 0.0, -0.4377]}
  - {type: box, size: [0.3024, 0.7053, 0.0175], position: [0.5955, -0.3453, 0.2428], rpy: [0.0, 0.0, -0.4377]}
  - {type: box, size: [0.3024, 0.7053, 0.0175], position: [0.5955, -0.3453, 0.5286], rpy: [0.0, 0.0, -0.4377]}
  - {type: box, size: [0.3024, 0.7053, 0.0175], position: [0.5955, -0.3453, 0.8144], rpy: [0.0, 0.0, -0.4377]}
  - {type: box, size: [0.0175, 0.7053, 0.8748], position: [0.7245, -0.4057, 0.3857], rpy: [0.0, 0.0, -0.4377]}
  - {type: box, size: [0.3024, 0.0175, 0.8748], position: [0.4497, -0.6568, 0.3857], rpy: [0.0, 0.0, -0.4377]}
  - {type: box, size: [0.3024, 0.0175, 0.8748], position: [0.7413, -0.0338, 0.3857], rpy: [0.0, 0.0, -0.4377]}
  - {type: box, size: [0.3024, 0.0175, 0.8748], position: [0.5955, -0.3453, 0.3857], rpy: [0.0, 0.0, -0.4377]}
