# The switched system of thesis section 2.4.3, eqs. (2.43)-(2.44).
# Continuous-time A matrices: with h given, A_i = expm(A_ci h).
# Run:  python -m coop switched data/specs/chapter2_example.yaml --kappa 2-6 --metzler-step 0.1
h: 0.1
H: [[-1], [1], [1]]
subsystems:
  - A: [[0, 1, 0], [0, 0, 1], [-45, -29, 1]]
    C: [[3, 0, 2]]
  - A: [[0, 1, 0], [0, 0, 1], [10, -5, -50]]
    C: [[1, 0, 2]]
