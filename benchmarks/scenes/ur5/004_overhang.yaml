# navigation suite: ur5, family 'overhang', seed 2000 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 39 cm from the target; the straight joint motion to an IK goal collides (wrist_3_link - obstacles[0] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 298 mm; OMPL RRTConnect + IK goal: clear, 3.39 s
robot: ../../../robots/ur5.yaml
map: ../../../maps/ur5.npz
start: [-0.42299, -1.62012, 1.55841, -1.61598, -1.79301, -0.11473]
target: {position: [0.5597, -0.1237, 0.0935]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3498, 0.6241, 0.0198], position: [0.5682, -0.1998, 0.2716], rpy: [0.0, 0.0, 0.0751]}
  - {type: cylinder, radius: 0.0219, length: 0.4401, position: [0.7379, -0.4737, 0.0416], rpy: [0.0, 0.0, 0.0751]}
  - {type: cylinder, radius: 0.0219, length: 0.4401, position: [0.695, 0.0964, 0.0416], rpy: [0.0, 0.0, 0.0751]}
