# The academic example of thesis section 4.1.3, eq. (4.35): two decoupled inverted pendulums on
# carts, m = (2, 4) kg, l = 1 m, M = 10 kg, g = 9.8 m/s^2, weights d = 0.5, h = 0.2 s.
# State x = [r, r_dot, theta, theta_dot], input u = f [N], output z = [r, theta, d u].
# H_i sets the initial angle: pi/3 and -pi/4 rad.
# Run:  python -m coop design data/specs/chapter4_academic.yaml --kappa 4
h: 0.2
plants:
  - name: pendulum 1
    A: [[0, 1, 0, 0], [0, 0, 1.96, 0], [0, 0, 0, 1], [0, 0, 11.76, 0]]
    B: [[0], [0.1], [0], [0.1]]
    C: [[1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 0]]
    D: [[0], [0], [0.5]]
    H: [[0], [0], [1.0471975511965976], [0]]
  - name: pendulum 2
    A: [[0, 1, 0, 0], [0, 0, 3.92, 0], [0, 0, 0, 1], [0, 0, 13.72, 0]]
    B: [[0], [0.1], [0], [0.1]]
    C: [[1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 0]]
    D: [[0], [0], [0.5]]
    H: [[0], [0], [-0.7853981633974483], [0]]
