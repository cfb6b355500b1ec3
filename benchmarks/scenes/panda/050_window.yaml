# navigation suite: panda, family 'window', seed 5048 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 46 cm from the target; the straight joint motion to an IK goal collides (panda_rightfinger - obstacles[3] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 209 mm; OMPL RRTConnect + IK goal: clear, 1.84 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.08323, -0.44993, -0.22172, -1.61499, -0.0916, 1.89917, 0.88601]
target: {position: [0.6728, -0.2844, 0.528]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.0261, 0.4142, 1.1], position: [0.3866, -0.6323, 0.45], rpy: [0.0, 0.0, -0.2943]}
  - {type: box, size: [0.0261, 0.4904, 1.1], position: [0.6615, 0.2747, 0.45], rpy: [0.0, 0.0, -0.2943]}
  - {type: box, size: [0.0261, 0.4955, 0.4545], position: [0.5185, -0.197, 0.1272], rpy: [0.0, 0.0, -0.2943]}
  - {type: box, size: [0.0261, 0.4955, 0.3566], position: [0.5185, -0.197, 0.8217], rpy: [0.0, 0.0, -0.2943]}
