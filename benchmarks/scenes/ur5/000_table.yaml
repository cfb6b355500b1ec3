# navigation suite: ur5, family 'table', seed 0 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 46 cm from the target; the straight joint motion to an IK goal collides (wrist_1_link - obstacles[7] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 274 mm; OMPL RRTConnect + IK goal: clear, 2.10 s
robot: ../../../robots/ur5.yaml
map: ../../../maps/ur5.npz
start: [-0.91878, -1.07546, 1.87571, -1.52999, -1.72751, -0.03332]
target: {position: [0.4747, 0.1262, 0.0819]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3518, 0.7895, 0.0262], position: [0.4681, 0.0645, -0.0551], rpy: [0.0, 0.0, 0.137]}
  - {type: box, size: [0.035, 0.035, 0.2851], position: [0.3702, -0.321, -0.2107], rpy: [0.0, 0.0, 0.137]}
  - {type: box, size: [0.035, 0.035, 0.2851], position: [0.2695, 0.4092, -0.2107], rpy: [0.0, 0.0, 0.137]}
  - {type: box, size: [0.035, 0.035, 0.2851], position: [0.6667, -0.2801, -0.2107], rpy: [0.0, 0.0, 0.137]}
  - {type: box, size: [0.035, 0.035, 0.2851], position: [0.5661, 0.45, -0.2107], rpy: [0.0, 0.0, 0.137]}
  - {type: box, size: [0.0548, 0.0846, 0.2285], position: [0.5056, -0.007, 0.0723], rpy: [0.0, 0.0, 0.2748]}
  - {type: cylinder, radius: 0.0257, length: 0.2331, position: [0.4583, 0.2446, 0.0746], rpy: [0.0, 0.0, 0.137]}
  - {type: cylinder, radius: 0.0302, length: 0.1722, position: [0.4262, -0.0752, 0.0442], rpy: [0.0, 0.0, 0.137]}
