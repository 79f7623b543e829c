# A tiny workflow config for the tests: short runs, small grids, small chunks.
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
sweeps:
  n:
    scenario: asymmetric
    grid:
      fluid.n: [0.3, 1.0]
  n_x_mu0:
    scenario: asymmetric
    mode: product
    grid:
      fluid.n: [0.2, 0.5]
      fluid.mu0_Pa_s: [0.1, 0.6]
chunk_size: 3
recordings: true
accessibility:
  depth: 2
