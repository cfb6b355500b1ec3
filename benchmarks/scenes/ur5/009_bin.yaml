# navigation suite: ur5, family 'bin', seed 4002 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 39 cm from the target; the straight joint motion to an IK goal collides (wrist_2_link - obstacles[4] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 252 mm; OMPL RRTConnect + IK goal: clear, 3.01 s
robot: ../../../robots/ur5.yaml
map: ../../../maps/ur5.npz
start: [-0.76409, -0.85002, 1.34289, -1.8575, -1.81308, 0.0546]
target: {position: [0.5362, -0.0417, 0.0564]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.5503, 0.547, 0.035], position: [0.5256, -0.0894, -0.0933], rpy: [0.0, 0.0, 0.0915]}
  - {type: box, size: [0.3185, 0.3152, 0.0152], position: [0.5256, -0.0894, -0.0682], rpy: [0.0, 0.0, 0.0915]}
  - {type: box, size: [0.0152, 0.3152, 0.205], position: [0.3746, -0.1033, 0.0354], rpy: [0.0, 0.0, 0.0915]}
  - {type: box, size: [0.0152, 0.3152, 0.205], position: [0.6766, -0.0756, 0.0354], rpy: [0.0, 0.0, 0.0915]}
  - {type: box, size: [0.2881, 0.0152, 0.205], position: [0.5393, -0.2388, 0.0354], rpy: [0.0, 0.0, 0.0915]}
  - {type: box, size: [0.2881, 0.0152, 0.205], position: [0.5119, 0.0599, 0.0354], rpy: [0.0, 0.0, 0.0915]}
