# A target outside the workspace: the hand hits the boundary and slides along it to the
# point closest to the target (section 5); the residual is reported and the exit status is 1.
robot: ../robots/planar2.yaml
map: ../maps/planar2.npz
start: home
target: {position: [2.2, 1.2, 0.0]}
duration: 2.0
dt: 0.01
