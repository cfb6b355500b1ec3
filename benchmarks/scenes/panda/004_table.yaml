# navigation suite: panda, family 'table', seed 9 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 38 cm from the target; the straight joint motion to an IK goal collides (panda_hand - obstacles[6] (cylinder))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 110 mm; OMPL RRTConnect + IK goal: clear, 1.73 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.52381, 0.33862, 0.73131, -2.01777, 0.17681, 2.15919, 0.66232]
target: {position: [0.4933, 0.3261, 0.2615]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.5166, 0.879, 0.03], position: [0.4849, 0.1882, 0.1255], rpy: [0.0, 0.0, 0.3702]}
  - {type: box, size: [0.04, 0.04, 0.4105], position: [0.4202, -0.2762, -0.0948], rpy: [0.0, 0.0, 0.3702]}
  - {type: box, size: [0.04, 0.04, 0.4105], position: [0.1239, 0.4874, -0.0948], rpy: [0.0, 0.0, 0.3702]}
  - {type: box, size: [0.04, 0.04, 0.4105], position: [0.8459, -0.1109, -0.0948], rpy: [0.0, 0.0, 0.3702]}
  - {type: box, size: [0.04, 0.04, 0.4105], position: [0.5496, 0.6526, -0.0948], rpy: [0.0, 0.0, 0.3702]}
  - {type: box, size: [0.1264, 0.0719, 0.2044], position: [0.5267, 0.1852, 0.2427], rpy: [0.0, 0.0, 0.6602]}
  - {type: cylinder, radius: 0.0446, length: 0.1858, position: [0.4382, 0.4678, 0.2334], rpy: [0.0, 0.0, 0.3702]}
