# navigation suite: panda, family 'shelf', seed 3000 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 40 cm from the target; the straight joint motion to an IK goal collides (panda_hand - obstacles[1] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 197 mm; OMPL RRTConnect + IK goal: clear, 10.45 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.08585, -0.38295, 0.12447, -1.8871, 0.22041, 1.82082, 0.77418]
target: {position: [0.669, 0.0023, 0.3936]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3337, 0.6583, 0.02], position: [0.6954, -0.0884, 0.2716], rpy: [0.0, 0.0, -0.0635]}
  - {type: box, size: [0.3337, 0.6583, 0.02], position: [0.6954, -0.0884, 0.6008], rpy: [0.0, 0.0, -0.0635]}
  - {type: box, size: [0.3337, 0.6583, 0.02], position: [0.6954, -0.0884, 0.93], rpy: [0.0, 0.0, -0.0635]}
  - {type: box, size: [0.02, 0.6583, 0.6784], position: [0.852, -0.0984, 0.6008], rpy: [0.0, 0.0, -0.0635]}
  - {type: box, size: [0.3337, 0.02, 0.6784], position: [0.6752, -0.4069, 0.6008], rpy: [0.0, 0.0, -0.0635]}
  - {type: box, size: [0.3337, 0.02, 0.6784], position: [0.7157, 0.23, 0.6008], rpy: [0.0, 0.0, -0.0635]}
