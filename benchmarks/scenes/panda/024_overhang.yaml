# navigation suite: panda, family 'overhang', seed 2006 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 49 cm from the target; the straight joint motion to an IK goal collides (panda_rightfinger - obstacles[0] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_leftfinger - obstacles[0] (box)); OMPL RRTConnect + IK goal: clear, 4.26 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [0.11367, 0.09156, -0.25574, -1.58751, 0.01543, 2.11501, 0.67917]
target: {position: [0.5778, 0.1407, 0.1845]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.3292, 0.8787, 0.0296], position: [0.5871, 0.2232, 0.314], rpy: [0.0, 0.0, 0.372]}
  - {type: cylinder, radius: 0.025, length: 0.3992, position: [0.8613, -0.1092, 0.0996], rpy: [0.0, 0.0, 0.372]}
  - {type: cylinder, radius: 0.025, length: 0.3992, position: [0.5637, 0.6535, 0.0996], rpy: [0.0, 0.0, 0.372]}
