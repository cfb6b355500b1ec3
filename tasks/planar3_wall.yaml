# planar3 behind a wall: the hand starts right of a wall that stands between it and the
# target. The straight virtual target drives the hand into the wall, where the descent stops
# (a local minimum of target + obstacle fields); the navigation field on the map's lateral
# connections leads the arm under the wall's lower end and up to the target.
robot: ../robots/planar3.yaml
map: ../maps/planar3.npz
start: home                        # hand at (1.0, 1.73)
target: {position: [0.2, 2.0, 0.0]}
duration: 3.0
dt: 0.01
obstacles:
  - {type: box, size: [0.1, 1.2, 0.3], position: [0.6, 2.1, 0.0]}   # the wall, y in [1.5, 2.7]
