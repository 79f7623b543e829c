# The provenance test (tests/workflow/test_provenance_reruns.py): the paper's five on short runs and one
# small sweep, no recordings, a shallow bracket depth; the smallest run with every kind of
# job whose re-runs it counts.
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
chunk_size: 6
recordings: false
sweep_slopes: false
accessibility:
  depth: 1
