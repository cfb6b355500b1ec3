# navigation suite: panda, family 'overhang', seed 2007 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 48 cm from the target; the straight joint motion to an IK goal collides (panda_leftfinger - obstacles[0] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): misses by 271 mm; OMPL RRTConnect + IK goal: clear, 4.89 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.03302, 0.09652, -0.2213, -1.47227, -0.07167, 2.21138, 0.68958]
target: {position: [0.5869, 0.0388, 0.2389]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3406, 0.7693, 0.0261], position: [0.5941, -0.0163, 0.3665], rpy: [0.0, 0.0, 0.2599]}
  - {type: cylinder, radius: 0.025, length: 0.4535, position: [0.8209, -0.323, 0.1267], rpy: [0.0, 0.0, 0.2599]}
  - {type: cylinder, radius: 0.025, length: 0.4535, position: [0.6386, 0.3625, 0.1267], rpy: [0.0, 0.0, 0.2599]}
