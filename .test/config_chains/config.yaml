# Chains in the workflow (tests/workflow/test_chain_workflow.py): the paper's five on short runs, two chain
# scenarios from package scenarios (on their own base: 1 s cycles, here two of them), a
# sweep over N (2, 3 and 5 links in one runs tree with the two-link scenarios: the readers'
# test) and two over Purcell's square; no recordings.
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
  purcell_square: {from: purcell_square, solver.t_end_s: 2.0}
  travelling_wave: {from: travelling_wave, solver.t_end_s: 2.0}
  chain: {from: purcell_square, solver.t_end_s: 2.0}
sweeps:
  links:                      # N = 2 flaps reciprocally (no net motion), N = 3 and 5 swim
    scenario: travelling_wave
    grid:
      geometry.links: [2, 3, 5]
  amplitude:                  # Purcell's square of half-side pi/6 and pi/3
    scenario: purcell_square
    grid:
      drive.amplitude_rad: [0.5235987755982988, 1.0471975511965976]
  arms:                       # outer links half and equal to the middle one
    scenario: purcell_square
    grid:
      geometry.length_m: [[0.5e-3, 1.0e-3, 0.5e-3], [1.0e-3, 1.0e-3, 1.0e-3]]
chunk_size: 6
recordings: false
sweep_slopes: false
accessibility:
  depth: 2
