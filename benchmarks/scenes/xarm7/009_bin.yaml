# navigation suite: xarm7, family 'bin', seed 4001 (benchmarks/nav_scenes.py, benchmarks/build_nav_suite.py)
# start hand 34 cm from the target; the straight joint motion to an IK goal collides (link6 - obstacles[5] (box))
# straight descent (obstacle field 0.3 / 5 cm, exact): collides (link7 - obstacles[5] (box)); OMPL RRTConnect + IK goal: clear, 1.75 s
robot: ../../../robots/xarm7.yaml
map: ../../../maps/xarm7.npz
start: [0.15419, 0.57468, -0.05571, 1.19668, 0.13587, 0.92547, -0.02094]
target: {position: [0.4198, -0.2667, 0.1753]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.5315, 0.5434, 0.035], position: [0.3988, -0.2521, 0.0107], rpy: [0.0, 0.0, -0.4336]}
  - {type: box, size: [0.2879, 0.2999, 0.0096], position: [0.3988, -0.2521, 0.033], rpy: [0.0, 0.0, -0.4336]}
  - {type: box, size: [0.0096, 0.2999, 0.1594], position: [0.2725, -0.1936, 0.1167], rpy: [0.0, 0.0, -0.4336]}
  - {type: box, size: [0.0096, 0.2999, 0.1594], position: [0.5251, -0.3105, 0.1167], rpy: [0.0, 0.0, -0.4336]}
  - {type: box, size: [0.2687, 0.0096, 0.1594], position: [0.3378, -0.3838, 0.1167], rpy: [0.0, 0.0, -0.4336]}
  - {type: box, size: [0.2687, 0.0096, 0.1594], position: [0.4598, -0.1204, 0.1167], rpy: [0.0, 0.0, -0.4336]}
