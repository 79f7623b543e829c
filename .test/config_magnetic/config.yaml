# The magnetic scallop and the wall through the whole workflow: short runs of two magnetic
# scenarios and of Purcell's swimmer near a wall, and a sweep over the wall's distance with
# its slopes (the rescaled solve of a free hinge moved by a square field).
base:
  solver:
    t_end_s: 8.0
    output_rate_Hz: 10.0
scenarios:
  symmetric: {drive.opening_fraction: 0.5}
  asymmetric: {drive.opening_fraction: 0.75}
  high_mu0: {drive.opening_fraction: 0.75, fluid.mu0_Pa_s: 0.6}
  low_n: {drive.opening_fraction: 0.75, fluid.n: 0.2}
  long_period: {drive.opening_fraction: 0.75, drive.period_s: 6.0}
  magnetic_both: {from: magnetic_both, solver.t_end_s: 12.0, solver.output_rate_Hz: 10.0}
  magnetic_one_wall: {from: magnetic_one_wall, solver.t_end_s: 12.0,
                      solver.output_rate_Hz: 10.0}
  purcell_square_wall: {from: purcell_square_wall, solver.t_end_s: 2.0}
sweeps:
  wall_distance:
    scenario: magnetic_both
    grid:
      fluid.wall_distance_m: [0.6e-3, 1.6e-3]
chunk_size: 6
recordings: true
sweep_slopes: true
accessibility:
  depth: 2
