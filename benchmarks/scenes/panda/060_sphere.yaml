# navigation suite: panda, family 'sphere', seed 6019 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 48 cm from the target; the straight joint motion to an IK goal collides (panda_link6 - obstacles[0] (sphere))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (panda_link7 - obstacles[0] (sphere)); OMPL RRTConnect + IK goal: clear, 0.61 s
robot: ../../../robots/panda.yaml
map: ../../../maps/panda.npz
start: [-0.01706, -0.05296, 0.13772, -2.56245, -0.07544, 1.85149, 0.68162]
target: {position: [0.7157, -0.2117, 0.4494]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: sphere, radius: 0.0872, position: [0.5238, -0.093, 0.3663]}
  - {type: sphere, radius: 0.0557, position: [0.3927, -0.2475, 0.3389]}
