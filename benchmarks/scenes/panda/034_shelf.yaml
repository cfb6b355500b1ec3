# navigation suite: panda, family 'shelf', seed 3017 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 51 cm from the target; the straight joint motion to an IK goal collides (panda_leftfinger - obstacles[1] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 196 mm; OMPL RRTConnect + IK goal: clear, 7.15 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.01585, -0.44404, 0.17691, -1.77793, -0.0697, 1.8519, 0.68264]
target: {position: [0.7545, -0.0566, 0.4191]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3383, 0.6682, 0.02], position: [0.7561, -0.0266, 0.2939], rpy: [0.0, 0.0, -0.1572]}
  - {type: box, size: [0.3383, 0.6682, 0.02], position: [0.7561, -0.0266, 0.6031], rpy: [0.0, 0.0, -0.1572]}
  - {type: box, size: [0.3383, 0.6682, 0.02], position: [0.7561, -0.0266, 0.9122], rpy: [0.0, 0.0, -0.1572]}
  - {type: box, size: [0.02, 0.6682, 0.6383], position: [0.9133, -0.0515, 0.6031], rpy: [0.0, 0.0, -0.1572]}
  - {type: box, size: [0.3383, 0.02, 0.6383], position: [0.7054, -0.3467, 0.6031], rpy: [0.0, 0.0, -0.1572]}
  - {type: box, size: [0.3383, 0.02, 0.6383], position: [0.8069, 0.2935, 0.6031], rpy: [0.0, 0.0, -0.1572]}
