# A motion library: the Go1's three-cycle trot (single rigid body, examples/go1_trot_forward_srb.yaml)
# for every forward displacement from 0.2 m to 1.6 m. Each case starts from the nearest
# finished one's solution (warm_start: nearest), as continuation does; docs/batch.md measures
# what that saves against cold starts.
#   build/bin/galileo batch examples/batch/go1_trot_library.yaml --out results/trot_library
#   mpirun -n 3 build/bin/galileo batch examples/batch/go1_trot_library.yaml --out results/trot_library
problem: ../go1_trot_forward_srb.yaml
warm_start: nearest
grid:
  schedule.goal.displacement:
    - [0.2, 0, 0]
    - [0.4, 0, 0]
    - [0.6, 0, 0]
    - [0.8, 0, 0]
    - [1.0, 0, 0]
    - [1.2, 0, 0]
    - [1.4, 0, 0]
    - [1.6, 0, 0]
