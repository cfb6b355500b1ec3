# navigation suite: panda, family 'sphere', seed 6027 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 58 cm from the target; the straight joint motion to an IK goal collides (panda_hand - obstacles[0] (sphere))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_link6 - obstacles[0] (sphere)); OMPL RRTConnect + IK goal: clear, 1.05 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.16243, -0.21467, -0.42508, -2.43182, -0.06778, 1.80004, 0.92133]
target: {position: [0.6409, 0.2519, 0.2342]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: sphere, radius: 0.1327, position: [0.5118, 0.0081, 0.2719]}
  - {type: sphere, radius: 0.0769, position: [0.753, -0.1374, 0.2901]}
