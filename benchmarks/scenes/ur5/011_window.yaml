# navigation suite: ur5, family 'window', seed 5005 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 41 cm from the target; the straight joint motion to an IK goal collides (wrist_3_link - obstacles[1] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 88 mm; OMPL RRTConnect + IK goal: clear, 8.41 s
robot: ../../../robots/ur5.yaml
map: ../../../maps/ur5.npz
start: [-0.48541, -1.82259, 1.23901, -1.51828, -1.56838, -0.04521]
target: {position: [0.5383, -0.1787, 0.3464]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.0197, 0.4151, 0.9614], position: [0.3517, -0.5182, 0.3023], rpy: [0.0, 0.0, -0.2729]}
  - {type: box, size: [0.0197, 0.4024, 0.9614], position: [0.5713, 0.2665, 0.3023], rpy: [0.0, 0.0, -0.2729]}
  - {type: box, size: [0.0197, 0.4061, 0.3335], position: [0.4623, -0.1228, -0.0117], rpy: [0.0, 0.0, -0.2729]}
  - {type: box, size: [0.0197, 0.4061, 0.3037], position: [0.4623, -0.1228, 0.6311], rpy: [0.0, 0.0, -0.2729]}
