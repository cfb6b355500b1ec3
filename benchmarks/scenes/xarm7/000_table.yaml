# navigation suite: xarm7, family 'table', seed 12 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 43 cm from the target; the straight joint motion to an IK goal collides (link6 - obstacles[7] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 137 mm; OMPL RRTConnect + IK goal: clear, 3.76 s
robot: ../../../robots/xarm7.yaml
map: ../../../maps/xarm7.npz
start: [-0.59808, 0.45536, -0.65969, 1.08401, -0.10145, 0.7845, -0.10969]
target: {position: [0.5182, -0.2363, 0.1805]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.374, 0.6898, 0.0263], position: [0.52, -0.1323, 0.0308], rpy: [0.0, 0.0, -0.2492]}
  - {type: box, size: [0.035, 0.035, 0.3052], position: [0.2857, -0.4015, -0.1349], rpy: [0.0, 0.0, -0.2492]}
  - {type: box, size: [0.035, 0.035, 0.3052], position: [0.4429, 0.2161, -0.1349], rpy: [0.0, 0.0, -0.2492]}
  - {type: box, size: [0.035, 0.035, 0.3052], position: [0.5972, -0.4807, -0.1349], rpy: [0.0, 0.0, -0.2492]}
  - {type: box, size: [0.035, 0.035, 0.3052], position: [0.7543, 0.1368, -0.1349], rpy: [0.0, 0.0, -0.2492]}
  - {type: cylinder, radius: 0.0407, length: 0.1631, position: [0.4894, -0.3495, 0.1255], rpy: [0.0, 0.0, -0.2492]}
  - {type: box, size: [0.0854, 0.0485, 0.1877], position: [0.5414, -0.1386, 0.1378], rpy: [0.0, 0.0, 0.0073]}
  - {type: box, size: [0.1012, 0.0836, 0.2033], position: [0.3866, -0.3281, 0.1456], rpy: [0.0, 0.0, 0.1224]}
